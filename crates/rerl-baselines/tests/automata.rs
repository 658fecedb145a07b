//! Invariants of the state-merging learners, and RPNI against a second, naive implementation.

use std::collections::{BTreeMap, BTreeSet};

use proptest::prelude::*;
use rerl_baselines::automata::{Edsm, EdsmConfig, MergeOrder, Rpni, RpniConfig, Step};
use rerl_lang::strings_up_to;
use rerl_reward::{Labelled, RewardError, RewardModel, ScoreKind};

/// Labelled samples over {a, b, c} with no string labelled both ways.
fn sample() -> impl Strategy<Value = Vec<Labelled>> {
    prop::collection::btree_map("[abc]{0,6}", any::<bool>(), 1..14).prop_flat_map(|map| {
        let data: Vec<Labelled> = map.into_iter().map(|(s, l)| Labelled::new(s, l)).collect();
        Just(data).prop_shuffle()
    })
}

fn shortlex(a: &str, b: &str) -> std::cmp::Ordering {
    a.chars().count().cmp(&b.chars().count()).then_with(|| a.cmp(b))
}

/// RPNI in the published order, written as directly as Oncina & García's partition form allows:
/// the states of the augmented prefix tree are strings, a hypothesis is a partition of them, a
/// block goes by its least string, and a merge unites two blocks and then the successors of any
/// two strings of one block on one symbol until the partition is a congruence (no fold, no
/// transition lists).
struct Naive {
    prefixes: BTreeSet<String>,
    label: BTreeMap<String, bool>,
}

impl Naive {
    fn new(data: &[Labelled]) -> Self {
        let mut prefixes = BTreeSet::new();
        let mut label = BTreeMap::new();
        for d in data {
            let chars: Vec<char> = d.trajectory.chars().collect();
            for i in 0..=chars.len() {
                prefixes.insert(chars[..i].iter().collect::<String>());
            }
            label.insert(d.trajectory.clone(), d.label);
        }
        Naive { prefixes, label }
    }

    fn find(block: &BTreeMap<String, String>, s: &str) -> String {
        let mut at = s.to_string();
        while block[&at] != at {
            at = block[&at].clone();
        }
        at
    }

    /// The congruence closure of `block` with `a` and `b` united, if no block mixes labels.
    fn merge(&self, block: &BTreeMap<String, String>, a: &str, b: &str) -> Option<BTreeMap<String, String>> {
        let mut block = block.clone();
        let mut todo = vec![(a.to_string(), b.to_string())];
        while let Some((x, y)) = todo.pop() {
            let (rx, ry) = (Self::find(&block, &x), Self::find(&block, &y));
            if rx == ry {
                continue;
            }
            // A block goes by its least string.
            let (rx, ry) = if shortlex(&rx, &ry).is_le() {
                (rx, ry)
            } else {
                (ry, rx)
            };
            block.insert(ry.clone(), rx.clone());
            // Successors of the united block, by symbol: any two must be united too.
            let mut first: BTreeMap<char, String> = BTreeMap::new();
            for p in &self.prefixes {
                let Some(last) = p.chars().last() else { continue };
                let parent: String = p.chars().take(p.chars().count() - 1).collect();
                if Self::find(&block, &parent) != rx {
                    continue;
                }
                match first.get(&last) {
                    Some(q) => todo.push((q.clone(), p.clone())),
                    None => {
                        first.insert(last, p.clone());
                    }
                }
            }
        }
        let mut seen: BTreeMap<String, bool> = BTreeMap::new();
        for (s, &l) in &self.label {
            if *seen.entry(Self::find(&block, s)).or_insert(l) != l {
                return None;
            }
        }
        Some(block)
    }

    /// The state reached on `s` from the block of `state`, if any.
    fn step(&self, block: &BTreeMap<String, String>, state: &str, symbol: char) -> Option<String> {
        self.prefixes
            .iter()
            .find(|p| {
                p.ends_with(symbol) && {
                    let parent: String = p.chars().take(p.chars().count() - 1).collect();
                    Self::find(block, &parent) == Self::find(block, state)
                }
            })
            .map(|p| Self::find(block, p))
    }

    /// The steps, the red states, and the final partition.
    fn run(&self) -> (Vec<Step>, Vec<String>, BTreeMap<String, String>) {
        let mut block: BTreeMap<String, String> =
            self.prefixes.iter().map(|p| (p.clone(), p.clone())).collect();
        let mut red = vec![String::new()];
        let mut steps = Vec::new();
        loop {
            // Blue: successors of red states that are not red; each is still its own block.
            let mut blue: Vec<String> = Vec::new();
            for r in &red {
                for p in &self.prefixes {
                    let Some(last) = p.chars().last() else { continue };
                    if let Some(t) = self.step(&block, r, last) {
                        let parent: String = p.chars().take(p.chars().count() - 1).collect();
                        let is_red = red.iter().any(|x| Self::find(&block, x) == t);
                        if Self::find(&block, &parent) == Self::find(&block, r) && !is_red {
                            blue.push(t);
                        }
                    }
                }
            }
            blue.sort_by(|a, b| shortlex(a, b));
            blue.dedup();
            let Some(b) = blue.first().cloned() else { break };
            let mut reds = red.clone();
            reds.sort_by(|a, b| shortlex(a, b));
            match reds
                .iter()
                .find_map(|r| self.merge(&block, r, &b).map(|m| (r.clone(), m)))
            {
                Some((r, merged)) => {
                    steps.push(Step::Merge { red: r, blue: b });
                    block = merged;
                }
                None => {
                    steps.push(Step::Promote { blue: b.clone() });
                    red.push(b);
                }
            }
        }
        (steps, red, block)
    }

    fn accepts(&self, block: &BTreeMap<String, String>, s: &str) -> bool {
        let mut state = String::new();
        for c in s.chars() {
            match self.step(block, &state, c) {
                Some(next) => state = next,
                None => return false,
            }
        }
        let state = Self::find(block, &state);
        self.label
            .iter()
            .any(|(p, &l)| l && Self::find(block, p) == state)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn learned_dfas_are_consistent_with_the_sample(data in sample()) {
        let mut models: Vec<Box<dyn RewardModel>> = vec![
            Box::new(Rpni::default()),
            Box::new(Rpni::new(RpniConfig { order: MergeOrder::FirstSeen })),
            Box::new(Edsm::default()),
            Box::new(Edsm::new(EdsmConfig { order: MergeOrder::FirstSeen })),
        ];
        for model in &mut models {
            model.fit(&data).unwrap();
            prop_assert_eq!(model.score_kind(), ScoreKind::Probability);
            for d in &data {
                let want = if d.label { 1.0 } else { 0.0 };
                prop_assert_eq!(model.score(&d.trajectory).unwrap(), want, "{} on {:?}", model.name(), d);
            }
            prop_assert_eq!(model.score("abz").unwrap(), 0.0);
            // The automaton an agent acts on is the learned DFA: it accepts exactly where the
            // model scores 1.
            let automaton = model.automaton().expect("a fitted DFA learner has an automaton");
            for s in strings_up_to(&['a', 'b', 'c'], 4) {
                prop_assert_eq!(automaton.accepts(&s), model.score(&s).unwrap() == 1.0, "on {:?}", s);
            }
        }
    }

    #[test]
    fn rpni_agrees_with_the_naive_implementation(data in sample()) {
        let naive = Naive::new(&data);
        let (steps, red, block) = naive.run();
        let mut rpni = Rpni::default();
        rpni.fit(&data).unwrap();
        prop_assert_eq!(rpni.steps(), &steps[..]);
        let dfa = rpni.dfa().unwrap();
        prop_assert_eq!(dfa.len(), red.len());
        for s in strings_up_to(&['a', 'b', 'c'], 5) {
            prop_assert_eq!(dfa.accepts(&s), naive.accepts(&block, &s), "on {:?}", s);
        }
    }

    /// The published order does not depend on the order of the sample; AALpy's may.
    #[test]
    fn shortlex_order_ignores_the_sample_order(data in sample(), seed in any::<u64>()) {
        let mut shuffled = data.clone();
        shuffled.rotate_left((seed as usize) % data.len());
        shuffled.reverse();
        {
            let order = MergeOrder::ShortLex;
            let (a, sa) = Rpni::new(RpniConfig { order }).learn(&data).unwrap();
            let (b, sb) = Rpni::new(RpniConfig { order }).learn(&shuffled).unwrap();
            prop_assert_eq!(sa, sb);
            prop_assert_eq!(a.len(), b.len());
            let (a, sa) = Edsm::new(EdsmConfig { order }).learn(&data).unwrap();
            let (b, sb) = Edsm::new(EdsmConfig { order }).learn(&shuffled).unwrap();
            prop_assert_eq!(sa, sb);
            prop_assert_eq!(a.len(), b.len());
        }
    }
}

#[test]
fn errors_name_the_culprit() {
    let mut rpni = Rpni::default();
    assert!(matches!(rpni.score("a"), Err(RewardError::NotFitted { .. })));
    let err = rpni.fit(&[]).unwrap_err();
    assert!(err.to_string().contains("no training data"), "{err}");
    let err = rpni
        .fit(&[
            Labelled::new("ab", true),
            Labelled::new("b", false),
            Labelled::new("ab", false),
        ])
        .unwrap_err();
    assert!(err.to_string().contains("\"ab\""), "{err}");
    let mut edsm = Edsm::default();
    assert!(matches!(edsm.score("a"), Err(RewardError::NotFitted { .. })));
    assert!(edsm
        .fit(&[Labelled::new("", true), Labelled::new("", false)])
        .is_err());
}

/// A run worked by hand, in the published order. Sample: + "", "aa", "b"; - "a", "ab".
/// Tree states: "", a, b, aa, ab. Blue a: merging into "" clashes (a is -, "" is +): promote.
/// Blue b: into "" is fine (b is +, no children). Blue aa (+): into "" folds nothing more and
/// agrees; ab (-) then: into "" clashes, into a agrees: merge. Two states, "" (+) and a (-),
/// with a swapping them and b looping on both: an even number of a's.
#[test]
fn hand_worked_run() {
    let data = [
        Labelled::new("", true),
        Labelled::new("aa", true),
        Labelled::new("b", true),
        Labelled::new("a", false),
        Labelled::new("ab", false),
    ];
    let mut rpni = Rpni::default();
    rpni.fit(&data).unwrap();
    let m = |r: &str, b: &str| Step::Merge {
        red: r.into(),
        blue: b.into(),
    };
    assert_eq!(
        rpni.steps(),
        &[
            Step::Promote { blue: "a".into() },
            m("", "b"),
            m("", "aa"),
            m("a", "ab")
        ]
    );
    let dfa = rpni.dfa().unwrap();
    assert_eq!(dfa.len(), 2);
    for (s, want) in [
        ("", true),
        ("a", false),
        ("aba", true),
        ("bab", false),
        ("aabba", false),
        ("baab", true),
    ] {
        assert_eq!(dfa.accepts(s), want, "{s:?}");
    }
}
