//! The gridworld side of the figures: tasks, world options, training demonstrations and test
//! environments, over `rerl-envs`' environments.

use rerl_envs::{
    sample_demos_with, CollectionOptions, CraftingOptions, DemoOptions, GemRule, GridWorld, Resample, Task,
    TrajectoryRule, WorldKind, DEFAULT_STATION_VISITS, OBJECTS,
};
use rerl_lang::Alphabet;
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

use crate::Result;

/// Table 3's task ids, crafting then collection.
pub const TABLE3: [&str; 10] = ["c1", "c2", "c3", "c4", "c5", "f1", "f2", "f3", "f4", "f5"];
/// Table 5's task ids (crafting).
pub const TABLE5: [&str; 5] = ["n1", "n2", "n3", "n4", "n5"];

/// How training or test environments are drawn.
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

/// Choices about the worlds that the paper leaves open (the `[<protocol>.world]` table of a
/// spec), each implemented by `rerl-envs`' world options. A choice at its default is left out of
/// a cell's serialised form, so that adding a choice keeps the hashes of recorded cells.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorldOptions {
    /// Crafting: most station visits in one trajectory.
    #[serde(skip_serializing_if = "is_default_visits")]
    pub station_visits: usize,
    /// Crafting: when a gem may be collected (`anytime`, `after_tool`: after a station visit
    /// that crafts a pickaxe or a hammer, `after_iron`: after a station visit with an iron).
    #[serde(skip_serializing_if = "is_default")]
    pub gems: GemRule,
    /// Collection: objects drawn per environment (appendix B.2: 5).
    #[serde(skip_serializing_if = "is_default_objects")]
    pub objects: usize,
    /// Collection: what a trajectory is (`distinct_strings`: each string of distinct objects
    /// once; `orderings`: once per visiting order of the object instances).
    #[serde(skip_serializing_if = "is_default")]
    pub trajectories: TrajectoryRule,
    /// How training environments are drawn (appendix B.4: redrawn until one holds a positive;
    /// `first`: the first drawn, whose demonstrations may then all be negative).
    #[serde(skip_serializing_if = "is_default")]
    pub train_environments: TestEnvironments,
    /// How test environments are drawn.
    #[serde(skip_serializing_if = "is_default")]
    pub test_environments: TestEnvironments,
    /// Whether test environments hold the training environment's number of objects (`same`,
    /// drawn as it is) or another (`differ`: crafting wood, iron and gem counts each the other
    /// of 1 and 2 than the training environment's; collection 4 or 6 objects against its
    /// `objects`, drawn per test environment). The paper's words are "testing environments
    /// with a different number of objects".
    #[serde(skip_serializing_if = "is_default")]
    pub test_objects: TestObjects,
}

/// Whether a test environment has the training environment's number of objects (see
/// [`WorldOptions::test_objects`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestObjects {
    /// Drawn as the training environment is (the counts may coincide).
    #[default]
    Same,
    /// Other counts than the training environment's.
    Differ,
}

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            station_visits: DEFAULT_STATION_VISITS,
            gems: GemRule::default(),
            objects: OBJECTS,
            trajectories: TrajectoryRule::default(),
            train_environments: TestEnvironments::default(),
            test_environments: TestEnvironments::default(),
            test_objects: TestObjects::default(),
        }
    }
}

impl TestEnvironments {
    fn resample(self) -> Resample {
        match self {
            TestEnvironments::ResampleUntilPositive => Resample::UntilPositive,
            TestEnvironments::First => Resample::Never,
        }
    }
}

fn is_default_visits(v: &usize) -> bool {
    *v == DEFAULT_STATION_VISITS
}

fn is_default_objects(v: &usize) -> bool {
    *v == OBJECTS
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

impl WorldOptions {
    /// `rerl-envs`' options for drawing environments under these choices.
    fn demo_options(&self, resample: Resample) -> DemoOptions {
        DemoOptions {
            world: rerl_envs::WorldOptions {
                crafting: CraftingOptions {
                    station_visits: self.station_visits,
                    gems: self.gems,
                },
                collection: CollectionOptions {
                    objects: self.objects,
                    trajectories: self.trajectories,
                },
            },
            resample,
        }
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

    /// The task's world.
    pub fn world(&self) -> WorldKind {
        self.task.world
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
    /// environment of the seed's stream with a positive trajectory (with `resample`), and that
    /// environment's trajectories.
    fn sample(
        &self,
        n: usize,
        seed: u64,
        options: &WorldOptions,
        resample: Resample,
    ) -> Result<(Vec<String>, Vec<Labelled>)> {
        let demos = sample_demos_with(self.task, n, seed, &options.demo_options(resample))?;
        let labelled = demos
            .demos
            .into_iter()
            .map(|d| Labelled::new(d.trajectory, d.positive))
            .collect();
        Ok((demos.world.trajectories(), labelled))
    }

    /// A test environment's trajectories with their labels, beside the training environment
    /// `train`: as [`GridTask::test_environment`] draws it, or, with [`TestObjects::Differ`],
    /// with other object counts than `train`'s.
    /// A crafting environment's trajectories depend on its counts alone, so with `differ` every
    /// test environment of a crafting run has the same trajectories, and it is kept whether or
    /// not it holds a positive (no redraw can change that).
    pub fn test_environment_beside(
        &self,
        seed: u64,
        train: &rerl_envs::World,
        options: &WorldOptions,
    ) -> Result<(Vec<String>, Vec<bool>)> {
        if options.test_objects == TestObjects::Same {
            return self.test_environment(seed, options);
        }
        let trajectories = match train {
            rerl_envs::World::Crafting(c) => {
                let k = c.counts();
                let other = |count: usize| if count == 1 { 2 } else { 1 };
                rerl_envs::Crafting::with_counts(other(k.wood), other(k.iron), other(k.gem), seed)?
                    .with_options(options.demo_options(Resample::Never).world.crafting)
                    .trajectories()
            }
            rerl_envs::World::Collection(_) => {
                use rand::{Rng, SeedableRng};
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                let objects = if rng.random_bool(0.5) {
                    options.objects.saturating_sub(1).max(1)
                } else {
                    options.objects + 1
                };
                let other = WorldOptions {
                    objects,
                    ..options.clone()
                };
                return self.test_environment(rng.random(), &other);
            }
        };
        let labels = trajectories.iter().map(|t| self.label(t)).collect();
        Ok((trajectories, labels))
    }

    /// A test environment's trajectories with their labels.
    pub fn test_environment(&self, seed: u64, options: &WorldOptions) -> Result<(Vec<String>, Vec<bool>)> {
        let (trajectories, _) = self.sample(0, seed, options, options.test_environments.resample())?;
        let labels = trajectories.iter().map(|t| self.label(t)).collect();
        Ok((trajectories, labels))
    }

    /// 2N demonstrations from the training environment of `env_seed`. The environment depends on
    /// the seed only, not on N, so the Ns of one training environment share it.
    pub fn demonstrations(&self, n: usize, env_seed: u64, options: &WorldOptions) -> Result<Vec<Labelled>> {
        Ok(self
            .sample(n, env_seed, options, options.train_environments.resample())?
            .1)
    }

    /// [`GridTask::demonstrations`] with the training environment itself (for an agent to act
    /// in); with `n = 0`, an environment drawn as the training environments are.
    pub fn training_world(
        &self,
        n: usize,
        env_seed: u64,
        options: &WorldOptions,
    ) -> Result<(rerl_envs::World, Vec<Labelled>)> {
        let demos = sample_demos_with(
            self.task,
            n,
            env_seed,
            &options.demo_options(options.train_environments.resample()),
        )?;
        let labelled = demos
            .demos
            .into_iter()
            .map(|d| Labelled::new(d.trajectory, d.positive))
            .collect();
        Ok((demos.world, labelled))
    }

    /// The test environment of `seed` itself (the one [`GridTask::test_environment`] lists).
    pub fn test_world(&self, seed: u64, options: &WorldOptions) -> Result<rerl_envs::World> {
        let resample = options.test_environments.resample();
        Ok(sample_demos_with(self.task, 0, seed, &options.demo_options(resample))?.world)
    }

    /// The task's regex, parsed over its world's alphabet.
    pub fn parsed_regex(&self) -> Result<rerl_lang::Regex> {
        Ok(self.task.regex()?)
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

    /// With `test_objects = "differ"` a crafting test environment has each count the other of
    /// 1 and 2 than the training environment's, and a collection one 4 or 6 objects against 5;
    /// with `same` the test environments are what `test_environment` draws.
    #[test]
    fn test_objects_differ_from_the_training_environment() -> Result<()> {
        use rerl_envs::GridWorld;
        let differ = WorldOptions {
            test_objects: TestObjects::Differ,
            ..WorldOptions::default()
        };
        let c1 = GridTask::get("c1")?;
        for env_seed in [1, 2, 3, 4] {
            let (train, _) = c1.training_world(3, env_seed, &differ)?;
            let rerl_envs::World::Crafting(t) = &train else {
                panic!("crafting")
            };
            let k = t.counts();
            let (trajectories, _) = c1.test_environment_beside(9, &train, &differ)?;
            let other = rerl_envs::Crafting::with_counts(3 - k.wood, 3 - k.iron, 3 - k.gem, 0)?;
            assert_eq!(trajectories, other.trajectories(), "{k:?}");
            let same = c1.test_environment_beside(9, &train, &WorldOptions::default())?;
            assert_eq!(same, c1.test_environment(9, &WorldOptions::default())?);
        }
        let f1 = GridTask::get("f1")?;
        let mut sizes = std::collections::BTreeSet::new();
        let (train, _) = f1.training_world(3, 1, &differ)?;
        for seed in 0..12 {
            let (trajectories, _) = f1.test_environment_beside(seed, &train, &differ)?;
            let longest = trajectories.iter().map(|t| t.chars().count()).max().unwrap_or(0);
            // Three feature symbols per object; a trajectory visiting every object is longest.
            assert!(
                longest % 3 == 0 && longest != 15,
                "seed {seed}: {longest} symbols"
            );
            sizes.insert(longest / 3);
        }
        assert_eq!(
            sizes,
            [4, 6].into_iter().collect(),
            "objects per test environment"
        );
        Ok(())
    }

    fn first(options: WorldOptions) -> WorldOptions {
        WorldOptions {
            test_environments: TestEnvironments::First,
            ..options
        }
    }

    #[test]
    fn gem_rules_reach_the_crafting_world() -> Result<()> {
        let c3 = GridTask::get("c3")?;
        let anytime = c3.test_environment(11, &first(WorldOptions::default()))?.0;
        let after_iron = first(WorldOptions {
            gems: GemRule::AfterIron,
            ..WorldOptions::default()
        });
        let gated = c3.test_environment(11, &after_iron)?.0;
        // A gem only after a station visit that follows an iron.
        for t in &gated {
            if let Some(g) = t.find('G') {
                let before = &t[..g];
                let s = before.rfind('S').expect("a station visit before the gem");
                assert!(before[..s].contains('I'), "{t}");
            }
        }
        assert!(anytime.len() > gated.len());
        assert!(gated.iter().all(|t| anytime.contains(t)));
        Ok(())
    }

    #[test]
    fn collection_options_reach_the_collection_world() -> Result<()> {
        let f1 = GridTask::get("f1")?;
        let default = f1.test_environment(3, &first(WorldOptions::default()))?.0;
        let one = f1
            .test_environment(
                3,
                &first(WorldOptions {
                    objects: 1,
                    ..WorldOptions::default()
                }),
            )?
            .0;
        assert!(one.len() <= 2 && default.len() > one.len(), "{one:?}");
        let orderings = f1
            .test_environment(
                3,
                &first(WorldOptions {
                    trajectories: TrajectoryRule::Orderings,
                    ..WorldOptions::default()
                }),
            )?
            .0;
        assert!(orderings.len() >= default.len());
        assert!(default.iter().all(|t| orderings.contains(t)));
        let zero = WorldOptions {
            objects: 0,
            ..WorldOptions::default()
        };
        assert!(f1.demonstrations(3, 3, &zero).is_err());
        Ok(())
    }

    #[test]
    fn training_environments_may_be_the_first_drawn() -> Result<()> {
        // f2 needs a large blue object: some seeds' first environment has no positive.
        let f2 = GridTask::get("f2")?;
        let first = WorldOptions {
            train_environments: TestEnvironments::First,
            ..WorldOptions::default()
        };
        let all_negative = (0..40u64).any(|seed| {
            f2.demonstrations(3, seed, &first)
                .is_ok_and(|d| !d.is_empty() && d.iter().all(|d| !d.label))
        });
        assert!(all_negative);
        for seed in 0..40u64 {
            let d = f2.demonstrations(3, seed, &WorldOptions::default())?;
            assert!(d.iter().any(|d| d.label));
        }
        Ok(())
    }

    #[test]
    fn default_options_are_left_out_of_cells() {
        assert_eq!(serde_json::to_string(&WorldOptions::default()).unwrap(), "{}");
        let json = serde_json::to_string(&WorldOptions {
            gems: GemRule::AfterTool,
            objects: 4,
            ..WorldOptions::default()
        })
        .unwrap();
        assert_eq!(json, r#"{"gems":"after_tool","objects":4}"#);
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
