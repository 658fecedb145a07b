//! The gridworld figures: 2 and 7 (AUC bars), 3 (more data for the LSTMs), 4 (interactive).

use std::collections::{BTreeMap, BTreeSet, HashSet};
use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_eval::{average_precision, pr_auc_trapezoid, roc_auc};
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

use crate::aggregate::{document, estimate, format_ci, summarise, write_markdown, Table};
use crate::cell::{nan, Keyed, Measured};
use crate::chart::{self, BarPanel, Heading, Layout, LinePanel, LineSeries};
use crate::check::{known_tasks, non_empty, positive, valid_models, Check};
use crate::registry::{FitNote, Model, ModelInput, ModelSpec};
use crate::seed::derive_seed;
use crate::world::{GridTask, WorldOptions, TABLE3, TABLE5};
use crate::Result;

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
    /// The models other than RERL get 10 K demonstrations for each K here.
    pub ks: Vec<usize>,
    /// RERL's reference lines: 10 K demonstrations for each K here (1x and 2x).
    pub rerl_ks: Vec<usize>,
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
        positive("train_envs", self.train_envs)?;
        positive("test_envs", self.test_envs)?;
        valid_models("models", &self.models)
    }

    /// The cells: task x training environment x (model, K), RERL's Ks first.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Result<Vec<Keyed<FitCell>>> {
        let mut runs: Vec<(&ModelSpec, usize)> = Vec::new();
        for model in self.models.iter().filter(|m| matches!(m, ModelSpec::Rerl(_))) {
            runs.extend(self.rerl_ks.iter().map(|&k| (model, k)));
        }
        for model in self.models.iter().filter(|m| !matches!(m, ModelSpec::Rerl(_))) {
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
                            5 * k,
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

/// A cell that fits a model on demonstrations of one training environment and evaluates it on
/// that environment's test environments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitCell {
    /// The task id.
    pub task: String,
    /// "crafting" or "collection".
    pub world: String,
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

impl FitCell {
    #[allow(clippy::too_many_arguments)]
    fn new(
        task: &GridTask,
        n: usize,
        train: usize,
        k: Option<usize>,
        model: &ModelSpec,
        (figure_seed, base): (u64, &str),
        tests: usize,
        world: &WorldOptions,
    ) -> FitCell {
        FitCell {
            task: task.id().to_string(),
            world: task.world().to_string(),
            n,
            train,
            k,
            model: model.resolve().unwrap_or_else(|_| model.clone()),
            env_seed: derive_seed(figure_seed, base),
            test_seeds: (0..tests)
                .map(|j| derive_seed(figure_seed, &format!("{base}/test{j}")))
                .collect(),
            world_options: world.clone(),
        }
    }

    /// The task, the demonstrations, the test environments (trajectories and labels) and the
    /// unfitted model, whose K > 1 solutions are distinct on the test environments' trajectories.
    #[allow(clippy::type_complexity)]
    fn prepare(&self, seed: u64) -> Result<(GridTask, Vec<Labelled>, Vec<(Vec<String>, Vec<bool>)>, Model)> {
        let task = GridTask::get(&self.task)?;
        let demos = task.demonstrations(self.n, self.env_seed, &self.world_options)?;
        let tests = (0..self.test_seeds.len())
            .map(|j| task.test_environment(self.test_seeds[j], &self.world_options))
            .collect::<Result<Vec<_>>>()?;
        let mut universe: Vec<String> = tests.iter().flat_map(|(t, _)| t.iter().cloned()).collect();
        universe.sort_unstable();
        universe.dedup();
        let alphabet = task.alphabet();
        let model = self.model.build(
            &ModelInput {
                alphabet: &alphabet,
                contexts: &[],
                universe: &universe,
            },
            seed,
        )?;
        Ok((task, demos, tests, model))
    }

    /// Fits once and evaluates on every test environment.
    pub fn run(&self, seed: u64) -> Result<BarsMetrics> {
        let (_, demos, tests, mut model) = self.prepare(seed)?;
        let fit = model.fit(&demos, false);
        let eval = evaluate(&model, &fit, &tests)?;
        Ok(BarsMetrics {
            ap: eval.ap,
            trapezoid: eval.trapezoid,
            roc_auc: eval.roc_auc,
            test_trajectories: eval.trajectories,
            test_positives: eval.positives,
            demos: demos.len(),
            demo_positives: demos.iter().filter(|d| d.label).count(),
            fit,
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
            ap: Vec::new(),
            trapezoid: Vec::new(),
            roc_auc: Vec::new(),
            queried_positives: Vec::new(),
            fits: Vec::new(),
        };
        for (round, test) in tests.iter().enumerate() {
            let fit = model.fit(&data, round > 0);
            let eval = evaluate(&model, &fit, std::slice::from_ref(test))?;
            metrics.train_size.push(data.len());
            metrics.ap.extend(eval.ap);
            metrics.trapezoid.extend(eval.trapezoid);
            metrics.roc_auc.extend(eval.roc_auc);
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
    /// Average precision on each test environment (the headline AUC).
    #[serde(deserialize_with = "nan::vec")]
    pub ap: Vec<f64>,
    /// Trapezoidal PR-AUC on each test environment.
    #[serde(deserialize_with = "nan::vec")]
    pub trapezoid: Vec<f64>,
    /// ROC-AUC on each test environment (empty in records made before it was recorded).
    #[serde(default, deserialize_with = "nan::vec", skip_serializing_if = "Vec::is_empty")]
    pub roc_auc: Vec<f64>,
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
}

/// What a figure-4 cell records: one entry per round.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct InteractiveMetrics {
    /// Training-set size at each evaluation.
    pub train_size: Vec<usize>,
    /// Average precision on each round's test environment.
    #[serde(deserialize_with = "nan::vec")]
    pub ap: Vec<f64>,
    /// Trapezoidal PR-AUC on each round's test environment.
    #[serde(deserialize_with = "nan::vec")]
    pub trapezoid: Vec<f64>,
    /// ROC-AUC on each round's test environment (empty in records made before it was recorded).
    #[serde(default, deserialize_with = "nan::vec", skip_serializing_if = "Vec::is_empty")]
    pub roc_auc: Vec<f64>,
    /// Positives among the queried trajectories after each round.
    pub queried_positives: Vec<usize>,
    /// The fit of each round.
    pub fits: Vec<FitNote>,
}

/// A model's AUCs on test environments, one entry per environment.
#[derive(Default)]
struct Evaluation {
    ap: Vec<f64>,
    trapezoid: Vec<f64>,
    roc_auc: Vec<f64>,
    trajectories: Vec<usize>,
    positives: Vec<usize>,
}

/// Evaluates a fitted model on test environments.
fn evaluate(model: &Model, note: &FitNote, tests: &[(Vec<String>, Vec<bool>)]) -> Result<Evaluation> {
    let mut out = Evaluation::default();
    for (trajectories, labels) in tests {
        let scores = model.scores(note, trajectories)?;
        out.ap.push(average_precision(&scores, labels));
        out.trapezoid.push(pr_auc_trapezoid(&scores, labels));
        out.roc_auc.push(roc_auc(&scores, labels));
        out.trajectories.push(trajectories.len());
        out.positives.push(labels.iter().filter(|&&l| l).count());
    }
    Ok(out)
}

#[derive(Default)]
struct Buckets {
    ap: BTreeMap<(String, usize, String, String), Vec<f64>>,
    trapezoid: BTreeMap<(String, usize, String, String), Vec<f64>>,
    fits: crate::registry::FitTally,
}

/// The models of `cells` in the spec's (legend) order.
fn ordered_models<'a>(models: &[ModelSpec], cells: impl Iterator<Item = &'a FitCell>) -> Vec<String> {
    let present: BTreeSet<&str> = cells.map(|c| c.model.name()).collect();
    models
        .iter()
        .map(ModelSpec::name)
        .filter(|n| present.contains(n))
        .map(str::to_string)
        .collect()
}

fn ordered_tasks<'a>(cells: impl Iterator<Item = &'a FitCell>) -> Vec<String> {
    let present: BTreeSet<String> = cells.map(|c| c.task.clone()).collect();
    let known = TABLE3.iter().chain(TABLE5.iter());
    known
        .map(|t| t.to_string())
        .filter(|t| present.contains(t))
        .collect()
}

fn task_rows(tasks: &[String]) -> String {
    let mut table = Table::new(["task", "world", "intent (regex)", "description"]);
    for id in tasks {
        if let Ok(task) = GridTask::get(id) {
            table.row([
                id.clone(),
                task.world().to_string(),
                format!("`{}`", task.regex().replace('|', "\\|")),
                task.description().to_string(),
            ]);
        }
    }
    table.to_markdown()
}

/// `c1: ISW*S`, the title of a task's panel.
fn panel_title(id: &str) -> String {
    GridTask::get(id).map_or_else(|_| id.to_string(), |t| format!("{id}: {}", t.regex()))
}

fn world_title(world: &str) -> &str {
    match world {
        "crafting" => "Crafting",
        "collection" => "Object collection",
        other => other,
    }
}

/// Table and plots of figure 2 or 7.
pub fn render_bars(
    spec: &BarsSpec,
    heading: &Heading<'_>,
    records: &[Measured<'_, FitCell>],
    base: &Path,
) -> Result<Vec<PathBuf>> {
    let mut buckets = Buckets::default();
    for record in records {
        let m: BarsMetrics = record.metrics_as()?;
        let cell = record.cell;
        let bucket = (
            cell.world.clone(),
            cell.n,
            cell.task.clone(),
            cell.model.name().to_string(),
        );
        buckets.fits.add(&m.fit.status);
        buckets.ap.entry(bucket.clone()).or_default().extend(&m.ap);
        buckets.trapezoid.entry(bucket).or_default().extend(&m.trapezoid);
    }
    let models = ordered_models(&spec.models, records.iter().map(|r| r.cell));
    let tasks = ordered_tasks(records.iter().map(|r| r.cell));
    let panels_keys: BTreeSet<(String, usize)> =
        buckets.ap.keys().map(|(w, n, _, _)| (w.clone(), *n)).collect();
    // Crafting first, then collection; N ascending.
    let mut panel_keys: Vec<(String, usize)> = panels_keys.into_iter().collect();
    panel_keys.sort_by_key(|(w, n)| (w != "crafting", *n));

    let mut panels = Vec::new();
    let mut sections = Vec::new();
    for (w, n) in &panel_keys {
        let groups: Vec<String> = tasks
            .iter()
            .filter(|t| {
                buckets
                    .ap
                    .keys()
                    .any(|(bw, bn, bt, _)| bw == w && bn == n && &bt == t)
            })
            .cloned()
            .collect();
        let mut table = Table::new(
            ["task".to_string()]
                .into_iter()
                .chain(models.iter().map(|m| format!("{m} AP")))
                .chain(models.iter().map(|m| format!("{m} trapezoid")))
                .chain(["n".to_string()]),
        );
        let mut values = vec![Vec::new(); models.len()];
        for task in &groups {
            let mut ap_cells = Vec::new();
            let mut trap_cells = Vec::new();
            let mut runs = 0;
            for (s, model) in models.iter().enumerate() {
                let key = (w.clone(), *n, task.clone(), model.clone());
                let ap = summarise(buckets.ap.get(&key).map_or(&[][..], Vec::as_slice));
                let trap = summarise(buckets.trapezoid.get(&key).map_or(&[][..], Vec::as_slice));
                values[s].push(estimate(&ap));
                ap_cells.push(format_ci(&ap));
                trap_cells.push(format_ci(&trap));
                runs = runs.max(ap.n);
            }
            table.row(
                [task.clone()]
                    .into_iter()
                    .chain(ap_cells)
                    .chain(trap_cells)
                    .chain([runs.to_string()]),
            );
        }
        sections.push((format!("{}, 2N = {}", world_title(w), 2 * n), table.to_markdown()));
        panels.push(BarPanel {
            title: format!("{}, 2N = {}", world_title(w), 2 * n),
            groups,
            values,
        });
    }
    let mut worlds: Vec<&String> = panel_keys.iter().map(|(w, _)| w).collect();
    worlds.dedup();
    for world in worlds {
        sections.push((
            format!("{}, every 2N pooled", world_title(world)),
            world_summary(&buckets, world, &models, &tasks),
        ));
    }
    let title = heading.text("AUC per task, 2N training demonstrations");
    let title = title.as_str();
    let columns = 3;
    let legend: Vec<(String, usize, bool)> = models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.clone(), i, false))
        .collect();
    let mut written = chart::bars(
        base,
        &Layout {
            title,
            legend: &legend,
            columns,
            panel_size: (520, 340),
        },
        &panels,
    )?;
    let about = format!(
        "AUC = area under the precision-recall curve over every trajectory of a test environment: \
         **AP** is average precision (scikit-learn's `average_precision_score`, the headline), \
         **trapezoid** the trapezoidal area of the same curve. Each entry is the mean ± the \
         half-width of the 95% Student t interval over n runs (training environment x test \
         environment). {} fit(s) failed and scored every trajectory 0.{}\n\n{}",
        buckets.fits.unfitted(),
        buckets.fits.partial_note(),
        task_rows(&tasks)
    );
    let md = document(title, &about, &sections);
    write_markdown(base, &md, &mut written)?;
    Ok(written)
}

/// One world's models over every task, N and run: mean AP with its 95% interval, and the tasks
/// each model wins (highest mean AP over the task's runs of every N; a tie counts for each).
fn world_summary(buckets: &Buckets, world: &str, models: &[String], tasks: &[String]) -> String {
    let pooled = |model: &str, task: Option<&str>| -> Vec<f64> {
        buckets
            .ap
            .iter()
            .filter(|((w, _, t, m), _)| w == world && m == model && task.is_none_or(|task| t == task))
            .flat_map(|(_, v)| v.iter().copied())
            .collect()
    };
    let world_tasks: Vec<&String> = tasks
        .iter()
        .filter(|t| buckets.ap.keys().any(|(w, _, bt, _)| w == world && &bt == t))
        .collect();
    let mut wins = vec![0usize; models.len()];
    for task in &world_tasks {
        let means: Vec<f64> = models
            .iter()
            .map(|m| summarise(&pooled(m, Some(task))).mean)
            .collect();
        let best = means
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        for (w, mean) in wins.iter_mut().zip(&means) {
            if best.is_finite() && *mean == best {
                *w += 1;
            }
        }
    }
    let mut table = Table::new(["model", "mean AP", "95% interval", "tasks won", "n"]);
    for (model, won) in models.iter().zip(&wins) {
        let ci = summarise(&pooled(model, None));
        let interval = if ci.half_width.is_finite() {
            format!("[{:.3}, {:.3}]", ci.mean - ci.half_width, ci.mean + ci.half_width)
        } else {
            "–".to_string()
        };
        let mean = if ci.mean.is_finite() {
            format!("{:.3}", ci.mean)
        } else {
            "–".to_string()
        };
        table.row([
            model.clone(),
            mean,
            interval,
            format!("{won} of {}", world_tasks.len()),
            ci.n.to_string(),
        ]);
    }
    table.to_markdown()
}

// ---------------------------------------------------------------- figure 3

/// Draws the data-efficiency figure (AP against the number of demonstrations) of `records` under `base`.
pub fn render_data_efficiency(
    spec: &DataEfficiencySpec,
    heading: &Heading<'_>,
    records: &[Measured<'_, FitCell>],
    base: &Path,
) -> Result<Vec<PathBuf>> {
    // (task, model, k) -> AP values.
    let mut ap: BTreeMap<(String, String, usize), Vec<f64>> = BTreeMap::new();
    let mut trap: BTreeMap<(String, String, usize), Vec<f64>> = BTreeMap::new();
    let mut demos: BTreeMap<(String, String, usize), Vec<f64>> = BTreeMap::new();
    for record in records {
        let m: BarsMetrics = record.metrics_as()?;
        let key = (
            record.cell.task.clone(),
            record.cell.model.name().to_string(),
            record.cell.k.unwrap_or(1),
        );
        ap.entry(key.clone()).or_default().extend(&m.ap);
        trap.entry(key.clone()).or_default().extend(&m.trapezoid);
        demos.entry(key).or_default().push(m.demos as f64);
    }
    let tasks = ordered_tasks(records.iter().map(|r| r.cell));
    let models = ordered_models(&spec.models, records.iter().map(|r| r.cell));
    // Colours: RERL 1x keeps the palette's first, RERL 2x its fourth (as before the registry
    // grew); the curves take the others in legend order.
    let curve_colours = [1, 2, 4, 5, 6, 7];
    let colour_of = |i: usize| curve_colours[i % curve_colours.len()];
    let curves: Vec<&String> = models.iter().filter(|m| *m != "RERL").collect();
    let mut panels = Vec::new();
    let mut table = Table::new([
        "task",
        "model",
        "K (10K demos)",
        "mean demos",
        "AP",
        "trapezoid",
        "n",
    ]);
    for task in &tasks {
        let mut series = Vec::new();
        let xs: BTreeSet<usize> = ap
            .keys()
            .filter(|(t, m, _)| t == task && m != "RERL")
            .map(|(_, _, k)| *k)
            .collect();
        let (x_lo, x_hi) = (
            xs.first().copied().unwrap_or(1) as f64,
            xs.last().copied().unwrap_or(1) as f64,
        );
        for model in &models {
            let model = model.as_str();
            let colour = curves.iter().position(|c| *c == model).map_or(0, colour_of);
            let ks: Vec<usize> = ap
                .keys()
                .filter(|(t, m, _)| t == task && m == model)
                .map(|(_, _, k)| *k)
                .collect();
            for &k in &ks {
                let key = (task.clone(), model.to_string(), k);
                let ci = summarise(&ap[&key]);
                table.row([
                    task.clone(),
                    model.to_string(),
                    format!("{k}x"),
                    format!("{:.1}", summarise(&demos[&key]).mean),
                    format_ci(&ci),
                    format_ci(&summarise(&trap[&key])),
                    ci.n.to_string(),
                ]);
                if model == "RERL" {
                    // A horizontal reference line across the LSTMs' range.
                    if let Some(e) = estimate(&ci) {
                        series.push(LineSeries {
                            points: vec![(x_lo, e), (x_hi, e)],
                            dashed: true,
                            colour: if k == 1 { 0 } else { 3 },
                        });
                    }
                }
            }
            if model != "RERL" {
                let points = ks
                    .iter()
                    .filter_map(|&k| {
                        estimate(&summarise(&ap[&(task.clone(), model.to_string(), k)]))
                            .map(|e| (k as f64, e))
                    })
                    .collect();
                series.push(LineSeries {
                    points,
                    dashed: false,
                    colour,
                });
            }
        }
        panels.push(LinePanel {
            title: panel_title(task),
            x_label: "K (10 K demonstrations)".into(),
            y_label: "AUC (AP)".into(),
            series,
            y_range: Some((0.0, 1.05)),
            clip: Some((0.0, 1.0)),
            integer_x: true,
        });
    }
    let mut legend = Vec::new();
    if models.iter().any(|m| m == "RERL") {
        legend.push(("RERL 1x".to_string(), 0, true));
        legend.push(("RERL 2x".to_string(), 3, true));
    }
    legend.extend(
        curves
            .iter()
            .enumerate()
            .map(|(i, m)| (m.to_string(), colour_of(i), false)),
    );
    let title = heading.text("The LSTMs with more demonstrations (10 K) against RERL with 10 and 20");
    let title = title.as_str();
    let mut written = chart::lines(
        base,
        &Layout {
            title,
            legend: &legend,
            columns: 5,
            panel_size: (330, 280),
        },
        &panels,
    )?;
    let about = format!(
        "AP = average precision (headline AUC), trapezoid = trapezoidal PR-AUC; mean ± 95% \
         interval half-width over n runs. Kx = 10 K demonstrations (K x 5 positive, K x 5 \
         negative as appendix B.4 samples them; all trajectories when the environment has \
         fewer).\n\n{}",
        task_rows(&tasks)
    );
    let md = document(title, &about, &[("Results".to_string(), table.to_markdown())]);
    write_markdown(base, &md, &mut written)?;
    Ok(written)
}

// ---------------------------------------------------------------- figure 4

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

/// Table and plots of figure 4.
pub fn render_interactive(
    spec: &InteractiveSpec,
    heading: &Heading<'_>,
    records: &[Measured<'_, InteractiveCell>],
    base: &Path,
) -> Result<Vec<PathBuf>> {
    // (task, model) -> per round AP values.
    let mut ap: BTreeMap<(String, String), Vec<Vec<f64>>> = BTreeMap::new();
    let mut trap: BTreeMap<(String, String), Vec<Vec<f64>>> = BTreeMap::new();
    let mut sizes: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for record in records {
        let m: InteractiveMetrics = record.metrics_as()?;
        let key = (
            record.cell.cell.task.clone(),
            record.cell.cell.model.name().to_string(),
        );
        sizes.insert(key.0.clone(), m.train_size.clone());
        let slots = ap
            .entry(key.clone())
            .or_insert_with(|| vec![Vec::new(); m.ap.len()]);
        for (i, v) in m.ap.iter().enumerate() {
            if let Some(slot) = slots.get_mut(i) {
                slot.push(*v);
            }
        }
        let slots = trap
            .entry(key)
            .or_insert_with(|| vec![Vec::new(); m.trapezoid.len()]);
        for (i, v) in m.trapezoid.iter().enumerate() {
            if let Some(slot) = slots.get_mut(i) {
                slot.push(*v);
            }
        }
    }
    let tasks = ordered_tasks(records.iter().map(|r| &r.cell.cell));
    let models = ordered_models(&spec.models, records.iter().map(|r| &r.cell.cell));
    let mut panels = Vec::new();
    let mut table = Table::new(["task", "model", "round (train size)", "AP", "trapezoid", "n"]);
    for task in &tasks {
        let train_sizes = sizes.get(task).cloned().unwrap_or_default();
        let mut series = Vec::new();
        for (colour, model) in models.iter().enumerate() {
            let Some(rounds) = ap.get(&(task.clone(), model.clone())) else {
                continue;
            };
            let traps = &trap[&(task.clone(), model.clone())];
            let mut points = Vec::new();
            for (i, values) in rounds.iter().enumerate() {
                let ci = summarise(values);
                let x = train_sizes.get(i).copied().unwrap_or(i) as f64;
                table.row([
                    task.clone(),
                    model.clone(),
                    format!("{} ({})", i + 1, x),
                    format_ci(&ci),
                    format_ci(&summarise(&traps[i])),
                    ci.n.to_string(),
                ]);
                if let Some(e) = estimate(&ci) {
                    points.push((x, e));
                }
            }
            series.push(LineSeries {
                points,
                dashed: false,
                colour,
            });
        }
        panels.push(LinePanel {
            title: panel_title(task),
            x_label: "training examples".into(),
            y_label: "AUC (AP)".into(),
            series,
            y_range: Some((0.0, 1.05)),
            clip: Some((0.0, 1.0)),
            integer_x: true,
        });
    }
    let legend: Vec<(String, usize, bool)> = models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.clone(), i, false))
        .collect();
    let title = heading.text("AUC with interactive queries");
    let title = title.as_str();
    let mut written = chart::lines(
        base,
        &Layout {
            title,
            legend: &legend,
            columns: 5,
            panel_size: (330, 280),
        },
        &panels,
    )?;
    let about = format!(
        "Each run starts with 2N = {} demonstrations from a training environment, is evaluated on \
         a first test environment, proposes w = {} of its trajectories (probability proportional \
         to the model's score, sigmoid for LSTM-LM), receives their true labels, refits, and \
         moves to the next test environment. AP = average precision (headline AUC); mean ± 95% \
         interval over n runs.\n\n{}",
        2 * spec.n,
        spec.w,
        task_rows(&tasks)
    );
    let md = document(title, &about, &[("Results".to_string(), table.to_markdown())]);
    write_markdown(base, &md, &mut written)?;
    Ok(written)
}
