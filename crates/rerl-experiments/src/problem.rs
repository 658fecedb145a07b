//! What is wrong with a spec: [`SpecProblem`], and [`Invalid`] with the key it is about. Its own
//! module (below `error.rs`, which carries it, and `check.rs`, which finds it), so that neither
//! reaches the model registry through the other.

use crate::model_kind::ModelKind;

/// What is wrong with a spec (or a sweep list): [`crate::ExperimentError::Spec`] carries it with
/// the file and the key.
#[derive(Debug, thiserror::Error)]
pub enum SpecProblem {
    /// The file is not TOML.
    #[error("{}{}", line.map(|n| format!("line {}: ", n + 1)).unwrap_or_default(), source.message().trim())]
    Toml {
        /// The 0-based line the error points at, when it points at one.
        line: Option<usize>,
        /// toml's error.
        #[source]
        source: toml::de::Error,
    },
    /// The file is TOML of another shape: an unknown key, a wrong type, a missing key.
    #[error("{}{source}", line.map(|n| format!("line {}: ", n + 1)).unwrap_or_default())]
    Shape {
        /// The 0-based line the error points at, when it points at one.
        line: Option<usize>,
        /// What is wrong, and where.
        #[source]
        source: crate::toml_read::ReadError,
    },
    /// A key that no field of its table takes.
    #[error("unknown key")]
    UnknownKey,
    /// A list that must have entries has none.
    #[error("must not be empty")]
    Empty,
    /// A count that must be positive is 0.
    #[error("must be at least 1")]
    Zero,
    /// A probability outside [0, 1].
    #[error("must lie in [0, 1]")]
    NotAProbability,
    /// An unknown task id.
    #[error(transparent)]
    Task(#[from] rerl_envs::EnvError),
    /// RERL with K = 0.
    #[error("k must be at least 1")]
    NoRegexes,
    /// RERL's `ties` reading with K > 1 or with noise tolerance.
    #[error("ties = \"worst\" or \"best\" reads the least-cost ties of K = 1 without noise tolerance (k must be 1, noise_lambda unset)")]
    TiesNeedOneExactRegex,
    /// A model listed twice in one table.
    #[error("model {0} is listed twice")]
    ListedTwice(ModelKind),
    /// A number of bandit arms that Table 1 does not have.
    #[error("{arms} arms: between 1 and {max} (Table 1)")]
    Arms {
        /// The number asked for.
        arms: usize,
        /// Table 1's arms.
        max: usize,
    },
    /// An episode shorter than the window its label is about.
    #[error("{episode} is shorter than the labelled window (steps = {steps})")]
    ShortEpisode {
        /// `episode_steps`.
        episode: u32,
        /// `steps`.
        steps: u32,
    },
    /// A list that must increase strictly does not (the budgets of the agent figure).
    #[error("must increase strictly")]
    NotIncreasing,
    /// A count below another that it must hold (the candidates of the shown environments).
    #[error("must be at least {least} ({what})")]
    TooSmall {
        /// The least value.
        least: usize,
        /// What sets it.
        what: &'static str,
    },
    /// A ladder of fewer than two steps.
    #[error("{0} steps: a ladder has at least 2")]
    Ladder(usize),
    /// A spec without exactly one protocol table.
    #[error(
        "a spec has exactly one protocol table ([bars], [data_efficiency], [interactive], \
         [overcooked], [bandit] or [agent]); this one has {0}"
    )]
    Protocols(usize),
    /// A `figure` or `name` that cannot be a folder name.
    #[error("{0:?} is not a folder name")]
    FolderName(String),
    /// A file named twice in a sweep list.
    #[error("{0} is listed twice")]
    SpecListedTwice(String),
    /// A combined variant naming a file that is not a single-choice variant of the list.
    #[error("{variant} combines {combined}, which is not a single-choice variant of the list")]
    NotCombinable {
        /// The combined variant's spec.
        variant: String,
        /// The file it names.
        combined: String,
    },
    /// A conclusion about a claim the report does not have.
    #[error("no claim is called {claim:?} (claims: {known})")]
    NoSuchClaim {
        /// The title given.
        claim: String,
        /// The claims' titles, comma-separated.
        known: String,
    },
}

/// A failed check: the key (dotted, relative to the table checked) and what is wrong.
#[derive(Debug)]
pub struct Invalid {
    /// The key.
    pub key: String,
    /// What is wrong.
    pub problem: SpecProblem,
}

impl Invalid {
    /// `problem` at `key`.
    pub fn at(key: impl Into<String>, problem: impl Into<SpecProblem>) -> Invalid {
        Invalid {
            key: key.into(),
            problem: problem.into(),
        }
    }

    /// The same problem with its key under `table` (`table.key`).
    pub fn under(self, table: &str) -> Invalid {
        Invalid {
            key: format!("{table}.{}", self.key),
            problem: self.problem,
        }
    }
}
