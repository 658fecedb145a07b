//! The contextual bandit: arms of Table 1, generated and file contexts, rewards and regret.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_envs::bandit::{
    arm_by_id, binary_strings, parse_examples, sample_arms, Bandit, RegretCurve, ARMS, MAX_GENERATED_LEN,
};
use rerl_envs::EnvError;

mod common;
use common::data_dir;

#[test]
fn table_one_has_twelve_arms_with_their_counts() {
    assert_eq!(ARMS.len(), 12);
    let total: usize = ARMS.iter().map(|a| a.positives + a.negatives).sum();
    assert_eq!(total, 14 + 17 + 11 + 10 + 18 + 15 + 14 + 15 + 13 + 15 + 15 + 8);
    assert_eq!(arm_by_id("b7").expect("b7").regex, "(1|01*0)*");
    assert!(matches!(arm_by_id("b13"), Err(EnvError::UnknownArm { .. })));
}

#[test]
fn arm_regexes_mean_what_table_one_says() {
    let all = Bandit::new(&ARMS, 0).expect("bandit");
    let zeros = |s: &str| s.chars().filter(|&c| c == '0').count();
    for s in binary_strings(MAX_GENERATED_LEN) {
        assert_eq!(all.reward(5, &s) == 1.0, zeros(&s) % 3 == 0, "b6 on {s:?}");
        assert_eq!(all.reward(6, &s) == 1.0, zeros(&s) % 2 == 0, "b7 on {s:?}");
        assert_eq!(all.reward(7, &s) == 1.0, zeros(&s) <= 2, "b8 on {s:?}");
        let alternating = s.as_bytes().windows(2).all(|w| w[0] != w[1]);
        assert_eq!(all.reward(1, &s) == 1.0, alternating, "b2 on {s:?}");
        assert_eq!(
            all.reward(11, &s) == 1.0,
            s.matches("00").count() == 1 && !s.contains("000"),
            "b12 on {s:?}"
        );
    }
}

#[test]
fn generated_contexts_follow_the_counts_and_the_seed() {
    let arms = [ARMS[0], ARMS[2], ARMS[11]];
    let a = Bandit::new(&arms, 3).expect("bandit");
    assert_eq!(a.contexts(), Bandit::new(&arms, 3).expect("bandit").contexts());
    assert_ne!(a.contexts(), Bandit::new(&arms, 4).expect("bandit").contexts());
    for (spec, ex) in arms.iter().zip(a.examples()) {
        assert_eq!(
            (ex.positive.len(), ex.negative.len()),
            (spec.positives, spec.negatives),
            "{}",
            spec.id
        );
    }
    for (i, ex) in a.examples().iter().enumerate() {
        assert!(ex
            .positive
            .iter()
            .all(|s| a.reward(i, s) == 1.0 && s.len() <= MAX_GENERATED_LEN));
        assert!(ex
            .negative
            .iter()
            .all(|s| a.reward(i, s) == 0.0 && s.len() <= MAX_GENERATED_LEN));
    }
    let union: std::collections::BTreeSet<&String> = a
        .examples()
        .iter()
        .flat_map(|e| e.positive.iter().chain(&e.negative))
        .collect();
    assert_eq!(union.len(), a.contexts().len());
    assert_eq!(a.horizon(), 300);
}

#[test]
fn reward_best_reward_and_regret() {
    let b = Bandit::new(&[arm_by_id("b7").expect("b7"), arm_by_id("b8").expect("b8")], 1).expect("bandit");
    // "000": odd number of 0s (b7 no) and three 0s (b8 no).
    assert_eq!(
        (b.reward(0, "000"), b.reward(1, "000"), b.best_reward("000")),
        (0.0, 0.0, 0.0)
    );
    // "0001"? Still three 0s. "00": even (b7 yes), two 0s (b8 yes).
    assert_eq!((b.reward(0, "010"), b.reward(1, "010")), (1.0, 1.0));
    // "0": odd (b7 no), one 0 (b8 yes): pulling b7 costs 1.
    assert_eq!((b.regret(0, "0"), b.regret(1, "0")), (1.0, 0.0));
    assert_eq!(b.reward(9, "0"), 0.0);
    let mut curve = RegretCurve::new();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..b.horizon() {
        let c = b.context(&mut rng);
        assert!(b.contexts().contains(&c));
        curve.record(b.best_reward(&c), b.reward(0, &c));
    }
    assert_eq!(curve.cumulative().len(), 200);
    assert!(curve.cumulative().windows(2).all(|w| w[1] >= w[0]));
    assert!(
        curve.total() > 0.0,
        "always pulling b7 must regret some odd-zero contexts"
    );
}

#[test]
fn both_example_file_formats_parse() {
    let lines = parse_examples("# no8 | even zeros\n+ 00\n+\n- 0\n-  010 \n").expect("lines");
    assert_eq!(lines.positive, vec!["00", ""]);
    assert_eq!(lines.negative, vec!["0", "010"]);
    let sections = parse_examples("even number of zeros\n++\n00\n1\n--\n0\n\n010\n").expect("sections");
    assert_eq!(sections.positive, vec!["00", "1"]);
    assert_eq!(sections.negative, vec!["0", "010"]);
    assert_eq!(parse_examples("+ 00\n* 1\n").expect_err("bad line").0, 2);
    assert_eq!(parse_examples("+ 00\n- 0X1\n").expect_err("bad symbol").0, 2);
    assert!(parse_examples("# nothing\n").is_err());
}

#[test]
fn reads_the_original_problem_files() {
    let Some(dir) = data_dir("RERL_BENCHMARKS", "the AlphaRegex problem files") else {
        return;
    };
    for sub in ["alpharegex", "alpharegex/raw"] {
        let dir = dir.join(sub);
        let b = Bandit::from_example_dir(&ARMS, &dir).expect("the 12 problem files");
        for (i, (spec, ex)) in ARMS.iter().zip(b.examples()).enumerate() {
            if sub == "alpharegex" {
                assert_eq!(
                    (ex.positive.len(), ex.negative.len()),
                    (spec.positives, spec.negatives),
                    "{}",
                    spec.id
                );
            }
            assert!(
                ex.positive.iter().all(|s| b.reward(i, s) == 1.0),
                "{} rejects a positive",
                spec.id
            );
            assert!(
                ex.negative.iter().all(|s| b.reward(i, s) == 0.0),
                "{} accepts a negative",
                spec.id
            );
        }
    }
}

proptest! {
    #[test]
    fn any_k_arms_give_a_consistent_bandit(seed in any::<u64>(), k in 1usize..=12) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let arms = sample_arms(k, &mut rng);
        prop_assert_eq!(arms.len(), k);
        let b = Bandit::new(&arms, seed).expect("bandit");
        for c in b.contexts() {
            let best = b.best_reward(c);
            prop_assert!((0..k).all(|a| b.regret(a, c) >= 0.0 && b.reward(a, c) <= best));
        }
    }
}
