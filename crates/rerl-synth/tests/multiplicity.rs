//! Examples with multiplicity (`Examples::with_multiplicity`, `parse_demonstrations`): a
//! noise-tolerant search counts every demonstration, repeats included, and a string may carry
//! both labels; the noiseless constructors keep deduplicating and rejecting contradictions.

mod common;

use common::{infix_closure, matches, small_universe, Reference};
use proptest::prelude::*;
use rerl_lang::{Alphabet, CostModel, Regex};
use rerl_synth::{
    parse_demonstrations, parse_examples, synthesize, Count, Examples, FormatError, StopReason, SynthError,
    SynthOptions,
};

/// A multiset of demonstrations: strings of length <= `max_len` over 2 or 3 symbols, drawn
/// with repetition, each with a random label (so one string may be both positive and negative).
fn demonstrations(max_len: usize) -> impl Strategy<Value = Examples> {
    small_universe(max_len).prop_flat_map(|(alphabet, strings)| {
        let n = strings.len();
        (
            Just(alphabet),
            Just(strings),
            proptest::collection::vec((0..n, any::<bool>()), 1..=10),
        )
            .prop_map(|(alphabet, strings, drawn)| {
                let pick = |label: bool| -> Vec<String> {
                    drawn
                        .iter()
                        .filter(|&&(_, l)| l == label)
                        .map(|&(i, _)| strings[i].clone())
                        .collect()
                };
                let alphabet = Alphabet::new(&alphabet.iter().collect::<String>()).unwrap();
                Examples::with_multiplicity(alphabet, pick(true), pick(false)).unwrap()
            })
    })
}

/// Demonstrations `regex` gets wrong, counted with the reference matcher (shares no code with
/// the search or with `Examples::misclassified`).
fn reference_errors(regex: &Regex, ex: &Examples) -> usize {
    ex.positive().iter().filter(|s| !matches(regex, s)).count()
        + ex.negative().iter().filter(|s| matches(regex, s)).count()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// The least `cost + λ · errors`, errors counted per demonstration, is the search's
    /// objective; a brute-force enumeration of languages weighs each distinct string by how
    /// often it is demonstrated with each label.
    #[test]
    fn noise_objective_counts_every_demonstration(ex in demonstrations(3), lambda in 1u32..=60) {
        let model = CostModel::table2();
        let mut opts = SynthOptions::new(model);
        opts.noise_lambda = Some(lambda);
        let out = synthesize(&ex, &opts).unwrap();
        prop_assert_eq!(out.stop_reason, StopReason::Found);
        let sol = &out.solutions[0];
        let errors = reference_errors(&sol.regex, &ex);
        prop_assert_eq!(errors, sol.errors);
        prop_assert_eq!(ex.misclassified(&sol.regex).unwrap().len(), errors);
        prop_assert_eq!(model.cost(&sol.regex), sol.cost);
        let objective = sol.cost + lambda * errors as u32;
        let counts = ex.counts();
        let distinct: Vec<String> = counts.iter().map(|c| c.string.to_string()).collect();
        let r = Reference::new(infix_closure(&distinct), ex.alphabet().symbols(), model);
        let mut best = u32::MAX;
        r.enumerate(objective, |c, l| {
            let e: usize = counts
                .iter()
                .map(|n| if l & r.bit(n.string) != 0 { n.negative } else { n.positive })
                .sum();
            best = best.min(c + lambda * e as u32);
            false
        });
        prop_assert_eq!(best, objective);
    }

    /// `counts` partitions the demonstrations: every entry counted once, under its label.
    #[test]
    fn counts_partition_the_demonstrations(ex in demonstrations(3)) {
        let counts = ex.counts();
        prop_assert_eq!(counts.iter().map(|c| c.positive).sum::<usize>(), ex.positive().len());
        prop_assert_eq!(counts.iter().map(|c| c.negative).sum::<usize>(), ex.negative().len());
        for c in &counts {
            prop_assert_eq!(c.positive, ex.positive().iter().filter(|s| *s == c.string).count());
            prop_assert_eq!(c.negative, ex.negative().iter().filter(|s| *s == c.string).count());
        }
        let both = counts.iter().find(|c| c.positive > 0 && c.negative > 0).map(|c| c.string);
        prop_assert_eq!(ex.contradiction().is_some(), both.is_some());
    }
}

/// Three demonstrations of `ab` outweigh the price of spelling it out; one does not. A search
/// that counted distinct strings would answer the same for both.
#[test]
fn repeats_change_the_answer() {
    let ab = || "ab".to_string();
    let mut opts = SynthOptions::new(CostModel::table2());
    opts.noise_lambda = Some(20);
    let once = Examples::with_multiplicity(Alphabet::new("ab").unwrap(), vec![ab()], vec![]).unwrap();
    let out = synthesize(&once, &opts).unwrap();
    // A single symbol (20) rejecting `ab` (20) beats `ab` (20 + 20 + 5).
    assert_eq!((out.solutions[0].cost, out.solutions[0].errors), (20, 1));
    let thrice =
        Examples::with_multiplicity(Alphabet::new("ab").unwrap(), vec![ab(), ab(), ab()], vec![]).unwrap();
    let out = synthesize(&thrice, &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Found);
    assert_eq!((out.solutions[0].cost, out.solutions[0].errors), (45, 0));
    assert_eq!(out.solutions[0].regex.to_string(), "ab");
}

/// A string demonstrated twice as positive and once as negative: the answer accepts it and pays
/// for the one negative.
#[test]
fn both_labels_under_noise() {
    let s = |x: &str| x.to_string();
    let ex = Examples::with_multiplicity(
        Alphabet::new("ab").unwrap(),
        vec![s("ab"), s("ab"), s("abab")],
        vec![s("ab"), s("a"), s("b")],
    )
    .unwrap();
    assert_eq!(ex.contradiction(), Some("ab"));
    assert_eq!(
        ex.counts()[0],
        Count {
            string: "ab",
            positive: 2,
            negative: 1
        }
    );
    let mut opts = SynthOptions::new(CostModel::table2());
    opts.noise_lambda = Some(100);
    let out = synthesize(&ex, &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Found);
    let best = &out.solutions[0];
    assert_eq!(best.errors, 1);
    let wrong = ex.misclassified(&best.regex).unwrap();
    assert!(wrong.positive.is_empty(), "{wrong:?}");
    assert_eq!(wrong.negative, [0]);
}

/// The noiseless constructors are as before: duplicates removed, a contradiction an error.
#[test]
fn noiseless_constructors_unchanged() {
    let s = |x: &str| x.to_string();
    let ex = Examples::from_strings(vec![s("a"), s("a"), s("b")], vec![s("ab")]).unwrap();
    assert_eq!(ex.positive(), ["a", "b"]);
    assert!(!ex.keeps_multiplicity());
    assert_eq!(ex.contradiction(), None);
    assert_eq!(
        Examples::from_strings(vec![s("a")], vec![s("a")]).unwrap_err(),
        SynthError::Contradiction { string: s("a") }
    );
    let e = parse_examples("+ a\n- b\n- a\n", None, None).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Contradiction {
                positive_line: 1,
                negative_line: 3,
                ..
            }
        ),
        "{e}"
    );
}

/// `parse_demonstrations` keeps every line, and reports the other errors as `parse_examples`.
#[test]
fn demonstrations_keep_their_lines() {
    let text = "# noisy\n+ a\n- b\n\n- a\n+ a\n";
    let d = parse_demonstrations(text, None, None).unwrap();
    assert_eq!(d.examples.positive(), ["a", "a"]);
    assert_eq!(d.positive_lines, [2, 6]);
    assert_eq!(d.examples.negative(), ["b", "a"]);
    assert_eq!(d.negative_lines, [3, 5]);
    assert!(d.examples.keeps_multiplicity());
    let jsonl = "{\"trajectory\": \"WI\", \"label\": true}\n{\"trajectory\": \"WI\", \"label\": false}\n";
    let d = parse_demonstrations(jsonl, None, None).unwrap();
    assert_eq!(
        (d.positive_lines.as_slice(), d.negative_lines.as_slice()),
        ([1].as_slice(), [2].as_slice())
    );
    let alphabet = Alphabet::new("ab").unwrap();
    for bad in ["+ a\n- c\n", "", "hello\n"] {
        assert_eq!(
            parse_demonstrations(bad, None, Some(&alphabet)).unwrap_err(),
            parse_examples(bad, None, Some(&alphabet)).unwrap_err(),
            "{bad:?}"
        );
    }
}

/// Strings with both labels are netted before the search: `OPS` shown 30 times rewarding and
/// 30 times not costs every regex 30 errors (6000 at λ = 200), which the search counts apart
/// instead of enumerating up to them. Without the netting the enumeration would have to reach
/// the level 6000 + the answer's own objective before it could stop.
#[test]
fn strings_with_both_labels_are_netted_before_the_search() {
    let ab = Alphabet::new("DOPS").unwrap();
    let mut positive: Vec<String> = ["OPS", "OOPS", "POPS", "OPOPS", "PDOPS"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut negative: Vec<String> = ["OP", "OPSO", "SOP", "DOP", "OPSD", "PS"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    positive.extend(std::iter::repeat_n("OPS".to_string(), 29));
    negative.extend(std::iter::repeat_n("OPS".to_string(), 30));
    // One more contrary label on a string shown once each way: netted away altogether.
    positive.push("DS".into());
    negative.push("DS".into());
    let ex = Examples::with_multiplicity(ab, positive, negative).unwrap();
    let mut opts = SynthOptions::new(CostModel::table4());
    opts.noise_lambda = Some(200);
    opts.limits.timeout = Some(std::time::Duration::from_secs(60));
    let out = synthesize(&ex, &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Found, "{:?}", out.stats);
    let sol = &out.solutions[0];
    assert_eq!(out.stats.unavoidable_errors, 31);
    assert_eq!(ex.misclassified(&sol.regex).unwrap().len(), sol.errors);
    assert_eq!(reference_errors(&sol.regex, &ex), sol.errors);
    let objective = sol.cost as u64 + 200 * sol.errors as u64;
    assert_eq!(out.stats.lower_bound, Some(objective));
    assert!(objective > 6200, "{objective}");
    // The levels enumerated stay near the netted objective, far below the whole one.
    assert!(out.stats.max_level < 1000, "{:?}", out.stats);
}
