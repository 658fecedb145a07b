//! The gridworld figures: 2 and 7 (AUC bars), 3 (more data for the LSTMs), 4 (interactive).
//!
//! This module holds the three specs and their expansion into cells; [`cell`] runs the cells
//! and [`render`] draws the figures from their records.

use serde::{Deserialize, Serialize};

use crate::cell::Keyed;
use crate::check::{known_tasks, non_empty, positive, valid_models, Check};
use crate::registry::{ModelKind, ModelSpec};
use crate::seed::derive_seed;
use crate::world::{GridTask, WorldOptions};
use crate::Result;

pub mod cell;
pub mod render;

pub use cell::{BarsMetrics, FitCell, InteractiveCell, InteractiveMetrics};
pub use render::{render_bars, render_data_efficiency, render_interactive};

/// `[bars]`: the protocol of figures 2 and 7.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarsSpec {
    /// Task ids (Table 3 or Table 5).
    pub tasks: Vec<String>,
    /// Demonstrations per class: 2N demonstrations in all.
    pub ns: Vec<usize>,
    /// Training environments per task.
    pub train_envs: usize,
    /// Test environments per training environment.
    pub test_envs: usize,
    /// World choices.
    #[serde(default)]
    pub world: WorldOptions,
    /// The models, in legend order.
    pub models: Vec<ModelSpec>,
}

/// `[data_efficiency]`: the protocol of figure 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataEfficiencySpec {
    /// Task ids.
    pub tasks: Vec<String>,
    /// The models other than RERL get 2 x `demos_per_k` x K demonstrations for each K here.
    pub ks: Vec<usize>,
    /// RERL's reference lines: 2 x `demos_per_k` x K demonstrations for each K here (1x and
    /// 2x), in legend order.
    pub rerl_ks: Vec<usize>,
    /// Demonstrations per class for each K (appendix B.4: 5, so K = 1 is 10 demonstrations).
    #[serde(
        default = "default_demos_per_k",
        skip_serializing_if = "is_default_demos_per_k"
    )]
    pub demos_per_k: usize,
    /// Training environments per task.
    pub train_envs: usize,
    /// Test environments per training environment.
    pub test_envs: usize,
    /// World choices.
    #[serde(default)]
    pub world: WorldOptions,
    /// The models (RERL runs at `rerl_ks`, the others at `ks`).
    pub models: Vec<ModelSpec>,
}

/// `[interactive]`: the protocol of figure 4 (appendix B.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InteractiveSpec {
    /// Task ids.
    pub tasks: Vec<String>,
    /// Initial demonstrations per class (2N = 6).
    pub n: usize,
    /// Trajectories proposed and labelled after each test environment.
    pub w: usize,
    /// Test environments in sequence (evaluations); queries follow all but the last.
    pub rounds: usize,
    /// Independent runs per task (a training environment and its sequence of test environments).
    pub runs: usize,
    /// World choices.
    #[serde(default)]
    pub world: WorldOptions,
    /// The models (the LSTMs train `iterations` at the start and after each query round).
    pub models: Vec<ModelSpec>,
}

fn default_demos_per_k() -> usize {
    5
}

fn is_default_demos_per_k(n: &usize) -> bool {
    *n == default_demos_per_k()
}

impl BarsSpec {
    pub(crate) fn validate(&self) -> Check {
        known_tasks("tasks", &self.tasks)?;
        non_empty("ns", &self.ns)?;
        positive("train_envs", self.train_envs)?;
        positive("test_envs", self.test_envs)?;
        valid_models("models", &self.models)
    }

    /// The cells: task x N x training environment x model.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Result<Vec<Keyed<FitCell>>> {
        let mut cells = Vec::new();
        for task_id in &self.tasks {
            let task = GridTask::get(task_id)?;
            for &n in &self.ns {
                for train in 0..self.train_envs {
                    let base = env_key(figure, task_id, train);
                    for model in &self.models {
                        let key = format!("{figure}/{task_id}/n{n}/train{train}/{}", model.name());
                        cells.push(Keyed {
                            seed: derive_seed(figure_seed, &key),
                            key,
                            cell: FitCell::new(
                                &task,
                                n,
                                train,
                                None,
                                model,
                                (figure_seed, &base),
                                self.test_envs,
                                &self.world,
                            ),
                        });
                    }
                }
            }
        }
        Ok(cells)
    }
}

impl DataEfficiencySpec {
    pub(crate) fn validate(&self) -> Check {
        known_tasks("tasks", &self.tasks)?;
        non_empty("ks", &self.ks)?;
        positive("demos_per_k", self.demos_per_k)?;
        positive("train_envs", self.train_envs)?;
        positive("test_envs", self.test_envs)?;
        valid_models("models", &self.models)
    }

    /// The cells: task x training environment x (model, K), RERL's Ks first.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Result<Vec<Keyed<FitCell>>> {
        let mut runs: Vec<(&ModelSpec, usize)> = Vec::new();
        for model in self.models.iter().filter(|m| m.kind() == ModelKind::Rerl) {
            runs.extend(self.rerl_ks.iter().map(|&k| (model, k)));
        }
        for model in self.models.iter().filter(|m| m.kind() != ModelKind::Rerl) {
            runs.extend(self.ks.iter().map(|&k| (model, k)));
        }
        let mut cells = Vec::new();
        for task_id in &self.tasks {
            let task = GridTask::get(task_id)?;
            for train in 0..self.train_envs {
                let base = env_key(figure, task_id, train);
                for &(model, k) in &runs {
                    let key = format!("{figure}/{task_id}/train{train}/k{k}/{}", model.name());
                    cells.push(Keyed {
                        seed: derive_seed(figure_seed, &key),
                        key,
                        cell: FitCell::new(
                            &task,
                            self.demos_per_k * k,
                            train,
                            Some(k),
                            model,
                            (figure_seed, &base),
                            self.test_envs,
                            &self.world,
                        ),
                    });
                }
            }
        }
        Ok(cells)
    }
}

impl InteractiveSpec {
    pub(crate) fn validate(&self) -> Check {
        known_tasks("tasks", &self.tasks)?;
        positive("n", self.n)?;
        positive("rounds", self.rounds)?;
        positive("runs", self.runs)?;
        valid_models("models", &self.models)
    }

    /// The cells: task x run x model.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Result<Vec<Keyed<InteractiveCell>>> {
        let mut cells = Vec::new();
        for task_id in &self.tasks {
            let task = GridTask::get(task_id)?;
            for run in 0..self.runs {
                let base = env_key(figure, task_id, run);
                for model in &self.models {
                    let key = format!("{figure}/{task_id}/run{run}/{}", model.name());
                    let fit = FitCell::new(
                        &task,
                        self.n,
                        run,
                        None,
                        model,
                        (figure_seed, &base),
                        self.rounds,
                        &self.world,
                    );
                    cells.push(Keyed {
                        seed: derive_seed(figure_seed, &key),
                        key,
                        cell: InteractiveCell { w: self.w, cell: fit },
                    });
                }
            }
        }
        Ok(cells)
    }
}

/// Keys of what the models of one run share: the training environment and its test
/// environments depend on (figure, task, training index) only, the demonstrations also on N, and
/// the models' own randomness on the whole cell key. So the models of a run see the same data,
/// and the Ns of one training environment differ only by the demonstrations.
fn env_key(figure: &str, task: &str, train: usize) -> String {
    format!("{figure}/{task}/train{train}")
}
