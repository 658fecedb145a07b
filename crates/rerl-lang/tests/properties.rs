//! Property tests: printing and parsing round-trip, simplification preserves the language, the
//! DFA agrees with the naive tree-walking matcher, and the relations agree with each other.

use proptest::prelude::*;
use proptest::sample::{select, subsequence};
use rerl_lang::{strings_up_to, Alphabet, Regex};

/// Symbols drawn from: `e`, `p`, `s` exercise the `eps` keyword rule.
const POOL: &[char] = &['a', 'b', 'e', 'p', 's', '0', '1', 'W'];

fn regex_over(symbols: Vec<char>) -> impl Strategy<Value = Regex> {
    let leaf = prop_oneof![
        1 => Just(Regex::Empty),
        1 => Just(Regex::Epsilon),
        6 => select(symbols).prop_map(Regex::sym),
    ];
    leaf.prop_recursive(4, 24, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 2..4).prop_map(Regex::concat),
            prop::collection::vec(inner.clone(), 2..4).prop_map(Regex::union),
            inner.clone().prop_map(Regex::star),
            inner.prop_map(Regex::opt),
        ]
    })
}

/// A random alphabet of 1 to 3 symbols and a random regex over it.
fn alphabet_and_regex() -> impl Strategy<Value = (Alphabet, Regex)> {
    subsequence(POOL, 1..=3).prop_flat_map(|symbols| {
        let alphabet: String = symbols.iter().collect();
        (
            Just(Alphabet::new(&alphabet).expect("pool symbols are valid")),
            regex_over(symbols),
        )
    })
}

/// Two random regexes over one random alphabet.
fn alphabet_and_two() -> impl Strategy<Value = (Alphabet, Regex, Regex)> {
    subsequence(POOL, 1..=2).prop_flat_map(|symbols| {
        let alphabet: String = symbols.iter().collect();
        (
            Just(Alphabet::new(&alphabet).expect("pool symbols are valid")),
            regex_over(symbols.clone()),
            regex_over(symbols),
        )
    })
}

proptest! {
    #[test]
    fn print_parse_round_trip((alphabet, r) in alphabet_and_regex()) {
        let printed = r.to_string();
        prop_assert_eq!(&Regex::parse(&printed, &alphabet).unwrap(), &r, "printed {}", printed);
        let ascii = r.to_ascii();
        prop_assert!(ascii.is_ascii());
        prop_assert_eq!(&Regex::parse(&ascii, &alphabet).unwrap(), &r, "ascii {}", ascii);
        prop_assert_eq!(&Regex::parse_any(&ascii).unwrap(), &r, "ascii {}", ascii);
    }

    #[test]
    fn dfa_agrees_with_naive_matcher((alphabet, r) in alphabet_and_regex()) {
        let dfa = r.compile(&alphabet).unwrap();
        for s in strings_up_to(alphabet.symbols(), 5) {
            prop_assert_eq!(dfa.is_match(&s), r.matches_naive(&s), "{} on {:?}", r, s);
        }
        // A character outside the alphabet is rejected by both.
        prop_assert!(!dfa.is_match("x") && !r.matches_naive("x"));
    }

    #[test]
    fn simplify_preserves_language((alphabet, r) in alphabet_and_regex()) {
        let s = r.simplify();
        prop_assert!(s.size() <= r.size(), "{} grew to {}", r, s);
        prop_assert_eq!(&s.simplify(), &s, "simplify is idempotent on {}", r);
        prop_assert!(r.equivalent(&s, &alphabet).unwrap(), "{} vs {}", r, s);
        // Minimal canonical DFAs: equal languages give equal automata.
        prop_assert_eq!(r.compile(&alphabet).unwrap(), s.compile(&alphabet).unwrap());
        for w in strings_up_to(alphabet.symbols(), 5) {
            prop_assert_eq!(r.matches_naive(&w), s.matches_naive(&w), "{} vs {} on {:?}", r, s, w);
        }
    }

    #[test]
    fn distances_are_consistent((alphabet, r) in alphabet_and_regex()) {
        let dfa = r.compile(&alphabet).unwrap();
        match dfa.shortest_accepted() {
            None => {
                prop_assert!(dfa.is_dead(dfa.start()));
                for w in strings_up_to(alphabet.symbols(), 4) {
                    prop_assert!(!r.matches_naive(&w));
                }
            }
            Some(w) => {
                prop_assert!(r.matches_naive(&w), "{} should accept {:?}", r, w);
                prop_assert_eq!(dfa.distance_to_accept(dfa.start()), Some(w.chars().count()));
                // No shorter string is accepted.
                for v in strings_up_to(alphabet.symbols(), w.chars().count().saturating_sub(1)) {
                    prop_assert!(v.len() >= w.len() || !r.matches_naive(&v));
                }
            }
        }
        for state in 0..dfa.num_states() {
            match dfa.distance_to_accept(state) {
                Some(0) => prop_assert!(dfa.is_accepting(state)),
                Some(d) => {
                    let best = (0..alphabet.len())
                        .filter_map(|i| dfa.distance_to_accept(dfa.next_index(state, i)))
                        .min();
                    prop_assert_eq!(best, Some(d - 1));
                }
                None => {
                    prop_assert!(dfa.is_dead(state) && !dfa.is_accepting(state));
                    for i in 0..alphabet.len() {
                        prop_assert!(dfa.is_dead(dfa.next_index(state, i)));
                    }
                }
            }
        }
    }

    #[test]
    fn relations_agree((alphabet, r1, r2) in alphabet_and_two()) {
        let (d1, d2) = (r1.compile(&alphabet).unwrap(), r2.compile(&alphabet).unwrap());
        let witness = r1.shortest_counterexample(&r2, &alphabet).unwrap();
        prop_assert_eq!(witness.is_none(), d1 == d2);
        prop_assert_eq!(witness.is_none(), r1.equivalent(&r2, &alphabet).unwrap());
        match &witness {
            Some(w) => {
                prop_assert_ne!(r1.matches_naive(w), r2.matches_naive(w), "witness {:?}", w);
                // Shortest: every shorter string is treated alike.
                for v in strings_up_to(alphabet.symbols(), w.chars().count().saturating_sub(1)) {
                    prop_assert!(
                        v.len() >= w.len() || r1.matches_naive(&v) == r2.matches_naive(&v)
                    );
                }
            }
            None => {
                for v in strings_up_to(alphabet.symbols(), 5) {
                    prop_assert_eq!(r1.matches_naive(&v), r2.matches_naive(&v));
                }
            }
        }
        let union = Regex::union(vec![r1.clone(), r2.clone()]);
        prop_assert!(r1.included_in(&union, &alphabet).unwrap());
        prop_assert!(r2.included_in(&union, &alphabet).unwrap());
        // r1 ⊆ r2 exactly when r1|r2 ≡ r2.
        prop_assert_eq!(
            r1.included_in(&r2, &alphabet).unwrap(),
            union.equivalent(&r2, &alphabet).unwrap()
        );
    }
}
