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
    /// A regex text is empty (or only whitespace).
    #[error("empty regex {input:?}: write ε (or `()`) for the empty string and ∅ (or `(|)`) for no string")]
    EmptyRegex {
        /// The text given.
        input: String,
    },
    /// A parenthesis has no partner.
    #[error("{}", unbalanced_message(*.position, .input, *.unclosed))]
    UnbalancedParen {
        /// Character position (0-based) of the unmatched parenthesis.
        position: usize,
        /// The whole regex text.
        input: String,
        /// True for a `(` never closed, false for a `)` never opened.
        unclosed: bool,
    },
    /// An operator lacks its operand(s).
    #[error("operator {operator:?} at position {position} of {input:?} {reason}")]
    DanglingOperator {
        /// The operator (`|`, `+`, `*` or `?`).
        operator: char,
        /// Its character position (0-based).
        position: usize,
        /// The whole regex text.
        input: String,
        /// What is missing.
        reason: &'static str,
    },
    /// A character reserved by the notation (`\`) or one that is neither a symbol nor an operator.
    #[error(
        "character {symbol:?} at position {position} of {input:?} is reserved and cannot appear in a regex"
    )]
    ReservedChar {
        /// The offending character.
        symbol: char,
        /// Its character position (0-based).
        position: usize,
        /// The whole regex text.
        input: String,
    },
    /// A regex text nests deeper than the parser allows (a guard against stack exhaustion).
    #[error("regex {input:?} nests deeper than {limit} levels (at position {position})")]
    TooDeep {
        /// Character position (0-based) where the limit was crossed.
        position: usize,
        /// The whole regex text.
        input: String,
        /// The nesting limit.
        limit: usize,
    },
    /// A regex tree uses a symbol that the alphabet it is compiled over lacks.
    #[error("regex {regex} uses symbol {symbol:?}, which is not in the alphabet {alphabet:?}")]
    SymbolNotInAlphabet {
        /// The offending symbol.
        symbol: char,
        /// The regex, printed.
        regex: String,
        /// The alphabet, printed.
        alphabet: String,
    },
    /// Two automata over different alphabets were combined.
    #[error("automata over different alphabets {left:?} and {right:?} cannot be compared")]
    AlphabetMismatch {
        /// The first alphabet, printed.
        left: String,
        /// The second alphabet, printed.
        right: String,
    },
    /// `regex-automata` refused to build the automaton (for example a size limit).
    #[error("cannot compile regex {regex}: {reason}")]
    Compile {
        /// The regex, printed.
        regex: String,
        /// The builder's message.
        reason: String,
    },
}

fn unbalanced_message(position: usize, input: &str, unclosed: bool) -> String {
    if unclosed {
        format!("'(' at position {position} of {input:?} is never closed")
    } else {
        format!("')' at position {position} of {input:?} has no matching '('")
    }
}
