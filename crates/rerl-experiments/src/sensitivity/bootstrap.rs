//! The paired intervals: a seeded bootstrap that resamples clusters (the training environments
//! or runs whose values share one fitted model, so are not independent of each other).

use serde::Deserialize;

use crate::seed::{derive_seed, mix};

/// `[bootstrap]` of `experiments/sensitivity.toml`: how the intervals are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BootstrapSpec {
    /// Replicates per interval.
    #[serde(default = "default_replicates")]
    pub replicates: usize,
    /// The seed every interval's generator is derived from (with the claim, reading, unit and
    /// group named in the key, so that adding a reading moves no other interval).
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_replicates() -> usize {
    2000
}

fn default_seed() -> u64 {
    20_210_000
}

impl Default for BootstrapSpec {
    fn default() -> Self {
        BootstrapSpec {
            replicates: default_replicates(),
            seed: default_seed(),
        }
    }
}

/// SplitMix64, whose output function is the cell seeds' finaliser: short enough that a reader's
/// script reproduces every draw (`scripts/check_sensitivity.py`).
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix(self.0)
    }

    /// Uniform in `0..n` (the high half of a 128-bit product: no modulo bias to speak of).
    fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }
}

/// A difference of means with its 95% bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    pub mean: f64,
    pub lo: f64,
    pub hi: f64,
}

/// A cluster's values: their sum and their count.
pub(super) type Cluster = (f64, usize);

fn mean_of(clusters: &[Cluster]) -> f64 {
    let (s, n) = clusters
        .iter()
        .fold((0.0, 0), |(s, n), &(cs, cn)| (s + cs, n + cn));
    s / n as f64
}

/// The mean of one resample of `clusters` (as many draws as clusters, with replacement).
fn resample(clusters: &[Cluster], rng: &mut SplitMix) -> f64 {
    let (mut s, mut n) = (0.0, 0);
    for _ in 0..clusters.len() {
        let (cs, cn) = clusters[rng.below(clusters.len())];
        s += cs;
        n += cn;
    }
    s / n as f64
}

/// The mean of `ours` minus the mean of `theirs` (none: `ours` are already paired
/// differences), with the 2.5% and 97.5% percentiles of `spec.replicates` resamples; each
/// replicate resamples `ours`' clusters, then `theirs`' independently. The generator is seeded
/// from `spec.seed` and `key`. `None` without a cluster on either side.
pub(super) fn interval(
    ours: &[Cluster],
    theirs: Option<&[Cluster]>,
    spec: &BootstrapSpec,
    key: &str,
) -> Option<Interval> {
    if ours.is_empty() || theirs.is_some_and(<[Cluster]>::is_empty) || spec.replicates == 0 {
        return None;
    }
    let mut rng = SplitMix(derive_seed(spec.seed, key));
    let offset = theirs.map_or(0.0, mean_of);
    let mut stats: Vec<f64> = (0..spec.replicates)
        .map(|_| {
            let ours = resample(ours, &mut rng);
            ours - theirs.map_or(0.0, |t| resample(t, &mut rng))
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    let b = stats.len() as f64;
    Some(Interval {
        mean: mean_of(ours) - offset,
        lo: stats[(b * 0.025).floor() as usize],
        hi: stats[((b * 0.975).ceil() as usize).saturating_sub(1)],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Clusters of `per` values drawn around `centre` by a seeded generator.
    fn clusters(centre: f64, spread: f64, count: usize, per: usize, seed: u64) -> Vec<Cluster> {
        let mut rng = SplitMix(seed);
        (0..count)
            .map(|_| {
                let s: f64 = (0..per)
                    .map(|_| centre + spread * (rng.next_u64() as f64 / u64::MAX as f64 - 0.5))
                    .sum();
                (s, per)
            })
            .collect()
    }

    #[test]
    fn the_generator_is_splitmix64() {
        // Golden values of SplitMix64 from seed 0 (Vigna's reference implementation).
        let mut rng = SplitMix(0);
        assert_eq!(rng.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(rng.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        let mut rng = SplitMix(7);
        assert!((0..1000).all(|_| rng.below(3) < 3));
    }

    #[test]
    fn seeded_and_reproducible() {
        let spec = BootstrapSpec::default();
        let ours = clusters(0.1, 1.0, 8, 4, 1);
        let a = interval(&ours, None, &spec, "fig2 crafting/paper/c1 2N=6");
        assert_eq!(a, interval(&ours, None, &spec, "fig2 crafting/paper/c1 2N=6"));
        assert_ne!(a, interval(&ours, None, &spec, "fig2 crafting/paper/c1 2N=10"));
        let other = BootstrapSpec { seed: 1, ..spec };
        assert_ne!(a, interval(&ours, None, &other, "fig2 crafting/paper/c1 2N=6"));
    }

    #[test]
    fn a_clear_difference_excludes_zero_and_noise_does_not() {
        let spec = BootstrapSpec::default();
        let clear = interval(&clusters(0.3, 0.2, 8, 4, 2), None, &spec, "clear").unwrap();
        assert!(
            clear.lo > 0.0 && clear.lo <= clear.mean && clear.mean <= clear.hi,
            "{clear:?}"
        );
        let noise = interval(&clusters(0.0, 1.0, 8, 4, 3), None, &spec, "noise").unwrap();
        assert!(noise.lo < 0.0 && noise.hi > 0.0, "{noise:?}");
        // Unpaired: two samples around the same centre, then one shifted well clear of it.
        let a = clusters(0.5, 0.4, 8, 1, 4);
        let same = interval(&a, Some(clusters(0.5, 0.4, 8, 4, 5).as_slice()), &spec, "same").unwrap();
        assert!(same.lo < 0.0 && same.hi > 0.0, "{same:?}");
        let low = interval(&a, Some(clusters(0.1, 0.1, 8, 4, 6).as_slice()), &spec, "low").unwrap();
        assert!(low.lo > 0.0, "{low:?}");
        assert_eq!(interval(&[], None, &spec, "none"), None);
    }

    #[test]
    fn one_cluster_has_a_point_interval() {
        // Resampling one cluster always draws it: no spread to measure.
        let i = interval(&[(1.5, 3)], None, &BootstrapSpec::default(), "one").unwrap();
        assert_eq!((i.mean, i.lo, i.hi), (0.5, 0.5, 0.5));
    }
}
