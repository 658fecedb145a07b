//! Test helpers independent of the search: a backtracking matcher, a reference enumerator of
//! languages by cost, and a parser for the benchmark file format.

#![allow(dead_code)]

use std::collections::{BTreeSet, HashMap, HashSet};

use rerl_lang::{CostModel, Regex};

/// End positions of `r` matched from `i` in `s` (backtracking over sets of positions).
fn ends(r: &Regex, s: &[char], i: usize) -> BTreeSet<usize> {
    match r {
        Regex::Empty => BTreeSet::new(),
        Regex::Epsilon => BTreeSet::from([i]),
        Regex::Symbol(c) => {
            if s.get(i) == Some(c) {
                BTreeSet::from([i + 1])
            } else {
                BTreeSet::new()
            }
        }
        Regex::Concat(parts) => {
            let mut at = BTreeSet::from([i]);
            for p in parts {
                at = at.iter().flat_map(|&j| ends(p, s, j)).collect();
            }
            at
        }
        Regex::Union(parts) => parts.iter().flat_map(|p| ends(p, s, i)).collect(),
        Regex::Star(e) => {
            let mut reached = BTreeSet::from([i]);
            let mut todo = vec![i];
            while let Some(j) = todo.pop() {
                for k in ends(e, s, j) {
                    if reached.insert(k) {
                        todo.push(k);
                    }
                }
            }
            reached
        }
        Regex::Option(e) => {
            let mut at = ends(e, s, i);
            at.insert(i);
            at
        }
    }
}

/// Whole-string match.
pub fn matches(r: &Regex, s: &str) -> bool {
    let chars: Vec<char> = s.chars().collect();
    ends(r, &chars, 0).contains(&chars.len())
}

/// True when `r` accepts every positive and rejects every negative.
pub fn consistent(r: &Regex, pos: &[String], neg: &[String]) -> bool {
    pos.iter().all(|s| matches(r, s)) && neg.iter().all(|s| !matches(r, s))
}

/// Every string over `alphabet` of length at most `len` (`rerl-lang`'s universe: the language
/// layer, not the search).
pub fn all_strings(alphabet: &[char], len: usize) -> Vec<String> {
    rerl_lang::strings_up_to(alphabet, len)
}

/// The infix closure of `strings` (ε included).
pub fn infix_closure(strings: &[String]) -> Vec<String> {
    let mut set = BTreeSet::from([String::new()]);
    for s in strings {
        for i in 0..=s.len() {
            for j in i..=s.len() {
                set.insert(s[i..j].to_string());
            }
        }
    }
    set.into_iter().collect()
}

/// Reference enumeration of the distinct languages restricted to an infix-closed set of at most
/// 128 strings, in order of cost (plain code: no bit slicing, no pruning, no lazy levels).
pub struct Reference {
    strings: Vec<String>,
    index: HashMap<String, usize>,
    splits: Vec<Vec<(usize, usize)>>,
    alphabet: Vec<char>,
    cost: CostModel,
}

impl Reference {
    pub fn new(strings: Vec<String>, alphabet: &[char], cost: CostModel) -> Reference {
        assert!(strings.len() <= 128);
        let index: HashMap<String, usize> = strings.iter().enumerate().map(|(i, s)| (s.clone(), i)).collect();
        let splits = strings
            .iter()
            .map(|w| (0..=w.len()).map(|k| (index[&w[..k]], index[&w[k..]])).collect())
            .collect();
        Reference {
            strings,
            index,
            splits,
            alphabet: alphabet.to_vec(),
            cost,
        }
    }

    pub fn bit(&self, s: &str) -> u128 {
        1 << self.index[s]
    }

    fn concat(&self, a: u128, b: u128) -> u128 {
        let mut out = 0;
        for (w, sp) in self.splits.iter().enumerate() {
            if sp.iter().any(|&(x, y)| a >> x & 1 == 1 && b >> y & 1 == 1) {
                out |= 1 << w;
            }
        }
        out
    }

    fn star(&self, a: u128) -> u128 {
        // Strings are sorted so that shorter come first only if we sort; use a fixpoint instead.
        let mut out = self.bit("");
        loop {
            let next = out | self.concat(a, out);
            if next == out {
                return out;
            }
            out = next;
        }
    }

    /// Calls `visit(cost, language)` for each distinct language in order of its cheapest cost, up
    /// to cost `max`; stops early when `visit` returns true.
    pub fn enumerate(&self, max: u32, mut visit: impl FnMut(u32, u128) -> bool) {
        let c = &self.cost;
        let mut levels: HashMap<u32, Vec<u128>> = HashMap::new();
        let mut seen: HashSet<u128> = HashSet::new();
        for cost in 1..=max {
            let mut cands: Vec<u128> = Vec::new();
            if c.symbol == cost {
                for s in &self.alphabet {
                    cands.push(self.index.get(&s.to_string()).map_or(0, |&i| 1 << i));
                }
            }
            if c.epsilon == cost {
                cands.push(self.bit(""));
            }
            if c.empty == cost {
                cands.push(0);
            }
            let get = |k: u32| levels.get(&k).cloned().unwrap_or_default();
            if cost > c.star {
                cands.extend(get(cost - c.star).iter().map(|&a| self.star(a)));
            }
            if cost > c.option {
                cands.extend(get(cost - c.option).iter().map(|&a| a | self.bit("")));
            }
            for k1 in 1..cost {
                if cost > c.union + k1 {
                    let (l1, l2) = (get(k1), get(cost - c.union - k1));
                    for &a in &l1 {
                        cands.extend(l2.iter().map(|&b| a | b));
                    }
                }
                if cost > c.concat + k1 {
                    let (l1, l2) = (get(k1), get(cost - c.concat - k1));
                    for &a in &l1 {
                        cands.extend(l2.iter().map(|&b| self.concat(a, b)));
                    }
                }
            }
            let mut level = Vec::new();
            for l in cands {
                if seen.insert(l) {
                    level.push(l);
                    if visit(cost, l) {
                        return;
                    }
                }
            }
            levels.insert(cost, level);
        }
    }

    /// The language of `r` restricted to the strings.
    pub fn language(&self, r: &Regex) -> u128 {
        let mut out = 0;
        for (i, s) in self.strings.iter().enumerate() {
            if matches(r, s) {
                out |= 1 << i;
            }
        }
        out
    }

    /// A mask of the given strings.
    pub fn mask(&self, strings: &[String]) -> u128 {
        strings.iter().fold(0, |m, s| m | self.bit(s))
    }
}

/// Every regex tree of cost exactly `cost` (alphabet leaves, ε, ∅, unary and binary nodes).
pub fn all_trees(alphabet: &[char], model: &CostModel, max: u32) -> Vec<Vec<Regex>> {
    let mut by_cost: Vec<Vec<Regex>> = vec![Vec::new(); max as usize + 1];
    for cost in 1..=max {
        let mut out = Vec::new();
        if model.symbol == cost {
            out.extend(alphabet.iter().map(|&c| Regex::Symbol(c)));
        }
        if model.epsilon == cost {
            out.push(Regex::Epsilon);
        }
        if model.empty == cost {
            out.push(Regex::Empty);
        }
        if cost > model.star {
            out.extend(
                by_cost[(cost - model.star) as usize]
                    .iter()
                    .map(|e| Regex::star(e.clone())),
            );
        }
        if cost > model.option {
            out.extend(
                by_cost[(cost - model.option) as usize]
                    .iter()
                    .map(|e| Regex::opt(e.clone())),
            );
        }
        for (op, price) in [(0, model.concat), (1, model.union)] {
            for k1 in 1..cost {
                if cost <= price + k1 {
                    continue;
                }
                let k2 = cost - price - k1;
                for a in &by_cost[k1 as usize] {
                    for b in &by_cost[k2 as usize] {
                        let v = vec![a.clone(), b.clone()];
                        out.push(if op == 0 {
                            Regex::Concat(v)
                        } else {
                            Regex::Union(v)
                        });
                    }
                }
            }
        }
        by_cost[cost as usize] = out;
    }
    by_cost
}

/// Parses a benchmark file: line 1 a `#` comment, then `+ s` / `- s` (a lone sign: ε).
pub fn parse_benchmark(text: &str) -> (Vec<String>, Vec<String>) {
    let (mut pos, mut neg) = (Vec::new(), Vec::new());
    for line in text.lines() {
        let line = line.trim_end();
        if line.starts_with('#') || line.is_empty() {
            continue;
        }
        let (sign, rest) = line.split_at(1);
        let s = rest.trim().to_string();
        match sign {
            "+" => pos.push(s),
            "-" => neg.push(s),
            _ => panic!("malformed benchmark line {line:?}"),
        }
    }
    (pos, neg)
}

/// Five random positives and five random negatives of length 25 over `OPDS` (seeded
/// xorshift64), the shape of the `random-L25` row of docs/BENCHMARKS.md: no cheap regex
/// separates them, so a search under the default limits ends on a limit.
pub fn random_l25() -> rerl_synth::Examples {
    let mut x: u64 = 0x5eed_0014;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let mut strings: Vec<String> = Vec::new();
    while strings.len() < 10 {
        let s: String = (0..25).map(|_| b"OPDS"[(next() % 4) as usize] as char).collect();
        if !strings.contains(&s) {
            strings.push(s);
        }
    }
    let neg = strings.split_off(5);
    rerl_synth::Examples::from_strings(strings, neg).expect("distinct strings")
}

/// Says on the terminal that (part of) a test was skipped and why. Written to stderr directly,
/// past the test harness's capture (which holds `eprintln!` back unless the test fails), so a
/// test whose data is missing never passes silently.
pub fn skipped(why: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "skipped: {why}");
}

/// An alphabet of 2 or 3 symbols (`a`, `b`, `c`) and every string over it of length <= `max_len`.
pub fn small_universe(max_len: usize) -> impl proptest::strategy::Strategy<Value = (Vec<char>, Vec<String>)> {
    use proptest::prelude::*;
    (2usize..=3).prop_map(move |k| {
        let alphabet: Vec<char> = "abc".chars().take(k).collect();
        let strings = all_strings(&alphabet, max_len);
        (alphabet, strings)
    })
}

/// A proptest runner of `cases` cases that keeps no failure file, for a property whose cases a
/// test also counts (so it runs them itself instead of through `proptest!`).
pub fn counting_runner(cases: u32) -> proptest::test_runner::TestRunner {
    proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
        cases,
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    })
}

/// Runs `test` on `cases` cases of `strategy`; each passing case says whether it is one the
/// property is meant for (`Ok(true)`), and at least 1/`share` of the cases must be, so that the
/// property is not passed by cases where it says nothing (`what` names what they show).
pub fn run_counting<S: proptest::strategy::Strategy>(
    cases: u32,
    strategy: &S,
    share: u32,
    what: &str,
    test: impl Fn(S::Value) -> Result<bool, proptest::test_runner::TestCaseError>,
) {
    let (run, meant) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
    counting_runner(cases)
        .run(strategy, |value| {
            let counts = test(value)?;
            run.set(run.get() + 1);
            meant.set(meant.get() + u32::from(counts));
            Ok(())
        })
        .unwrap();
    assert!(
        share * meant.get() >= run.get(),
        "{what} in only {} of {} cases",
        meant.get(),
        run.get()
    );
}

/// A small random example set: alphabet of 2 or 3 symbols, strings of length <= `max_len`.
pub fn examples(max_len: usize) -> impl proptest::strategy::Strategy<Value = rerl_synth::Examples> {
    use proptest::prelude::*;
    small_universe(max_len).prop_flat_map(|(alphabet, strings)| {
        let n = strings.len();
        let sample = || proptest::collection::btree_set(0..n, 1..=4);
        (Just(alphabet), Just(strings), sample(), sample()).prop_map(|(alphabet, strings, p, n)| {
            let pos: Vec<String> = p.iter().map(|&i| strings[i].clone()).collect();
            let neg: Vec<String> = n
                .iter()
                .filter(|i| !p.contains(i))
                .map(|&i| strings[i].clone())
                .collect();
            let alphabet = rerl_lang::Alphabet::new(&alphabet.iter().collect::<String>()).unwrap();
            rerl_synth::Examples::new(alphabet, pos, neg).unwrap()
        })
    })
}
