//! The crate's one error type.

/// Everything that can go wrong in `rerl-lang`; each variant names its culprit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LangError {
    /// A symbol is not allowed in an alphabet (an operator character, whitespace, non-ASCII).
    #[error("symbol {symbol:?} cannot be a task symbol: {reason}")]
    BadSymbol {
        /// The offending character.
        symbol: char,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A symbol appears twice when building an alphabet.
    #[error("symbol {symbol:?} appears twice in the alphabet")]
    DuplicateSymbol {
        /// The repeated character.
        symbol: char,
    },
    /// A string uses a symbol outside the alphabet.
    #[error("symbol {symbol:?} at position {position} of {input:?} is not in the alphabet {alphabet:?}")]
    UnknownSymbol {
        /// The offending character.
        symbol: char,
        /// Its character position (0-based) in `input`.
        position: usize,
        /// The whole string being read.
        input: String,
        /// The alphabet, printed.
        alphabet: String,
    },
    /// A cost model's textual form is malformed.
    #[error("bad cost model {input:?}: {reason}")]
    BadCostModel {
        /// The text given.
        input: String,
        /// What is wrong with it.
        reason: String,
    },
}
