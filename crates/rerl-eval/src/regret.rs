//! Regret curves for the contextual bandit (paper, appendix A and Figure 6).

use crate::{mean_ci95_per_index, MeanCi};

/// Mean of `values` over consecutive windows of `m` rounds: element `n` is
/// `(1/m) * sum_{t = mn}^{m(n+1) - 1} values[t]`, the paper's averaged regret over a period
/// (appendix A writes the upper bound as `m(n+1)`, which would count a round twice; the windows
/// here are disjoint).
///
/// A last partial window (fewer than `m` rounds) is dropped, so every element averages exactly
/// `m` rounds and curves of different runs line up. `m = 0` gives an empty vector.
///
/// ```
/// assert_eq!(rerl_eval::windowed_average(&[1.0, 3.0, 2.0, 4.0, 9.0], 2), [2.0, 3.0]);
/// ```
pub fn windowed_average(values: &[f64], m: usize) -> Vec<f64> {
    if m == 0 {
        return Vec::new();
    }
    values
        .chunks_exact(m)
        .map(|window| window.iter().sum::<f64>() / m as f64)
        .collect()
}

/// Running sum of per-round regret: element `t` is the regret accumulated over rounds `0..=t`.
pub fn cumulative_regret(per_round: &[f64]) -> Vec<f64> {
    per_round
        .iter()
        .scan(0.0, |total, r| {
            *total += r;
            Some(*total)
        })
        .collect()
}

/// Figure 6's curve: [`windowed_average`] of each run's per-round regret with window `m`, then
/// [`mean_ci95_per_index`] across runs (mean and 95% band per window).
pub fn windowed_mean_ci95(runs: &[Vec<f64>], m: usize) -> Vec<MeanCi> {
    let windowed: Vec<Vec<f64>> = runs.iter().map(|run| windowed_average(run, m)).collect();
    mean_ci95_per_index(&windowed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows() {
        assert!(windowed_average(&[1.0, 2.0], 0).is_empty());
        assert!(windowed_average(&[1.0, 2.0], 3).is_empty());
        assert_eq!(windowed_average(&[1.0, 2.0, 3.0], 1), [1.0, 2.0, 3.0]);
        assert_eq!(
            windowed_average(&[0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 5.0], 3),
            [2.0 / 3.0, 1.0]
        );
    }

    #[test]
    fn cumulative() {
        assert_eq!(cumulative_regret(&[1.0, 0.0, 2.0]), [1.0, 1.0, 3.0]);
        assert!(cumulative_regret(&[]).is_empty());
    }

    #[test]
    fn windowed_band() {
        let runs = vec![vec![1.0, 1.0, 0.0, 0.0], vec![0.0, 0.0, 0.0, 1.0]];
        let band = windowed_mean_ci95(&runs, 2);
        assert_eq!(band.len(), 2);
        assert_eq!((band[0].mean, band[0].n), (0.5, 2));
        assert_eq!(band[1].mean, 0.25);
    }
}
