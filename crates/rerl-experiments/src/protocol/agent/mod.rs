//! "An agent on the inferred reward": how well the exact optimal agent on a learned reward does
//! the task in unseen environments, before and after the demonstrator labels the agent's own
//! trajectories (issue 21).
//!
//! Per task and training environment, each model is fitted on 2N demonstrations and refined by
//! `rerl_reward::refine` with the task's own regex as the demonstrator, the agent's trajectories
//! asked in the training environment and `shown_envs` more; the run's prefixes are the smaller
//! budgets. At each budget, the agent maximising the reward acts in `test_envs` unseen
//! environments, and success is the share of those with a positive trajectory in which its
//! trajectory does the task. This module holds the spec and its cells; [`cell`] runs a cell and
//! [`render`] draws the figure.

use serde::{Deserialize, Serialize};

use crate::cell::Keyed;
use crate::check::{
    known_tasks, non_empty, positive, probability, valid_models, Check, Invalid, SpecProblem,
};
use crate::registry::ModelSpec;
use crate::seed::derive_seed;
use crate::world::{GridTask, WorldOptions};
use crate::Result;

pub mod cell;
mod memo;
pub mod render;

pub use cell::{AgentCell, AgentMetrics, AtBudget};
pub use render::render;

/// `[agent]`: the protocol of the figure "an agent on the inferred reward".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    /// Task ids (Tables 3 and 5).
    pub tasks: Vec<String>,
    /// Demonstrations per class: 2N demonstrations of the training environment.
    pub n: usize,
    /// Training environments per task: one refinement run per training environment and model.
    pub train_envs: usize,
    /// Environments the demonstrator sees besides the training environment (drawn as training
    /// environments are): the agent's trajectory in each is a query.
    pub shown_envs: usize,
    /// Absent (the paper spec): the shown environments are drawn as training environments are.
    /// A count of at least `shown_envs`: that many candidates are drawn (the first `shown_envs`
    /// of them the environments drawn otherwise), and after the first fit `shown_envs` of them
    /// are shown, chosen by the model's own agent (`rerl_reward::choose_shown`: first where it
    /// would do nothing, then where it does something not yet seen).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shown_pool: Option<usize>,
    /// Unseen test environments per training environment.
    pub test_envs: usize,
    /// The query budgets recorded, increasing: a run of the largest, whose prefixes are the
    /// smaller ones.
    pub budgets: Vec<usize>,
    /// Success at which the figure's tables count a task as solved (issue 21's target: 0.95).
    pub solved: f64,
    /// World choices.
    #[serde(default)]
    pub world: WorldOptions,
    /// The models, in legend order.
    pub models: Vec<ModelSpec>,
}

impl AgentSpec {
    pub(crate) fn validate(&self) -> Check {
        known_tasks("tasks", &self.tasks)?;
        positive("n", self.n)?;
        positive("train_envs", self.train_envs)?;
        positive("test_envs", self.test_envs)?;
        non_empty("budgets", &self.budgets)?;
        probability("solved", self.solved)?;
        if self.shown_pool.is_some_and(|pool| pool < self.shown_envs) {
            return Err(Invalid::at(
                "shown_pool",
                SpecProblem::TooSmall {
                    least: self.shown_envs,
                    what: "shown_envs",
                },
            ));
        }
        if self.budgets.windows(2).any(|w| w[0] >= w[1]) {
            return Err(Invalid::at("budgets", SpecProblem::NotIncreasing));
        }
        valid_models("models", &self.models)
    }

    /// The largest budget: the length of each refinement run.
    pub fn max_budget(&self) -> usize {
        self.budgets.last().copied().unwrap_or(0)
    }

    /// The cells: task x training environment x model. The models of one training environment
    /// see the same demonstrations, shown environments and test environments.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Result<Vec<Keyed<AgentCell>>> {
        let mut cells = Vec::new();
        for task_id in &self.tasks {
            let task = GridTask::get(task_id)?;
            for train in 0..self.train_envs {
                let base = format!("{figure}/{task_id}/train{train}");
                let seeds = |what: &str, count: usize| -> Vec<u64> {
                    (0..count)
                        .map(|j| derive_seed(figure_seed, &format!("{base}/{what}{j}")))
                        .collect()
                };
                for model in &self.models {
                    let key = format!("{base}/{}", model.name());
                    cells.push(Keyed {
                        seed: derive_seed(figure_seed, &key),
                        key,
                        cell: AgentCell {
                            task: task.id().to_string(),
                            world: task.world(),
                            n: self.n,
                            train,
                            model: model.resolve(),
                            env_seed: derive_seed(figure_seed, &base),
                            shown_seeds: seeds("shown", self.shown_pool.unwrap_or(self.shown_envs)),
                            choose_shown: self.shown_pool.map(|_| self.shown_envs),
                            test_seeds: seeds("test", self.test_envs),
                            budgets: self.budgets.clone(),
                            world_options: self.world.clone(),
                        },
                    });
                }
            }
        }
        Ok(cells)
    }
}
