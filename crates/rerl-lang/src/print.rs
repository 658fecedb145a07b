//! Printing regexes in the paper's notation with minimal parentheses.
//!
//! [`Display`](std::fmt::Display) writes `ε` and `∅`; [`Regex::to_ascii`] writes `()` (the empty
//! concatenation) and `(|)` (the empty union) instead, so its output is pure ASCII. Both read back
//! with [`Regex::parse`] to the very same tree, for every tree built with the smart constructors
//! or the parser: a child gets parentheses exactly when it is a concatenation or union under a
//! node that binds tighter, or a union directly inside a union, or a concatenation directly
//! inside a concatenation (without them the n-ary node would absorb the child).
//!
//! Degenerate nodes that only direct construction can make print as their language: a
//! `Concat` of no child as `ε`, a `Union` of no child as `∅`, and either with one child as that
//! child. They read back as that smaller, equal-language tree.

use std::fmt::{self, Display, Formatter, Write};

use crate::Regex;

static EPSILON: Regex = Regex::Epsilon;
static EMPTY: Regex = Regex::Empty;

/// How tightly the context binds its operand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Context {
    /// The whole regex or a parenthesised group.
    Top,
    /// A child of a union.
    Union,
    /// A child of a concatenation.
    Concat,
    /// The operand of `*` or `?`.
    Postfix,
}

/// The node that `regex` prints as: degenerate n-ary nodes collapse to their language.
fn effective(regex: &Regex) -> &Regex {
    let mut r = regex;
    loop {
        match r {
            Regex::Concat(v) if v.is_empty() => return &EPSILON,
            Regex::Union(v) if v.is_empty() => return &EMPTY,
            Regex::Concat(v) | Regex::Union(v) if v.len() == 1 => r = &v[0],
            _ => return r,
        }
    }
}

fn write_regex<W: Write>(out: &mut W, regex: &Regex, context: Context, ascii: bool) -> fmt::Result {
    let regex = effective(regex);
    let needs_parens = match regex {
        Regex::Union(_) => context >= Context::Union,
        Regex::Concat(_) => context >= Context::Concat,
        _ => false,
    };
    if needs_parens {
        out.write_char('(')?;
    }
    match regex {
        Regex::Empty => out.write_str(if ascii { "(|)" } else { "∅" })?,
        Regex::Epsilon => out.write_str(if ascii { "()" } else { "ε" })?,
        Regex::Symbol(c) => out.write_char(*c)?,
        Regex::Concat(v) => {
            for child in v {
                write_regex(out, child, Context::Concat, ascii)?;
            }
        }
        Regex::Union(v) => {
            for (i, child) in v.iter().enumerate() {
                if i > 0 {
                    out.write_char('|')?;
                }
                write_regex(out, child, Context::Union, ascii)?;
            }
        }
        Regex::Star(e) => {
            write_regex(out, e, Context::Postfix, ascii)?;
            out.write_char('*')?;
        }
        Regex::Option(e) => {
            write_regex(out, e, Context::Postfix, ascii)?;
            out.write_char('?')?;
        }
    }
    if needs_parens {
        out.write_char(')')?;
    }
    Ok(())
}

impl Display for Regex {
    /// The paper's notation with minimal parentheses, `ε` and `∅`.
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write_regex(f, self, Context::Top, false)
    }
}

impl Regex {
    /// The paper's notation in ASCII only: `()` for `ε` and `(|)` for `∅`.
    ///
    /// ```
    /// use rerl_lang::Regex;
    /// let r = Regex::union(vec![Regex::Epsilon, Regex::star(Regex::sym('a'))]);
    /// assert_eq!(r.to_string(), "ε|a*");
    /// assert_eq!(r.to_ascii(), "()|a*");
    /// assert_eq!(Regex::parse_any(&r.to_ascii())?, r);
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn to_ascii(&self) -> String {
        let mut out = String::new();
        write_regex(&mut out, self, Context::Top, true).expect("writing to a String cannot fail");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(c: char) -> Regex {
        Regex::sym(c)
    }

    #[test]
    fn minimal_parentheses() {
        let cases = [
            (Regex::concat(vec![s('a'), s('b'), s('c')]), "abc"),
            (
                Regex::concat(vec![Regex::concat(vec![s('a'), s('b')]), s('c')]),
                "(ab)c",
            ),
            (
                Regex::union(vec![Regex::concat(vec![s('a'), s('b')]), s('c')]),
                "ab|c",
            ),
            (
                Regex::union(vec![Regex::union(vec![s('a'), s('b')]), s('c')]),
                "(a|b)|c",
            ),
            (
                Regex::concat(vec![Regex::union(vec![s('a'), s('b')]), s('c')]),
                "(a|b)c",
            ),
            (Regex::star(Regex::star(s('a'))), "a**"),
            (Regex::opt(Regex::concat(vec![s('a'), s('b')])), "(ab)?"),
            (Regex::concat(vec![s('a'), Regex::Epsilon, Regex::Empty]), "aε∅"),
            (Regex::star(Regex::Epsilon), "ε*"),
        ];
        for (regex, text) in cases {
            assert_eq!(regex.to_string(), text);
        }
    }

    #[test]
    fn ascii_spelling() {
        let r = Regex::concat(vec![s('a'), Regex::star(Regex::Epsilon), Regex::Empty]);
        assert_eq!(r.to_ascii(), "a()*(|)");
        assert_eq!(Regex::parse_any(&r.to_ascii()).unwrap(), r);
    }

    #[test]
    fn degenerate_nodes_print_their_language() {
        assert_eq!(Regex::Concat(vec![]).to_string(), "ε");
        assert_eq!(Regex::Union(vec![]).to_string(), "∅");
        let single = Regex::Concat(vec![Regex::Union(vec![s('a'), s('b')])]);
        assert_eq!(single.to_string(), "a|b");
        // Under a star the collapsed child still gets its parentheses.
        assert_eq!(Regex::star(single).to_string(), "(a|b)*");
        let nested = Regex::Concat(vec![s('a'), Regex::Concat(vec![s('b')])]);
        assert_eq!(nested.to_string(), "ab");
    }
}
