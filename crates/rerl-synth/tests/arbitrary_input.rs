//! Arbitrary input into the example-file parser (each [`Format`], detection, alphabets) and into
//! [`synthesize`] (tiny example sets under arbitrary prices): no panic, an error names its line and
//! culprit, and an answer is consistent, checked with the DFA. The cargo-fuzz targets in `fuzz/`
//! run the same entry points for longer; this keeps CI covering them.

use std::time::Duration;

use proptest::prelude::*;
use rerl_lang::{Alphabet, CostModel};
use rerl_synth::{
    parse_examples, synthesize, Examples, Format, FormatError, StopReason, SynthError, SynthOptions,
};

/// Text that is sometimes an example file: markers, signs, quotes, braces, comments, strangers.
/// A cost model with every price `price`.
fn every_price(price: u32) -> CostModel {
    CostModel {
        symbol: price,
        epsilon: price,
        empty: price,
        concat: price,
        union: price,
        star: price,
        option: price,
    }
}

fn file_like() -> impl Strategy<Value = String> {
    let line = prop_oneof![
        "[+-]? ?[01WIx#*\" ]{0,6}",
        Just("++".to_string()),
        Just("--".to_string()),
        "\\{\"trajectory\": \"[01x\\\\]{0,4}\", \"label\": (true|false|1)\\}",
        "[{}\":,a-z0-9 \t\r]{0,16}",
        any::<String>(),
    ];
    prop_oneof![
        proptest::collection::vec(line, 0..8).prop_map(|lines| lines.join("\n")),
        proptest::collection::vec(any::<u8>(), 0..48).prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    ]
}

fn format() -> impl Strategy<Value = Option<Format>> {
    prop_oneof![
        Just(None),
        Just(Some(Format::Lines)),
        Just(Some(Format::Sections)),
        Just(Some(Format::JsonLines))
    ]
}

/// Checks that `e`, returned for `text`, names its line and culprit.
fn check_error(e: &FormatError, text: &str) -> Result<(), TestCaseError> {
    let lines: Vec<&str> = text.lines().map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
    let shown = e.to_string();
    let names_line = |line: usize| -> Result<(), TestCaseError> {
        prop_assert!(
            (1..=lines.len()).contains(&line),
            "line {} of {}: {}",
            line,
            lines.len(),
            shown
        );
        prop_assert!(shown.contains(&format!("line {line}")), "{}", shown);
        Ok(())
    };
    if let Some(line) = e.line() {
        names_line(line)?;
    }
    match e {
        FormatError::NoExamples | FormatError::MissingMarker { .. } => {}
        FormatError::Undetected { line, content } | FormatError::Malformed { line, content, .. } => {
            prop_assert_eq!(lines[line - 1], content.as_str(), "{}", shown);
        }
        FormatError::UnknownSymbol {
            symbol,
            string,
            alphabet,
            ..
        } => {
            prop_assert!(
                string.contains(*symbol) && !alphabet.contains(*symbol),
                "{}",
                shown
            );
            prop_assert!(shown.contains(&format!("{symbol:?}")), "{}", shown);
        }
        FormatError::BadSymbol { symbol, string, .. } => {
            prop_assert!(string.contains(*symbol), "{}", shown);
            prop_assert!(Alphabet::new(&symbol.to_string()).is_err(), "{}", shown);
        }
        FormatError::Contradiction {
            positive_line,
            negative_line,
            ..
        } => {
            names_line(*positive_line)?;
            names_line(*negative_line)?;
        }
        other => prop_assert!(false, "an error that names no line: {:?}", other),
    }
    Ok(())
}

/// Prices drawn small, with zero (an input error) now and then.
fn cost_model() -> impl Strategy<Value = CostModel> {
    let price = || prop_oneof![8 => 1u32..=30, 1 => Just(0u32)];
    (price(), price(), price(), price(), price(), price(), price()).prop_map(
        |(symbol, epsilon, empty, concat, union, star, option)| CostModel {
            symbol,
            epsilon,
            empty,
            concat,
            union,
            star,
            option,
        },
    )
}

/// Up to 3 positives and 3 negatives of length <= 4 over `ab`, contradictions dropped.
fn tiny_examples() -> impl Strategy<Value = Examples> {
    let strings = || proptest::collection::vec("[ab]{0,4}", 0..=3);
    (strings(), strings()).prop_map(|(pos, neg)| {
        let neg = neg.into_iter().filter(|s| !pos.contains(s)).collect();
        Examples::new(Alphabet::new("ab").unwrap(), pos, neg).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn parse_examples_never_panics_and_names_the_line(
        text in file_like(),
        format in format(),
        alphabet in prop_oneof![Just(None), Just(Some("01")), Just(Some("WISG"))],
    ) {
        let alphabet = alphabet.map(|a| Alphabet::new(a).unwrap());
        let result = parse_examples(&text, format, alphabet.as_ref());
        if format.is_none() {
            match Format::detect(&text) {
                Some(f) => prop_assert_eq!(&result, &parse_examples(&text, Some(f), alphabet.as_ref())),
                None => prop_assert!(
                    matches!(result, Err(FormatError::Undetected { .. } | FormatError::NoExamples)),
                    "{:?}", result
                ),
            }
        }
        match result {
            Ok(ex) => {
                prop_assert!(!ex.positive().is_empty() || !ex.negative().is_empty());
                if let Some(a) = &alphabet {
                    prop_assert_eq!(ex.alphabet(), a);
                }
                prop_assert!(ex.positive().iter().all(|s| !ex.negative().contains(s)));
                for s in ex.positive().iter().chain(ex.negative()) {
                    prop_assert!(ex.alphabet().check(s).is_ok(), "{:?}", s);
                }
            }
            Err(e) => check_error(&e, &text)?,
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Every answer is consistent (checked with its DFA) and priced by the model; the only error
    /// is a zero price, which names its node.
    #[test]
    fn synthesize_arbitrary_prices(ex in tiny_examples(), model in cost_model(), top_k in 1usize..=2) {
        let mut opts = SynthOptions::new(model);
        opts.top_k = top_k;
        opts.limits.timeout = Some(Duration::from_secs(5));
        match synthesize(&ex, &opts) {
            Ok(out) => {
                for s in &out.solutions {
                    let dfa = s.regex.compile(ex.alphabet()).unwrap();
                    prop_assert!(ex.positive().iter().all(|p| dfa.is_match(p)), "{}", s.regex);
                    prop_assert!(ex.negative().iter().all(|n| !dfa.is_match(n)), "{}", s.regex);
                    prop_assert_eq!(model.cost(&s.regex), s.cost);
                }
                prop_assert!(out.solutions.windows(2).all(|w| w[0].cost <= w[1].cost));
                if out.stop_reason == StopReason::Found {
                    prop_assert_eq!(out.solutions.len(), top_k);
                }
            }
            Err(SynthError::ZeroCost { node }) => {
                let shown = SynthError::ZeroCost { node }.to_string();
                prop_assert!(shown.contains(node), "{}", shown);
            }
            Err(e) => prop_assert!(false, "{}", e),
        }
    }
}

/// Found by the `synth_small` fuzz target: with noise tolerance, a search whose K-th objective
/// is proven at the last level under `max_cost` reported `MaxCost` instead of `Found`.
#[test]
fn noise_answer_proven_at_max_cost_is_found() {
    for positive in [vec![], vec!["a".to_string()]] {
        let ex = Examples::new(Alphabet::new("a").unwrap(), positive, vec![]).unwrap();
        let mut opts = SynthOptions::new(CostModel::table4());
        opts.noise_lambda = Some(1);
        opts.limits.max_cost = Some(10);
        let out = synthesize(&ex, &opts).unwrap();
        assert_eq!(out.stop_reason, StopReason::Found, "{ex:?}: {out:?}");
        assert_eq!(out.solutions.len(), 1);
        assert_eq!(out.solutions[0].cost + out.solutions[0].errors as u32, 10);
    }
}

/// Found while fuzzing huge prices: a cost level past `Cost::MAX` overflowed (a panic in debug
/// builds, wrapped costs in release builds). Such a level is past every `max_cost` now.
#[test]
fn levels_past_the_largest_cost_stop_with_max_cost() {
    let big = 1 << 31;
    let m = every_price(big);
    // The cheapest answer, aa, costs 3 * 2^31: more than a Cost holds.
    let ex = Examples::from_strings(vec!["aa".into()], vec!["a".into(), "".into()]).unwrap();
    let out = synthesize(&ex, &SynthOptions::new(m)).unwrap();
    assert_eq!(out.stop_reason, StopReason::MaxCost);
    assert!(out.solutions.is_empty());
    // One symbol more is still representable.
    let ex = Examples::from_strings(vec!["a".into()], vec!["".into()]).unwrap();
    let out = synthesize(&ex, &SynthOptions::new(m)).unwrap();
    assert_eq!(out.stop_reason, StopReason::Found);
    assert_eq!(out.solutions[0].cost, big);
    // With noise tolerance, K answers at the largest cost are proven by the level past it,
    // which no `Cost` holds (found by `synth_small` once the overflow was fixed).
    let top = u32::MAX;
    let m = every_price(top);
    let ex = Examples::new(Alphabet::new("a").unwrap(), vec![], vec![]).unwrap();
    let mut opts = SynthOptions::new(m);
    opts.top_k = 2;
    opts.noise_lambda = Some(1);
    let out = synthesize(&ex, &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Found);
    assert_eq!(out.solutions.len(), 2);
}

/// Found by the `synth_small` fuzz target: the context enumeration of budgeted pruning skipped
/// every sibling `{ε}`, but `ε|□` is a context (`□?` at union + ε, cheaper than the option under
/// Table 4), so `a(aa)*` was pruned from `ε|a(aa)*` and the pruned search returned a dearer
/// second solution (or needed a larger budget).
#[test]
fn pruning_keeps_the_epsilon_union_context() {
    let ex = Examples::from_strings(vec!["".into(), "aaaaa".into()], vec!["aa".into()]).unwrap();
    let mut plain = SynthOptions::new(CostModel::table4());
    plain.top_k = 2;
    plain.prune_after_bytes = None;
    let mut pruned = plain.clone();
    pruned.prune_after_bytes = Some(0);
    let costs = |o: &SynthOptions| {
        let out = synthesize(&ex, o).unwrap();
        assert_eq!(out.stop_reason, StopReason::Found);
        out.solutions.iter().map(|s| s.cost).collect::<Vec<_>>()
    };
    assert_eq!(costs(&plain), [90, 90]);
    assert_eq!(costs(&pruned), [90, 90]);
    // With `a` positive, ε|a(aa)* is the only answer at 90.
    let ex = Examples::from_strings(vec!["".into(), "a".into(), "aaaaa".into()], vec!["aa".into()]).unwrap();
    pruned.top_k = 1;
    let out = synthesize(&ex, &pruned).unwrap();
    assert_eq!(out.solutions[0].cost, 90);
}

/// Found by the `synth_small` fuzz target (a 250 ms search still running after 10 s): with every
/// operator priced far above the leaves, the levels in between construct nothing, so no batch
/// polled the deadline and the search walked billions of empty levels. Each level polls it now.
/// No timed assertion: had the deadline gone unpolled, each search would have run on for
/// minutes and ended on its own, with `Found` (the first at `aa`, the second with three answers
/// at `u32::MAX`), not `Timeout`.
#[test]
fn deadline_holds_across_empty_levels() {
    let far = 3_000_000_000;
    let m = CostModel {
        symbol: 1,
        epsilon: 1,
        empty: 1,
        ..every_price(far)
    };
    let ex = Examples::from_strings(vec!["aa".into()], vec!["a".into(), "".into()]).unwrap();
    let mut opts = SynthOptions::new(m);
    let deadline = Duration::from_millis(100);
    opts.limits.timeout = Some(deadline);
    let out = synthesize(&ex, &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Timeout);
    // Leaves priced far above the cheapest operator: billions of empty levels to build before
    // the first leaf level (also found by `synth_small`).
    let top = u32::MAX;
    let m = CostModel {
        star: 1_650_574_847,
        ..every_price(top)
    };
    let ex = Examples::new(Alphabet::new("a").unwrap(), vec![], vec![]).unwrap();
    let mut opts = SynthOptions::new(m);
    opts.top_k = 2;
    opts.limits.timeout = Some(deadline);
    let out = synthesize(&ex, &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Timeout);
    assert_eq!(
        out.stats.max_level, 0,
        "the time went to building the empty levels"
    );
}

/// Found by the `synth_small` fuzz target (fuzz/README.md, finding 7): every price `u32::MAX`
/// but `union = 2590113784`, the one example `+ a`, top-2. The answer's level, `u32::MAX`,
/// walked its 850 million pairs of (empty) child levels with no poll of the deadline between:
/// `rerl infer --timeout 1` (2, 4) ended after 5.1-5.4 s in a release build, and a debug build
/// took over a minute. The walks step over the non-empty levels only now: that level takes
/// microseconds, and the search ends on its own with `MaxCost` (the next level is past the
/// largest cost) and `a` its one answer, well within the 10 s limit (before the fix, in a debug
/// build, the limit ended it first: `Timeout`).
#[test]
fn pair_walks_step_over_empty_levels() {
    let top = u32::MAX;
    let m = CostModel {
        union: 2_590_113_784,
        ..every_price(top)
    };
    let ex = Examples::from_strings(vec!["a".into()], vec![]).unwrap();
    let mut opts = SynthOptions::new(m);
    opts.top_k = 2;
    opts.limits.timeout = Some(Duration::from_secs(10));
    let out = synthesize(&ex, &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::MaxCost, "{out:?}");
    let found: Vec<(String, u32)> = out
        .solutions
        .iter()
        .map(|s| (s.regex.to_string(), s.cost))
        .collect();
    assert_eq!(found, [("a".to_string(), top)]);
    assert_eq!(out.stats.max_level, top);
}
