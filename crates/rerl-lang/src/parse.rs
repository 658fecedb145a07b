//! Reading regexes in the paper's notation.
//!
//! Grammar (whitespace is ignored everywhere):
//!
//! ```text
//! union   := concat (('|' | '+') concat)*
//! concat  := postfix postfix*
//! postfix := atom ('*' | '?')*
//! atom    := symbol | 'ε' | 'eps' | '()' | '∅' | '(|)' | '(' union ')'
//! ```
//!
//! The tree is exactly what is written: `abc` is one three-child [`Regex::Concat`], `(ab)c` is a
//! concatenation whose first child is the concatenation `ab`, and parentheses around a single
//! operand add no node. `()` (the empty concatenation) is `ε` and `(|)` (the empty union) is `∅`;
//! they are the ASCII spellings that [`Regex::to_ascii`] prints.
//!
//! **`eps`.** The three letters `eps` read as `ε` only when `e` is not a symbol of the alphabet;
//! otherwise they are the three symbols `e`, `p`, `s` (so [`Regex::parse_any`], whose alphabet has
//! every letter, never reads `eps` as `ε`). The printer never writes `eps`, so printing and parsing
//! round-trip whatever the alphabet.

use crate::alphabet::OPERATOR_CHARS;
use crate::{Alphabet, LangError, Regex};

/// Deepest tree (and deepest parenthesis nesting) the parser builds; deeper input is rejected
/// with [`LangError::TooDeep`] so that no later recursive walk can exhaust the stack.
pub const MAX_DEPTH: usize = 200;

/// Description of the alphabet of [`Regex::parse_any`], used in error messages.
const ANY_ALPHABET: &str = "any printable ASCII character except | + * ? ( ) \\ and whitespace";

impl Regex {
    /// Parses `text` in the paper's notation, accepting only symbols of `alphabet`.
    ///
    /// ```
    /// use rerl_lang::{Alphabet, Regex};
    /// let alphabet = Alphabet::new("WISG")?;
    /// let r = Regex::parse("(W|I)G*(W|S)", &alphabet)?;
    /// assert_eq!(r.to_string(), "(W|I)G*(W|S)");
    /// assert!(Regex::parse("WX", &alphabet).is_err()); // X is not a symbol
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn parse(text: &str, alphabet: &Alphabet) -> Result<Regex, LangError> {
        Parser::new(text, Some(alphabet))?.run()
    }

    /// Parses `text` with every printable ASCII character that is not an operator as a symbol.
    ///
    /// ```
    /// use rerl_lang::Regex;
    /// let r = Regex::parse_any("(0+1)*1")?;
    /// assert_eq!(r.to_string(), "(0|1)*1");
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn parse_any(text: &str) -> Result<Regex, LangError> {
        Parser::new(text, None)?.run()
    }
}

impl std::str::FromStr for Regex {
    type Err = LangError;

    /// The same as [`Regex::parse_any`].
    ///
    /// ```
    /// let r: rerl_lang::Regex = "a(b|c)*".parse()?;
    /// assert_eq!(r.to_string(), "a(b|c)*");
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    fn from_str(text: &str) -> Result<Regex, LangError> {
        Regex::parse_any(text)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Token {
    Symbol(char),
    Epsilon,
    Empty,
    Union(char),
    Star,
    Option,
    Open,
    Close,
}

struct Parser<'a> {
    input: &'a str,
    /// Tokens with the character position where each starts.
    tokens: Vec<(Token, usize)>,
    at: usize,
}

impl<'a> Parser<'a> {
    fn new(input: &'a str, alphabet: Option<&Alphabet>) -> Result<Self, LangError> {
        let chars: Vec<char> = input.chars().collect();
        let eps_is_keyword = alphabet.is_some_and(|a| !a.contains('e'));
        let mut tokens = Vec::new();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            let token = match c {
                c if c.is_whitespace() => {
                    i += 1;
                    continue;
                }
                '|' | '+' => Token::Union(c),
                '*' => Token::Star,
                '?' => Token::Option,
                '(' => Token::Open,
                ')' => Token::Close,
                'ε' => Token::Epsilon,
                '∅' => Token::Empty,
                'e' if eps_is_keyword && chars[i..].starts_with(&['e', 'p', 's']) => {
                    tokens.push((Token::Epsilon, i));
                    i += 3;
                    continue;
                }
                c if OPERATOR_CHARS.contains(&c) => {
                    return Err(LangError::ReservedChar {
                        symbol: c,
                        position: i,
                        input: input.to_string(),
                    })
                }
                c => {
                    let known = match alphabet {
                        Some(a) => a.contains(c),
                        None => c.is_ascii_graphic(),
                    };
                    if !known {
                        return Err(LangError::UnknownSymbol {
                            symbol: c,
                            position: i,
                            input: input.to_string(),
                            alphabet: alphabet.map_or(ANY_ALPHABET.to_string(), |a| a.to_string()),
                        });
                    }
                    Token::Symbol(c)
                }
            };
            tokens.push((token, i));
            i += 1;
        }
        Ok(Parser { input, tokens, at: 0 })
    }

    fn run(mut self) -> Result<Regex, LangError> {
        if self.tokens.is_empty() {
            return Err(LangError::EmptyRegex {
                input: self.input.to_string(),
            });
        }
        let (regex, _) = self.union(0)?;
        match self.peek() {
            None => Ok(regex),
            Some((Token::Close, position)) => Err(LangError::UnbalancedParen {
                position,
                input: self.input.to_string(),
                unclosed: false,
            }),
            // `union` stops only at the end, at `)`, or after reporting an error.
            Some((_, position)) => unreachable!("parser stopped at position {position}"),
        }
    }

    fn peek(&self) -> Option<(Token, usize)> {
        self.tokens.get(self.at).copied()
    }

    /// Position just past the last token, for errors at the end of the input.
    fn end(&self) -> usize {
        self.input.chars().count()
    }

    fn dangling(&self, operator: char, position: usize, reason: &'static str) -> LangError {
        LangError::DanglingOperator {
            operator,
            position,
            input: self.input.to_string(),
            reason,
        }
    }

    fn check_height(&self, height: usize, position: usize) -> Result<(), LangError> {
        if height > MAX_DEPTH {
            return Err(LangError::TooDeep {
                position,
                input: self.input.to_string(),
                limit: MAX_DEPTH,
            });
        }
        Ok(())
    }

    /// Parses a union; returns the tree and its height. `nesting` counts open parentheses.
    fn union(&mut self, nesting: usize) -> Result<(Regex, usize), LangError> {
        let start = self.peek().map_or(self.end(), |(_, p)| p);
        let mut parts = Vec::new();
        let mut height = 0;
        loop {
            match self.peek() {
                Some((Token::Union(op), position)) => {
                    let reason = if parts.is_empty() {
                        "has no left operand"
                    } else {
                        "follows another union operator"
                    };
                    return Err(self.dangling(op, position, reason));
                }
                Some((Token::Close, position)) => {
                    return Err(LangError::UnbalancedParen {
                        position,
                        input: self.input.to_string(),
                        unclosed: false,
                    })
                }
                None => {
                    return Err(LangError::EmptyRegex {
                        input: self.input.to_string(),
                    })
                }
                _ => {}
            }
            let (part, h) = self.concat(nesting)?;
            height = height.max(h);
            parts.push(part);
            match self.peek() {
                Some((Token::Union(op), position)) => {
                    self.at += 1;
                    match self.peek() {
                        None => return Err(self.dangling(op, position, "has no right operand")),
                        Some((Token::Close, _)) => {
                            return Err(self.dangling(op, position, "has no right operand"))
                        }
                        _ => {}
                    }
                }
                _ => break,
            }
        }
        if parts.len() == 1 {
            return Ok((parts.pop().expect("one part"), height));
        }
        self.check_height(height + 1, start)?;
        Ok((Regex::Union(parts), height + 1))
    }

    /// Parses a concatenation of at least one postfix term.
    fn concat(&mut self, nesting: usize) -> Result<(Regex, usize), LangError> {
        let start = self.peek().map_or(self.end(), |(_, p)| p);
        let mut parts = Vec::new();
        let mut height = 0;
        while let Some((token, _)) = self.peek() {
            if matches!(token, Token::Union(_) | Token::Close) {
                break;
            }
            let (part, h) = self.postfix(nesting)?;
            height = height.max(h);
            parts.push(part);
        }
        debug_assert!(!parts.is_empty(), "callers check for an operand first");
        if parts.len() == 1 {
            return Ok((parts.pop().expect("one part"), height));
        }
        self.check_height(height + 1, start)?;
        Ok((Regex::Concat(parts), height + 1))
    }

    fn postfix(&mut self, nesting: usize) -> Result<(Regex, usize), LangError> {
        let (mut regex, mut height) = self.atom(nesting)?;
        while let Some((token, position)) = self.peek() {
            regex = match token {
                Token::Star => Regex::star(regex),
                Token::Option => Regex::opt(regex),
                _ => break,
            };
            self.at += 1;
            height += 1;
            self.check_height(height, position)?;
        }
        Ok((regex, height))
    }

    fn atom(&mut self, nesting: usize) -> Result<(Regex, usize), LangError> {
        let Some((token, position)) = self.peek() else {
            unreachable!("callers check for a token first")
        };
        self.at += 1;
        match token {
            Token::Symbol(c) => Ok((Regex::Symbol(c), 1)),
            Token::Epsilon => Ok((Regex::Epsilon, 1)),
            Token::Empty => Ok((Regex::Empty, 1)),
            Token::Star => Err(self.dangling('*', position, "has nothing to repeat")),
            Token::Option => Err(self.dangling('?', position, "has nothing to make optional")),
            Token::Union(_) | Token::Close => unreachable!("callers stop at | and )"),
            Token::Open => {
                if nesting + 1 > MAX_DEPTH {
                    return Err(LangError::TooDeep {
                        position,
                        input: self.input.to_string(),
                        limit: MAX_DEPTH,
                    });
                }
                let unclosed = || LangError::UnbalancedParen {
                    position,
                    input: self.input.to_string(),
                    unclosed: true,
                };
                // `()` is ε and `(|)` is ∅.
                match (self.peek(), self.tokens.get(self.at + 1).copied()) {
                    (Some((Token::Close, _)), _) => {
                        self.at += 1;
                        return Ok((Regex::Epsilon, 1));
                    }
                    (Some((Token::Union(_), _)), Some((Token::Close, _))) => {
                        self.at += 2;
                        return Ok((Regex::Empty, 1));
                    }
                    (None, _) => return Err(unclosed()),
                    _ => {}
                }
                let inner = self.union(nesting + 1)?;
                match self.peek() {
                    Some((Token::Close, _)) => {
                        self.at += 1;
                        Ok(inner)
                    }
                    _ => Err(unclosed()),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wisg() -> Alphabet {
        Alphabet::new("WISG").unwrap()
    }

    fn s(c: char) -> Regex {
        Regex::sym(c)
    }

    #[test]
    fn tree_is_what_is_written() {
        let a = Alphabet::new("abc").unwrap();
        let cases = [
            ("abc", Regex::Concat(vec![s('a'), s('b'), s('c')])),
            (
                "(ab)c",
                Regex::Concat(vec![Regex::Concat(vec![s('a'), s('b')]), s('c')]),
            ),
            // Parentheses add no node.
            ("((a))", s('a')),
            ("a|b+c", Regex::Union(vec![s('a'), s('b'), s('c')])),
            (
                "(a|b)|c",
                Regex::Union(vec![Regex::Union(vec![s('a'), s('b')]), s('c')]),
            ),
            (
                " a b * ? ",
                Regex::Concat(vec![s('a'), Regex::opt(Regex::star(s('b')))]),
            ),
            ("a**", Regex::star(Regex::star(s('a')))),
        ];
        for (text, tree) in cases {
            assert_eq!(Regex::parse(text, &a).unwrap(), tree, "{text:?}");
        }
    }

    #[test]
    fn precedence_postfix_concat_union() {
        let a = Alphabet::new("abc").unwrap();
        assert_eq!(
            Regex::parse("ab*|c", &a).unwrap(),
            Regex::Union(vec![Regex::Concat(vec![s('a'), Regex::star(s('b'))]), s('c')])
        );
    }

    #[test]
    fn epsilon_and_empty_spellings() {
        let a = Alphabet::new("ab").unwrap();
        for text in ["ε", "eps", "()", " ( ) "] {
            assert_eq!(Regex::parse(text, &a).unwrap(), Regex::Epsilon, "{text}");
        }
        for text in ["∅", "(|)", "( + )"] {
            assert_eq!(Regex::parse(text, &a).unwrap(), Regex::Empty, "{text}");
        }
        assert_eq!(
            Regex::parse("a()*", &a).unwrap(),
            Regex::Concat(vec![s('a'), Regex::star(Regex::Epsilon)])
        );
    }

    #[test]
    fn eps_is_symbols_when_e_is_a_symbol() {
        let a = Alphabet::new("eps").unwrap();
        assert_eq!(
            Regex::parse("eps", &a).unwrap(),
            Regex::Concat(vec![s('e'), s('p'), s('s')])
        );
        assert_eq!(
            Regex::parse_any("eps").unwrap(),
            Regex::Concat(vec![s('e'), s('p'), s('s')])
        );
        // With `e` absent, `ep` alone is not the keyword: `e` is an unknown symbol.
        let b = Alphabet::new("ps").unwrap();
        assert!(matches!(
            Regex::parse("ep", &b),
            Err(LangError::UnknownSymbol {
                symbol: 'e',
                position: 0,
                ..
            })
        ));
        assert_eq!(
            Regex::parse("peps", &b).unwrap(),
            Regex::Concat(vec![s('p'), Regex::Epsilon])
        );
    }

    #[test]
    fn unknown_symbol_names_position_input_and_alphabet() {
        let e = Regex::parse("WI(G|X)", &wisg()).unwrap_err();
        assert_eq!(
            e,
            LangError::UnknownSymbol {
                symbol: 'X',
                position: 5,
                input: "WI(G|X)".into(),
                alphabet: "WISG".into()
            }
        );
        assert!(e.to_string().contains("'X'") && e.to_string().contains("position 5"));
        // Positions count characters, not bytes.
        for (e, at) in [
            (Regex::parse("εεx", &wisg()), ('x', 2)),
            (Regex::parse_any("aé"), ('é', 1)),
        ] {
            assert!(
                matches!(e, Err(LangError::UnknownSymbol { symbol, position, .. }) if (symbol, position) == at),
                "{e:?}"
            );
        }
    }

    #[test]
    fn reserved_character() {
        let e = Regex::parse_any("a\\b").unwrap_err();
        assert!(matches!(
            e,
            LangError::ReservedChar {
                symbol: '\\',
                position: 1,
                ..
            }
        ));
    }

    #[test]
    fn unbalanced_parentheses_name_their_position() {
        let cases = [
            ("(W", 0, true),
            ("W(I(S)", 1, true),
            ("(", 0, true),
            ("((W)", 0, true),
            ("W(", 1, true),
            ("W)", 1, false),
            ("(W))", 3, false),
            (")", 0, false),
            ("W|I)S", 3, false),
        ];
        for (text, position, unclosed) in cases {
            let e = Regex::parse(text, &wisg()).unwrap_err();
            assert_eq!(
                e,
                LangError::UnbalancedParen {
                    position,
                    input: text.into(),
                    unclosed
                },
                "{text}"
            );
            let says = if unclosed { "never closed" } else { "no matching" };
            assert!(e.to_string().contains(says), "{e}");
        }
    }

    #[test]
    fn dangling_operators_name_operator_and_position() {
        let cases = [
            ("|W", '|', 0, "no left operand"),
            ("W|", '|', 1, "no right operand"),
            ("W||I", '|', 2, "follows another union"),
            ("W+", '+', 1, "no right operand"),
            ("(W|)", '|', 2, "no right operand"),
            ("(|W)", '|', 1, "no left operand"),
            ("*W", '*', 0, "nothing to repeat"),
            ("W|*", '*', 2, "nothing to repeat"),
            ("(?)", '?', 1, "nothing to make optional"),
        ];
        for (text, operator, position, reason) in cases {
            let e = Regex::parse(text, &wisg()).unwrap_err();
            match &e {
                LangError::DanglingOperator {
                    operator: o,
                    position: p,
                    input,
                    ..
                } => {
                    assert_eq!((*o, *p, input.as_str()), (operator, position, text), "{text}")
                }
                other => panic!("{text}: unexpected {other:?}"),
            }
            assert!(e.to_string().contains(reason), "{text}: {e}");
        }
    }

    #[test]
    fn empty_input() {
        for text in ["", "   "] {
            assert_eq!(
                Regex::parse(text, &wisg()).unwrap_err(),
                LangError::EmptyRegex { input: text.into() }
            );
        }
    }

    #[test]
    fn too_deep_is_an_error_not_a_crash() {
        let deep = format!("{}W{}", "(".repeat(1000), ")".repeat(1000));
        assert!(matches!(
            Regex::parse(&deep, &wisg()),
            Err(LangError::TooDeep { limit: MAX_DEPTH, .. })
        ));
        let stars = format!("W{}", "*".repeat(1000));
        assert!(matches!(
            Regex::parse(&stars, &wisg()),
            Err(LangError::TooDeep { .. })
        ));
        let ok = format!("{}W{}", "(".repeat(50), ")".repeat(50));
        assert_eq!(Regex::parse(&ok, &wisg()).unwrap(), s('W'));
    }
}
