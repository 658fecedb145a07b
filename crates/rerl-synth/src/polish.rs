//! Polishing, the last stage of a noise-tolerant search with one solution that a limit ended
//! unproven (see the crate doc, "Polishing last"): a hill climb from the best answer found, by
//! edits of its tree, each scored on every demonstration. It only ever lowers the answer's
//! objective, an upper bound; what the search proved is left as it is.

use std::time::Instant;

use rerl_lang::{Cost, CostModel, Regex};
use rustc_hash::FxHashSet;

use crate::search::{acceptor, Solution};
use crate::Examples;

/// The most improving edits one polish makes (a bound for searches without a time limit).
const MAX_MOVES: u32 = 64;

/// What polishing did.
pub(crate) struct Polish {
    /// The best regex it reached (the start when no edit improved it).
    pub best: Solution,
    /// Improving edits taken.
    pub moves: u32,
    /// Candidate regexes scored.
    pub candidates: u64,
    /// Whether it stopped at a regex no single edit improves (else the deadline stopped it).
    pub local_optimum: bool,
}

/// Scores regexes on the distinct strings of `examples`, with their multiplicities.
struct Scorer<'a> {
    examples: &'a Examples,
    strings: Vec<(&'a str, usize, usize)>,
    model: &'a CostModel,
    lambda: u64,
}

impl Scorer<'_> {
    /// Errors (demonstrations misclassified) of `regex`.
    fn errors(&self, regex: &Regex) -> usize {
        let accepts = acceptor(regex, self.examples.alphabet());
        self.strings
            .iter()
            .map(|&(s, p, n)| if accepts(s) { n } else { p })
            .sum()
    }

    fn objective(&self, cost: Cost, errors: usize) -> u64 {
        u64::from(cost) + self.lambda * errors as u64
    }
}

/// Hill-climbs from `start` until no edit lowers the objective, `MAX_MOVES` edits, or
/// `deadline`, taking no regex dearer than `max_cost`. Deterministic for a given start: candidates are tried in a fixed order and the
/// best of each round is taken (the first of equal objectives).
pub(crate) fn polish(
    start: &Solution,
    examples: &Examples,
    model: &CostModel,
    lambda: Cost,
    max_cost: Option<Cost>,
    deadline: Option<Instant>,
) -> Polish {
    let scorer = Scorer {
        examples,
        strings: examples
            .counts()
            .iter()
            .map(|c| (c.string, c.positive, c.negative))
            .collect(),
        model,
        lambda: u64::from(lambda),
    };
    let fillers = fillers(examples.alphabet().symbols());
    let mut best = start.clone();
    let mut best_objective = scorer.objective(best.cost, best.errors);
    let (mut moves, mut candidates) = (0u32, 0u64);
    let late = || deadline.is_some_and(|d| Instant::now() >= d);
    loop {
        if moves >= MAX_MOVES || late() {
            return Polish {
                best,
                moves,
                candidates,
                local_optimum: false,
            };
        }
        let mut seen: FxHashSet<Regex> = FxHashSet::default();
        let mut round_best: Option<(Regex, Cost, usize, u64)> = None;
        let mut out_of_time = false;
        for candidate in neighbours(&best.regex, &fillers) {
            if !seen.insert(candidate.clone()) {
                continue;
            }
            let cost = scorer.model.cost(&candidate);
            let bar = round_best.as_ref().map_or(best_objective, |b| b.3);
            // Its cost alone already reaches the bar (no error count can bring it below), or
            // passes the caller's cap.
            if u64::from(cost) >= bar || max_cost.is_some_and(|m| cost > m) {
                continue;
            }
            if candidates % 64 == 0 && late() {
                out_of_time = true;
                break;
            }
            candidates += 1;
            let errors = scorer.errors(&candidate);
            let objective = scorer.objective(cost, errors);
            if objective < bar {
                round_best = Some((candidate, cost, errors, objective));
            }
        }
        match round_best {
            Some((regex, cost, errors, objective)) => {
                best = Solution { regex, cost, errors };
                best_objective = objective;
                moves += 1;
            }
            None => {
                return Polish {
                    best,
                    moves,
                    candidates,
                    local_optimum: !out_of_time,
                }
            }
        }
    }
}

/// The small regexes an edit may put in: each symbol, a union of two, a sequence of two, each
/// of these starred, and the star of every symbol's union.
fn fillers(symbols: &[char]) -> Vec<Regex> {
    let mut out: Vec<Regex> = Vec::new();
    let sym = |c: char| Regex::sym(c);
    for &a in symbols {
        out.push(sym(a));
    }
    for (i, &a) in symbols.iter().enumerate() {
        for &b in &symbols[i + 1..] {
            out.push(Regex::union(vec![sym(a), sym(b)]));
        }
    }
    for &a in symbols {
        for &b in symbols {
            out.push(Regex::concat(vec![sym(a), sym(b)]));
        }
    }
    let starred: Vec<Regex> = out.iter().cloned().map(Regex::star).collect();
    out.extend(starred);
    if symbols.len() > 2 {
        out.push(Regex::star(Regex::union(
            symbols.iter().map(|&c| sym(c)).collect(),
        )));
    }
    out.push(Regex::Epsilon);
    out
}

/// Every regex one edit away from `regex`, in a fixed order: at each node (pre-order) it is
/// replaced by a filler, prefixed, suffixed or joined in a union with one, starred, made
/// optional, or replaced by one of its children; a child of a concatenation or union is dropped.
fn neighbours<'a>(regex: &'a Regex, fillers: &'a [Regex]) -> impl Iterator<Item = Regex> + 'a {
    let paths = paths(regex);
    paths.into_iter().flat_map(move |path| {
        let node = at(regex, &path).clone();
        let mut edits: Vec<Regex> = Vec::new();
        match &node {
            Regex::Concat(v) | Regex::Union(v) => {
                edits.extend(v.iter().cloned());
                for i in 0..v.len() {
                    let mut rest = v.clone();
                    rest.remove(i);
                    edits.push(match node {
                        Regex::Concat(_) => Regex::concat(rest),
                        _ => Regex::union(rest),
                    });
                }
            }
            Regex::Star(e) | Regex::Option(e) => edits.push((**e).clone()),
            _ => {}
        }
        if !matches!(node, Regex::Star(_)) {
            edits.push(Regex::star(node.clone()));
        }
        if !matches!(node, Regex::Option(_) | Regex::Star(_)) {
            edits.push(Regex::opt(node.clone()));
        }
        for f in fillers {
            edits.push(f.clone());
            edits.push(join_concat(f.clone(), node.clone()));
            edits.push(join_concat(node.clone(), f.clone()));
            edits.push(join_union(node.clone(), f.clone()));
        }
        let path = path.clone();
        edits.into_iter().map(move |e| replace(regex, &path, e))
    })
}

/// `a b` with a concatenation's parts spliced in (no nested concatenation).
fn join_concat(a: Regex, b: Regex) -> Regex {
    let mut parts = Vec::new();
    for r in [a, b] {
        match r {
            Regex::Concat(v) => parts.extend(v),
            Regex::Epsilon => {}
            r => parts.push(r),
        }
    }
    Regex::concat(parts)
}

/// `a | b` with a union's parts spliced in.
fn join_union(a: Regex, b: Regex) -> Regex {
    let mut parts = Vec::new();
    for r in [a, b] {
        match r {
            Regex::Union(v) => parts.extend(v),
            r => parts.push(r),
        }
    }
    Regex::union(parts)
}

/// The paths (child indices from the root) of every node, in pre-order.
fn paths(regex: &Regex) -> Vec<Vec<usize>> {
    fn walk(r: &Regex, path: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        out.push(path.clone());
        match r {
            Regex::Concat(v) | Regex::Union(v) => {
                for (i, c) in v.iter().enumerate() {
                    path.push(i);
                    walk(c, path, out);
                    path.pop();
                }
            }
            Regex::Star(e) | Regex::Option(e) => {
                path.push(0);
                walk(e, path, out);
                path.pop();
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(regex, &mut Vec::new(), &mut out);
    out
}

/// The node at `path`.
fn at<'a>(regex: &'a Regex, path: &[usize]) -> &'a Regex {
    path.iter().fold(regex, |r, &i| match r {
        Regex::Concat(v) | Regex::Union(v) => &v[i],
        Regex::Star(e) | Regex::Option(e) => e,
        _ => unreachable!("paths() only descends into inner nodes"),
    })
}

/// `regex` with the node at `path` replaced by `with` (a concatenation put into a
/// concatenation, or a union into a union, is spliced in).
fn replace(regex: &Regex, path: &[usize], with: Regex) -> Regex {
    let Some((&i, rest)) = path.split_first() else {
        return with;
    };
    match regex {
        Regex::Concat(v) => {
            let mut parts = v.clone();
            let new = replace(&v[i], rest, with);
            match new {
                Regex::Concat(inner) => {
                    parts.splice(i..=i, inner);
                }
                Regex::Epsilon => {
                    parts.remove(i);
                }
                new => parts[i] = new,
            }
            Regex::concat(parts)
        }
        Regex::Union(v) => {
            let mut parts = v.clone();
            let new = replace(&v[i], rest, with);
            match new {
                Regex::Union(inner) => {
                    parts.splice(i..=i, inner);
                }
                new => parts[i] = new,
            }
            Regex::union(parts)
        }
        Regex::Star(e) => Regex::star(replace(e, rest, with)),
        Regex::Option(e) => Regex::opt(replace(e, rest, with)),
        _ => unreachable!("paths() only descends into inner nodes"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ex(pos: &[&str], neg: &[&str]) -> Examples {
        Examples::from_strings(
            pos.iter().map(|s| s.to_string()).collect(),
            neg.iter().map(|s| s.to_string()).collect(),
        )
        .unwrap()
    }

    /// Edits keep the tree well formed, and every node of it can be reached.
    #[test]
    fn edits_replace_the_node_they_name() {
        let r: Regex = "a(b|c)*d".parse().unwrap();
        assert_eq!(paths(&r).len(), r.size());
        let p = paths(&r);
        assert_eq!(at(&r, &p[2]).to_string(), "(b|c)*");
        assert_eq!(replace(&r, &p[2], Regex::sym('e')).to_string(), "aed");
        // A concatenation put into one is spliced in; ε drops the part.
        let bc: Regex = "bc".parse().unwrap();
        assert_eq!(replace(&r, &p[2], bc), "abcd".parse().unwrap());
        assert_eq!(replace(&r, &p[2], Regex::Epsilon).to_string(), "ad");
    }

    /// From a regex that pays for two errors, one edit (a suffix) reaches a consistent one; the
    /// objective only goes down, and the errors are counted on every demonstration.
    #[test]
    fn a_climb_lowers_the_objective() {
        let e = ex(&["ab", "aab", "aaab"], &["a", "aa", "b"]);
        let model = CostModel::table4();
        let start_regex: Regex = "a*".parse().unwrap();
        let start = Solution {
            cost: model.cost(&start_regex),
            errors: e.misclassified(&start_regex).unwrap().len(),
            regex: start_regex,
        };
        assert_eq!(start.errors, 5);
        let p = polish(&start, &e, &model, 200, None, None);
        assert!(p.local_optimum);
        assert!(p.moves >= 1);
        assert_eq!(p.best.errors, 0, "{}", p.best.regex);
        assert_eq!(p.best.errors, e.misclassified(&p.best.regex).unwrap().len());
        assert_eq!(p.best.cost, model.cost(&p.best.regex));
        assert!(p.best.cost < 200 * 5);
        // The same start gives the same climb.
        let q = polish(&start, &e, &model, 200, None, None);
        assert_eq!(
            (q.best.regex, q.moves, q.candidates),
            (p.best.regex, p.moves, p.candidates)
        );
    }
}
