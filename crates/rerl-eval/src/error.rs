//! The one error type of the crate.

/// Why a ranking metric cannot be computed from the given scores and labels.
///
/// Only [`crate::pr_curve`] and [`crate::validate`] return it; the scalar metrics
/// ([`crate::average_precision`], [`crate::pr_auc_trapezoid`], [`crate::roc_auc`]) return NaN in
/// exactly the cases where these would be errors (see the crate documentation).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// There are no scores at all.
    #[error("no scores: a ranking metric needs at least one scored example")]
    Empty,
    /// `scores` and `labels` differ in length.
    #[error("{scores} scores but {labels} labels")]
    LengthMismatch {
        /// Length of `scores`.
        scores: usize,
        /// Length of `labels`.
        labels: usize,
    },
    /// A score is NaN or infinite (scikit-learn rejects these too).
    #[error("score {index} is {value}, not a finite number")]
    NonFiniteScore {
        /// Position of the offending score.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// No label is positive, so recall (and with it the precision-recall curve) is undefined.
    #[error("none of the {n} labels is positive: recall is undefined")]
    NoPositives {
        /// Number of (all negative) labels.
        n: usize,
    },
}
