//! Invariants of the ranking metrics, over random scores and labels.

use proptest::prelude::*;
use rerl_eval::{average_precision, mean_ci95, pr_auc_trapezoid, pr_curve, roc_auc};

/// Scores and labels of equal length with at least one positive. Half of the cases draw scores
/// from a few integers, so ties are common, as with RERL's 0/1 scores.
fn scored() -> impl Strategy<Value = (Vec<f64>, Vec<bool>)> {
    (1usize..40).prop_flat_map(|n| {
        let scores = prop_oneof![
            prop::collection::vec((0i32..6).prop_map(f64::from), n),
            prop::collection::vec(-1e3..1e3f64, n),
        ];
        let labels = prop::collection::vec(any::<bool>(), n).prop_map(|mut l| {
            l[0] = true;
            l
        });
        (scores, labels)
    })
}

/// Strictly increasing maps that stay strictly increasing in f64 on the scores drawn above.
fn increasing(kind: u8, x: f64) -> f64 {
    match kind {
        0 => 3.0 * x + 7.0,
        1 => (x / 100.0).exp(),
        2 => x * x * x + x,
        _ => (x / 1e3).atan(),
    }
}

proptest! {
    #[test]
    fn areas_lie_in_the_unit_interval((scores, labels) in scored()) {
        let ap = average_precision(&scores, &labels);
        let trapezoid = pr_auc_trapezoid(&scores, &labels);
        prop_assert!((0.0..=1.0).contains(&ap), "ap {ap}");
        prop_assert!((0.0..=1.0).contains(&trapezoid), "trapezoid {trapezoid}");
        let roc = roc_auc(&scores, &labels);
        prop_assert!(roc.is_nan() == labels.iter().all(|&l| l));
        prop_assert!(roc.is_nan() || (0.0..=1.0).contains(&roc), "roc {roc}");
    }

    #[test]
    fn curve_is_well_formed((scores, labels) in scored()) {
        let curve = pr_curve(&scores, &labels).unwrap();
        prop_assert_eq!(curve.precision.len(), curve.thresholds.len() + 1);
        prop_assert_eq!(curve.recall.len(), curve.thresholds.len() + 1);
        prop_assert!(curve.thresholds.windows(2).all(|t| t[0] < t[1]));
        prop_assert!(curve.recall.windows(2).all(|r| r[0] >= r[1]));
        prop_assert_eq!(curve.recall[0], 1.0);
        prop_assert_eq!(curve.recall.last().copied(), Some(0.0));
        prop_assert_eq!(curve.precision.last().copied(), Some(1.0));
    }

    #[test]
    fn metrics_depend_only_on_the_ranking((scores, labels) in scored(), kind in 0u8..4) {
        let transformed: Vec<f64> = scores.iter().map(|&x| increasing(kind, x)).collect();
        let before = pr_curve(&scores, &labels).unwrap();
        let after = pr_curve(&transformed, &labels).unwrap();
        prop_assert_eq!(&before.precision, &after.precision);
        prop_assert_eq!(&before.recall, &after.recall);
        prop_assert_eq!(average_precision(&scores, &labels), average_precision(&transformed, &labels));
        let (roc_before, roc_after) = (roc_auc(&scores, &labels), roc_auc(&transformed, &labels));
        prop_assert!(roc_before == roc_after || (roc_before.is_nan() && roc_after.is_nan()));
    }

    #[test]
    fn perfect_ranking_scores_one(labels in prop::collection::vec(any::<bool>(), 1..40)) {
        prop_assume!(labels.iter().any(|&l| l));
        // Positives above negatives, ties inside each class.
        let scores: Vec<f64> = labels.iter().map(|&l| if l { 1.0 } else { 0.0 }).collect();
        prop_assert_eq!(average_precision(&scores, &labels), 1.0);
        prop_assert_eq!(pr_auc_trapezoid(&scores, &labels), 1.0);
        if labels.iter().any(|&l| !l) {
            prop_assert_eq!(roc_auc(&scores, &labels), 1.0);
        }
    }

    #[test]
    fn reversing_scores_complements_roc_auc((scores, labels) in scored()) {
        prop_assume!(labels.iter().any(|&l| !l));
        let reversed: Vec<f64> = scores.iter().map(|x| -x).collect();
        let sum = roc_auc(&scores, &labels) + roc_auc(&reversed, &labels);
        prop_assert!((sum - 1.0).abs() < 1e-12, "sum {sum}");
    }

    #[test]
    fn roc_auc_counts_pairs((scores, labels) in scored()) {
        prop_assume!(labels.iter().any(|&l| !l));
        let (mut wins, mut pairs) = (0.0, 0.0);
        for (i, &si) in scores.iter().enumerate().filter(|&(i, _)| labels[i]) {
            for (_, &sj) in scores.iter().enumerate().filter(|&(j, _)| !labels[j] && j != i) {
                pairs += 1.0;
                wins += if si > sj { 1.0 } else if si == sj { 0.5 } else { 0.0 };
            }
        }
        prop_assert!((roc_auc(&scores, &labels) - wins / pairs).abs() < 1e-12);
    }

    #[test]
    fn interval_brackets_the_mean(values in prop::collection::vec(-1e3..1e3f64, 2..30)) {
        let ci = mean_ci95(&values);
        prop_assert!(ci.half_width >= 0.0);
        prop_assert!(ci.lower <= ci.mean && ci.mean <= ci.upper);
        prop_assert_eq!(ci.n, values.len());
    }
}

/// The case the proptest found (AP summed to 1.0000000000000002 before the areas were clamped).
#[test]
fn rounding_leaves_the_areas_at_most_one() {
    let scores = [
        0.0,
        -737.1299595573814,
        -494.1308476017759,
        877.4243474495465,
        -103.5319744748111,
        172.72325764573284,
        -25.22972008761639,
        -785.0401993347334,
        -533.6907373955505,
        -289.42597206099583,
    ];
    let labels = [true, true, true, true, true, true, true, false, true, true];
    assert!(average_precision(&scores, &labels) <= 1.0);
    assert!(pr_auc_trapezoid(&scores, &labels) <= 1.0);
}
