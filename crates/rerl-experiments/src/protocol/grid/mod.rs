//! The gridworld figures: 2 and 7 (AUC bars), 3 (more data for the LSTMs), 4 (interactive).
//!
//! This module holds the three specs and their expansion into cells; [`cell`] runs the cells
//! and [`render`] draws the figures from their records.

use serde::{Deserialize, Serialize};

use crate::cell::Keyed;
use crate::check::{known_tasks, no_unknown_keys, non_empty, positive, valid_models, Check, UnknownKeys};
use crate::registry::{ModelKind, ModelSpec};
use crate::world::{GridTask, WorldOptions};
use crate::Result;

mod aucs;
pub mod cell;
pub mod render;
pub mod ties;

use cell::Run;
pub use cell::{Aucs, BarsMetrics, FitCell, InteractiveCell, InteractiveMetrics};
pub use render::{render_bars, render_data_efficiency, render_interactive};

/// A gridworld protocol: the tasks, the protocol's own settings `P` (keys of the same table),
/// the world choices and the models. Serialised in that order, the order of the spec files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridSpec<P> {
    /// Task ids (Table 3 or Table 5).
    pub tasks: Vec<String>,
    /// The protocol's own settings.
    #[serde(flatten)]
    pub settings: P,
    /// World choices.
    #[serde(default)]
    pub world: WorldOptions,
    /// The models, in legend order (figure 3: RERL runs at `rerl_ks`, the others at `ks`;
    /// figure 4: the LSTMs train `iterations` at the start and after each query round).
    pub models: Vec<ModelSpec>,
    /// Keys none of the above takes (refused by validation).
    #[serde(flatten, skip_serializing)]
    pub unknown: UnknownKeys,
}

/// `[bars]`: the protocol of figures 2 and 7.
pub type BarsSpec = GridSpec<Bars>;
/// `[data_efficiency]`: the protocol of figure 3.
pub type DataEfficiencySpec = GridSpec<DataEfficiency>;
/// `[interactive]`: the protocol of figure 4 (appendix B.5).
pub type InteractiveSpec = GridSpec<Interactive>;

/// Figures 2 and 7's own settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bars {
    /// Demonstrations per class: 2N demonstrations in all.
    pub ns: Vec<usize>,
    /// Training environments per task.
    pub train_envs: usize,
    /// Test environments per training environment.
    pub test_envs: usize,
}

/// Figure 3's own settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataEfficiency {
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
}

/// Figure 4's own settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Interactive {
    /// Initial demonstrations per class (2N = 6).
    pub n: usize,
    /// Trajectories proposed and labelled after each test environment.
    pub w: usize,
    /// Test environments in sequence (evaluations); queries follow all but the last.
    pub rounds: usize,
    /// Independent runs per task (a training environment and its sequence of test environments).
    pub runs: usize,
}

/// Demonstrations per class for each K in the paper (appendix B.4), `demos_per_k`'s default.
pub const PAPER_DEMOS_PER_K: usize = 5;

fn default_demos_per_k() -> usize {
    PAPER_DEMOS_PER_K
}

fn is_default_demos_per_k(n: &usize) -> bool {
    *n == default_demos_per_k()
}

impl<P> GridSpec<P> {
    /// The checks every gridworld protocol shares, around `own`, the protocol's.
    fn validate_with(&self, own: impl FnOnce(&P) -> Check) -> Check {
        no_unknown_keys(&self.unknown)?;
        known_tasks("tasks", &self.tasks)?;
        own(&self.settings)?;
        valid_models("models", &self.models)
    }
}

/// Positive counts of training and test environments.
fn environments(train_envs: usize, test_envs: usize) -> Check {
    positive("train_envs", train_envs)?;
    positive("test_envs", test_envs)
}

impl BarsSpec {
    pub(crate) fn validate(&self) -> Check {
        self.validate_with(|p| {
            non_empty("ns", &p.ns)?;
            environments(p.train_envs, p.test_envs)
        })
    }

    /// The cells: task x N x training environment x model.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Result<Vec<Keyed<FitCell>>> {
        let (mut cells, sweep) = (Vec::new(), (figure, figure_seed));
        for task_id in &self.tasks {
            let task = GridTask::get(task_id)?;
            for &n in &self.settings.ns {
                for train in 0..self.settings.train_envs {
                    let run = Run::new(&task, sweep, train, self.settings.test_envs, &self.world);
                    for model in &self.models {
                        let key = format!("{figure}/{task_id}/n{n}/train{train}/{}", model.name());
                        cells.push(Keyed::new(figure_seed, key, run.cell(n, None, model)));
                    }
                }
            }
        }
        Ok(cells)
    }
}

impl DataEfficiencySpec {
    pub(crate) fn validate(&self) -> Check {
        self.validate_with(|p| {
            non_empty("ks", &p.ks)?;
            positive("demos_per_k", p.demos_per_k)?;
            environments(p.train_envs, p.test_envs)
        })
    }

    /// The cells: task x training environment x (model, K), RERL's Ks first.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Result<Vec<Keyed<FitCell>>> {
        let mut runs: Vec<(&ModelSpec, usize)> = Vec::new();
        for model in self.models.iter().filter(|m| m.kind() == ModelKind::Rerl) {
            runs.extend(self.settings.rerl_ks.iter().map(|&k| (model, k)));
        }
        for model in self.models.iter().filter(|m| m.kind() != ModelKind::Rerl) {
            runs.extend(self.settings.ks.iter().map(|&k| (model, k)));
        }
        let (mut cells, sweep) = (Vec::new(), (figure, figure_seed));
        for task_id in &self.tasks {
            let task = GridTask::get(task_id)?;
            for train in 0..self.settings.train_envs {
                let run = Run::new(&task, sweep, train, self.settings.test_envs, &self.world);
                for &(model, k) in &runs {
                    let key = format!("{figure}/{task_id}/train{train}/k{k}/{}", model.name());
                    let cell = run.cell(self.settings.demos_per_k * k, Some(k), model);
                    cells.push(Keyed::new(figure_seed, key, cell));
                }
            }
        }
        Ok(cells)
    }
}

impl InteractiveSpec {
    pub(crate) fn validate(&self) -> Check {
        self.validate_with(|p| {
            positive("n", p.n)?;
            positive("rounds", p.rounds)?;
            positive("runs", p.runs)
        })
    }

    /// The cells: task x run x model.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Result<Vec<Keyed<InteractiveCell>>> {
        let (mut cells, sweep) = (Vec::new(), (figure, figure_seed));
        for task_id in &self.tasks {
            let task = GridTask::get(task_id)?;
            for run in 0..self.settings.runs {
                let fits = Run::new(&task, sweep, run, self.settings.rounds, &self.world);
                for model in &self.models {
                    let key = format!("{figure}/{task_id}/run{run}/{}", model.name());
                    let cell = InteractiveCell {
                        w: self.settings.w,
                        cell: fits.cell(self.settings.n, None, model),
                    };
                    cells.push(Keyed::new(figure_seed, key, cell));
                }
            }
        }
        Ok(cells)
    }
}
