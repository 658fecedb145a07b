//! Noise tolerance (`cost + λ · errors`), checked against code that shares nothing with the
//! search (see `common`): the least objective against every tree up to a small cost, with
//! random λ and flipped labels, on both routes (every example at once, and the growing subset);
//! the subset route against the plain one where it takes several rounds (trimming runs on the
//! subset route, never on the plain one); a memory limit that ends a noisy search; trimming's
//! set-aside string and its proven floor.

mod common;

use std::time::Duration;

use common::{all_trees, examples, matches, random_l25};
use proptest::prelude::*;
use rerl_lang::{CostModel, Regex};
use rerl_synth::{synthesize, Examples, Incremental, Outcome, Route, StopReason, SynthOptions};

/// Errors of `r` on `ex`, by the backtracking matcher of `common`.
fn errors(r: &Regex, ex: &Examples) -> usize {
    ex.positive().iter().filter(|s| !matches(r, s)).count()
        + ex.negative().iter().filter(|s| matches(r, s)).count()
}

/// `ex` with the labels of the strings `flip` picks swapped (positives first, then negatives).
fn flipped(ex: &Examples, flip: &[bool]) -> Examples {
    let (mut pos, mut neg) = (Vec::new(), Vec::new());
    for (i, s) in ex.positive().iter().enumerate() {
        if flip[i % flip.len()] {
            neg.push(s.clone())
        } else {
            pos.push(s.clone())
        }
    }
    for (i, s) in ex.negative().iter().enumerate() {
        if flip[(ex.positive().len() + i) % flip.len()] {
            pos.push(s.clone())
        } else {
            neg.push(s.clone())
        }
    }
    Examples::new(ex.alphabet().clone(), pos, neg).unwrap()
}

fn noisy(model: CostModel, lambda: u32, route: Incremental) -> SynthOptions {
    let mut opts = SynthOptions::new(model);
    opts.noise_lambda = Some(lambda);
    opts.incremental = route;
    opts
}

/// The objective of the first solution, its errors checked by the matcher.
fn objective(out: &Outcome, ex: &Examples, lambda: u32) -> Result<u32, TestCaseError> {
    let sol = &out.solutions[0];
    prop_assert_eq!(errors(&sol.regex, ex), sol.errors, "{}", sol.regex);
    Ok(sol.cost + lambda * sol.errors as u32)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Uniform costs: no tree of a cost below the answer's objective (up to 6) has a lower
    /// objective, on either route; when the objective is at most 7 this proves it least by
    /// exhaustive enumeration of trees. `lower_bound` is the objective (proven).
    #[test]
    fn least_objective_against_every_tree(
        ex in examples(4),
        flip in proptest::collection::vec(any::<bool>(), 8),
        lambda in 1u32..=4,
        subset in any::<bool>(),
    ) {
        let ex = flipped(&ex, &flip);
        let model = CostModel::uniform();
        let route = if subset { Incremental::Always } else { Incremental::Never };
        let out = synthesize(&ex, &noisy(model, lambda, route)).unwrap();
        prop_assert_eq!(out.stop_reason, StopReason::Found);
        let best = objective(&out, &ex, lambda)?;
        prop_assert_eq!(model.cost(&out.solutions[0].regex), out.solutions[0].cost);
        prop_assert_eq!(out.stats.lower_bound, Some(u64::from(best)));
        let trees = all_trees(ex.alphabet().symbols(), &model, (best - 1).min(6));
        for (cost, level) in trees.iter().enumerate() {
            for t in level {
                let o = cost as u32 + lambda * errors(t, &ex) as u32;
                prop_assert!(o >= best, "{} has objective {} < {}", t, o, best);
            }
        }
    }
}

/// The subset route finds the plain search's least objective under Table 4 costs with random λ
/// and flipped labels, and at least a quarter of the cases take two rounds or more: there the
/// first round's answer is not proven best on every example, so a route that skipped its
/// stopping check (and returned the first answer) would be caught where that answer is worse.
#[test]
fn subset_route_agrees_with_plain() {
    let config = ProptestConfig {
        cases: 48,
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let mut runner = proptest::test_runner::TestRunner::new(config);
    let (cases, several) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
    let strategy = (
        examples(5),
        proptest::collection::vec(any::<bool>(), 8),
        5u32..=60,
    );
    runner
        .run(&strategy, |(ex, flip, lambda)| {
            let ex = flipped(&ex, &flip);
            let model = CostModel::table4();
            let plain = synthesize(&ex, &noisy(model, lambda, Incremental::Never)).unwrap();
            let subset = synthesize(&ex, &noisy(model, lambda, Incremental::Always)).unwrap();
            prop_assert_eq!(plain.stop_reason, StopReason::Found);
            prop_assert_eq!(subset.stop_reason, StopReason::Found);
            prop_assert_eq!(plain.stats.route, Route::AllExamples);
            prop_assert_eq!(objective(&subset, &ex, lambda)?, objective(&plain, &ex, lambda)?);
            prop_assert_eq!(subset.stats.lower_bound, plain.stats.lower_bound);
            if ex.positive().len() + ex.negative().len() > 2 {
                prop_assert_eq!(subset.stats.route, Route::Subset);
                prop_assert!(subset.stats.rounds >= 1);
            }
            cases.set(cases.get() + 1);
            several.set(several.get() + u32::from(subset.stats.rounds >= 2));
            Ok(())
        })
        .unwrap();
    assert!(
        4 * several.get() >= cases.get(),
        "only {} of {} cases took more than one round",
        several.get(),
        cases.get()
    );
}

/// A noisy search the memory limit ends keeps the best answer it found, as the plain search
/// always has (`Memory`, one solution, its errors on every example), on both routes; the
/// lower bound it proved lies at or below that answer's objective.
#[test]
fn a_memory_limited_noisy_search_is_partial() {
    let ex = random_l25();
    let lambda = 200;
    for route in [Incremental::Never, Incremental::Always] {
        let mut opts = noisy(CostModel::table4(), lambda, route);
        opts.limits.max_bytes = Some(48 << 20);
        opts.limits.timeout = Some(Duration::from_secs(300));
        opts.threads = Some(1);
        let out = synthesize(&ex, &opts).unwrap();
        assert_eq!(out.stop_reason, StopReason::Memory, "{route:?}: {:?}", out.stats);
        assert_eq!(out.solutions.len(), 1, "{route:?}");
        let sol = &out.solutions[0];
        assert_eq!(errors(&sol.regex, &ex), sol.errors, "{route:?}: {}", sol.regex);
        let objective = u64::from(sol.cost) + u64::from(lambda) * sol.errors as u64;
        let lower = out.stats.lower_bound.expect("noise tolerance");
        assert!(lower <= objective, "{route:?}: {lower} > {objective}");
        // Unproven on a limit: polishing ran from the answer, and only ever lowered it.
        let p = out.stats.polished.expect("an unproven search polishes");
        assert!(p.objective <= p.from, "{route:?}: {p:?}");
        assert_eq!(p.answer, p.objective < p.from, "{route:?}: {p:?}");
        if p.answer {
            assert_eq!(p.objective, objective, "{route:?}: {p:?}");
        }
        let subset = route == Incremental::Always;
        assert_eq!(out.stats.route == Route::Subset, subset, "{route:?}");
    }
}

/// Ten Overcooked event strings (figure 5's kind): the least consistent regex costs 200 under
/// Table 4.
fn overcooked_ten() -> Examples {
    let pos = ["DPOSPOO", "DPPOSP", "PSPODP", "OPOPDPOPS", "OPPSOPDOPO"];
    let neg = ["POPD", "OPOPOP", "OPOOPPD", "POOPDP", "OOPOPP"];
    Examples::from_strings(
        pos.iter().map(|s| s.to_string()).collect(),
        neg.iter().map(|s| s.to_string()).collect(),
    )
    .unwrap()
}

/// The consistent search that runs first proves what the noise-tolerant enumeration alone
/// cannot reach: ten Overcooked event strings (figure 5's kind, λ = 200, Table 4). Without it
/// the enumeration ends on the memory limit with `((D|P)*(O|SP*))*` (cost 160, one error,
/// objective 360); the least consistent regex costs 200, and every regex with an error pays
/// at least 10 + 200, so the consistent one is the answer, proven.
#[test]
fn the_consistent_search_first_proves_the_answer() {
    let ex = overcooked_ten();
    let mut opts = noisy(CostModel::table4(), 200, Incremental::Never);
    opts.limits.max_bytes = Some(512 << 20);
    let out = synthesize(&ex, &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Found, "{:?}", out.stats);
    let sol = &out.solutions[0];
    assert_eq!((sol.cost, sol.errors), (200, 0), "{}", sol.regex);
    assert_eq!(errors(&sol.regex, &ex), 0);
    assert_eq!(out.stats.lower_bound, Some(200));
    let first = out.stats.consistent_first.expect("it ran");
    assert_eq!(
        (first.stop_reason, first.cost, first.answer),
        (StopReason::Found, Some(200), true)
    );
    // The enumeration with errors stopped at once: a regex with one costs 10 + 200 at least.
    assert!(out.stats.max_level <= 10, "{:?}", out.stats);
}

/// Under `Incremental::Auto` the least consistent regex is proven on a growing subset of the
/// examples (by trimming, which then leaves nothing for the consistent search, or by the
/// consistent search on the subset route: figure 5's slowest fit took 6.5 s there against
/// 24.5 s on every example), and it is the same answer as on every example at once; `Never`
/// runs no trimming and keeps the consistent search on every example.
#[test]
fn the_consistent_search_first_takes_the_subset_route() {
    let ex = overcooked_ten();
    let mut answers = Vec::new();
    for route in [Incremental::Auto, Incremental::Never] {
        let mut opts = noisy(CostModel::table4(), 200, route);
        opts.limits.max_bytes = Some(512 << 20);
        let out = synthesize(&ex, &opts).unwrap();
        assert_eq!(out.stop_reason, StopReason::Found, "{route:?}: {:?}", out.stats);
        assert_eq!(out.stats.lower_bound, Some(200), "{route:?}");
        // Proven: nothing to polish.
        assert_eq!(out.stats.polished, None, "{route:?}");
        match (route, out.stats.trimmed, out.stats.consistent_first) {
            (Incremental::Never, None, Some(first)) => {
                assert_eq!(
                    (first.stop_reason, first.cost, first.answer, first.rounds),
                    (StopReason::Found, Some(200), true, 0)
                );
            }
            (Incremental::Auto, Some(t), None) => {
                // Trimming proved it: nothing set aside, its last regex right on every string.
                assert_eq!(
                    (t.stop_reason, t.set_aside, t.consistent_cost, t.answer),
                    (StopReason::Found, 0, Some(200), true),
                    "{t:?}"
                );
                assert!(t.rounds >= 2, "{t:?}");
            }
            (Incremental::Auto, Some(t), Some(first)) => {
                assert_eq!(t.consistent_cost, None, "{t:?}");
                assert_eq!(
                    (first.stop_reason, first.cost, first.answer),
                    (StopReason::Found, Some(200), true)
                );
                assert!(first.rounds >= 1, "{first:?}");
            }
            other => panic!("{route:?}: {other:?}"),
        }
        // The noise-tolerant search after it keeps Auto's own rule: small tables, every example.
        assert_eq!(out.stats.route, Route::AllExamples, "{route:?}");
        let sol = &out.solutions[0];
        assert_eq!(errors(&sol.regex, &ex), 0, "{route:?}: {}", sol.regex);
        answers.push((sol.cost, sol.errors));
    }
    assert_eq!(answers[0], answers[1]);
}

/// Trimming sets aside a mislabelled string whose fix costs more than its error: strings of 0s
/// with `000` labelled negative (the CLI's `noisy.txt`), Table 2 costs, λ = 50. Growing its
/// subset from `0`, it reaches `0*` (40), finds that no regex right on `000` too costs below
/// 40 + 50 (the least, `0|(00)*`, costs 115), sets `000` aside and ends: `0*` with one error,
/// objective 90, which is the answer. The floor trimming proved (every consistent regex costs
/// 90 or more) proves it at once, without the consistent search: the same least objective as
/// without trimming, where the consistent search finds `0|(00)*` on the way.
#[test]
fn trimming_sets_aside_a_mislabelled_string() {
    let ex = Examples::from_strings(
        ["0", "00", "00", "0000"].map(String::from).to_vec(),
        ["1", "01", "000", "10"].map(String::from).to_vec(),
    )
    .unwrap();
    let model = CostModel::table2();
    let out = synthesize(&ex, &noisy(model, 50, Incremental::Auto)).unwrap();
    assert_eq!(out.stop_reason, StopReason::Found, "{:?}", out.stats);
    let sol = &out.solutions[0];
    assert_eq!(
        (sol.regex.to_string(), sol.cost, sol.errors),
        ("0*".to_string(), 40, 1)
    );
    assert_eq!(out.stats.lower_bound, Some(90));
    let t = out.stats.trimmed.expect("trimming ran");
    assert_eq!(
        (
            t.stop_reason,
            t.set_aside,
            t.objective,
            t.consistent_cost,
            t.answer
        ),
        (StopReason::Found, 1, Some(90), None, true),
        "{t:?}"
    );
    assert!(t.rounds >= 2, "{t:?}");
    // Its floor (a consistent regex costs 90 or more) is the answer's objective already: the
    // consistent search has nothing to find and does not run.
    assert_eq!(out.stats.consistent_first, None);
    // Without trimming: the same least objective, the consistent regex found on the way.
    let plain = synthesize(&ex, &noisy(model, 50, Incremental::Never)).unwrap();
    assert_eq!(plain.stop_reason, StopReason::Found);
    assert_eq!(plain.stats.trimmed, None);
    assert_eq!(plain.stats.lower_bound, Some(90));
    assert_eq!(plain.stats.consistent_first.and_then(|c| c.cost), Some(115));
}
