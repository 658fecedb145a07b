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

impl Regex {
    /// Flattens nested concatenations and unions into n-ary nodes (`a(bc)` becomes `abc`,
    /// `a|(b|c)` becomes `a|b|c`) and changes nothing else.
    ///
    /// Unlike [`Regex::simplify`] this keeps the cost under every [`CostModel`](crate::CostModel),
    /// since an n-ary node of `k` children is priced as `k - 1` binary nodes; searches that build
    /// binary trees use it to print their results readably.
    ///
    /// ```
    /// use rerl_lang::{CostModel, Regex};
    /// let nested = Regex::parse_any("0(0(0*1))")?;
    /// let flat = nested.flatten();
    /// assert_eq!(flat.to_string(), "000*1");
    /// assert_eq!(CostModel::table2().cost(&flat), CostModel::table2().cost(&nested));
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn flatten(&self) -> Regex {
        match self {
            Regex::Empty | Regex::Epsilon | Regex::Symbol(_) => self.clone(),
            Regex::Concat(v) => Regex::Concat(flatten_into(v, |r| matches!(r, Regex::Concat(_)))),
            Regex::Union(v) => Regex::Union(flatten_into(v, |r| matches!(r, Regex::Union(_)))),
            Regex::Star(e) => Regex::star(e.flatten()),
            Regex::Option(e) => Regex::opt(e.flatten()),
        }
    }
}

/// The flattened children of an n-ary node: children of the same kind are spliced in.
fn flatten_into(children: &[Regex], same_kind: impl Fn(&Regex) -> bool + Copy) -> Vec<Regex> {
    let mut out = Vec::with_capacity(children.len());
    for child in children {
        let flat = child.flatten();
        if same_kind(&flat) {
            match flat {
                Regex::Concat(inner) | Regex::Union(inner) => out.extend(inner),
                _ => unreachable!("same_kind matched an n-ary node"),
            }
        } else {
            out.push(flat);
        }
    }
    out
}

#[cfg(test)]
mod flatten_tests {
    use crate::{Alphabet, CostModel, Regex};
    use proptest::prelude::*;

    fn arb_regex() -> impl Strategy<Value = Regex> {
        let leaf = prop_oneof![Just(Regex::Epsilon), Just(Regex::sym('a')), Just(Regex::sym('b'))];
        leaf.prop_recursive(4, 24, 3, |inner| {
            prop_oneof![
                prop::collection::vec(inner.clone(), 2..4).prop_map(Regex::Concat),
                prop::collection::vec(inner.clone(), 2..4).prop_map(Regex::Union),
                inner.clone().prop_map(Regex::star),
                inner.prop_map(Regex::opt),
            ]
        })
    }

    proptest! {
        #[test]
        fn flatten_keeps_cost_and_language(r in arb_regex()) {
            let f = r.flatten();
            for model in [CostModel::table2(), CostModel::table4(), CostModel::uniform()] {
                prop_assert_eq!(model.cost(&f), model.cost(&r));
            }
            let ab = Alphabet::new("ab").unwrap();
            prop_assert!(f.equivalent(&r, &ab).unwrap());
            prop_assert_eq!(f.flatten(), f.clone());
        }
    }
}
