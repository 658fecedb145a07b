//! The synthesizer's stop reasons as Python sees them: their names (`rerl.StopReason`), in one
//! list that the stubs are held to.

use rerl_synth::StopReason;

/// Every stop reason, in [`stop_reason_index`]'s order; exported as `rerl._rerl.STOP_REASONS`
/// by name, which a test holds equal to the stubs' `StopReason` literal.
pub const STOP_REASONS: [StopReason; 6] = [
    StopReason::Found,
    StopReason::Exhausted,
    StopReason::MaxCost,
    StopReason::Timeout,
    StopReason::Memory,
    StopReason::Cancelled,
];

/// Where `reason` stands in [`STOP_REASONS`]. The match has no catch-all, so that a new
/// variant does not compile until it is listed there (and in `rerl/_rerl.pyi`).
pub const fn stop_reason_index(reason: StopReason) -> usize {
    match reason {
        StopReason::Found => 0,
        StopReason::Exhausted => 1,
        StopReason::MaxCost => 2,
        StopReason::Timeout => 3,
        StopReason::Memory => 4,
        StopReason::Cancelled => 5,
    }
}

/// The name a stop reason has in JSON (`found`, `timeout`, `cancelled`, ...).
pub fn stop_reason_name(reason: StopReason) -> String {
    serde_json::to_value(reason)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{reason:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stop_reasons_are_listed_once_each_in_order() {
        for (i, &reason) in STOP_REASONS.iter().enumerate() {
            assert_eq!(stop_reason_index(reason), i, "{reason:?}");
        }
        let names: Vec<String> = STOP_REASONS.iter().map(|&r| stop_reason_name(r)).collect();
        assert_eq!(
            names,
            ["found", "exhausted", "max_cost", "timeout", "memory", "cancelled"]
        );
    }
}
