//! The gridworld side of the figures: tasks, training demonstrations and test environments,
//! over `rerl-envs`' environments.

use anyhow::{Context, Result};
use rerl_envs::{sample_demos, GridWorld, Task};
use rerl_lang::Alphabet;
use rerl_reward::Labelled;

/// Table 3's task ids, crafting then collection.
pub const TABLE3: [&str; 10] = ["c1", "c2", "c3", "c4", "c5", "f1", "f2", "f3", "f4", "f5"];
/// Table 5's task ids (crafting).
pub const TABLE5: [&str; 5] = ["n1", "n2", "n3", "n4", "n5"];

/// A task: a world and the demonstrator's intent (a view of `rerl_envs::Task` with the fields
/// the tables print).
#[derive(Clone, Copy)]
pub struct GridTask {
    /// "c1", ...
    pub id: &'static str,
    /// "crafting" or "collection".
    pub world: &'static str,
    /// The intent in the paper's notation.
    pub regex: &'static str,
    /// The paper's description.
    pub description: &'static str,
    task: &'static Task,
}

impl GridTask {
    /// The world's alphabet.
    pub fn alphabet(&self) -> Alphabet {
        self.task.world.alphabet()
    }

    /// Whether `trajectory` achieves the task.
    pub fn label(&self, trajectory: &str) -> bool {
        self.task.label(trajectory)
    }
}

/// The task with this id (Table 3 or Table 5).
pub fn task(id: &str) -> Result<GridTask> {
    let task = Task::get(id)?;
    Ok(GridTask {
        id: task.id,
        world: task.world.name(),
        regex: task.regex,
        description: task.description,
        task,
    })
}

/// A test environment's trajectories: the first environment of the seed's stream with a
/// positive trajectory. Appendix B.4 resamples training environments so; we do the same for
/// test environments, where the AUC is undefined without a positive.
pub fn test_environment(task: &GridTask, seed: u64) -> Result<Vec<String>> {
    let demos = sample_demos(task.task, 0, seed)
        .with_context(|| format!("task {}: sampling a test environment", task.id))?;
    Ok(demos.world.trajectories())
}

/// 2N demonstrations from the training environment of `env_seed`, as appendix B.4 samples
/// them (`rerl_envs::sample_demos`). The environment depends on the seed only, not on N, so the
/// Ns of one training environment share it.
pub fn demonstrations(task: &GridTask, n: usize, env_seed: u64) -> Result<Vec<Labelled>> {
    let demos = sample_demos(task.task, n, env_seed)
        .with_context(|| format!("task {}: sampling {} demonstrations", task.id, 2 * n))?;
    Ok(demos
        .demos
        .into_iter()
        .map(|d| Labelled::new(d.trajectory, d.positive))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tasks_compile_and_label() -> Result<()> {
        for id in TABLE3.iter().chain(&TABLE5) {
            task(id)?;
        }
        let c1 = task("c1")?;
        assert!(c1.label("ISWWS") && !c1.label("ISW"));
        assert!(task("x9").is_err());
        Ok(())
    }

    #[test]
    fn demonstrations_follow_b4() -> Result<()> {
        let c5 = task("c5")?;
        let demos = demonstrations(&c5, 3, 1)?;
        assert_eq!(demos.len(), 6);
        let positives = demos.iter().filter(|d| d.label).count();
        assert!((1..=3).contains(&positives));
        for d in &demos {
            assert_eq!(d.label, c5.label(&d.trajectory));
        }
        assert_eq!(demos, demonstrations(&c5, 3, 1)?);
        Ok(())
    }
}
