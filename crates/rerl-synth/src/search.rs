//! The search. (To be written: see the crate doc.)

use std::time::Duration;

use rerl_lang::{Cost, CostModel, Regex};

use crate::{Examples, SynthError};

/// Limits on one search. Hitting one ends the search with a [`StopReason`], never a crash.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Stop once every regex of cost up to this has been considered.
    pub max_cost: Option<Cost>,
    /// Wall-clock limit (default 60 s).
    pub timeout: Option<Duration>,
    /// Maximum number of distinct stored languages.
    pub max_languages: Option<usize>,
    /// Maximum bytes of stored languages (default 4 GiB).
    pub max_bytes: Option<usize>,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_cost: None,
            timeout: Some(Duration::from_secs(60)),
            max_languages: None,
            max_bytes: Some(4 << 30),
        }
    }
}

/// Options of one search.
#[derive(Debug, Clone)]
pub struct SynthOptions {
    /// Node prices.
    pub cost: CostModel,
    /// Limits.
    pub limits: Limits,
    /// How many solutions, cheapest first, pairwise distinct on the universe (default 1).
    pub top_k: usize,
    /// Extra strings added to the universe (its infix closure joins the examples').
    pub universe: Vec<String>,
    /// Noise tolerance: minimise `cost + lambda * misclassified` instead of requiring consistency.
    pub noise_lambda: Option<Cost>,
    /// Called once per finished cost level with (cost, languages stored so far).
    pub on_level: Option<fn(Cost, usize)>,
}

impl SynthOptions {
    /// Default options under `cost`.
    pub fn new(cost: CostModel) -> Self {
        SynthOptions {
            cost,
            limits: Limits::default(),
            top_k: 1,
            universe: Vec::new(),
            noise_lambda: None,
            on_level: None,
        }
    }
}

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
}

/// One solution.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Solution {
    /// The regex, as built by the search.
    pub regex: Regex,
    /// Its cost under the search's model.
    pub cost: Cost,
    /// Examples it misclassifies (0 unless noise tolerance is on).
    pub errors: usize,
}

/// Search statistics.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Size of the universe (infix closure).
    pub infixes: usize,
    /// Distinct languages stored.
    pub languages: usize,
    /// Wall-clock milliseconds.
    pub millis: u64,
    /// Highest cost level completed.
    pub max_level: Cost,
}

/// The outcome of a search: the solutions found (cheapest first), why it stopped, statistics.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    /// Solutions, cheapest first.
    pub solutions: Vec<Solution>,
    /// Why the search ended.
    pub stop_reason: StopReason,
    /// Statistics.
    pub stats: Stats,
}

/// Runs the search.
pub fn synthesize(examples: &Examples, options: &SynthOptions) -> Result<Outcome, SynthError> {
    let _ = (examples, options);
    todo!("exact bottom-up search")
}
