//! Task alphabets.

use crate::LangError;

/// Characters with a meaning in the regex notation; none may be a task symbol.
pub const OPERATOR_CHARS: &[char] = &['|', '+', '*', '?', '(', ')', '\\'];

/// An ordered set of task symbols, each one printable ASCII character that is not an operator.
///
/// The order is the order of construction; it is the order in which search enumerates symbols.
#[derive(Debug, Clone, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Alphabet {
    symbols: Vec<char>,
}

impl Alphabet {
    /// Builds an alphabet from the characters of `symbols`, in order.
    ///
    /// ```
    /// let a = rerl_lang::Alphabet::new("WISG")?;
    /// assert_eq!(a.len(), 4);
    /// assert!(a.contains('S'));
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn new(symbols: &str) -> Result<Self, LangError> {
        let mut out = Vec::new();
        for c in symbols.chars() {
            check_symbol(c)?;
            if out.contains(&c) {
                return Err(LangError::DuplicateSymbol { symbol: c });
            }
            out.push(c);
        }
        Ok(Alphabet { symbols: out })
    }

    /// The alphabet of the symbols seen in `strings`, sorted by character code.
    pub fn from_examples<S: AsRef<str>>(strings: &[S]) -> Result<Self, LangError> {
        let mut seen: Vec<char> = Vec::new();
        for s in strings {
            for c in s.as_ref().chars() {
                check_symbol(c)?;
                if !seen.contains(&c) {
                    seen.push(c);
                }
            }
        }
        seen.sort_unstable();
        Ok(Alphabet { symbols: seen })
    }

    /// The symbols, in order.
    pub fn symbols(&self) -> &[char] {
        &self.symbols
    }

    /// Number of symbols.
    pub fn len(&self) -> usize {
        self.symbols.len()
    }

    /// True when the alphabet has no symbol.
    pub fn is_empty(&self) -> bool {
        self.symbols.is_empty()
    }

    /// True when `c` is one of the symbols.
    pub fn contains(&self, c: char) -> bool {
        self.symbols.contains(&c)
    }

    /// The position of `c` in the alphabet.
    pub fn index_of(&self, c: char) -> Option<usize> {
        self.symbols.iter().position(|&s| s == c)
    }

    /// Checks that every character of `s` is a symbol of this alphabet.
    pub fn check(&self, s: &str) -> Result<(), LangError> {
        for (position, c) in s.chars().enumerate() {
            if !self.contains(c) {
                return Err(LangError::UnknownSymbol {
                    symbol: c,
                    position,
                    input: s.to_string(),
                    alphabet: self.to_string(),
                });
            }
        }
        Ok(())
    }
}

impl std::fmt::Display for Alphabet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for c in &self.symbols {
            write!(f, "{c}")?;
        }
        Ok(())
    }
}

fn check_symbol(c: char) -> Result<(), LangError> {
    if !c.is_ascii() || c.is_ascii_control() {
        return Err(LangError::BadSymbol {
            symbol: c,
            reason: "task symbols are printable ASCII characters",
        });
    }
    if c.is_ascii_whitespace() {
        return Err(LangError::BadSymbol {
            symbol: c,
            reason: "whitespace is not a task symbol",
        });
    }
    if OPERATOR_CHARS.contains(&c) {
        return Err(LangError::BadSymbol {
            symbol: c,
            reason: "operator characters | + * ? ( ) \\ are not task symbols",
        });
    }
    Ok(())
}

/// Every string over `symbols` of length at most `max_len`, shortest first and, within a length,
/// in the order of `symbols` (length-lexicographic): the finite universes that tests and the
/// bandit's generated contexts are drawn from.
///
/// ```
/// assert_eq!(rerl_lang::strings_up_to(&['a', 'b'], 2), ["", "a", "b", "aa", "ab", "ba", "bb"]);
/// ```
pub fn strings_up_to(symbols: &[char], max_len: usize) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut level = vec![String::new()];
    for _ in 0..max_len {
        level = level
            .iter()
            .flat_map(|s| symbols.iter().map(move |c| format!("{s}{c}")))
            .collect();
        out.extend(level.iter().cloned());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_operators_and_duplicates() {
        assert!(matches!(
            Alphabet::new("a*"),
            Err(LangError::BadSymbol { symbol: '*', .. })
        ));
        assert!(matches!(
            Alphabet::new("aba"),
            Err(LangError::DuplicateSymbol { symbol: 'a' })
        ));
        assert!(Alphabet::new("01BC").is_ok());
    }

    #[test]
    fn from_examples_sorts() {
        let a = Alphabet::from_examples(&["SW", "IG"]).unwrap();
        assert_eq!(a.to_string(), "GISW");
    }

    #[test]
    fn check_names_position() {
        let a = Alphabet::new("01").unwrap();
        let e = a.check("0121").unwrap_err();
        assert!(matches!(
            e,
            LangError::UnknownSymbol {
                symbol: '2',
                position: 2,
                ..
            }
        ));
    }
}
