//! The memory limit holds in a budgeted search on long demonstrations: the search ends with
//! [`StopReason::Memory`], and the process's peak resident memory stays near the limit. Alone
//! in its own test binary, so that the peak is this search's.

mod common;

use std::time::Duration;

use rerl_lang::CostModel;
use rerl_synth::{synthesize, StopReason, SynthOptions};

/// `VmHWM` of this process in bytes, where `/proc` has it.
fn peak_bytes() -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<usize>().ok()? * 1024)
}

#[test]
fn a_budgeted_search_stops_at_the_memory_limit() {
    let limit = 96 << 20;
    let mut opts = SynthOptions::new(CostModel::table4());
    opts.limits.max_bytes = Some(limit);
    // Pruning takes over early, so that the budgeted attempts (contexts, their enumeration,
    // the worker threads' logs) are what meets the limit.
    opts.prune_after_bytes = Some(limit / 4);
    // Generous: the limit, not the deadline, must end the search.
    opts.limits.timeout = Some(Duration::from_secs(300));
    opts.threads = Some(2);
    let out = synthesize(&common::random_l25(), &opts).unwrap();
    assert_eq!(out.stop_reason, StopReason::Memory, "{:?}", out.stats);
    assert!(out.stats.budgeted_attempts >= 1, "{:?}", out.stats);
    assert!(out.solutions.is_empty());
    if let Some(peak) = peak_bytes() {
        // The limit plus what the search does not own: the test binary, its libraries, stacks.
        assert!(peak < limit + (32 << 20), "peak {} MiB", peak >> 20);
    }
}
