//! # rerl-lang: regular expressions over a task alphabet
//!
//! The bottom layer of rerl. A task is a regular expression over a small alphabet of task symbols
//! (`W` wood, `I` iron, `S` station, `G` gem, ...), and everything above this crate (the
//! synthesizer, the reward models, the environments) speaks in these regexes. This crate defines:
//!
//! - [`Alphabet`]: an ordered set of one-character task symbols.
//! - [`Regex`]: the tree `∅ | ε | a | e? | e* | e1e2... | e1|e2|...`, kept exactly as built
//!   (costs depend on the tree). [`Regex::parse`] reads the paper's notation, `Display` prints it
//!   back with minimal parentheses so that `parse(print(r)) == r`, and [`Regex::simplify`] is a
//!   separate, language-preserving rewrite.
//! - [`CostModel`]: the additive cost of a tree, with the paper's presets
//!   [`CostModel::table2`] and [`CostModel::table4`].
//! - [`Dfa`]: the minimal complete automaton of a regex over an alphabet ([`Regex::compile`]),
//!   with whole-string matching, dead-state detection and distance to acceptance for reward
//!   shaping and planning, and language equality and inclusion ([`Regex::equivalent`],
//!   [`Regex::included_in`], [`Regex::shortest_counterexample`]).
//!
//! Compilation goes through `regex-syntax`'s `Hir`, built node by node (no pattern string), and a
//! `regex-automata` dense DFA; [`Regex::matches_naive`] is a slow tree-walking reference used to
//! test it.
//!
//! ```
//! use rerl_lang::{Alphabet, CostModel, Regex};
//!
//! let alphabet = Alphabet::new("WISG")?;
//! // Table 3, task c2: iron or wood, some gems, wood or station.
//! let task = Regex::parse("(W|I)G*(W|S)", &alphabet)?;
//! assert_eq!(task.to_string(), "(W|I)G*(W|S)");
//! // 2 unions (10+10+20 each), a star (10+20), 2 concatenations (5 each).
//! assert_eq!(CostModel::table4().cost(&task), 120);
//!
//! let dfa = task.compile(&alphabet)?;
//! assert!(dfa.is_match("WGGS"));
//! assert!(!dfa.is_match("WGG"));
//! assert_eq!(dfa.distance_to_accept(dfa.state_after("WGG").unwrap()), Some(1));
//! # Ok::<(), rerl_lang::LangError>(())
//! ```
//!
//! **Architecture Invariant:** this crate does no I/O and depends on no other rerl crate.
//! **Architecture Invariant:** `regex-automata` and `regex-syntax` are used only here; other
//! crates see the explicit [`Dfa`].

mod alphabet;
mod compile;
mod cost;
mod error;
mod naive;
mod parse;
mod print;
mod regex;
mod simplify;

pub use alphabet::{strings_up_to, Alphabet, OPERATOR_CHARS};
pub use compile::Dfa;
pub use cost::{Cost, CostModel};
pub use error::LangError;
pub use parse::MAX_DEPTH;
pub use regex::Regex;
