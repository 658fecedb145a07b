//! Golden values from scikit-learn and scipy.
//!
//! `tests/golden/sklearn.json` is the output of `crates/rerl-eval/scripts/golden_sklearn.py`
//! (run by hand; its `generated_by` names the versions). Floats were written with Python's
//! `repr`, so each number is the exact f64 scikit-learn computed (serde_json reads it back to
//! within an ulp, far inside the tolerances). `null` marks a value rerl-eval defines as undefined
//! (NaN); the case's `sklearn_notes` keep scikit-learn's own answer there.

use std::sync::LazyLock;

use rerl_eval::{average_precision, pr_auc_trapezoid, pr_curve, roc_auc, student_t_quantile};
use serde::Deserialize;

#[derive(Deserialize)]
struct Golden {
    cases: Vec<Case>,
    curves: Vec<CurveCase>,
    /// `scipy.stats.t.ppf(0.975, df)`: (df, quantile).
    t975: Vec<(f64, f64)>,
    /// `scipy.stats.t.ppf(p, df)` at other points: (p, df, quantile).
    t_other: Vec<(f64, f64, f64)>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    scores: Vec<f64>,
    labels: Vec<bool>,
    #[serde(deserialize_with = "nan_if_null")]
    average_precision: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pr_auc_trapezoid: f64,
    #[serde(deserialize_with = "nan_if_null")]
    roc_auc: f64,
}

#[derive(Deserialize)]
struct CurveCase {
    name: String,
    scores: Vec<f64>,
    labels: Vec<bool>,
    precision: Vec<f64>,
    recall: Vec<f64>,
    thresholds: Vec<f64>,
}

/// JSON has no NaN: the script writes an undefined value as `null`.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

static GOLDEN: LazyLock<Golden> = LazyLock::new(|| {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/sklearn.json");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
});

fn close(ours: f64, expected: f64, tolerance: f64) -> bool {
    if expected.is_nan() {
        ours.is_nan()
    } else {
        (ours - expected).abs() <= tolerance
    }
}

fn check_slice(case: &str, what: &str, ours: &[f64], expected: &[f64]) {
    assert_eq!(ours.len(), expected.len(), "{case}: {what} length");
    for (i, (o, e)) in ours.iter().zip(expected).enumerate() {
        assert!(close(*o, *e, 1e-12), "{case}: {what}[{i}] ours {o} sklearn {e}");
    }
}

#[test]
fn scalar_metrics_match_sklearn() {
    assert!(GOLDEN.cases.len() >= 30);
    let mut table = String::from("case | metric | ours | sklearn | |diff|\n");
    for case in &GOLDEN.cases {
        let ours = [
            (
                "average_precision",
                average_precision(&case.scores, &case.labels),
                case.average_precision,
            ),
            (
                "pr_auc_trapezoid",
                pr_auc_trapezoid(&case.scores, &case.labels),
                case.pr_auc_trapezoid,
            ),
            ("roc_auc", roc_auc(&case.scores, &case.labels), case.roc_auc),
        ];
        for (metric, got, expected) in ours {
            table.push_str(&format!(
                "{} | {metric} | {got:.17} | {expected:.17} | {:.1e}\n",
                case.name,
                (got - expected).abs()
            ));
            assert!(
                close(got, expected, 1e-12),
                "{}: {metric} ours {got} sklearn {expected}",
                case.name
            );
        }
    }
    // Shown with `cargo test -p rerl-eval --test golden -- --nocapture`.
    println!("{table}");
}

#[test]
fn pr_curves_match_sklearn() {
    assert!(!GOLDEN.curves.is_empty());
    for case in &GOLDEN.curves {
        let curve = pr_curve(&case.scores, &case.labels).expect("golden curves have a positive");
        check_slice(&case.name, "precision", &curve.precision, &case.precision);
        check_slice(&case.name, "recall", &curve.recall, &case.recall);
        check_slice(&case.name, "thresholds", &curve.thresholds, &case.thresholds);
    }
}

#[test]
fn t_quantile_975_matches_scipy() {
    assert_eq!(GOLDEN.t975.len(), 42);
    for &(df, expected) in &GOLDEN.t975 {
        let got = student_t_quantile(0.975, df);
        assert!(
            (got - expected).abs() <= 1e-12 * expected.abs(),
            "df {df}: ours {got} scipy {expected}"
        );
    }
}

#[test]
fn t_quantile_matches_scipy_elsewhere() {
    assert_eq!(GOLDEN.t_other.len(), 64);
    for &(p, df, expected) in &GOLDEN.t_other {
        let got = student_t_quantile(p, df);
        // At df = 1e6 the continued fraction runs close to its switch point and keeps about 11
        // digits; confidence intervals over runs never get there.
        let tolerance = if df > 1e3 { 1e-10 } else { 1e-12 };
        assert!(
            (got - expected).abs() <= tolerance * expected.abs(),
            "p {p} df {df}: ours {got} scipy {expected}"
        );
    }
}
