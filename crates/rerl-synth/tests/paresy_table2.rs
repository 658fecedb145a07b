//! Three Paresy type2 problems under Table 2 costs whose committed benchmark rows of 2026-12-13
//! (57e1ca3) had answers dearer than the least: exp66 365, exp77 345, exp133 360. The search
//! now finds 340, 335 and 345 (docs/BENCHMARKS.md, "Table 2 costs"); the answers are checked
//! consistent here, and their costs are golden values of this search (found 2026-12-15, no
//! independent oracle: Paresy's 128-bit solver was not run on them).
//!
//! Needs `RERL_BENCHMARKS` (the path of `../shared/benchmarks`); prints a `skipped:` line when unset.
//! A few seconds each in a release build; in a debug build only exp77 runs.

mod common;

use std::path::PathBuf;

use common::{consistent, parse_benchmark, skipped};
use rerl_lang::CostModel;
use rerl_synth::{synthesize, Examples, StopReason, SynthOptions};

fn dir() -> Option<PathBuf> {
    std::env::var_os("RERL_BENCHMARKS").map(|d| PathBuf::from(d).join("paresy/type2"))
}

#[test]
fn paresy_table2_answers_dearer_before_are_cheaper_now() {
    let Some(dir) = dir() else {
        skipped("RERL_BENCHMARKS unset: the Paresy Table 2 regressions did not run");
        return;
    };
    for (name, least, before) in [("exp77", 335, 345), ("exp66", 340, 365), ("exp133", 345, 360)] {
        if cfg!(debug_assertions) && name != "exp77" {
            skipped(&format!("{name}: runs only in a release build"));
            continue;
        }
        let text = std::fs::read_to_string(dir.join(format!("type2_{name}.txt"))).unwrap();
        let (pos, neg) = parse_benchmark(&text);
        let ex = Examples::from_strings(pos.clone(), neg.clone()).unwrap();
        let mut opts = SynthOptions::new(CostModel::table2());
        opts.limits.timeout = Some(std::time::Duration::from_secs(600));
        opts.threads = Some(1);
        let out = synthesize(&ex, &opts).unwrap();
        assert_eq!(out.stop_reason, StopReason::Found, "{name}");
        let best = &out.solutions[0];
        assert!(
            consistent(&best.regex, &pos, &neg),
            "{name}: {} inconsistent",
            best.regex
        );
        assert_eq!(CostModel::table2().cost(&best.regex), best.cost, "{name}");
        assert_eq!(
            best.cost, least,
            "{name}: {} (the rows of 2026-12-13 had {before})",
            best.regex
        );
    }
}
