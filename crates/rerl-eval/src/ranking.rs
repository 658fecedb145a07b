//! Precision-recall curve, its two areas, and ROC-AUC.

use std::cmp::Ordering;

use crate::EvalError;

/// How many positive and negative labels a validated input holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Counts {
    /// Number of `true` labels.
    pub positives: usize,
    /// Number of `false` labels.
    pub negatives: usize,
}

/// Check `scores` and `labels` as every metric of this module does, and count the classes.
///
/// Errors: [`EvalError::Empty`], [`EvalError::LengthMismatch`], [`EvalError::NonFiniteScore`] (the
/// first one). Missing classes are not an error here; the counts let the caller see them.
pub fn validate(scores: &[f64], labels: &[bool]) -> Result<Counts, EvalError> {
    if scores.len() != labels.len() {
        return Err(EvalError::LengthMismatch {
            scores: scores.len(),
            labels: labels.len(),
        });
    }
    if scores.is_empty() {
        return Err(EvalError::Empty);
    }
    if let Some((index, &value)) = scores.iter().enumerate().find(|(_, s)| !s.is_finite()) {
        return Err(EvalError::NonFiniteScore { index, value });
    }
    let positives = labels.iter().filter(|&&l| l).count();
    Ok(Counts {
        positives,
        negatives: labels.len() - positives,
    })
}

/// A precision-recall curve in scikit-learn's layout (`precision_recall_curve`, sklearn >= 1.3,
/// `drop_intermediate=False`).
///
/// `thresholds` holds every distinct score, increasing. `precision[i]` and `recall[i]` are those
/// of predicting positive every example scoring at least `thresholds[i]`; so recall decreases
/// (weakly) along the vectors. One last point, precision 1 and recall 0, closes the curve and has
/// no threshold: `precision.len() == recall.len() == thresholds.len() + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct PrCurve {
    /// Precision at each threshold, then 1.
    pub precision: Vec<f64>,
    /// Recall at each threshold, then 0.
    pub recall: Vec<f64>,
    /// The distinct scores, increasing.
    pub thresholds: Vec<f64>,
}

impl PrCurve {
    /// The step-wise area `sum_n (R_n - R_{n+1}) P_n`: scikit-learn's
    /// `average_precision_score`, in [0, 1].
    pub fn average_precision(&self) -> f64 {
        let area: f64 = self
            .recall
            .windows(2)
            .zip(&self.precision)
            .map(|(r, p)| (r[0] - r[1]) * p)
            .sum();
        // sklearn clips the -0.0 that rounding can produce; rounding can also leave the sum one
        // unit in the last place above 1 (found by the proptest `areas_lie_in_the_unit_interval`).
        area.clamp(0.0, 1.0)
    }

    /// The trapezoidal area under precision over recall: scikit-learn's
    /// `auc(recall, precision)`.
    pub fn trapezoid_area(&self) -> f64 {
        let area: f64 = self
            .recall
            .windows(2)
            .zip(self.precision.windows(2))
            .map(|(r, p)| (r[0] - r[1]) * (p[0] + p[1]) / 2.0)
            .sum();
        // In [0, 1] but for rounding, as above.
        area.clamp(0.0, 1.0)
    }
}

/// Indices of `scores` in decreasing score order, ties in the order scikit-learn leaves them
/// (a stable ascending sort, reversed), so that reported thresholds are bit-identical to its own.
fn descending_order(scores: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..scores.len()).collect();
    // Scores are finite here, so `partial_cmp` is total; -0.0 and 0.0 tie, as in numpy.
    order.sort_by(|&a, &b| scores[a].partial_cmp(&scores[b]).unwrap_or(Ordering::Equal));
    order.reverse();
    order
}

/// The precision-recall curve of ranking by `scores` (higher = more likely positive), exactly as
/// scikit-learn's `precision_recall_curve(labels, scores)`.
///
/// One point per distinct score: tied examples enter the predicted-positive set together, so a
/// 0/1 scorer gives a curve of two thresholds. Errors: [`EvalError::Empty`],
/// [`EvalError::LengthMismatch`], [`EvalError::NonFiniteScore`], and [`EvalError::NoPositives`]
/// when no label is `true` (scikit-learn then warns and sets recall to 1; here the curve is
/// refused). All labels positive is fine: precision is 1 everywhere.
///
/// ```
/// # fn main() -> Result<(), rerl_eval::EvalError> {
/// let curve = rerl_eval::pr_curve(&[1.0, 1.0, 0.0, 0.0], &[true, false, true, false])?;
/// assert_eq!(curve.thresholds, [0.0, 1.0]);
/// assert_eq!(curve.precision, [0.5, 0.5, 1.0]);
/// assert_eq!(curve.recall, [1.0, 0.5, 0.0]);
/// # Ok(())
/// # }
/// ```
pub fn pr_curve(scores: &[f64], labels: &[bool]) -> Result<PrCurve, EvalError> {
    let counts = validate(scores, labels)?;
    if counts.positives == 0 {
        return Err(EvalError::NoPositives { n: labels.len() });
    }
    let order = descending_order(scores);
    let total_positives = counts.positives as f64;
    let mut precision = Vec::new();
    let mut recall = Vec::new();
    let mut thresholds = Vec::new();
    let mut true_positives = 0usize;
    for (k, &i) in order.iter().enumerate() {
        true_positives += usize::from(labels[i]);
        let last_of_tie = order.get(k + 1).is_none_or(|&next| scores[next] != scores[i]);
        if last_of_tie {
            let predicted = (k + 1) as f64;
            precision.push(true_positives as f64 / predicted);
            recall.push(true_positives as f64 / total_positives);
            thresholds.push(scores[i]);
        }
    }
    precision.reverse();
    recall.reverse();
    thresholds.reverse();
    precision.push(1.0);
    recall.push(0.0);
    Ok(PrCurve {
        precision,
        recall,
        thresholds,
    })
}

/// Average precision, as scikit-learn's `average_precision_score(labels, scores)`: the step-wise
/// area `sum_n (R_n - R_{n-1}) P_n` over [`pr_curve`]. This is the headline "AUC" of the paper's
/// tables.
///
/// Returns NaN exactly when [`pr_curve`] is an error: empty input, length mismatch, a non-finite
/// score, or no positive label (scikit-learn returns 0.0 there, with a warning). All tied scores
/// give the positive rate; all positives give 1.
pub fn average_precision(scores: &[f64], labels: &[bool]) -> f64 {
    pr_curve(scores, labels).map_or(f64::NAN, |c| c.average_precision())
}

/// The trapezoidal area under [`pr_curve`], as scikit-learn's `auc(recall, precision)`.
///
/// Linear interpolation between the points is optimistic for ties: all tied scores give
/// `(rate + 1) / 2`, not the positive rate. Returns NaN in the same cases as
/// [`average_precision`] (scikit-learn's `auc` of its no-positive curve is 0.5).
pub fn pr_auc_trapezoid(scores: &[f64], labels: &[bool]) -> f64 {
    pr_curve(scores, labels).map_or(f64::NAN, |c| c.trapezoid_area())
}

/// Area under the ROC curve, as the Mann-Whitney statistic: the probability that a random
/// positive scores above a random negative, ties counted half. Equal to scikit-learn's
/// `roc_auc_score(labels, scores)`.
///
/// Returns NaN when [`validate`] fails (empty input, length mismatch, a non-finite score) or when
/// either class is missing (scikit-learn also returns NaN then, with a warning). All tied scores
/// give 0.5.
pub fn roc_auc(scores: &[f64], labels: &[bool]) -> f64 {
    let Ok(counts) = validate(scores, labels) else {
        return f64::NAN;
    };
    if counts.positives == 0 || counts.negatives == 0 {
        return f64::NAN;
    }
    let mut order = descending_order(scores);
    order.reverse();
    // Sum of the (1-based, tie-averaged) ascending ranks of the positives. Ranks are
    // half-integers, so the sum is exact in f64 far beyond any realistic input.
    let mut positive_rank_sum = 0.0;
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && scores[order[end]] == scores[order[start]] {
            end += 1;
        }
        let mean_rank = (start + 1 + end) as f64 / 2.0;
        let tied_positives = order[start..end].iter().filter(|&&i| labels[i]).count();
        positive_rank_sum += mean_rank * tied_positives as f64;
        start = end;
    }
    let p = counts.positives as f64;
    let u = positive_rank_sum - p * (p + 1.0) / 2.0;
    u / (p * counts.negatives as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_culprit() {
        assert_eq!(pr_curve(&[], &[]), Err(EvalError::Empty));
        assert_eq!(
            pr_curve(&[0.1, 0.2], &[true]),
            Err(EvalError::LengthMismatch { scores: 2, labels: 1 })
        );
        let err = pr_curve(&[0.1, f64::INFINITY, f64::NAN], &[true, false, true]).unwrap_err();
        assert!(matches!(err, EvalError::NonFiniteScore { index: 1, value } if value.is_infinite()));
        assert_eq!(
            pr_curve(&[0.1, 0.2], &[false, false]),
            Err(EvalError::NoPositives { n: 2 })
        );
    }

    #[test]
    fn scalar_metrics_are_nan_when_undefined() {
        let cases: [(&[f64], &[bool]); 4] = [
            (&[], &[]),
            (&[0.1], &[true, false]),
            (&[f64::NAN, 0.2], &[true, false]),
            (&[0.3, 0.2], &[false, false]),
        ];
        for (s, l) in cases {
            assert!(average_precision(s, l).is_nan());
            assert!(pr_auc_trapezoid(s, l).is_nan());
            assert!(roc_auc(s, l).is_nan());
        }
        assert!(roc_auc(&[0.3, 0.2], &[true, true]).is_nan());
    }

    #[test]
    fn all_tied_scores() {
        let s = [0.5; 4];
        let l = [true, false, false, false];
        let c = pr_curve(&s, &l).unwrap();
        assert_eq!(c.thresholds, [0.5]);
        assert_eq!(c.precision, [0.25, 1.0]);
        assert_eq!(c.recall, [1.0, 0.0]);
        assert_eq!(average_precision(&s, &l), 0.25);
        assert_eq!(pr_auc_trapezoid(&s, &l), 0.625);
        assert_eq!(roc_auc(&s, &l), 0.5);
    }

    #[test]
    fn all_positive_labels() {
        let s = [0.1, 0.7, 0.3];
        let l = [true; 3];
        let c = pr_curve(&s, &l).unwrap();
        assert_eq!(c.precision, [1.0; 4]);
        assert_eq!(c.recall, [1.0, 2.0 / 3.0, 1.0 / 3.0, 0.0]);
        assert_eq!(average_precision(&s, &l), 1.0);
        assert_eq!(pr_auc_trapezoid(&s, &l), 1.0);
    }

    #[test]
    fn binary_scores_as_rerl_with_k1() {
        // Regex accepts 2 of 3 positives and 1 of 5 negatives.
        let s = [1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        let l = [true, true, true, false, false, false, false, false];
        let c = pr_curve(&s, &l).unwrap();
        assert_eq!(c.thresholds, [0.0, 1.0]);
        assert_eq!(c.precision, [3.0 / 8.0, 2.0 / 3.0, 1.0]);
        // (1 - 2/3) * 3/8 + (2/3) * (2/3)
        let expected = (1.0 - 2.0 / 3.0) * (3.0 / 8.0) + (2.0 / 3.0) * (2.0 / 3.0);
        assert!((average_precision(&s, &l) - expected).abs() < 1e-15);
        // Positives beat 4 of 5 negatives when accepted; ties count half.
        let expected_roc = (2.0 * (4.0 + 0.5) + 1.0 * (4.0 * 0.5)) / 15.0;
        assert!((roc_auc(&s, &l) - expected_roc).abs() < 1e-15);
    }

    #[test]
    fn negative_zero_ties_with_zero() {
        let c = pr_curve(&[0.0, -0.0, 1.0], &[true, false, true]).unwrap();
        assert_eq!(c.thresholds.len(), 2);
        assert_eq!(roc_auc(&[0.0, -0.0], &[true, false]), 0.5);
    }
}
