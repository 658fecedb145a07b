//! The gridworld cells: fit on demonstrations of a training environment, evaluate on its test
//! environments (figures 2, 3, 7), and the interactive rounds of figure 4.

use std::collections::HashSet;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_envs::WorldKind;
use rerl_eval::{average_precision, pr_auc_trapezoid, roc_auc};
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

pub use super::aucs::Aucs;
use super::ties::{self, TieCensus};
use crate::fit::FitStatus;
use crate::registry::{FitNote, Model, ModelInput, ModelSpec, Ties};
use crate::seed::derive_seed;
use crate::world::{GridTask, WorldOptions};
use crate::Result;

/// A cell that fits a model on demonstrations of one training environment and evaluates it on
/// that environment's test environments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitCell {
    /// The task id.
    pub task: String,
    /// The task's world.
    pub world: WorldKind,
    /// Demonstrations per class.
    pub n: usize,
    /// The training environment's index (the run's, in the interactive setting).
    pub train: usize,
    /// Figure 3's K (10 K demonstrations), when the protocol has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<usize>,
    /// The model.
    pub model: ModelSpec,
    /// The training environment's seed.
    pub env_seed: u64,
    /// The test environments' seeds.
    pub test_seeds: Vec<u64>,
    /// World choices.
    pub world_options: WorldOptions,
}

/// Keys of what the models of one run share: the training environment and its test
/// environments depend on (figure, task, training index) only, the demonstrations also on N, and
/// the models' own randomness on the whole cell key. So the models of a run see the same data,
/// and the Ns of one training environment differ only by the demonstrations.
fn env_key(figure: &str, task: &str, train: usize) -> String {
    format!("{figure}/{task}/train{train}")
}

/// What the models of one run share: the task, the training environment (index and seed), the
/// seeds of its test environments and the world choices.
pub(super) struct Run<'a> {
    task: &'a GridTask,
    train: usize,
    env_seed: u64,
    test_seeds: Vec<u64>,
    world: &'a WorldOptions,
}

impl<'a> Run<'a> {
    /// Run `train` of `task` with `tests` test environments in `figure`'s sweep of
    /// `figure_seed` (seeds derived from [`env_key`]).
    pub(super) fn new(
        task: &'a GridTask,
        (figure, figure_seed): (&str, u64),
        train: usize,
        tests: usize,
        world: &'a WorldOptions,
    ) -> Run<'a> {
        let base = &env_key(figure, task.id(), train);
        Run {
            task,
            train,
            env_seed: derive_seed(figure_seed, base),
            test_seeds: (0..tests)
                .map(|j| derive_seed(figure_seed, &format!("{base}/test{j}")))
                .collect(),
            world,
        }
    }

    /// The cell of `model` on `n` demonstrations per class (figure 3's `k` with it).
    pub(super) fn cell(&self, n: usize, k: Option<usize>, model: &ModelSpec) -> FitCell {
        FitCell {
            task: self.task.id().to_string(),
            world: self.task.world(),
            n,
            train: self.train,
            k,
            model: model.resolve(),
            env_seed: self.env_seed,
            test_seeds: self.test_seeds.clone(),
            world_options: self.world.clone(),
        }
    }
}

impl FitCell {
    /// The task, the demonstrations, the test environments (trajectories and labels) and the
    /// unfitted model, whose K > 1 solutions are distinct on the test environments' trajectories.
    #[allow(clippy::type_complexity)]
    fn prepare(&self, seed: u64) -> Result<(GridTask, Vec<Labelled>, Vec<(Vec<String>, Vec<bool>)>, Model)> {
        let task = GridTask::get(&self.task)?;
        let (train, demos) = task.training_world(self.n, self.env_seed, &self.world_options)?;
        let tests = (0..self.test_seeds.len())
            .map(|j| task.test_environment_beside(self.test_seeds[j], &train, &self.world_options))
            .collect::<Result<Vec<_>>>()?;
        let mut universe: Vec<String> = tests.iter().flat_map(|(t, _)| t.iter().cloned()).collect();
        universe.sort_unstable();
        universe.dedup();
        let alphabet = task.alphabet();
        let model = self
            .model
            .build(&ModelInput::trajectories(&alphabet, &universe), seed)?;
        Ok((task, demos, tests, model))
    }

    /// Fits once and evaluates on every test environment; a RERL spec with a `ties` reading
    /// is scored with the least-cost regex it picks ([`super::ties`]).
    pub fn run(&self, seed: u64) -> Result<BarsMetrics> {
        let (task, demos, tests, mut model) = self.prepare(seed)?;
        let mut fit = model.fit(&demos, false);
        let mut eval = evaluate(&model, &fit, &tests)?;
        let mut census = None;
        if let ModelSpec::Rerl(spec) = &self.model {
            if spec.ties != Ties::First && fit.status == FitStatus::Ok {
                let (regex, aucs, tie) = ties::pick(spec, &task.alphabet(), &demos, &tests)?;
                fit.regex = Some(regex.to_string());
                eval.aucs = aucs;
                census = Some(tie);
            }
        }
        Ok(BarsMetrics {
            aucs: eval.aucs,
            test_trajectories: eval.trajectories,
            test_positives: eval.positives,
            demos: demos.len(),
            demo_positives: demos.iter().filter(|d| d.label).count(),
            fit,
            ties: census,
        })
    }
}

/// A figure-4 cell: a [`FitCell`] whose test environments come in sequence, with `w` queries
/// after each but the last.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InteractiveCell {
    /// Trajectories proposed and labelled after each test environment.
    pub w: usize,
    /// The task, initial demonstrations, model and test environments (one per round).
    pub cell: FitCell,
}

impl InteractiveCell {
    /// Runs the rounds.
    pub fn run(&self, seed: u64) -> Result<InteractiveMetrics> {
        let (task, mut data, tests, mut model) = self.cell.prepare(seed)?;
        let rounds = self.cell.test_seeds.len();
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, "queries"));
        let mut metrics = InteractiveMetrics {
            train_size: Vec::new(),
            aucs: Aucs::default(),
            queried_positives: Vec::new(),
            fits: Vec::new(),
        };
        for (round, test) in tests.iter().enumerate() {
            let fit = model.fit(&data, round > 0);
            let eval = evaluate(&model, &fit, std::slice::from_ref(test))?;
            metrics.train_size.push(data.len());
            metrics.aucs.extend(eval.aucs);
            if round + 1 < rounds {
                let exclude: HashSet<String> = data.iter().map(|d| d.trajectory.clone()).collect();
                let queries = if fit.status.is_fitted() {
                    rerl_reward::propose_queries(model.as_dyn(), &test.0, &exclude, self.w, &mut rng)?
                } else {
                    uniform_queries(&test.0, &exclude, self.w, &mut rng)
                };
                let labelled: Vec<Labelled> = queries
                    .into_iter()
                    .map(|t| {
                        let label = task.label(&t);
                        Labelled::new(t, label)
                    })
                    .collect();
                metrics
                    .queried_positives
                    .push(labelled.iter().filter(|l| l.label).count());
                data.extend(labelled);
            }
            metrics.fits.push(fit);
        }
        Ok(metrics)
    }
}

/// What a figure-2 cell records: one entry per test environment.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct BarsMetrics {
    /// The areas on each test environment.
    #[serde(flatten)]
    pub aucs: Aucs,
    /// Trajectories of each test environment.
    pub test_trajectories: Vec<usize>,
    /// Positive trajectories of each test environment.
    pub test_positives: Vec<usize>,
    /// Demonstrations given (2N, or all trajectories of a small environment).
    pub demos: usize,
    /// Positive demonstrations among them.
    pub demo_positives: usize,
    /// The fit.
    pub fit: FitNote,
    /// RERL's least-cost ties, with a `ties` reading (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ties: Option<TieCensus>,
}

/// What a figure-4 cell records: one entry per round.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct InteractiveMetrics {
    /// Training-set size at each evaluation.
    pub train_size: Vec<usize>,
    /// The areas on each round's test environment.
    #[serde(flatten)]
    pub aucs: Aucs,
    /// Positives among the queried trajectories after each round.
    pub queried_positives: Vec<usize>,
    /// The fit of each round.
    pub fits: Vec<FitNote>,
}

/// A model's AUCs on test environments, one entry per environment.
#[derive(Default)]
struct Evaluation {
    aucs: Aucs,
    trajectories: Vec<usize>,
    positives: Vec<usize>,
}

/// Evaluates a fitted model on test environments.
fn evaluate(model: &Model, note: &FitNote, tests: &[(Vec<String>, Vec<bool>)]) -> Result<Evaluation> {
    let mut out = Evaluation::default();
    for (trajectories, labels) in tests {
        let scores = model.scores(note, trajectories)?;
        out.aucs.ap.push(average_precision(&scores, labels));
        out.aucs.trapezoid.push(pr_auc_trapezoid(&scores, labels));
        out.aucs.roc_auc.push(roc_auc(&scores, labels));
        out.trajectories.push(trajectories.len());
        out.positives.push(labels.iter().filter(|&&l| l).count());
    }
    Ok(out)
}

/// `w` of the candidates outside `exclude`, uniformly (the queries of a model without a fit).
fn uniform_queries(
    candidates: &[String],
    exclude: &HashSet<String>,
    w: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<String> {
    use rand::seq::SliceRandom;
    let mut pool: Vec<String> = candidates
        .iter()
        .filter(|c| !exclude.contains(*c))
        .cloned()
        .collect();
    pool.shuffle(rng);
    pool.truncate(w);
    pool
}
