//! The regex tree.

/// A regular expression over task symbols, kept exactly as built.
///
/// `Concat` and `Union` are n-ary (at least two children when built through the smart
/// constructors [`Regex::concat`] and [`Regex::union`]; those flatten nothing, so the tree and its
/// cost stay what the caller built). Language-preserving rewriting is a separate step.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum Regex {
    /// The empty language `∅`.
    Empty,
    /// The empty string `ε`.
    Epsilon,
    /// One task symbol.
    Symbol(char),
    /// Concatenation `e1 e2 ... en`.
    Concat(Vec<Regex>),
    /// Union `e1 | e2 | ... | en`.
    Union(Vec<Regex>),
    /// Kleene star `e*`.
    Star(Box<Regex>),
    /// Option `e?` (the same language as `ε | e`).
    Option(Box<Regex>),
}

impl Regex {
    /// A symbol leaf.
    pub fn sym(c: char) -> Regex {
        Regex::Symbol(c)
    }

    /// Concatenation of `parts`; a single part is returned as is, none gives `ε`.
    pub fn concat(mut parts: Vec<Regex>) -> Regex {
        match parts.len() {
            0 => Regex::Epsilon,
            1 => parts.pop().expect("one part"),
            _ => Regex::Concat(parts),
        }
    }

    /// Union of `parts`; a single part is returned as is, none gives `∅`.
    pub fn union(mut parts: Vec<Regex>) -> Regex {
        match parts.len() {
            0 => Regex::Empty,
            1 => parts.pop().expect("one part"),
            _ => Regex::Union(parts),
        }
    }

    /// `e*`.
    pub fn star(e: Regex) -> Regex {
        Regex::Star(Box::new(e))
    }

    /// `e?`.
    pub fn opt(e: Regex) -> Regex {
        Regex::Option(Box::new(e))
    }

    /// Number of nodes (an n-ary node counts once).
    pub fn size(&self) -> usize {
        match self {
            Regex::Empty | Regex::Epsilon | Regex::Symbol(_) => 1,
            Regex::Concat(v) | Regex::Union(v) => 1 + v.iter().map(Regex::size).sum::<usize>(),
            Regex::Star(e) | Regex::Option(e) => 1 + e.size(),
        }
    }

    /// True when the language contains the empty string.
    pub fn is_nullable(&self) -> bool {
        match self {
            Regex::Empty | Regex::Symbol(_) => false,
            Regex::Epsilon | Regex::Star(_) | Regex::Option(_) => true,
            Regex::Concat(v) => v.iter().all(Regex::is_nullable),
            Regex::Union(v) => v.iter().any(Regex::is_nullable),
        }
    }

    /// The symbols used, each once, in order of first appearance.
    pub fn symbols(&self) -> Vec<char> {
        let mut out = Vec::new();
        self.collect_symbols(&mut out);
        out
    }

    fn collect_symbols(&self, out: &mut Vec<char>) {
        match self {
            Regex::Empty | Regex::Epsilon => {}
            Regex::Symbol(c) => {
                if !out.contains(c) {
                    out.push(*c)
                }
            }
            Regex::Concat(v) | Regex::Union(v) => v.iter().for_each(|e| e.collect_symbols(out)),
            Regex::Star(e) | Regex::Option(e) => e.collect_symbols(out),
        }
    }
}
