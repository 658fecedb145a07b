//! How a fit ended ([`FitStatus`]), what a record keeps of it ([`FitNote`]), and fits counted
//! by how they ended ([`FitTally`]).

use rerl_reward::RewardError;
use rerl_synth::StopReason;
use serde::{Deserialize, Serialize};

/// How a fit ended. Serialised under `status`: `"ok"`, `"partial"` or `"limit"` (each of the
/// last two with `stop`), or `"failed"` (with `error`, the error and its sources).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum FitStatus {
    /// The model is fitted.
    Ok,
    /// A search limit ended the fit before a model was found.
    Limit {
        /// Which limit.
        stop: StopReason,
    },
    /// A search limit ended RERL's search after it had found regexes, which the model keeps
    /// and scores with: with noise tolerance the best found so far (not proven the cheapest),
    /// with K > 1 fewer than K.
    Partial {
        /// Which limit.
        stop: StopReason,
        /// With noise tolerance: the least objective (`cost + λ · errors`) the search proved
        /// before the limit (the answer's objective is above it).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        bound: Option<u64>,
    },
    /// Fitting failed.
    Failed {
        /// The error with its chain of sources, `: `-separated.
        error: String,
    },
}

impl FitStatus {
    /// Whether the fit ended as asked (for RERL: its regexes proven the cheapest).
    pub fn is_ok(&self) -> bool {
        matches!(self, FitStatus::Ok)
    }

    /// Whether there is a model to score with ([`FitStatus::Ok`] or [`FitStatus::Partial`]).
    pub fn is_fitted(&self) -> bool {
        matches!(self, FitStatus::Ok | FitStatus::Partial { .. })
    }
}

impl From<Result<(), RewardError>> for FitStatus {
    fn from(outcome: Result<(), RewardError>) -> FitStatus {
        match outcome {
            Ok(()) => FitStatus::Ok,
            Err(RewardError::Limit { stop, .. }) => FitStatus::Limit { stop },
            Err(e) => {
                let mut error = e.to_string();
                let mut source = std::error::Error::source(&e);
                while let Some(s) = source {
                    let text = s.to_string();
                    // `Fit`'s message already ends with its source's.
                    if !error.ends_with(&text) {
                        error.push_str(": ");
                        error.push_str(&text);
                    }
                    source = s.source();
                }
                FitStatus::Failed { error }
            }
        }
    }
}

/// Fits counted by how they ended, for a figure's text and the sensitivity report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FitTally {
    /// [`FitStatus::Partial`]: scored with the regexes found before a limit.
    pub partial: usize,
    /// [`FitStatus::Limit`]: a limit before any model.
    pub limit: usize,
    /// [`FitStatus::Failed`].
    pub failed: usize,
}

impl FitTally {
    /// Counts one fit.
    pub fn add(&mut self, status: &FitStatus) {
        match status {
            FitStatus::Ok => {}
            FitStatus::Partial { .. } => self.partial += 1,
            FitStatus::Limit { .. } => self.limit += 1,
            FitStatus::Failed { .. } => self.failed += 1,
        }
    }

    /// Fits without a model to score with (they score every trajectory 0).
    pub fn unfitted(&self) -> usize {
        self.limit + self.failed
    }

    /// The sentence a figure's text adds when some RERL fits were partial; empty when none were.
    pub fn partial_note(&self) -> String {
        if self.partial == 0 {
            String::new()
        } else {
            format!(
                " {} RERL fit(s) ended on a search limit (memory or time) with regexes found \
                 but not proven the cheapest (noise tolerance) or fewer than K, and scored with those.",
                self.partial
            )
        }
    }
}

/// What a fit produced, for the record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitNote {
    /// How the fit ended (a failed fit scores every trajectory 0).
    #[serde(flatten)]
    pub status: FitStatus,
    /// RERL's regex (none for the others and after a failed fit; recorded as `""` then, the
    /// shape of every record).
    #[serde(with = "empty_is_none")]
    pub regex: Option<String>,
}

/// `None` as the empty string, the record shape from before the regex was optional.
mod empty_is_none {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(regex: &Option<String>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(regex.as_deref().unwrap_or(""))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
        let text = String::deserialize(d)?;
        Ok((!text.is_empty()).then_some(text))
    }
}
