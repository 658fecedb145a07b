//! # rerl-synth: exact minimal-cost regex synthesis
//!
//! Given positive and negative example strings ([`Examples`]) and a
//! [`CostModel`](rerl_lang::CostModel), find a regex of *minimal* total cost that accepts every
//! positive and rejects every negative, or the K cheapest such regexes that are pairwise distinct
//! on a universe of strings.
//!
//! (The algorithm and its minimality argument are described here once implemented.)
//!
//! **Architecture Invariant:** this crate does no I/O; it depends only on `rerl-lang`.

mod examples;
mod format;
mod search;

pub use examples::{Examples, SynthError};
pub use format::{parse_examples, Format, FormatError};
pub use search::{synthesize, Limits, Outcome, Solution, Stats, StopReason, SynthOptions};
