//! Polishing, the last stage of a noise-tolerant search with one solution that a limit ended
//! unproven (see the crate doc, "Polishing last"): a hill climb from the best answer found, by
//! edits of its tree, each scored on every demonstration. It only ever lowers the answer's
//! objective, an upper bound; what the search proved is left as it is.

use std::time::Instant;

use rerl_lang::{Cost, CostModel, Regex};
use rustc_hash::FxHashSet;

use crate::search::{acceptor, Polished, Solution};
use crate::Examples;

/// The most rounds one climb makes (a bound for searches without a time limit).
const MAX_MOVES: u32 = 64;

/// The most candidates one climb scores when there is no time limit (a deterministic bound in
/// place of one: a few seconds on 100 demonstrations).
const MAX_UNTIMED_CANDIDATES: u64 = 250_000;

/// The last climb, from the best regex the plain climbs reached: a beam of this many regexes,
/// ended after this many rounds in a row without a better one.
const BEAM_WIDTH: usize = 4;
const BEAM_PATIENCE: u32 = 2;

/// Polishes an unproven answer: plain climbs from each of `starts` (the answer first, then the
/// other stages' regexes, least objective first; repeats dropped), then a beam from the best
/// regex reached, until `deadline` (the first climb runs whatever the time). Returns what it
/// did and the best regex, which beats the answer when `Polished::answer`; None without starts.
pub(crate) fn polish(
    starts: &[Solution],
    examples: &Examples,
    model: &CostModel,
    lambda: Cost,
    max_cost: Option<Cost>,
    deadline: Option<Instant>,
) -> Option<(Polished, Solution)> {
    let began = Instant::now();
    let (answer, others) = starts.split_first()?;
    let climber = Climber::new(examples, model, lambda, max_cost, deadline);
    let objective = |s: &Solution| climber.scorer.objective(s.cost, s.errors);
    let mut order: Vec<&Solution> = vec![answer];
    for s in others {
        if !order.iter().any(|t| t.regex == s.regex) {
            order.push(s);
        }
    }
    // A stable sort keeps equal objectives in the order given.
    order[1..].sort_by_key(|s| objective(s));
    let mut record = Polished {
        from: objective(answer),
        objective: objective(answer),
        starts: 0,
        moves: 0,
        candidates: 0,
        local_optimum: true,
        millis: 0,
        answer: false,
    };
    let mut best = answer.clone();
    // `None` stands for the best regex so far, where the beam starts.
    let climbs =
        order
            .into_iter()
            .map(|s| (Some(s), 1, 0))
            .chain(std::iter::once((None, BEAM_WIDTH, BEAM_PATIENCE)));
    for (start, width, patience) in climbs {
        if record.starts > 0 && deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        let start = start.cloned().unwrap_or_else(|| best.clone());
        let c = climber.climb(&start, width, patience);
        record.starts += 1;
        record.moves += c.moves;
        record.candidates += c.candidates;
        record.local_optimum &= c.local_optimum;
        record.objective = record.objective.min(objective(&c.best));
        if objective(&c.best) < objective(&best) {
            best = c.best;
            record.answer = true;
        }
    }
    record.millis = began.elapsed().as_millis() as u64;
    Some((record, best))
}

/// What one climb did.
struct Climb {
    /// The best regex it reached (the start when no edit improved it).
    best: Solution,
    /// Improving edits taken.
    moves: u32,
    /// Candidate regexes scored.
    candidates: u64,
    /// Whether it stopped at a regex no single edit improves (else its deadline, candidate
    /// bound or rounds stopped it).
    local_optimum: bool,
}

/// Scores regexes on the distinct strings of `examples`, with their multiplicities.
struct Scorer<'a> {
    examples: &'a Examples,
    strings: Vec<(&'a str, usize, usize)>,
    /// Each string as indices into the alphabet's symbols.
    coded: Vec<Vec<u8>>,
    model: &'a CostModel,
    lambda: u64,
}

impl Scorer<'_> {
    /// Errors (demonstrations misclassified) of `regex`.
    fn errors(&self, regex: &Regex) -> usize {
        if let Some(g) = Glushkov::of(regex, self.examples.alphabet().symbols()) {
            return self
                .strings
                .iter()
                .zip(&self.coded)
                .map(|(&(_, p, n), s)| if g.accepts(s) { n } else { p })
                .sum();
        }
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

/// What every climb of one polish shares: the scorer, the fillers and the limits.
struct Climber<'a> {
    scorer: Scorer<'a>,
    fillers: Vec<Regex>,
    max_cost: Option<Cost>,
    deadline: Option<Instant>,
}

impl<'a> Climber<'a> {
    fn new(
        examples: &'a Examples,
        model: &'a CostModel,
        lambda: Cost,
        max_cost: Option<Cost>,
        deadline: Option<Instant>,
    ) -> Self {
        let symbols = examples.alphabet().symbols();
        let strings: Vec<(&str, usize, usize)> = examples
            .counts()
            .iter()
            .map(|c| (c.string, c.positive, c.negative))
            .collect();
        let coded = strings
            .iter()
            .map(|(s, _, _)| {
                s.chars()
                    .map(|c| symbols.iter().position(|&a| a == c).map_or(u8::MAX, |i| i as u8))
                    .collect()
            })
            .collect();
        Climber {
            scorer: Scorer {
                examples,
                strings,
                coded,
                model,
                lambda: u64::from(lambda),
            },
            fillers: fillers(symbols),
            max_cost,
            deadline,
        }
    }

    /// Climbs from `start`, taking no regex dearer than `max_cost`, until `deadline` (without
    /// one, `MAX_UNTIMED_CANDIDATES` candidates) or `MAX_MOVES` rounds. With `width` 1 each
    /// round moves to the best edit that lowers the objective and the climb ends when none
    /// does (a local optimum). A wider climb is a beam: each round keeps the `width` best
    /// regexes one edit from the last round's (lower or not, never one it kept before), and it
    /// ends once `patience` rounds in a row found nothing below the best. Deterministic for a
    /// given start: candidates come in a fixed order, and among equal objectives the first is
    /// kept.
    fn climb(&self, start: &Solution, width: usize, patience: u32) -> Climb {
        let (scorer, fillers, max_cost, deadline) =
            (&self.scorer, &self.fillers, self.max_cost, self.deadline);
        let width = width.max(1);
        let mut best = start.clone();
        let mut best_objective = scorer.objective(best.cost, best.errors);
        let mut beam: Vec<Regex> = vec![start.regex.clone()];
        let mut kept: FxHashSet<Regex> = FxHashSet::default();
        kept.insert(start.regex.clone());
        let (mut moves, mut candidates, mut rounds, mut stale) = (0u32, 0u64, 0u32, 0u32);
        // Out of time, or (without a time limit) out of candidates.
        let late = |candidates: u64| match deadline {
            Some(d) => Instant::now() >= d,
            None => candidates >= MAX_UNTIMED_CANDIDATES,
        };
        loop {
            if rounds >= MAX_MOVES || late(candidates) {
                return Climb {
                    best,
                    moves,
                    candidates,
                    local_optimum: false,
                };
            }
            rounds += 1;
            let mut seen: FxHashSet<Regex> = FxHashSet::default();
            // The round's best, least objective first (at most `width`).
            let mut pool: Vec<(u64, Solution)> = Vec::new();
            let mut out_of_time = false;
            'beam: for from in &beam {
                for candidate in neighbours(from, fillers) {
                    if kept.contains(&candidate) || !seen.insert(candidate.clone()) {
                        continue;
                    }
                    let cost = scorer.model.cost(&candidate);
                    // A plain climb takes only what beats the best; a beam what beats its last.
                    let bar = if pool.len() == width {
                        pool[width - 1].0
                    } else if width == 1 {
                        best_objective
                    } else {
                        u64::MAX
                    };
                    // Its cost alone already reaches the bar (no error count can bring it below),
                    // or passes the caller's cap.
                    if u64::from(cost) >= bar || max_cost.is_some_and(|m| cost > m) {
                        continue;
                    }
                    if (deadline.is_none() || candidates % 64 == 0) && late(candidates) {
                        out_of_time = true;
                        break 'beam;
                    }
                    candidates += 1;
                    let errors = scorer.errors(&candidate);
                    let objective = scorer.objective(cost, errors);
                    if objective < bar {
                        let at = pool.partition_point(|(o, _)| *o <= objective);
                        pool.insert(
                            at,
                            (
                                objective,
                                Solution {
                                    regex: candidate,
                                    cost,
                                    errors,
                                },
                            ),
                        );
                        pool.truncate(width);
                    }
                }
            }
            let improved = pool.first().is_some_and(|(o, _)| *o < best_objective);
            if improved {
                let (o, s) = &pool[0];
                best_objective = *o;
                best = s.clone();
                moves += 1;
                stale = 0;
            } else {
                stale += 1;
            }
            if out_of_time || pool.is_empty() || stale > patience {
                return Climb {
                    best,
                    moves,
                    candidates,
                    local_optimum: !out_of_time,
                };
            }
            beam = pool.into_iter().map(|(_, s)| s.regex).collect();
            kept.extend(beam.iter().cloned());
        }
    }
}

/// A regex's position automaton (Glushkov's): one state per symbol leaf, at most 128, so that
/// a string is matched with a few bit operations per symbol, without building a DFA.
struct Glushkov {
    /// Positions holding each symbol (by its index in the alphabet).
    masks: Vec<u128>,
    /// Positions that may follow each position.
    follow: Vec<u128>,
    first: u128,
    last: u128,
    nullable: bool,
}

impl Glushkov {
    /// None when the regex has more than 128 symbol leaves or a symbol outside `symbols`
    /// (the caller then falls back on a DFA).
    fn of(regex: &Regex, symbols: &[char]) -> Option<Glushkov> {
        let mut g = Glushkov {
            masks: vec![0; symbols.len()],
            follow: Vec::new(),
            first: 0,
            last: 0,
            nullable: false,
        };
        let (nullable, first, last) = g.build(regex, symbols)?;
        (g.first, g.last, g.nullable) = (first, last, nullable);
        Some(g)
    }

    /// (nullable, first, last) of `r`, its positions added and their follow sets filled in.
    fn build(&mut self, r: &Regex, symbols: &[char]) -> Option<(bool, u128, u128)> {
        Some(match r {
            Regex::Empty => (false, 0, 0),
            Regex::Epsilon => (true, 0, 0),
            Regex::Symbol(c) => {
                let p = self.follow.len();
                if p >= 128 {
                    return None;
                }
                let i = symbols.iter().position(|a| a == c)?;
                self.follow.push(0);
                self.masks[i] |= 1 << p;
                (false, 1 << p, 1 << p)
            }
            Regex::Union(v) => {
                let mut out = (false, 0, 0);
                for e in v {
                    let (n, f, l) = self.build(e, symbols)?;
                    out = (out.0 || n, out.1 | f, out.2 | l);
                }
                out
            }
            Regex::Concat(v) => {
                let parts: Vec<(bool, u128, u128)> =
                    v.iter().map(|e| self.build(e, symbols)).collect::<Option<_>>()?;
                // What may come first after part k: the firsts of the parts after it, up to and
                // including the first one that is not nullable.
                let mut after = 0u128;
                for k in (0..parts.len()).rev() {
                    let (n, f, l) = parts[k];
                    for p in bits(l) {
                        self.follow[p] |= after;
                    }
                    after = if n { after | f } else { f };
                }
                let nullable = parts.iter().all(|p| p.0);
                let mut first = 0;
                for &(n, f, _) in &parts {
                    first |= f;
                    if !n {
                        break;
                    }
                }
                let mut last = 0;
                for &(n, _, l) in parts.iter().rev() {
                    last |= l;
                    if !n {
                        break;
                    }
                }
                (nullable, first, last)
            }
            Regex::Star(e) => {
                let (_, f, l) = self.build(e, symbols)?;
                for p in bits(l) {
                    self.follow[p] |= f;
                }
                (true, f, l)
            }
            Regex::Option(e) => {
                let (_, f, l) = self.build(e, symbols)?;
                (true, f, l)
            }
        })
    }

    /// Whether the whole of `s` (symbol indices; `u8::MAX` for one outside the alphabet)
    /// matches.
    fn accepts(&self, s: &[u8]) -> bool {
        let Some((&c0, rest)) = s.split_first() else {
            return self.nullable;
        };
        let mask = |c: u8| self.masks.get(c as usize).copied().unwrap_or(0);
        let mut state = self.first & mask(c0);
        for &c in rest {
            if state == 0 {
                return false;
            }
            let mut next = 0u128;
            for p in bits(state) {
                next |= self.follow[p];
            }
            state = next & mask(c);
        }
        state & self.last != 0
    }
}

/// The indices of the set bits of `x`, lowest first.
fn bits(mut x: u128) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (x != 0).then(|| {
            let i = x.trailing_zeros() as usize;
            x &= x - 1;
            i
        })
    })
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

    /// The position automaton accepts what the regex's DFA accepts, on every string up to
    /// length 6 over three symbols, for regexes with every kind of node.
    #[test]
    fn the_position_automaton_matches_as_the_dfa_does() {
        let alphabet = rerl_lang::Alphabet::new("abc").unwrap();
        let symbols = alphabet.symbols();
        let mut strings = vec![String::new()];
        for _ in 0..6 {
            let longer: Vec<String> = strings
                .iter()
                .filter(|s| s.len() == strings.last().map_or(0, |l| l.len()))
                .flat_map(|s| symbols.iter().map(move |c| format!("{s}{c}")))
                .collect();
            strings.extend(longer);
        }
        for text in [
            "a",
            "ε",
            "∅",
            "a*",
            "ab",
            "a|b",
            "(ab)*",
            "a*b*",
            "(a|bc)*c?",
            "a(b|ε)*c",
            "((a?b)*|c)a",
            "(a*|b)(c*|a)*",
            "a∅",
            "(a|∅)b",
            "a?b?c?",
            "((ab)?c*)*",
        ] {
            let r: Regex = text.parse().unwrap();
            let g = Glushkov::of(&r, symbols).unwrap();
            let dfa = r.compile(&alphabet).unwrap();
            for s in &strings {
                let coded: Vec<u8> = s
                    .chars()
                    .map(|c| symbols.iter().position(|&a| a == c).unwrap() as u8)
                    .collect();
                assert_eq!(g.accepts(&coded), dfa.is_match(s), "{text} on {s:?}");
            }
        }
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
        let climber = Climber::new(&e, &model, 200, None, None);
        let p = climber.climb(&start, 1, 0);
        assert!(p.local_optimum);
        assert!(p.moves >= 1);
        assert_eq!(p.best.errors, 0, "{}", p.best.regex);
        assert_eq!(p.best.errors, e.misclassified(&p.best.regex).unwrap().len());
        assert_eq!(p.best.cost, model.cost(&p.best.regex));
        assert!(p.best.cost < 200 * 5);
        // The same start gives the same climb.
        let q = climber.climb(&start, 1, 0);
        assert_eq!(
            (q.best.regex, q.moves, q.candidates),
            (p.best.regex, p.moves, p.candidates)
        );
    }
}
