//! Soundness, minimality, top-K, noise and limits of `synthesize`, checked against code that
//! shares nothing with the search (see `common`).

mod common;

use std::time::Duration;

use common::{all_strings, all_trees, consistent, examples, infix_closure, matches, run_counting, Reference};
use proptest::prelude::*;
use rerl_lang::CostModel;
use rerl_synth::{
    synthesize, Examples, Incremental, Limits, OnProgress, Outcome, Progress, StopReason, SynthOptions,
};

fn run(ex: &Examples, cost: CostModel, top_k: usize) -> rerl_synth::Outcome {
    let mut opts = SynthOptions::new(cost);
    opts.top_k = top_k;
    synthesize(ex, &opts).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Uniform costs: the solution is consistent, priced right, and no tree at all of a lower
    /// cost (up to 6) is consistent; when the optimum is at most 7 this proves minimality
    /// by exhaustive enumeration of trees.
    #[test]
    fn minimal_against_every_tree(ex in examples(4)) {
        let model = CostModel::uniform();
        let out = run(&ex, model, 1);
        prop_assert_eq!(out.stop_reason, StopReason::Found);
        let sol = &out.solutions[0];
        prop_assert!(consistent(&sol.regex, ex.positive(), ex.negative()), "{:?}", sol.regex);
        prop_assert_eq!(model.cost(&sol.regex), sol.cost);
        let trees = all_trees(ex.alphabet().symbols(), &model, (sol.cost - 1).min(6));
        for level in &trees {
            for t in level {
                prop_assert!(!consistent(t, ex.positive(), ex.negative()), "cheaper: {:?}", t);
            }
        }
    }

    /// Table 2 costs, binary alphabet: the cost equals the first consistent language of a plain
    /// enumeration over all strings up to the longest example (infix-closed, but not the
    /// search's universe).
    #[test]
    fn minimal_against_reference(ex in examples(3).prop_filter("binary", |e| e.alphabet().len() == 2)) {
        let model = CostModel::table2();
        let out = run(&ex, model, 1);
        let sol = &out.solutions[0];
        prop_assert!(consistent(&sol.regex, ex.positive(), ex.negative()));
        prop_assert_eq!(model.cost(&sol.regex), sol.cost);
        let strings = all_strings(ex.alphabet().symbols(), 3);
        let r = Reference::new(strings, ex.alphabet().symbols(), model);
        let (pos, neg) = (r.mask(ex.positive()), r.mask(ex.negative()));
        let mut best = None;
        r.enumerate(sol.cost, |c, l| {
            let ok = l & pos == pos && l & neg == 0;
            if ok { best = Some(c); }
            ok
        });
        prop_assert_eq!(best, Some(sol.cost));
    }

    /// Top-K: consistent, costs nondecreasing and equal to the K cheapest distinct languages on
    /// the infix closure, pairwise distinct there, the first as cheap as the K = 1 solution.
    #[test]
    fn top_k(ex in examples(3)) {
        let model = CostModel::table4();
        let k = 4;
        let out = run(&ex, model, k);
        let one = run(&ex, model, 1);
        prop_assert_eq!(out.solutions[0].cost, one.solutions[0].cost);
        let all: Vec<String> = ex.positive().iter().chain(ex.negative()).cloned().collect();
        let r = Reference::new(infix_closure(&all), ex.alphabet().symbols(), model);
        let mut langs = Vec::new();
        for s in &out.solutions {
            prop_assert!(consistent(&s.regex, ex.positive(), ex.negative()));
            prop_assert_eq!(model.cost(&s.regex), s.cost);
            langs.push(r.language(&s.regex));
        }
        for w in out.solutions.windows(2) {
            prop_assert!(w[0].cost <= w[1].cost);
        }
        for i in 0..langs.len() {
            for j in 0..i {
                prop_assert_ne!(langs[i], langs[j]);
            }
        }
        let (pos, neg) = (r.mask(ex.positive()), r.mask(ex.negative()));
        let mut expected = Vec::new();
        let max = out.solutions.last().unwrap().cost;
        r.enumerate(max, |c, l| {
            if l & pos == pos && l & neg == 0 { expected.push(c); }
            false
        });
        expected.truncate(k);
        let got: Vec<u32> = out.solutions.iter().map(|s| s.cost).collect();
        prop_assert_eq!(got, expected);
    }

    /// The thread count changes nothing but time: solutions, stop reason and every statistic
    /// but `millis` agree for 1, 2 and 3 threads, with top-K, with pruning forced from the
    /// start, and with noise tolerance.
    #[test]
    fn thread_count_does_not_change_the_outcome(
        ex in examples(5),
        preset in 0usize..3,
        top_k in 1usize..=3,
        mode in 0usize..3,
    ) {
        let model = [CostModel::uniform(), CostModel::table2(), CostModel::table4()][preset];
        let mut opts = SynthOptions::new(model);
        opts.top_k = top_k;
        match mode {
            0 => opts.prune_after_bytes = None,
            1 => opts.prune_after_bytes = Some(0),
            _ => opts.noise_lambda = Some(model.symbol),
        }
        let mut outcomes = Vec::new();
        for threads in [1, 2, 3] {
            opts.threads = Some(threads);
            let mut out = synthesize(&ex, &opts).unwrap();
            out.stats.millis = 0;
            if let Some(first) = &mut out.stats.consistent_first {
                first.millis = 0;
            }
            if let Some(trimmed) = &mut out.stats.trimmed {
                trimmed.millis = 0;
            }
            outcomes.push(out);
        }
        prop_assert_eq!(&outcomes[0], &outcomes[1]);
        prop_assert_eq!(&outcomes[0], &outcomes[2]);
    }

    /// A growing subset of the examples finds the same least cost and stop reason as the search
    /// of every example at once, under each preset, and its answer is consistent with every
    /// example.
    #[test]
    fn incremental_search_agrees(ex in examples(5), preset in 0usize..3) {
        let model = [CostModel::uniform(), CostModel::table2(), CostModel::table4()][preset];
        let mut plain = SynthOptions::new(model);
        plain.incremental = Incremental::Never;
        let mut subset = plain.clone();
        subset.incremental = Incremental::Always;
        let a = synthesize(&ex, &plain).unwrap();
        let b = synthesize(&ex, &subset).unwrap();
        let costs = |o: &rerl_synth::Outcome| o.solutions.iter().map(|s| s.cost).collect::<Vec<_>>();
        prop_assert_eq!(costs(&a), costs(&b));
        prop_assert_eq!(a.stop_reason, b.stop_reason);
        prop_assert_eq!(a.stats.rounds, 0);
        let total = ex.positive().len() + ex.negative().len();
        prop_assert_eq!(a.stats.examples_searched, total);
        if total > 2 {
            prop_assert!(b.stats.rounds >= 1);
            prop_assert!(b.stats.examples_searched <= total);
        }
        for s in &b.solutions {
            prop_assert!(consistent(&s.regex, ex.positive(), ex.negative()), "{:?}", s.regex);
            prop_assert_eq!(model.cost(&s.regex), s.cost);
        }
    }

    /// The subset route with budgeted pruning forced in every round (each round's attempts
    /// start at the floor the round before proved, its answer's cost) finds the same least cost
    /// as the plain search, and a consistent answer. An attempt finds every answer up to its
    /// budget, so where the attempts start changes the time, not the answer; this holds the
    /// rounds' budgeted attempts to the plain search's answers.
    #[test]
    fn incremental_budgets_from_the_last_rounds_floor(ex in examples(5), preset in 0usize..3) {
        let model = [CostModel::uniform(), CostModel::table2(), CostModel::table4()][preset];
        let mut plain = SynthOptions::new(model);
        plain.incremental = Incremental::Never;
        plain.prune_after_bytes = None;
        let mut subset = plain.clone();
        subset.incremental = Incremental::Always;
        subset.prune_after_bytes = Some(0);
        let a = synthesize(&ex, &plain).unwrap();
        let b = synthesize(&ex, &subset).unwrap();
        let costs = |o: &rerl_synth::Outcome| o.solutions.iter().map(|s| s.cost).collect::<Vec<_>>();
        prop_assert_eq!(costs(&a), costs(&b));
        prop_assert_eq!(a.stop_reason, b.stop_reason);
        for s in &b.solutions {
            prop_assert!(consistent(&s.regex, ex.positive(), ex.negative()), "{:?}", s.regex);
        }
    }

    /// Noise tolerance: the objective cost + lambda * errors is minimal over the languages of a
    /// plain enumeration, and `errors` is what the regex really misclassifies.
    #[test]
    fn noise_objective_is_minimal(ex in examples(3)) {
        let model = CostModel::table2();
        let lambda = 30;
        let mut opts = SynthOptions::new(model);
        opts.noise_lambda = Some(lambda);
        let out = synthesize(&ex, &opts).unwrap();
        prop_assert_eq!(out.stop_reason, StopReason::Found);
        let sol = &out.solutions[0];
        let errors = ex.positive().iter().filter(|s| !matches(&sol.regex, s)).count()
            + ex.negative().iter().filter(|s| matches(&sol.regex, s)).count();
        prop_assert_eq!(errors, sol.errors);
        let objective = sol.cost + lambda * errors as u32;
        let all: Vec<String> = ex.positive().iter().chain(ex.negative()).cloned().collect();
        let r = Reference::new(infix_closure(&all), ex.alphabet().symbols(), model);
        let (pos, neg) = (r.mask(ex.positive()), r.mask(ex.negative()));
        let mut best = u32::MAX;
        r.enumerate(objective, |c, l| {
            let e = (pos & !l).count_ones() + (neg & l).count_ones();
            best = best.min(c + lambda * e);
            false
        });
        prop_assert_eq!(best, objective);
    }
}

#[test]
fn exhausted_when_fewer_than_k_exist() {
    // U = {ε, a}: four languages, two of them contain "a".
    let ex = Examples::from_strings(vec!["a".into()], vec![]).unwrap();
    let out = run(&ex, CostModel::table2(), 10);
    assert_eq!(out.stop_reason, StopReason::Exhausted);
    assert_eq!(out.solutions.len(), 2);
}

#[test]
fn universe_strings_separate_top_k() {
    // On the examples' closure alone "a" and "a*" agree except on ε, which is negative; adding
    // "aa" to the universe separates "a" from "aa*" and more.
    let ex = Examples::from_strings(vec!["a".into()], vec!["".into()]).unwrap();
    let mut opts = SynthOptions::new(CostModel::table2());
    opts.top_k = 3;
    let small = synthesize(&ex, &opts).unwrap();
    opts.universe = vec!["aaa".into()];
    let big = synthesize(&ex, &opts).unwrap();
    assert_eq!(small.stop_reason, StopReason::Exhausted);
    assert_eq!(small.solutions.len(), 1);
    assert_eq!(big.stop_reason, StopReason::Found);
    assert_eq!(big.solutions.len(), 3);
    assert_eq!(big.stats.infixes, 4);
}

#[test]
fn universe_string_outside_alphabet_is_an_error() {
    let ex = Examples::from_strings(vec!["a".into()], vec![]).unwrap();
    let mut opts = SynthOptions::new(CostModel::table2());
    opts.universe = vec!["ab".into()];
    assert!(synthesize(&ex, &opts).is_err());
}

#[test]
fn zero_price_is_an_error_naming_the_node() {
    let ex = Examples::from_strings(vec!["a".into()], vec![]).unwrap();
    let mut cost = CostModel::table2();
    cost.star = 0;
    let e = synthesize(&ex, &SynthOptions::new(cost)).unwrap_err();
    assert!(e.to_string().contains("star"), "{e}");
}

/// An instance whose optimum is far away (parity of length 7 strings over 3 symbols).
fn hard() -> Examples {
    let strings = all_strings(&['a', 'b', 'c'], 5);
    let (pos, neg): (Vec<String>, Vec<String>) = strings.into_iter().partition(|s| {
        s.chars().filter(|&c| c == 'a').count() % 3 == s.chars().filter(|&c| c == 'b').count() % 2
    });
    Examples::from_strings(pos, neg).unwrap()
}

/// The search of [`hard`] under Table 2 with `limit` set on its limits.
fn hard_under(limit: impl FnOnce(&mut Limits)) -> Outcome {
    let mut opts = SynthOptions::new(CostModel::table2());
    limit(&mut opts.limits);
    synthesize(&hard(), &opts).unwrap()
}

#[test]
fn timeout_stops_with_reason() {
    let out = hard_under(|l| l.timeout = Some(Duration::from_millis(200)));
    assert_eq!(out.stop_reason, StopReason::Timeout);
    assert!(out.solutions.is_empty());
    assert!(out.stats.millis < 5_000, "{}", out.stats.millis);
}

/// A long demonstration: `(01)^5000` has 20,000 infixes and about 10^8 splits.
fn long() -> Examples {
    Examples::from_strings(vec!["01".repeat(5000)], vec!["1".into()]).unwrap()
}

#[test]
fn deadline_holds_while_the_universe_is_built() {
    // No memory limit, so the tables are really built: the deadline must cut that short.
    let mut opts = SynthOptions::new(CostModel::table2());
    opts.limits.max_bytes = None;
    opts.limits.timeout = Some(Duration::from_millis(250));
    let started = std::time::Instant::now();
    let out = synthesize(&long(), &opts).unwrap();
    let took = started.elapsed();
    assert_eq!(out.stop_reason, StopReason::Timeout);
    assert!(out.solutions.is_empty());
    assert!(took < Duration::from_millis(20 * 250), "{took:?}");
}

#[test]
fn deadline_holds_in_a_budgeted_search() {
    // Pruning from a small store on: the contexts' work (star inner chains over the whole
    // universe) must poll the deadline too.
    let mut opts = SynthOptions::new(CostModel::table4());
    opts.prune_after_bytes = Some(8 << 20);
    opts.limits.timeout = Some(Duration::from_millis(500));
    let started = std::time::Instant::now();
    let out = synthesize(&common::random_l25(), &opts).unwrap();
    let took = started.elapsed();
    assert_eq!(out.stop_reason, StopReason::Timeout, "{:?}", out.stats);
    assert!(out.stats.budgeted_attempts >= 1, "{:?}", out.stats);
    assert!(took < Duration::from_millis(20 * 500), "{took:?}");
}

#[test]
fn cancel_holds_while_the_universe_is_built() {
    let mut opts = SynthOptions::new(CostModel::table2());
    opts.limits.max_bytes = None;
    opts.limits.timeout = None;
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    opts.cancel = Some(flag);
    let out = synthesize(&long(), &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Cancelled);
}

#[test]
fn tables_over_the_memory_limit_are_refused_before_they_are_built() {
    let opts = SynthOptions::new(CostModel::table2());
    let out = synthesize(&long(), &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Memory);
    // ε, "0...", "1..." of each length below 10,000, and the whole.
    assert_eq!(out.stats.infixes, 20_000);
    assert_eq!(out.stats.languages, 0);
    let limit = opts.limits.max_bytes.unwrap() as u64;
    assert!(
        out.stats.table_bytes > limit,
        "{} <= {limit}",
        out.stats.table_bytes
    );
    // Three tables of 8-byte pairs, one entry per split: 1 + 2 * (2 + ... + 10000) + 10001.
    let splits: u64 = 1 + 2 * (2..=10_000u64).sum::<u64>() + 10_001;
    assert!(out.stats.table_bytes >= 24 * splits, "{}", out.stats.table_bytes);
}

#[test]
fn language_and_memory_limits_stop_with_reason() {
    let out = hard_under(|l| l.max_languages = Some(1000));
    assert_eq!(out.stop_reason, StopReason::Memory);
    assert!(out.stats.languages <= 1001);
    let out = hard_under(|l| l.max_bytes = Some(1 << 20));
    assert_eq!(out.stop_reason, StopReason::Memory);
}

#[test]
fn max_cost_stops_with_reason() {
    let out = hard_under(|l| l.max_cost = Some(100));
    assert_eq!(out.stop_reason, StopReason::MaxCost);
    assert_eq!(out.stats.max_level, 100);
}

#[test]
fn on_progress_reports_each_level() {
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let log = seen.clone();
    let ex = Examples::from_strings(vec!["ab".into(), "abab".into()], vec!["a".into()]).unwrap();
    let mut opts = SynthOptions::new(CostModel::table2());
    opts.on_progress = Some(OnProgress::new(move |p| log.lock().unwrap().push(*p)));
    let out = synthesize(&ex, &opts).unwrap();
    assert_eq!(out.solutions[0].cost, 65);
    let seen = seen.lock().unwrap();
    // Every finished level from the cheapest leaf's (20) to below the answer's, in increasing
    // cost, languages never fewer.
    let levels: Vec<(u32, usize)> = seen
        .iter()
        .map(|p| match *p {
            Progress::Level { cost, languages } => (cost, languages),
            other => panic!("only levels in a plain search: {other:?}"),
        })
        .collect();
    assert_eq!(
        levels.iter().map(|l| l.0).collect::<Vec<_>>(),
        (4..13).map(|i| 5 * i).collect::<Vec<_>>()
    );
    assert!(levels.windows(2).all(|w| w[0].1 <= w[1].1), "{levels:?}");
}

/// Budgeted pruning (forced from the first stored language) finds the same costs as the plain
/// search, top-K included, under each preset, and its solutions are consistent. At least half
/// of the cases must prune something (`Stats::pruned > 0`), so that the property is tested
/// where pruning acts (a runner of its own, to count the cases).
#[test]
fn pruned_search_agrees() {
    let strategy = (examples(5), 0usize..3, 1usize..=3);
    run_counting(48, &strategy, 2, "pruning acted", |(ex, preset, top_k)| {
        let model = [CostModel::uniform(), CostModel::table2(), CostModel::table4()][preset];
        let mut plain = SynthOptions::new(model);
        plain.top_k = top_k;
        plain.prune_after_bytes = None;
        let mut pruned = plain.clone();
        pruned.prune_after_bytes = Some(0);
        let a = synthesize(&ex, &plain).unwrap();
        let b = synthesize(&ex, &pruned).unwrap();
        let costs = |o: &rerl_synth::Outcome| o.solutions.iter().map(|s| s.cost).collect::<Vec<_>>();
        prop_assert_eq!(costs(&a), costs(&b));
        prop_assert_eq!(a.stop_reason, b.stop_reason);
        for s in &b.solutions {
            prop_assert!(
                consistent(&s.regex, ex.positive(), ex.negative()),
                "{:?}",
                s.regex
            );
            prop_assert_eq!(model.cost(&s.regex), s.cost);
        }
        Ok(b.stats.pruned > 0)
    });
}

/// Five positives of length `len` from `(O|P)*D(O|P)*S` and five negatives: random strings over
/// `OPDS` (`near`: false) or near misses, positives with a second `D`, without the `D`, or with
/// an `S` before the end (`near`: true). Seeded.
fn demonstrations(len: usize, near: bool) -> Examples {
    let mut state = 0x2545_f491_4f6c_dd1d_u64 ^ len as u64;
    let mut below = |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    let intent = |below: &mut dyn FnMut(usize) -> usize| -> Vec<u8> {
        let mut s: Vec<u8> = (0..len).map(|_| b"OP"[below(2)]).collect();
        s[below(len - 1)] = b'D';
        s[len - 1] = b'S';
        s
    };
    let pos: Vec<String> = (0..5)
        .map(|_| String::from_utf8(intent(&mut below)).unwrap())
        .collect();
    let neg: Vec<String> = (0..5)
        .map(|k| {
            let s = if near {
                let mut s = intent(&mut below);
                let d = s.iter().position(|&b| b == b'D').unwrap();
                let other = (d + 1 + below(len - 2)) % (len - 1);
                match k % 3 {
                    0 => s[other] = b'D',
                    1 => s[d] = b'O',
                    _ => s[other] = b'S',
                }
                s
            } else {
                // Two S: never in the intent.
                let mut s: Vec<u8> = (0..len).map(|_| b"OPDS"[below(4)]).collect();
                s[0] = b'S';
                s[len - 1] = b'S';
                s
            };
            String::from_utf8(s).unwrap()
        })
        .collect();
    Examples::from_strings(pos, neg).unwrap()
}

#[test]
fn long_demonstrations_search_a_subset_with_the_same_cost() {
    for near in [false, true] {
        let ex = demonstrations(24, near);
        let mut plain = SynthOptions::new(CostModel::table4());
        plain.incremental = Incremental::Never;
        let mut subset = plain.clone();
        subset.incremental = Incremental::Always;
        let a = synthesize(&ex, &plain).unwrap();
        let b = synthesize(&ex, &subset).unwrap();
        assert_eq!(a.stop_reason, StopReason::Found);
        assert_eq!(b.stop_reason, StopReason::Found);
        assert_eq!(a.solutions[0].cost, b.solutions[0].cost, "near misses: {near}");
        assert!(consistent(&b.solutions[0].regex, ex.positive(), ex.negative()));
        assert!(
            b.stats.rounds >= 1 && b.stats.examples_searched < 10,
            "{:?}",
            b.stats
        );
        assert!(
            b.stats.infixes < a.stats.infixes,
            "{:?} vs {:?}",
            b.stats,
            a.stats
        );
    }
}

#[test]
fn auto_searches_a_subset_only_when_the_tables_are_large() {
    let short = demonstrations(24, false);
    let out = synthesize(&short, &SynthOptions::new(CostModel::table4())).unwrap();
    assert_eq!(out.stats.rounds, 0);
    assert_eq!(out.stats.examples_searched, 10);
    // Ten strings of length 100: about 45,000 infixes, tables over 32 MiB.
    let long = demonstrations(100, false);
    let out = synthesize(&long, &SynthOptions::new(CostModel::table4())).unwrap();
    assert_eq!(out.stop_reason, StopReason::Found);
    assert!(out.stats.rounds >= 1, "{:?}", out.stats);
    assert_eq!(out.solutions[0].cost, 105, "{}", out.solutions[0].regex); // (D|O|P)*S
    assert!(consistent(
        &out.solutions[0].regex,
        long.positive(),
        long.negative()
    ));
    // With several solutions asked for the universe stays the closure of every example.
    let mut top = SynthOptions::new(CostModel::table4());
    top.top_k = 2;
    top.incremental = Incremental::Always;
    let out = synthesize(&short, &top).unwrap();
    assert_eq!((out.stats.rounds, out.stats.examples_searched), (0, 10));
}

/// A budgeted search whose last attempt a limit ends still reports, as its completed level,
/// the widest budget an earlier attempt ran to: every regex up to it was considered, though
/// the last attempt, starting over, completed fewer levels.
#[test]
fn a_limit_in_a_later_attempt_keeps_what_the_earlier_ones_cleared() {
    let budgets = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let seen = budgets.clone();
    let mut opts = SynthOptions::new(CostModel::table4());
    opts.threads = Some(1);
    opts.prune_after_bytes = Some(1 << 20);
    opts.limits.max_bytes = Some(48 << 20);
    opts.limits.timeout = Some(Duration::from_secs(300));
    opts.on_progress = Some(rerl_synth::OnProgress::new(move |p| {
        if let rerl_synth::Progress::Budget { budget } = p {
            seen.lock().unwrap().push(*budget);
        }
    }));
    let out = synthesize(&common::random_l25(), &opts).unwrap();
    let budgets = budgets.lock().unwrap().clone();
    assert_eq!(out.stop_reason, StopReason::Memory, "{:?}", out.stats);
    assert!(budgets.len() >= 2, "{budgets:?}");
    let cleared = budgets[budgets.len() - 2];
    assert!(
        out.stats.max_level >= cleared,
        "{} < {cleared}: {budgets:?}",
        out.stats.max_level
    );
}

/// The subset route ended by a limit in a later round reports, as its completed level, at
/// least what the rounds before proved: each round's answer costs more than the last level
/// that round completed, and no regex consistent with every example costs less than it. Here
/// the limit is a cancel at the start of round 3, which completes no level of its own.
#[test]
fn a_limit_in_a_later_round_keeps_the_floor_of_the_rounds_before() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, Mutex};
    let levels = Arc::new(Mutex::new(Vec::new()));
    let cancel = Arc::new(AtomicBool::new(false));
    let (seen, flag) = (levels.clone(), cancel.clone());
    let mut opts = SynthOptions::new(CostModel::table4());
    opts.threads = Some(1);
    opts.incremental = Incremental::Always;
    opts.cancel = Some(cancel);
    opts.on_progress = Some(rerl_synth::OnProgress::new(move |p| match p {
        rerl_synth::Progress::Round { round: 3, .. } => flag.store(true, Ordering::SeqCst),
        rerl_synth::Progress::Level { cost, .. } if !flag.load(Ordering::SeqCst) => {
            seen.lock().unwrap().push(*cost)
        }
        _ => {}
    }));
    let out = synthesize(&demonstrations(24, true), &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Cancelled, "{:?}", out.stats);
    assert_eq!(out.stats.rounds, 3, "{:?}", out.stats);
    let before = *levels
        .lock()
        .unwrap()
        .iter()
        .max()
        .expect("rounds 1 and 2 completed levels");
    assert!(
        out.stats.max_level >= before,
        "{} < {before}",
        out.stats.max_level
    );
}

/// Top-K under budgeted pruning, cancelled at the start of its `n`-th attempt, keeps every
/// solution the attempts before found: each attempt finds every solution up to its budget, and
/// the next starts over from level 0, so a cancel before it reaches them must not lose them.
#[test]
fn a_cancelled_attempt_keeps_the_solutions_found_before_it() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, Mutex};
    let ex = Examples::from_strings(
        vec!["ab".into(), "aab".into(), "abab".into(), "b".into()],
        vec!["a".into(), "ba".into(), "aa".into()],
    )
    .unwrap();
    let mut opts = SynthOptions::new(CostModel::table4());
    opts.threads = Some(1);
    opts.top_k = 6;
    opts.incremental = Incremental::Never;
    opts.prune_after_bytes = Some(0);
    let full = synthesize(&ex, &opts).unwrap();
    assert_eq!(full.stop_reason, StopReason::Found);
    let mut kept_some = false;
    for n in 2..=full.stats.budgeted_attempts as usize {
        let budgets = Arc::new(Mutex::new(Vec::new()));
        let cancel = Arc::new(AtomicBool::new(false));
        let (seen, flag) = (budgets.clone(), cancel.clone());
        let mut cut = opts.clone();
        cut.cancel = Some(cancel);
        cut.on_progress = Some(rerl_synth::OnProgress::new(move |p| {
            if let rerl_synth::Progress::Budget { budget } = p {
                let mut b = seen.lock().unwrap();
                b.push(*budget);
                if b.len() == n {
                    flag.store(true, Ordering::SeqCst);
                }
            }
        }));
        let out = synthesize(&ex, &cut).unwrap();
        assert_eq!(out.stop_reason, StopReason::Cancelled, "attempt {n}");
        let before = budgets.lock().unwrap()[n - 2];
        let expected: Vec<_> = full
            .solutions
            .iter()
            .filter(|s| s.cost <= before)
            .map(|s| s.cost)
            .collect();
        let got: Vec<_> = out.solutions.iter().map(|s| s.cost).collect();
        assert_eq!(
            got, expected,
            "cancelled at attempt {n}, the one before had budget {before}"
        );
        kept_some |= !got.is_empty();
    }
    assert!(
        kept_some,
        "no attempt before a cancel found a solution: the test tests nothing"
    );
}
