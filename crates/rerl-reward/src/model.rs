//! The reward-model trait.

use crate::Automaton;

/// A trajectory with its label: `true` when it achieves the task.
#[derive(Debug, Clone, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Labelled {
    /// The trajectory as a string of task symbols.
    pub trajectory: String,
    /// Whether it is rewarding.
    pub label: bool,
}

impl Labelled {
    /// A labelled trajectory.
    pub fn new(trajectory: impl Into<String>, label: bool) -> Self {
        Labelled {
            trajectory: trajectory.into(),
            label,
        }
    }
}

impl From<&rerl_envs::Demo> for Labelled {
    /// A demonstration, labelled positive when it fulfils the task's intent.
    fn from(demo: &rerl_envs::Demo) -> Labelled {
        Labelled::new(demo.trajectory.clone(), demo.positive)
    }
}

/// What a model's scores mean, for callers that need a probability (query proposal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScoreKind {
    /// Scores lie in `[0, 1]` and can be used as probabilities.
    Probability,
    /// Scores are unbounded (for example a log-likelihood ratio); squash with a sigmoid.
    Unbounded,
}

/// Errors of reward models; each names its culprit.
#[derive(Debug, thiserror::Error)]
pub enum RewardError {
    /// Fitting failed; `source` says why (a contradictory example, a foreign symbol, a failed
    /// training step of a baseline).
    #[error("{model}: fitting failed: {source}")]
    Fit {
        /// The model's name.
        model: String,
        /// What went wrong, kept whole so that callers can inspect it.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// Fitting ended at a search limit before any model was found: an outcome of the
    /// experiment (the time limit was too short), not bad input.
    #[error("{model}: fitting stopped by a limit ({stop:?}) before a model was found")]
    Limit {
        /// The model's name.
        model: String,
        /// Which limit ended the search.
        stop: rerl_synth::StopReason,
    },
    /// Acting from a regex failed (the regex does not fit the environment's alphabet, or the
    /// planner found no route).
    #[error("acting from a regex: {reason}")]
    Act {
        /// What happened.
        reason: String,
    },
    /// The demonstrator of a refinement failed, or answered with a trajectory the environment
    /// does not allow.
    #[error("the demonstrator failed: {source}")]
    Demonstrator {
        /// What went wrong, kept whole (a Python labeler's exception, for example).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// `score` was called before `fit`.
    #[error("{model}: score called before fit")]
    NotFitted {
        /// The model's name.
        model: String,
    },
}

impl RewardError {
    /// A [`RewardError::Fit`] of `model` caused by `source`.
    pub fn fit(
        model: impl Into<String>,
        source: impl Into<Box<dyn std::error::Error + Send + Sync + 'static>>,
    ) -> RewardError {
        RewardError::Fit {
            model: model.into(),
            source: source.into(),
        }
    }
}

/// A learned reward function over trajectories. Object-safe: experiments hold
/// `Box<dyn RewardModel>`.
pub trait RewardModel {
    /// A short name for tables and records ("RERL", "LSTM-LM", ...).
    fn name(&self) -> String;

    /// Fits the model on `data` from scratch.
    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError>;

    /// Refits after more data arrived; `data` is the whole training set so far. Models that can
    /// continue training (the LSTMs) do so; the default fits from scratch.
    fn refit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        self.fit(data)
    }

    /// The score of `trajectory`: higher means more likely rewarding.
    fn score(&self, trajectory: &str) -> Result<f64, RewardError>;

    /// Scores of many trajectories (models may batch).
    fn score_all(&self, trajectories: &[&str]) -> Result<Vec<f64>, RewardError> {
        trajectories.iter().map(|t| self.score(t)).collect()
    }

    /// What the scores mean.
    fn score_kind(&self) -> ScoreKind;

    /// The model's reward as an automaton, where it is the indicator of a language: then a
    /// trajectory scores its maximum exactly when the automaton accepts it, and every other
    /// trajectory scores less. Acting from such a model is an exact search
    /// ([`act_model`](crate::act_model)). The default is `None` (acting scores every trajectory).
    fn automaton(&self) -> Option<&dyn Automaton> {
        None
    }

    /// The regexes the model's reward consists of, in the paper's notation, where it has them
    /// (for records and explanations). The default is `None`.
    fn regex_strings(&self) -> Option<Vec<String>> {
        None
    }
}
