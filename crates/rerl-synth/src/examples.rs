//! Labelled example sets.

use rerl_lang::{Alphabet, LangError, Regex};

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
/// Built with [`Examples::new`], duplicates are removed (order of first appearance is kept) and
/// a string with both labels is an error. Built with [`Examples::with_multiplicity`], for
/// noise-tolerant search, every demonstration is kept as given: a string demonstrated three
/// times is three examples, and one string may be both positive and negative. Either way a
/// regex's errors are the entries of [`Examples::positive`] it rejects and of
/// [`Examples::negative`] it accepts ([`Examples::misclassified`]), so with multiplicity they
/// count demonstrations, not distinct strings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Examples {
    alphabet: Alphabet,
    positive: Vec<String>,
    negative: Vec<String>,
    multiplicity: bool,
}

/// One distinct string of an example set and how often it is demonstrated with each label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Count<'a> {
    /// The string.
    pub string: &'a str,
    /// Entries of [`Examples::positive`] equal to it.
    pub positive: usize,
    /// Entries of [`Examples::negative`] equal to it.
    pub negative: usize,
}

/// The examples a regex gets wrong, as indices into [`Examples::positive`] (the positives it
/// rejects) and [`Examples::negative`] (the negatives it accepts), ascending.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Misclassified {
    /// Indices of the rejected positives.
    pub positive: Vec<usize>,
    /// Indices of the accepted negatives.
    pub negative: Vec<usize>,
}

impl Misclassified {
    /// The error count: every misclassified entry, repeats included.
    pub fn len(&self) -> usize {
        self.positive.len() + self.negative.len()
    }

    /// True when the regex gets every example right.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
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
            multiplicity: false,
        })
    }

    /// Builds an example set that keeps every demonstration as given, for noise-tolerant search
    /// ([`SynthOptions::noise_lambda`](crate::SynthOptions::noise_lambda)): repeated strings
    /// stay repeated, in order, and a string may be both positive and negative. Every string
    /// must use only the alphabet's symbols.
    ///
    /// ```
    /// use rerl_lang::{Alphabet, Regex};
    /// use rerl_synth::Examples;
    /// let ab = Alphabet::new("ab")?;
    /// let pos = vec!["ab".to_string(), "ab".into(), "b".into()];
    /// let ex = Examples::with_multiplicity(ab, pos, vec!["b".into()])?;
    /// assert_eq!(ex.positive(), ["ab", "ab", "b"]);
    /// assert_eq!(ex.contradiction(), Some("b"));
    /// // `a*b` gets only the negative `b` wrong; `a` gets both `ab`s and the positive `b` wrong.
    /// let a_star_b = Regex::concat(vec![Regex::star(Regex::sym('a')), Regex::sym('b')]);
    /// assert_eq!(ex.misclassified(&a_star_b)?.len(), 1);
    /// assert_eq!(ex.misclassified(&Regex::sym('a'))?.len(), 3);
    /// # Ok::<(), rerl_synth::SynthError>(())
    /// ```
    pub fn with_multiplicity(
        alphabet: Alphabet,
        positive: Vec<String>,
        negative: Vec<String>,
    ) -> Result<Self, SynthError> {
        for s in positive.iter().chain(&negative) {
            alphabet.check(s)?;
        }
        Ok(Examples {
            alphabet,
            positive,
            negative,
            multiplicity: true,
        })
    }

    /// [`Examples::with_multiplicity`] over the symbols seen in the examples.
    pub fn from_strings_with_multiplicity(
        positive: Vec<String>,
        negative: Vec<String>,
    ) -> Result<Self, SynthError> {
        let all: Vec<&String> = positive.iter().chain(&negative).collect();
        let alphabet = Alphabet::from_examples(&all)?;
        Self::with_multiplicity(alphabet, positive, negative)
    }

    /// True when built by [`Examples::with_multiplicity`] (repeats and doubly labelled strings
    /// kept).
    pub fn keeps_multiplicity(&self) -> bool {
        self.multiplicity
    }

    /// The first string (in order of the positives) that is also a negative example: never one
    /// for a set built by [`Examples::new`]. No regex is consistent with a set that has one,
    /// so only a noise-tolerant search has an answer.
    pub fn contradiction(&self) -> Option<&str> {
        if !self.multiplicity {
            return None;
        }
        let negative: rustc_hash::FxHashSet<&str> = self.negative.iter().map(String::as_str).collect();
        self.positive
            .iter()
            .map(String::as_str)
            .find(|s| negative.contains(s))
    }

    /// The distinct strings, in order of first appearance (positives first), each with how
    /// often it is demonstrated positive and negative.
    pub fn counts(&self) -> Vec<Count<'_>> {
        let mut at: rustc_hash::FxHashMap<&str, usize> = rustc_hash::FxHashMap::default();
        let mut out: Vec<Count<'_>> = Vec::new();
        for (s, positive) in self
            .positive
            .iter()
            .map(|s| (s, true))
            .chain(self.negative.iter().map(|s| (s, false)))
        {
            let i = *at.entry(s.as_str()).or_insert_with(|| {
                out.push(Count {
                    string: s,
                    positive: 0,
                    negative: 0,
                });
                out.len() - 1
            });
            if positive {
                out[i].positive += 1;
            } else {
                out[i].negative += 1;
            }
        }
        out
    }

    /// The examples `regex` gets wrong; their number is its error count in the objective
    /// `cost + λ · errors` of a noise-tolerant search. Errors only when `regex` uses a symbol
    /// outside the alphabet.
    pub fn misclassified(&self, regex: &Regex) -> Result<Misclassified, SynthError> {
        let dfa = match regex.compile(&self.alphabet) {
            Ok(dfa) => Some(dfa),
            Err(e @ LangError::SymbolNotInAlphabet { .. }) => return Err(e.into()),
            // An automaton too large to build: the tree matcher gives the same answers.
            Err(_) => None,
        };
        let accepts = |s: &str| match &dfa {
            Some(d) => d.is_match(s),
            None => regex.matches_naive(s),
        };
        let wrong = |strings: &[String], label: bool| -> Vec<usize> {
            (0..strings.len())
                .filter(|&i| accepts(&strings[i]) != label)
                .collect()
        };
        Ok(Misclassified {
            positive: wrong(&self.positive, true),
            negative: wrong(&self.negative, false),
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

    /// The positive examples (with repeats when built with multiplicity).
    pub fn positive(&self) -> &[String] {
        &self.positive
    }

    /// The negative examples (with repeats when built with multiplicity).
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
