//! The gridworld side of the figures: tasks, world options, training demonstrations and test
//! environments, over `rerl-envs`' environments.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_envs::{sample_demos, select_demos, GridWorld, Task, World, DEFAULT_STATION_VISITS, MAX_ENV_TRIES};
use rerl_lang::Alphabet;
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

use crate::Result;

/// Table 3's task ids, crafting then collection.
pub const TABLE3: [&str; 10] = ["c1", "c2", "c3", "c4", "c5", "f1", "f2", "f3", "f4", "f5"];
/// Table 5's task ids (crafting).
pub const TABLE5: [&str; 5] = ["n1", "n2", "n3", "n4", "n5"];

/// How test environments are drawn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestEnvironments {
    /// Resampled until they hold a positive trajectory, like the training environments of
    /// appendix B.4 (the AUC is undefined without a positive).
    #[default]
    ResampleUntilPositive,
    /// The first environment of the seed's stream, positive or not (a test environment
    /// without a positive has an undefined AUC and is left out of the means).
    First,
}

/// Choices about the worlds that the paper leaves open. A choice at its default is left out of
/// a cell's serialised form, so that adding a choice keeps the hashes of recorded cells.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorldOptions {
    /// Most station visits in one crafting trajectory.
    #[serde(skip_serializing_if = "is_default_visits")]
    pub station_visits: usize,
    /// How test environments are drawn.
    #[serde(skip_serializing_if = "is_default")]
    pub test_environments: TestEnvironments,
}

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            station_visits: DEFAULT_STATION_VISITS,
            test_environments: TestEnvironments::default(),
        }
    }
}

fn is_default_visits(v: &usize) -> bool {
    *v == DEFAULT_STATION_VISITS
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

impl WorldOptions {
    /// `world` with these options applied.
    fn apply(&self, world: World) -> World {
        match world {
            World::Crafting(c) => World::Crafting(c.with_station_visits(self.station_visits)),
            other => other,
        }
    }

    /// Whether these are `rerl-envs`' own defaults (then its samplers are used unchanged).
    fn is_env_default(&self) -> bool {
        self.station_visits == DEFAULT_STATION_VISITS
    }
}

/// A task of Table 3 or Table 5 (a view of `rerl_envs::Task`).
#[derive(Clone, Copy)]
pub struct GridTask {
    task: &'static Task,
}

impl GridTask {
    /// The task with this id.
    pub fn get(id: &str) -> Result<GridTask> {
        Ok(GridTask { task: Task::get(id)? })
    }

    /// "c1", ...
    pub fn id(&self) -> &'static str {
        self.task.id
    }

    /// "crafting" or "collection".
    pub fn world(&self) -> &'static str {
        self.task.world.name()
    }

    /// The intent in the paper's notation.
    pub fn regex(&self) -> &'static str {
        self.task.regex
    }

    /// The paper's description.
    pub fn description(&self) -> &'static str {
        self.task.description
    }

    /// The world's alphabet.
    pub fn alphabet(&self) -> Alphabet {
        self.task.world.alphabet()
    }

    /// Whether `trajectory` achieves the task.
    pub fn label(&self, trajectory: &str) -> bool {
        self.task.label(trajectory)
    }

    /// Appendix B.4's sampling under `options`: `n` demonstrations per label from the first
    /// environment of the seed's stream with a positive trajectory, and that environment.
    fn sample(&self, n: usize, seed: u64, options: &WorldOptions) -> Result<(World, Vec<Labelled>)> {
        let to_labelled = |demos: Vec<rerl_envs::Demo>| {
            demos
                .into_iter()
                .map(|d| Labelled::new(d.trajectory, d.positive))
                .collect()
        };
        if options.is_env_default() {
            let demos = sample_demos(self.task, n, seed)?;
            return Ok((demos.world, to_labelled(demos.demos)));
        }
        // The same stream as `rerl_envs::sample_demos_in`, with the options applied to each
        // environment drawn.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..MAX_ENV_TRIES {
            let world = options.apply(World::sample(self.task.world, rng.random())?);
            let trajectories = world.trajectories();
            if trajectories.iter().any(|t| self.label(t)) {
                let demos = select_demos(&trajectories, |t| self.label(t), n, &mut rng);
                return Ok((world, to_labelled(demos)));
            }
        }
        Err(rerl_envs::EnvError::NoPositive {
            task: self.id().to_string(),
            tries: MAX_ENV_TRIES,
        }
        .into())
    }

    /// A test environment's trajectories with their labels.
    pub fn test_environment(&self, seed: u64, options: &WorldOptions) -> Result<(Vec<String>, Vec<bool>)> {
        let world = match options.test_environments {
            TestEnvironments::ResampleUntilPositive => self.sample(0, seed, options)?.0,
            TestEnvironments::First => {
                let env_seed: u64 = ChaCha8Rng::seed_from_u64(seed).random();
                options.apply(World::sample(self.task.world, env_seed)?)
            }
        };
        let trajectories = world.trajectories();
        let labels = trajectories.iter().map(|t| self.label(t)).collect();
        Ok((trajectories, labels))
    }

    /// 2N demonstrations from the training environment of `env_seed`. The environment depends on
    /// the seed only, not on N, so the Ns of one training environment share it.
    pub fn demonstrations(&self, n: usize, env_seed: u64, options: &WorldOptions) -> Result<Vec<Labelled>> {
        Ok(self.sample(n, env_seed, options)?.1)
    }
}

impl std::fmt::Debug for GridTask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.id())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tasks_compile_and_label() -> Result<()> {
        for id in TABLE3.iter().chain(&TABLE5) {
            GridTask::get(id)?;
        }
        let c1 = GridTask::get("c1")?;
        assert!(c1.label("ISWWS") && !c1.label("ISW"));
        assert!(GridTask::get("x9").is_err());
        Ok(())
    }

    #[test]
    fn demonstrations_follow_b4() -> Result<()> {
        let c5 = GridTask::get("c5")?;
        let options = WorldOptions::default();
        let demos = c5.demonstrations(3, 1, &options)?;
        assert_eq!(demos.len(), 6);
        let positives = demos.iter().filter(|d| d.label).count();
        assert!((1..=3).contains(&positives));
        for d in &demos {
            assert_eq!(d.label, c5.label(&d.trajectory));
        }
        assert_eq!(demos, c5.demonstrations(3, 1, &options)?);
        Ok(())
    }

    #[test]
    fn station_visits_bound_the_trajectories() -> Result<()> {
        let c1 = GridTask::get("c1")?;
        let one = WorldOptions {
            station_visits: 1,
            ..WorldOptions::default()
        };
        let (trajectories, _) = c1.test_environment(
            5,
            &WorldOptions {
                test_environments: TestEnvironments::First,
                ..one.clone()
            },
        )?;
        assert!(trajectories.iter().all(|t| t.matches('S').count() <= 1));
        let (two, _) = c1.test_environment(
            5,
            &WorldOptions {
                test_environments: TestEnvironments::First,
                ..WorldOptions::default()
            },
        )?;
        assert!(two.iter().any(|t| t.matches('S').count() == 2));
        Ok(())
    }
}
