//! Language-preserving rewriting.
//!
//! [`Regex::simplify`] rewrites bottom-up with identities that hold for every regular language, so
//! the result denotes the same set of strings (proptests check this against the DFA and against
//! the naive matcher). It never makes a tree larger. Cost models are not consulted: a simplified
//! tree is usually, not always, cheaper (`ε|a` becomes `a?`, which costs more under Table 4).

use crate::Regex;

impl Regex {
    /// A smaller tree with the same language.
    ///
    /// Rules: nested concatenations and unions are flattened; `ε` is dropped from concatenations
    /// and `∅` from unions; `∅` in a concatenation makes it `∅`; repeated union children are
    /// removed (the first copy stays); `ε` is dropped from a union that has another nullable
    /// child, and `ε|e` becomes `e?`; `∅*`, `ε*`, `∅?` and `ε?` are `ε`; `(e*)*`, `(e?)*` are
    /// `e*`; `e?` with nullable `e` is `e`; under a star, `ε` and the `?` of union children
    /// and `*` of union children are dropped (`(ε|a?|b*)*` is `(a|b)*`).
    ///
    /// ```
    /// use rerl_lang::Regex;
    /// let r = Regex::parse_any("(a|b|a)((c))ε(d**)?")?;
    /// assert_eq!(r.simplify().to_string(), "(a|b)cd*");
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn simplify(&self) -> Regex {
        match self {
            Regex::Empty | Regex::Epsilon | Regex::Symbol(_) => self.clone(),
            Regex::Concat(v) => concat(v.iter().map(Regex::simplify).collect()),
            Regex::Union(v) => union(v.iter().map(Regex::simplify).collect()),
            Regex::Star(e) => star(e.simplify()),
            Regex::Option(e) => opt(e.simplify()),
        }
    }
}

/// Concatenation of simplified parts.
fn concat(parts: Vec<Regex>) -> Regex {
    let mut out = Vec::with_capacity(parts.len());
    for part in parts {
        match part {
            Regex::Empty => return Regex::Empty,
            Regex::Epsilon => {}
            Regex::Concat(inner) => out.extend(inner),
            other => out.push(other),
        }
    }
    Regex::concat(out)
}

/// Union of simplified parts.
fn union(parts: Vec<Regex>) -> Regex {
    let mut out: Vec<Regex> = Vec::with_capacity(parts.len());
    for part in parts {
        let flat = match part {
            Regex::Union(inner) => inner,
            Regex::Empty => Vec::new(),
            other => vec![other],
        };
        for child in flat {
            if !out.contains(&child) {
                out.push(child);
            }
        }
    }
    if out.contains(&Regex::Epsilon) {
        let others: Vec<Regex> = out.iter().filter(|r| **r != Regex::Epsilon).cloned().collect();
        if others.iter().any(Regex::is_nullable) || others.is_empty() {
            out = if others.is_empty() {
                vec![Regex::Epsilon]
            } else {
                others
            };
        } else {
            // ε|e1|...|en is (e1|...|en)?; the inner union of simplified, distinct,
            // non-union children is already simplified.
            return opt(Regex::union(others));
        }
    }
    Regex::union(out)
}

/// Star of a simplified operand.
fn star(e: Regex) -> Regex {
    match e {
        Regex::Empty | Regex::Epsilon => Regex::Epsilon,
        Regex::Star(inner) | Regex::Option(inner) => star(*inner),
        Regex::Union(children) if children.iter().any(Regex::is_nullable) => {
            // (e1|...|en)* with a nullable child: the empty string adds nothing under a star, so
            // `ε` children go and `f?`, `f*` children become `f`.
            let stripped = children
                .into_iter()
                .filter(|c| *c != Regex::Epsilon)
                .map(|c| match c {
                    Regex::Option(inner) | Regex::Star(inner) => *inner,
                    other => other,
                })
                .collect();
            match union(stripped) {
                // Stop here: a child like `a*b*` stays nullable, and recursing would not end.
                u @ Regex::Union(_) => Regex::star(u),
                smaller => star(smaller),
            }
        }
        other => Regex::star(other),
    }
}

/// Option of a simplified operand.
fn opt(e: Regex) -> Regex {
    match e {
        Regex::Empty | Regex::Epsilon => Regex::Epsilon,
        nullable if nullable.is_nullable() => nullable,
        other => Regex::opt(other),
    }
}

#[cfg(test)]
mod tests {
    use crate::Regex;

    fn simp(text: &str) -> String {
        Regex::parse_any(text).unwrap().simplify().to_string()
    }

    #[test]
    fn rules() {
        let cases = [
            ("(ab)c", "abc"),
            ("a(bc)ε", "abc"),
            ("a∅b", "∅"),
            ("a|∅", "a"),
            ("(a|b)|a", "a|b"),
            ("(a*)*", "a*"),
            ("(a?)*", "a*"),
            ("ε*", "ε"),
            ("∅*", "ε"),
            ("∅?", "ε"),
            ("(a*)?", "a*"),
            ("ε|a", "a?"),
            ("ε|a*", "a*"),
            ("(ε|a?|b)*", "(a|b)*"),
            ("(ε|a)*", "a*"),
            ("(a*|b)*", "(a|b)*"),
            ("(a*b*|c)*", "(a*b*|c)*"),
            ("ε|ε", "ε"),
            ("(∅|∅)", "∅"),
        ];
        for (input, expected) in cases {
            assert_eq!(simp(input), expected, "{input}");
        }
    }
}
