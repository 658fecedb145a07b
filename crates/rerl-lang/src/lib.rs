//! # rerl-lang: regular expressions over a task alphabet
//!
//! The bottom layer of rerl. A task is a regular expression over a small alphabet of task symbols
//! (`W` wood, `I` iron, ...). This crate defines:
//!
//! - [`Alphabet`]: an ordered set of one-character task symbols.
//! - [`Regex`]: the tree `∅ | ε | a | e? | e* | e1e2... | e1|e2|...`, exactly as built (costs depend
//!   on the tree).
//! - [`CostModel`]: the additive cost of a tree, with the paper's presets
//!   [`CostModel::table2`] and [`CostModel::table4`].
//!
//! Parsing, printing, simplification and compilation to `regex-automata` DFAs live in their own
//! modules.
//!
//! **Architecture Invariant:** this crate does no I/O and depends on no other rerl crate.

mod alphabet;
mod cost;
mod error;
mod regex;

pub use alphabet::Alphabet;
pub use cost::{Cost, CostModel};
pub use error::LangError;
pub use regex::Regex;
