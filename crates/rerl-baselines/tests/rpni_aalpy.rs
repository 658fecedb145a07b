//! RPNI against AALpy 2.0.
//!
//! `tests/golden/aalpy_rpni.txt` is the output of `scripts/golden_aalpy_rpni.py` (run by hand;
//! its first line names the versions): for 20 seeded samples, AALpy's
//! `run_RPNI(data, automaton_type='dfa')` sequence of merges and promotions, its number of
//! states and its verdict on 50 probe strings. With [`MergeOrder::FirstSeen`] (AALpy's order)
//! `Rpni` must reproduce all three exactly. The default, length-lexicographic order is the
//! published one; where it differs from AALpy's the learned DFA may differ too, so for it the
//! test checks what must hold whatever the order: the DFA is consistent with the sample.

use rerl_baselines::automata::{MergeOrder, Rpni, RpniConfig, Step};
use rerl_reward::{Labelled, RewardModel};

const GOLDEN: &str = include_str!("golden/aalpy_rpni.txt");

struct Sample {
    seed: u64,
    states: usize,
    data: Vec<Labelled>,
    steps: Vec<Step>,
    probes: Vec<(String, bool)>,
}

fn field<'a>(line: &'a str, key: &str) -> &'a str {
    line.strip_prefix(key)
        .and_then(|rest| rest.strip_prefix(' ').or(Some(rest).filter(|r| r.is_empty())))
        .unwrap_or_else(|| panic!("golden line {line:?} does not start with {key:?}"))
}

fn parse_step(token: &str) -> Step {
    let mut parts = token.split(':');
    match (parts.next(), parts.next(), parts.next(), parts.next()) {
        (Some("m"), Some(red), Some(blue), None) => Step::Merge {
            red: red.to_string(),
            blue: blue.to_string(),
        },
        (Some("p"), Some(blue), None, None) => Step::Promote {
            blue: blue.to_string(),
        },
        _ => panic!("bad step {token:?}"),
    }
}

fn samples() -> Vec<Sample> {
    let lines: Vec<&str> = GOLDEN.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines.len() % 4, 0, "four lines per sample");
    lines
        .chunks(4)
        .map(|chunk| {
            let head: Vec<&str> = field(chunk[0], "sample").split(' ').collect();
            let [seed, "alphabet", _, "states", states] = head[..] else {
                panic!("bad sample line {:?}", chunk[0]);
            };
            let data = field(chunk[1], "data")
                .split(' ')
                .map(|t| match t.split_at(1) {
                    ("+", s) => Labelled::new(s, true),
                    ("-", s) => Labelled::new(s, false),
                    _ => panic!("bad datum {t:?}"),
                })
                .collect();
            let steps = field(chunk[2], "steps")
                .split(' ')
                .filter(|t| !t.is_empty())
                .map(parse_step)
                .collect();
            let probes = field(chunk[3], "probes")
                .split(' ')
                .map(|t| {
                    let (s, verdict) = t.rsplit_once(':').expect("probe:verdict");
                    (s.to_string(), verdict == "1")
                })
                .collect();
            Sample {
                seed: seed.parse().unwrap(),
                states: states.parse().unwrap(),
                data,
                steps,
                probes,
            }
        })
        .collect()
}

#[test]
fn first_seen_order_reproduces_aalpy() {
    let samples = samples();
    assert_eq!(samples.len(), 20);
    for sample in &samples {
        let mut rpni = Rpni::new(RpniConfig {
            order: MergeOrder::FirstSeen,
        });
        rpni.fit(&sample.data).unwrap();
        assert_eq!(
            rpni.steps(),
            &sample.steps[..],
            "sample {}: merge order",
            sample.seed
        );
        let dfa = rpni.dfa().unwrap();
        assert_eq!(dfa.len(), sample.states, "sample {}: states", sample.seed);
        assert_eq!(sample.probes.len(), 50);
        for (probe, verdict) in &sample.probes {
            assert_eq!(
                dfa.accepts(probe),
                *verdict,
                "sample {}: probe {probe:?}",
                sample.seed
            );
            assert_eq!(rpni.score(probe).unwrap(), if *verdict { 1.0 } else { 0.0 });
        }
    }
}

/// The published order differs from AALpy's on some samples (so the golden test above tells the
/// orders apart), and is consistent with every sample.
#[test]
fn shortlex_order_is_consistent_and_differs_from_aalpy_somewhere() {
    let mut differ = 0;
    for sample in samples() {
        let mut rpni = Rpni::default();
        rpni.fit(&sample.data).unwrap();
        let dfa = rpni.dfa().unwrap();
        for datum in &sample.data {
            assert_eq!(
                dfa.accepts(&datum.trajectory),
                datum.label,
                "sample {}: {datum:?}",
                sample.seed
            );
        }
        if rpni.steps() != &sample.steps[..] {
            differ += 1;
        }
    }
    assert!(differ > 0, "no sample tells the two orders apart");
}
