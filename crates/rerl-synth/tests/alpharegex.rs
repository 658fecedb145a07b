//! The 25 AlphaRegex teaching problems under both cost presets, against the exact minimal costs
//! in `alpharegex/oracle_min_costs.tsv` (found by an independent exact solver).
//!
//! Needs `RERL_BENCHMARKS` (the path of `../shared/benchmarks`); prints a `skipped:` line when unset. In
//! a debug build only the problems that take well under a second there run (the rest are named
//! in the note); `cargo test --release -p rerl-synth --test alpharegex` runs all 25.
//!
//! no9 (255 infixes) has no oracle. Under Table 4 costs it must be solved (by the budgeted
//! search) at cost 245, `(0*1)*(0|1)(0|1)(0|1)(0|1)`: that cost was first found by this search
//! (2026-12-13); the test also checks the answer is consistent and cheaper than the published
//! regex (255). Under Table 2 costs the same search finds 385 (the same regex) but needs about
//! three minutes here, so that check runs only with `RERL_NO9_TABLE2=1` (else a note says it
//! was skipped).

mod common;

use std::path::PathBuf;

use common::{consistent, parse_benchmark, skipped};
use rerl_lang::{CostModel, Regex};
use rerl_synth::{synthesize, Examples, StopReason, SynthOptions};

/// Problems too slow for an unoptimised build of this crate (seconds in debug, see the bench).
const HEAVY_IN_DEBUG: &[&str] = &["no3", "no5", "no6", "no9", "no13", "no14", "no25"];

fn dir() -> Option<PathBuf> {
    std::env::var_os("RERL_BENCHMARKS").map(|d| PathBuf::from(d).join("alpharegex"))
}

/// `(0|1)*1(0|1)(0|1)(0|1)(0|1)`, the published regex of no9.
fn no9_published() -> Regex {
    let bit = || Regex::union(vec![Regex::sym('0'), Regex::sym('1')]);
    Regex::concat(vec![
        Regex::star(bit()),
        Regex::sym('1'),
        bit(),
        bit(),
        bit(),
        bit(),
    ])
}

#[test]
fn alpharegex_at_oracle_cost() {
    let Some(dir) = dir() else {
        skipped("RERL_BENCHMARKS unset: the AlphaRegex oracle suite did not run");
        return;
    };
    let oracle = std::fs::read_to_string(dir.join("oracle_min_costs.tsv")).unwrap();
    let mut rows = Vec::new();
    for line in oracle
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("name"))
    {
        let f: Vec<&str> = line.split('\t').collect();
        rows.push((
            f[0].to_string(),
            f[2].parse::<u32>().ok(),
            f[5].parse::<u32>().ok(),
        ));
    }
    assert_eq!(rows.len(), 25);
    // By hand: 11 symbols, 5 unions, 1 star, 5 concatenations. Table 2: 220 + 150 + 20 + 25 = 415;
    // Table 4: 110 + 100 + 20 + 25 = 255.
    assert_eq!(CostModel::table2().cost(&no9_published()), 415);
    assert_eq!(CostModel::table4().cost(&no9_published()), 255);
    let heavy_skipped = cfg!(debug_assertions);
    let mut left_out = Vec::new();
    for (name, cost_a, cost_b) in rows {
        let short = name.split('_').next().unwrap();
        if heavy_skipped && HEAVY_IN_DEBUG.contains(&short) {
            left_out.push(short.to_string());
            continue;
        }
        let text = std::fs::read_to_string(dir.join(format!("{name}.txt"))).unwrap();
        let (pos, neg) = parse_benchmark(&text);
        let ex = Examples::from_strings(pos.clone(), neg.clone()).unwrap();
        // no9: the minimal costs found by this search (see the module doc).
        let (cost_a, cost_b) = if short == "no9" {
            (Some(385), Some(245))
        } else {
            (cost_a, cost_b)
        };
        for (model, expected) in [(CostModel::table2(), cost_a), (CostModel::table4(), cost_b)] {
            let mut opts = SynthOptions::new(model);
            if short == "no9" && model == CostModel::table2() {
                if std::env::var_os("RERL_NO9_TABLE2").is_none() {
                    skipped(&format!(
                        "{name} under {model} (about 3 min; set RERL_NO9_TABLE2=1)"
                    ));
                    continue;
                }
                opts.limits.timeout = Some(std::time::Duration::from_secs(900));
            }
            let out = synthesize(&ex, &opts).unwrap();
            assert_eq!(out.stop_reason, StopReason::Found, "{name} under {model}");
            let sol = &out.solutions[0];
            assert!(consistent(&sol.regex, &pos, &neg), "{name}: {:?}", sol.regex);
            assert_eq!(model.cost(&sol.regex), sol.cost, "{name}");
            if short == "no9" {
                assert!(sol.cost <= model.cost(&no9_published()), "{name}");
            }
            if let Some(c) = expected {
                assert_eq!(sol.cost, c, "{name} under {model}");
            }
        }
    }
    if !left_out.is_empty() {
        skipped(&format!(
            "debug build: {left_out:?} did not run (run with --release for all 25)"
        ));
    }
}
