//! The crate's one error type.

use rerl_reward::RewardError;

/// Everything that can go wrong in `rerl-baselines`; each variant names its culprit.
#[derive(Debug, thiserror::Error)]
pub enum BaselineError {
    /// `fit` was given no labelled trajectory.
    #[error("{model}: no training data")]
    EmptyData {
        /// The model's name.
        model: String,
    },
    /// A trajectory uses a symbol outside the model's vocabulary.
    #[error("{model}: {source}")]
    Vocabulary {
        /// The model's name.
        model: String,
        /// The alphabet check that failed (names the symbol, its position and the string).
        #[source]
        source: rerl_lang::LangError,
    },
    /// A bandit context is longer than the padded length the encoder was built for.
    #[error("{model}: context {context:?} has {len} symbols, more than the padded length {max_len}")]
    ContextTooLong {
        /// The model's name.
        model: String,
        /// The context string.
        context: String,
        /// Its length.
        len: usize,
        /// The encoder's padded length.
        max_len: usize,
    },
    /// `score` was called before `fit`.
    #[error("{model}: score called before fit")]
    NotFitted {
        /// The model's name.
        model: String,
    },
    /// candle failed (tensor construction, autograd, safetensors I/O).
    #[error("{model}: candle: {source}")]
    Candle {
        /// The model's name.
        model: String,
        /// candle's error.
        #[source]
        source: candle_core::Error,
    },
    /// A loaded parameter file does not fit the model (missing tensor, wrong shape).
    #[error("{model}: parameter {name}: expected shape {expected:?}, found {found:?}")]
    ParameterShape {
        /// The model's name.
        model: String,
        /// The tensor's name in the `VarMap`.
        name: String,
        /// The shape the model needs.
        expected: Vec<usize>,
        /// The shape found.
        found: Vec<usize>,
    },
    /// smartcore refused to fit or predict.
    #[error("{model}: smartcore: {reason}")]
    Smartcore {
        /// The model's name.
        model: String,
        /// smartcore's message.
        reason: String,
    },
    /// A configuration value is out of range.
    #[error("{model}: bad configuration: {reason}")]
    Config {
        /// The model's name.
        model: String,
        /// What is wrong.
        reason: String,
    },
}

impl BaselineError {
    pub(crate) fn candle(model: &str) -> impl FnOnce(candle_core::Error) -> BaselineError + '_ {
        move |source| BaselineError::Candle {
            model: model.to_string(),
            source,
        }
    }
}

/// The reward-model trait has two error variants; everything but "not fitted" becomes a `Fit`
/// error whose source is this crate's error (which names the culprit).
impl From<BaselineError> for RewardError {
    fn from(err: BaselineError) -> Self {
        match err {
            BaselineError::NotFitted { model } => RewardError::NotFitted { model },
            other => {
                let model = other.model().to_string();
                RewardError::fit(model, other)
            }
        }
    }
}

impl BaselineError {
    /// The name of the model the error is about.
    pub fn model(&self) -> &str {
        match self {
            BaselineError::EmptyData { model }
            | BaselineError::Vocabulary { model, .. }
            | BaselineError::ContextTooLong { model, .. }
            | BaselineError::NotFitted { model }
            | BaselineError::Candle { model, .. }
            | BaselineError::ParameterShape { model, .. }
            | BaselineError::Smartcore { model, .. }
            | BaselineError::Config { model, .. } => model,
        }
    }
}
