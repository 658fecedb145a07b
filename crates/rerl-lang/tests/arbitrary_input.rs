//! Arbitrary text into the parsers (`Regex::parse`, `Regex::parse_any`, `CostModel::parse`,
//! `Alphabet::new`): no panic, a parse prints back to the same tree, and an error names its
//! culprit (the character at the position it states, the symbol, the key). The cargo-fuzz
//! targets in `fuzz/` run the same entry points for longer; this keeps CI covering them.

use proptest::prelude::*;
use rerl_lang::{Alphabet, CostModel, LangError, Regex};

/// Text that is sometimes a regex: the notation's characters, symbols and a few strangers.
fn regex_like() -> impl Strategy<Value = String> {
    prop_oneof![
        "[ab()|+*?εe∅ ps\\\\x\t]{0,24}",
        any::<String>(),
        proptest::collection::vec(any::<u8>(), 0..32).prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        // Deep nesting, around the parser's depth limit.
        (150usize..260).prop_map(|n| format!("{}a{}", "(".repeat(n), ")".repeat(n))),
        (150usize..260).prop_map(|n| format!("a{}", "*".repeat(n))),
    ]
}

/// Checks that `e`, returned for `text`, names its culprit.
fn check_parse_error(e: &LangError, text: &str) -> Result<(), TestCaseError> {
    let chars: Vec<char> = text.chars().collect();
    let shown = e.to_string();
    let at = |p: usize| chars.get(p).copied();
    match e {
        LangError::UnknownSymbol { symbol, position, .. }
        | LangError::ReservedChar { symbol, position, .. } => {
            prop_assert_eq!(at(*position), Some(*symbol), "{}", shown);
            prop_assert!(shown.contains(&format!("{symbol:?}")), "{}", shown);
            prop_assert!(shown.contains(&format!("position {position}")), "{}", shown);
        }
        LangError::DanglingOperator {
            operator, position, ..
        } => {
            prop_assert_eq!(at(*position), Some(*operator), "{}", shown);
            prop_assert!(shown.contains(&format!("position {position}")), "{}", shown);
        }
        LangError::UnbalancedParen {
            position, unclosed, ..
        } => {
            prop_assert_eq!(
                at(*position),
                Some(if *unclosed { '(' } else { ')' }),
                "{}",
                shown
            );
            prop_assert!(shown.contains(&format!("position {position}")), "{}", shown);
        }
        LangError::TooDeep { position, .. } => {
            prop_assert!(*position < chars.len(), "{}", shown);
            prop_assert!(shown.contains(&format!("position {position}")), "{}", shown);
        }
        LangError::EmptyRegex { .. } => prop_assert!(text.trim().is_empty(), "{}", shown),
        other => prop_assert!(false, "unexpected parse error {:?}", other),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn parse_any_never_panics_and_names_the_culprit(text in regex_like()) {
        match Regex::parse_any(&text) {
            Ok(r) => {
                prop_assert_eq!(Regex::parse_any(&r.to_string()), Ok(r.clone()));
                prop_assert_eq!(Regex::parse_any(&r.to_ascii()), Ok(r));
            }
            Err(e) => check_parse_error(&e, &text)?,
        }
    }

    #[test]
    fn parse_over_an_alphabet_never_panics_and_names_the_culprit(text in regex_like()) {
        let alphabet = Alphabet::new("ab").unwrap();
        match Regex::parse(&text, &alphabet) {
            Ok(r) => {
                prop_assert!(r.symbols().iter().all(|&c| alphabet.contains(c)));
                prop_assert_eq!(Regex::parse(&r.to_string(), &alphabet), Ok(r.clone()));
                // Every tree the parser accepts compiles and matches like the reference matcher.
                if r.size() <= 40 {
                    let dfa = r.compile(&alphabet).unwrap();
                    for s in ["", "a", "b", "ab", "ba", "aab", "bba"] {
                        prop_assert_eq!(dfa.is_match(s), r.matches_naive(s), "{} on {:?}", r, s);
                    }
                }
            }
            Err(e) => check_parse_error(&e, &text)?,
        }
    }

    #[test]
    fn cost_model_text_never_panics_and_names_the_culprit(
        text in prop_oneof![
            any::<String>(),
            "((symbol|epsilon|empty|concat|union|star|option|sym|x)=[0-9x -]{0,11},?){0,8}",
        ]
    ) {
        match CostModel::parse(&text) {
            Ok(m) => prop_assert_eq!(CostModel::parse(&m.to_string()), Ok(m)),
            Err(LangError::BadCostModel { reason, .. }) => {
                let shown = CostModel::parse(&text).unwrap_err().to_string();
                prop_assert!(shown.contains(&reason), "{}", shown);
                // The reason quotes the part, key or value at fault (unless Debug escaped it), or
                // names the missing key.
                let quoted = reason.split('"').nth(1).unwrap_or_default();
                prop_assert!(
                    reason.starts_with("missing key") || quoted.contains('\\') || text.contains(quoted),
                    "{} does not quote a part of {:?}", reason, text
                );
            }
            Err(other) => prop_assert!(false, "unexpected error {:?}", other),
        }
    }

    #[test]
    fn alphabet_never_panics_and_names_the_symbol(text in any::<String>()) {
        match Alphabet::new(&text) {
            Ok(a) => prop_assert_eq!(a.to_string(), text),
            Err(LangError::BadSymbol { symbol, .. }) => prop_assert!(text.contains(symbol)),
            Err(LangError::DuplicateSymbol { symbol }) => {
                prop_assert!(text.matches(symbol).count() >= 2)
            }
            Err(other) => prop_assert!(false, "unexpected error {:?}", other),
        }
    }
}

/// Found while fuzzing huge prices: costs overflowed (a panic in debug builds, a wrapped, wrong
/// cost in release builds). They saturate at `Cost::MAX` now.
#[test]
fn huge_prices_saturate() {
    let m = CostModel::parse("symbol=4294967295,concat=1,union=1,star=1,option=1,epsilon=1").unwrap();
    let r = Regex::parse_any("ab|c*").unwrap();
    assert_eq!(m.cost(&r), u32::MAX);
    let m = CostModel::parse("symbol=2147483648,concat=0,union=0,star=0,option=0,epsilon=0").unwrap();
    assert_eq!(m.cost(&Regex::parse_any("a").unwrap()), 1 << 31);
    assert_eq!(m.cost(&Regex::parse_any("ab").unwrap()), u32::MAX);
}
