//! Demonstration sampling, exactly as appendix B.4 describes it.
//!
//! From a seed: draw a training environment; if none of its trajectories is positive, draw
//! another (B.4 case 1). From its trajectories take `N` positives and `N` negatives, uniformly
//! without replacement. With only `N' < N` positives, take all `N'` and `2N - N'` negatives (B.4
//! case 2), so that there are `2N` demonstrations in all; when the environment has no more than
//! `2N` trajectories, take them all (B.4, last paragraph).
//!
//! One case the paper leaves open, decided here the same way: with only `M < N` negatives, take
//! all `M` and `2N - M` positives.
//!
//! [`sample_demos_with`] takes [`DemoOptions`]: the worlds' options, and whether an environment
//! without a positive is redrawn ([`Resample`]; a test environment is drawn the same way, with
//! `n = 0`).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::EnvError;
use crate::gridworld::GridWorld;
use crate::tasks::Task;
use crate::world::{World, WorldKind, WorldOptions};

/// Environments [`sample_demos`] draws before it gives up on finding a positive.
pub const MAX_ENV_TRIES: usize = 10_000;

/// Whether an environment without a positive trajectory is replaced by the next one of the
/// seed's stream.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Resample {
    /// Draw until an environment has a positive (appendix B.4 for training environments; the
    /// default, and how the committed records drew test environments too).
    #[default]
    UntilPositive,
    /// Keep the first environment drawn, positive or not (its demonstrations are then all
    /// negative, and a test environment's precision-recall area is undefined).
    Never,
}

/// How demonstrations (and test environments) are drawn: the worlds' options and the
/// resampling rule. `Default` is [`sample_demos`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemoOptions {
    /// The worlds' options.
    pub world: WorldOptions,
    /// Whether an environment without a positive is redrawn.
    pub resample: Resample,
}

/// A labelled demonstration.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Demo {
    /// The trajectory string.
    pub trajectory: String,
    /// True when it fulfils the intent.
    pub positive: bool,
}

/// The demonstrations of one run and the training environment they come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Demos {
    /// The seed of the training environment ([`World::sample_with`] and the options rebuild it).
    pub env_seed: u64,
    /// How many environments were drawn (1 when the first had a positive).
    pub tries: usize,
    /// The training environment.
    pub world: World,
    /// Positives first, then negatives, each in sampled order.
    pub demos: Vec<Demo>,
}

impl Demos {
    /// The positive trajectories.
    pub fn positives(&self) -> impl Iterator<Item = &str> {
        self.demos
            .iter()
            .filter(|d| d.positive)
            .map(|d| d.trajectory.as_str())
    }

    /// The negative trajectories.
    pub fn negatives(&self) -> impl Iterator<Item = &str> {
        self.demos
            .iter()
            .filter(|d| !d.positive)
            .map(|d| d.trajectory.as_str())
    }
}

/// Samples the demonstrations of `task` with `n` per label from the training environment drawn
/// from `seed`: environment seeds are successive `u64`s of a ChaCha8 stream seeded with `seed`,
/// and the same stream then picks the demonstrations.
///
/// ```
/// use rerl_envs::{sample_demos, Task};
/// let demos = sample_demos(Task::get("c5")?, 3, 42)?;
/// assert_eq!(demos.demos.len(), 6);
/// assert!(demos.positives().all(|t| Task::get("c5").unwrap().label(t)));
/// assert_eq!(demos, sample_demos(Task::get("c5")?, 3, 42)?);
/// # Ok::<(), rerl_envs::EnvError>(())
/// ```
pub fn sample_demos(task: &Task, n: usize, seed: u64) -> Result<Demos, EnvError> {
    sample_demos_with(task, n, seed, &DemoOptions::default())
}

/// [`sample_demos`] under `options`: the same environment seeds, each environment built with
/// `options.world`, redrawn or not as `options.resample` says.
///
/// ```
/// use rerl_envs::{sample_demos_with, DemoOptions, GridWorld, Resample, Task};
/// let f2 = Task::get("f2")?; // needs a large blue object
/// let first = DemoOptions { resample: Resample::Never, ..DemoOptions::default() };
/// let demos = sample_demos_with(f2, 3, 2, &first)?;
/// assert_eq!(demos.tries, 1);
/// # Ok::<(), rerl_envs::EnvError>(())
/// ```
pub fn sample_demos_with(task: &Task, n: usize, seed: u64, options: &DemoOptions) -> Result<Demos, EnvError> {
    sample_labelled(task.world, |t| task.label(t), n, seed, options, MAX_ENV_TRIES).map_err(|e| match e {
        EnvError::NoPositive { tries, .. } => EnvError::NoPositive {
            task: task.id.to_string(),
            tries,
        },
        other => other,
    })
}

/// [`sample_demos`] for any labelling of the trajectories of world `kind`, drawing at most
/// `max_tries` environments.
pub fn sample_demos_in(
    kind: WorldKind,
    label: impl Fn(&str) -> bool,
    n: usize,
    seed: u64,
    max_tries: usize,
) -> Result<Demos, EnvError> {
    sample_labelled(kind, label, n, seed, &DemoOptions::default(), max_tries)
}

/// [`sample_demos_with`] for any labelling of the trajectories of world `kind`, drawing at most
/// `max_tries` environments.
pub fn sample_labelled(
    kind: WorldKind,
    label: impl Fn(&str) -> bool,
    n: usize,
    seed: u64,
    options: &DemoOptions,
    max_tries: usize,
) -> Result<Demos, EnvError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for tries in 1..=max_tries {
        let env_seed: u64 = rng.random();
        let world = World::sample_with(kind, env_seed, &options.world)?;
        let trajectories = world.trajectories();
        if options.resample == Resample::UntilPositive && !trajectories.iter().any(|t| label(t)) {
            continue;
        }
        let demos = select_demos(&trajectories, &label, n, &mut rng);
        return Ok(Demos {
            env_seed,
            tries,
            world,
            demos,
        });
    }
    Err(EnvError::NoPositive {
        task: "(custom label)".into(),
        tries: max_tries,
    })
}

/// The B.4 selection from one environment's `trajectories`: `n` positives and `n` negatives
/// without replacement, topped up from the other label when one label has fewer than `n`, all of
/// them when there are at most `2n`. Positives first, then negatives, each in sampled order.
pub fn select_demos<R: Rng>(
    trajectories: &[String],
    label: impl Fn(&str) -> bool,
    n: usize,
    rng: &mut R,
) -> Vec<Demo> {
    let (pos, neg): (Vec<&String>, Vec<&String>) = trajectories.iter().partition(|t| label(t.as_str()));
    let total = 2 * n;
    let (take_pos, take_neg) = if pos.len() + neg.len() <= total {
        (pos.len(), neg.len())
    } else if pos.len() < n {
        (pos.len(), total - pos.len())
    } else if neg.len() < n {
        (total - neg.len(), neg.len())
    } else {
        (n, n)
    };
    let mut out = Vec::with_capacity(take_pos + take_neg);
    for (group, take, positive) in [(&pos, take_pos, true), (&neg, take_neg, false)] {
        for i in rand::seq::index::sample(rng, group.len(), take) {
            out.push(Demo {
                trajectory: group[i].clone(),
                positive,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(n: usize, prefix: &str) -> Vec<String> {
        (0..n).map(|i| format!("{prefix}{i}")).collect()
    }

    fn counts(demos: &[Demo]) -> (usize, usize) {
        let p = demos.iter().filter(|d| d.positive).count();
        (p, demos.len() - p)
    }

    fn pool(p: usize, q: usize) -> Vec<String> {
        let mut all = strings(p, "p");
        all.extend(strings(q, "q"));
        all
    }

    fn is_pos(t: &str) -> bool {
        t.starts_with('p')
    }

    #[test]
    fn n_and_n_when_plenty() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let d = select_demos(&pool(10, 10), is_pos, 3, &mut rng);
        assert_eq!(counts(&d), (3, 3));
        assert!(d.iter().all(|x| x.positive == is_pos(&x.trajectory)));
    }

    #[test]
    fn few_positives_are_topped_up_with_negatives() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let d = select_demos(&pool(2, 10), is_pos, 5, &mut rng);
        assert_eq!(counts(&d), (2, 8));
        let d = select_demos(&pool(10, 1), is_pos, 5, &mut rng);
        assert_eq!(counts(&d), (9, 1));
    }

    #[test]
    fn everything_when_2n_exceeds_the_pool() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let d = select_demos(&pool(2, 3), is_pos, 3, &mut rng);
        assert_eq!(counts(&d), (2, 3));
        let mut got: Vec<String> = d.into_iter().map(|x| x.trajectory).collect();
        got.sort();
        assert_eq!(got, pool(2, 3));
    }

    #[test]
    fn no_repeats_and_seeded() {
        let all = pool(30, 30);
        let a = select_demos(&all, is_pos, 7, &mut ChaCha8Rng::seed_from_u64(5));
        let b = select_demos(&all, is_pos, 7, &mut ChaCha8Rng::seed_from_u64(5));
        let c = select_demos(&all, is_pos, 7, &mut ChaCha8Rng::seed_from_u64(6));
        assert_eq!(a, b);
        assert_ne!(a, c);
        let mut t: Vec<&String> = a.iter().map(|d| &d.trajectory).collect();
        t.sort();
        t.dedup();
        assert_eq!(t.len(), 14);
    }

    #[test]
    fn resamples_until_a_positive_exists() {
        // f2 needs a large blue object (01B or 01C): an environment lacks both with probability
        // (6/8)^5 = 0.24, so some seed among the first 40 starts with a useless environment.
        let task = Task::get("f2").unwrap();
        let resampled = (0..40)
            .map(|seed| sample_demos(task, 3, seed).unwrap())
            .find(|d| d.tries > 1)
            .expect("some seed needs a second environment");
        assert!(resampled.world.trajectories().iter().any(|t| task.label(t)));
        assert!(resampled.positives().count() >= 1);
        assert_eq!(resampled.demos.len(), 6);
        // The first environment of that seed really has no positive.
        let first_seed: u64 = {
            let seed = (0..40)
                .find(|&s| sample_demos(task, 3, s).unwrap().tries > 1)
                .unwrap();
            ChaCha8Rng::seed_from_u64(seed).random()
        };
        let first = World::sample(WorldKind::Collection, first_seed).unwrap();
        assert!(!first.trajectories().iter().any(|t| task.label(t)));
    }

    #[test]
    fn never_resampling_keeps_the_first_environment() {
        let task = Task::get("f2").unwrap();
        let seed = (0..40)
            .find(|&s| sample_demos(task, 3, s).unwrap().tries > 1)
            .expect("some seed needs a second environment");
        let first = DemoOptions {
            resample: Resample::Never,
            ..DemoOptions::default()
        };
        let kept = sample_demos_with(task, 3, seed, &first).unwrap();
        assert_eq!(kept.tries, 1);
        assert_eq!(kept.positives().count(), 0);
        assert_eq!(kept.demos.len(), 6);
        assert_eq!(kept.env_seed, ChaCha8Rng::seed_from_u64(seed).random::<u64>());
        let e = sample_labelled(WorldKind::Collection, |_| false, 3, 0, &first, 1).unwrap();
        assert_eq!(e.tries, 1);
    }

    #[test]
    fn world_options_reach_the_sampled_environment() {
        let mut options = DemoOptions::default();
        options.world.collection.objects = 2;
        let demos = sample_demos_with(Task::get("f1").unwrap(), 3, 7, &options).unwrap();
        match &demos.world {
            World::Collection(c) => assert_eq!(c.items().len(), 2),
            other => panic!("{other:?}"),
        }
        let same = sample_demos_with(Task::get("f1").unwrap(), 3, 7, &DemoOptions::default()).unwrap();
        assert_eq!(same, sample_demos(Task::get("f1").unwrap(), 3, 7).unwrap());
    }

    #[test]
    fn impossible_labels_give_up_with_an_error() {
        let e = sample_demos_in(WorldKind::Collection, |t| t == "no such", 3, 0, 25).unwrap_err();
        assert!(matches!(e, EnvError::NoPositive { tries: 25, .. }));
    }
}
