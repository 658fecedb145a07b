//! How a search ends early: the [`StopReason`]s and the [`Deadline`] every long phase polls.
//! A module of its own so that the search's phases (universe, engine, pruning) and its public
//! face (`search.rs`) all depend on it, not on each other.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Why a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// All requested solutions were found (proven minimal).
    Found,
    /// Fewer than `top_k` solutions exist (all were found).
    Exhausted,
    /// `max_cost` reached first.
    MaxCost,
    /// The wall-clock limit was reached first.
    Timeout,
    /// A memory limit was reached first.
    Memory,
    /// The caller's cancel flag ([`SynthOptions::cancel`](crate::SynthOptions::cancel)) was set first.
    Cancelled,
}

/// When a search must end early: the wall-clock deadline and the caller's cancel flag, checked
/// together everywhere a long phase polls (enumeration, pruning contexts).
#[derive(Debug, Clone, Default)]
pub(crate) struct Deadline {
    pub at: Option<Instant>,
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Deadline {
    /// The stop reason if the search must end now.
    pub fn reached(&self) -> Option<StopReason> {
        if self.cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Some(StopReason::Cancelled);
        }
        match self.at {
            Some(d) if Instant::now() >= d => Some(StopReason::Timeout),
            _ => None,
        }
    }
}
