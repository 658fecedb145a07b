//! Means with 95% Student t confidence intervals.

use crate::student_t_quantile;

/// A sample mean with its two-sided 95% confidence interval (Student t, `n - 1` degrees of
/// freedom, sample standard deviation with the `n - 1` denominator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanCi {
    /// Sample mean; NaN when `n == 0`.
    pub mean: f64,
    /// `t_{0.975, n-1} * s / sqrt(n)`; NaN when `n < 2` (no spread can be estimated).
    pub half_width: f64,
    /// `mean - half_width`.
    pub lower: f64,
    /// `mean + half_width`.
    pub upper: f64,
    /// Number of values.
    pub n: usize,
}

/// Mean and 95% confidence interval of `values`, as
/// `scipy.stats.t.interval(0.95, n - 1, loc=mean, scale=sem)`.
///
/// `n = 0` gives NaN everywhere; `n = 1` gives the value as mean and NaN for the half-width and
/// bounds (one run says nothing about spread; NaN leaves the band out of a plot instead of
/// drawing a false zero-width one). Identical values give half-width 0. NaN or infinite values
/// propagate into the result, as IEEE arithmetic does.
///
/// ```
/// let ci = rerl_eval::mean_ci95(&[1.0, 2.0, 3.0]);
/// assert_eq!(ci.mean, 2.0);
/// // t_{0.975, 2} * 1 / sqrt(3)
/// assert!((ci.half_width - 2.484_137_711_750_330_3).abs() < 1e-12);
/// ```
pub fn mean_ci95(values: &[f64]) -> MeanCi {
    let n = values.len();
    if n == 0 {
        return MeanCi {
            mean: f64::NAN,
            half_width: f64::NAN,
            lower: f64::NAN,
            upper: f64::NAN,
            n,
        };
    }
    let count = n as f64;
    let mean = values.iter().sum::<f64>() / count;
    let half_width = if n < 2 {
        f64::NAN
    } else {
        // Two passes: the textbook one-pass formula cancels catastrophically.
        let variance = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (count - 1.0);
        student_t_quantile(0.975, count - 1.0) * (variance / count).sqrt()
    };
    MeanCi {
        mean,
        half_width,
        lower: mean - half_width,
        upper: mean + half_width,
        n,
    }
}

/// [`mean_ci95`] at each index across runs: element `i` summarises `runs[r][i]` over the runs
/// long enough to have an index `i` (its `n` says how many). The result is as long as the
/// longest run; an empty slice gives an empty vector.
pub fn mean_ci95_per_index(runs: &[Vec<f64>]) -> Vec<MeanCi> {
    let len = runs.iter().map(Vec::len).max().unwrap_or(0);
    let mut column = Vec::with_capacity(runs.len());
    (0..len)
        .map(|i| {
            column.clear();
            column.extend(runs.iter().filter_map(|run| run.get(i)));
            mean_ci95(&column)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_samples() {
        let empty = mean_ci95(&[]);
        assert!(empty.mean.is_nan() && empty.half_width.is_nan() && empty.n == 0);
        let one = mean_ci95(&[4.5]);
        assert_eq!((one.mean, one.n), (4.5, 1));
        assert!(one.half_width.is_nan() && one.lower.is_nan() && one.upper.is_nan());
        let same = mean_ci95(&[2.0; 5]);
        assert_eq!(
            (same.mean, same.half_width, same.lower, same.upper),
            (2.0, 0.0, 2.0, 2.0)
        );
    }

    #[test]
    fn matches_scipy_interval() {
        // scipy.stats.t.interval(0.95, 4, loc=np.mean(v), scale=scipy.stats.sem(v)) for
        // v = [0.2, 0.5, 0.1, 0.9, 0.4]: (0.03328594544517827, 0.8067140545548218)
        let ci = mean_ci95(&[0.2, 0.5, 0.1, 0.9, 0.4]);
        assert!((ci.mean - 0.42).abs() < 1e-15);
        assert!((ci.lower - 0.033_285_945_445_178_27).abs() < 1e-12, "{ci:?}");
        assert!((ci.upper - 0.806_714_054_554_821_8).abs() < 1e-12, "{ci:?}");
    }

    #[test]
    fn per_index_uses_the_runs_that_reach_it() {
        let runs = vec![vec![1.0, 2.0, 5.0], vec![3.0, 4.0]];
        let cis = mean_ci95_per_index(&runs);
        assert_eq!(cis.len(), 3);
        assert_eq!((cis[0].mean, cis[0].n), (2.0, 2));
        assert_eq!((cis[1].mean, cis[1].n), (3.0, 2));
        assert_eq!((cis[2].mean, cis[2].n), (5.0, 1));
        assert!(mean_ci95_per_index(&[]).is_empty());
    }
}
