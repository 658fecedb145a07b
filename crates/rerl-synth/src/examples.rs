//! Labelled example sets.

use rerl_lang::{Alphabet, LangError};

/// Errors of this crate; each names its culprit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SynthError {
    /// A string is both a positive and a negative example.
    #[error("the string {} is both a positive and a negative example", quote(string))]
    Contradiction {
        /// The contradicting string.
        string: String,
    },
    /// A node price is zero; the search enumerates by increasing cost and needs every price >= 1.
    #[error("the cost of {node} is 0; every node price must be at least 1")]
    ZeroCost {
        /// The node kind (`symbol`, `concat`, ...).
        node: &'static str,
    },
    /// An example uses a symbol outside the alphabet, or the alphabet is invalid.
    #[error(transparent)]
    Lang(#[from] LangError),
}

/// Positive and negative example strings over an alphabet (the empty string is allowed).
///
/// Duplicates are removed; order of first appearance is kept.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Examples {
    alphabet: Alphabet,
    positive: Vec<String>,
    negative: Vec<String>,
}

impl Examples {
    /// Builds an example set over `alphabet`; every string must use only its symbols, and no
    /// string may be both positive and negative.
    pub fn new(alphabet: Alphabet, positive: Vec<String>, negative: Vec<String>) -> Result<Self, SynthError> {
        let positive = dedup(positive);
        let negative = dedup(negative);
        for s in positive.iter().chain(&negative) {
            alphabet.check(s)?;
        }
        if let Some(s) = positive.iter().find(|s| negative.contains(s)) {
            return Err(SynthError::Contradiction { string: s.clone() });
        }
        Ok(Examples {
            alphabet,
            positive,
            negative,
        })
    }

    /// Builds an example set over the symbols seen in the examples.
    pub fn from_strings(positive: Vec<String>, negative: Vec<String>) -> Result<Self, SynthError> {
        let all: Vec<&String> = positive.iter().chain(&negative).collect();
        let alphabet = Alphabet::from_examples(&all)?;
        Self::new(alphabet, positive, negative)
    }

    /// The alphabet.
    pub fn alphabet(&self) -> &Alphabet {
        &self.alphabet
    }

    /// The positive examples.
    pub fn positive(&self) -> &[String] {
        &self.positive
    }

    /// The negative examples.
    pub fn negative(&self) -> &[String] {
        &self.negative
    }
}

/// Most characters of an input string an error message quotes.
const QUOTE_CHARS: usize = 80;

/// `s` quoted for an error message: whole when short, else its first [`QUOTE_CHARS`] characters
/// and its length, so that a long trajectory does not flood the terminal.
pub(crate) fn quote(s: &str) -> String {
    let n = s.chars().count();
    if n <= QUOTE_CHARS {
        return format!("{s:?}");
    }
    let head: String = s.chars().take(QUOTE_CHARS).collect();
    format!("{head:?}... ({n} characters)")
}

fn dedup(v: Vec<String>) -> Vec<String> {
    let mut seen = rustc_hash::FxHashSet::default();
    v.into_iter().filter(|s| seen.insert(s.clone())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_strings_are_quoted_short() {
        assert_eq!(quote("ab"), "\"ab\"");
        let long = "01".repeat(5000);
        let q = quote(&long);
        assert!(q.len() < 120 && q.ends_with("... (10000 characters)"), "{q}");
        let e = Examples::from_strings(vec![long.clone()], vec![long]).unwrap_err();
        assert!(e.to_string().len() < 200, "{e}");
    }
}
