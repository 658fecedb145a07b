//! The gridworld figures: 2 and 7 (AUC bars), 3 (more data for the LSTMs), 4 (interactive).

use std::collections::{BTreeMap, BTreeSet, HashSet};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_eval::{average_precision, pr_auc_trapezoid};
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::aggregate::{document, estimate, format_ci, summarise, Table};
use super::models::{self, FitNote, ModelKind, ModelSettings};
use super::seed::derive_seed;
use super::store::{nan, Record};
use super::world::{self, GridTask};
use super::{Cell, FigureName, Scale, Sweep};
use crate::plot::{self, BarPanel, Layout, LinePanel, LineSeries};

/// The protocol of figures 2 and 7.
#[derive(Debug, Clone, Serialize)]
pub struct BarsConfig {
    /// Task ids (Table 3 or Table 5).
    pub tasks: Vec<String>,
    /// Demonstrations per class: 2N demonstrations in all.
    pub ns: Vec<usize>,
    /// Training environments per task.
    pub train_envs: usize,
    /// Test environments per training environment.
    pub test_envs: usize,
    /// The models.
    pub models: Vec<ModelKind>,
    /// Training settings.
    pub settings: ModelSettings,
}

fn settings(scale: Scale) -> ModelSettings {
    ModelSettings {
        lstm_iterations: match scale {
            Scale::Smoke => 50,
            Scale::Paper => 6000,
        },
        synth_timeout_s: 60,
    }
}

impl BarsConfig {
    /// The protocol of `figure` (2 or 7) at `scale`.
    pub fn new(figure: FigureName, scale: Scale) -> Self {
        let tasks: Vec<String> = match (figure, scale) {
            (FigureName::Fig7, Scale::Paper) => world::TABLE5.to_vec(),
            (FigureName::Fig7, Scale::Smoke) => vec!["n1"],
            (_, Scale::Paper) => world::TABLE3.to_vec(),
            (_, Scale::Smoke) => vec!["c1", "f1"],
        }
        .into_iter()
        .map(String::from)
        .collect();
        match scale {
            Scale::Paper => BarsConfig {
                tasks,
                ns: vec![3, 5, 7],
                train_envs: 8,
                test_envs: 4,
                models: ModelKind::ALL.to_vec(),
                settings: settings(scale),
            },
            Scale::Smoke => BarsConfig {
                tasks,
                ns: vec![3],
                train_envs: 1,
                test_envs: 1,
                models: ModelKind::ALL.to_vec(),
                settings: settings(scale),
            },
        }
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

/// Keys of what the models of one run share: the training environment and its test
/// environments depend on (figure, task, training index) only, the demonstrations also on N, and
/// the models' own randomness on the whole cell key. So the models of a run see the same data,
/// and the Ns of one training environment differ only by the demonstrations.
fn env_key(figure: &str, task: &str, train: usize) -> String {
    format!("{figure}/{task}/train{train}")
}

/// A model's AUCs on test environments, one entry per environment.
#[derive(Default)]
struct Evaluation {
    ap: Vec<f64>,
    trapezoid: Vec<f64>,
    trajectories: Vec<usize>,
    positives: Vec<usize>,
}

/// Evaluates a fitted model on test environments.
fn evaluate(model: &models::Model, note: &FitNote, tests: &[(Vec<String>, Vec<bool>)]) -> Result<Evaluation> {
    let mut out = Evaluation::default();
    for (trajectories, labels) in tests {
        let scores = models::scores(model, note, trajectories)?;
        out.ap.push(average_precision(&scores, labels));
        out.trapezoid.push(pr_auc_trapezoid(&scores, labels));
        out.trajectories.push(trajectories.len());
        out.positives.push(labels.iter().filter(|&&l| l).count());
    }
    Ok(out)
}

/// What a cell that fits once records.
fn bars_metrics(eval: Evaluation, demos: &[Labelled], fit: FitNote) -> BarsMetrics {
    BarsMetrics {
        ap: eval.ap,
        trapezoid: eval.trapezoid,
        test_trajectories: eval.trajectories,
        test_positives: eval.positives,
        demos: demos.len(),
        demo_positives: demos.iter().filter(|d| d.label).count(),
        fit,
    }
}

/// The test environments of a run, with the task's labels.
fn test_envs(
    task: &GridTask,
    figure_seed: u64,
    base: &str,
    count: usize,
) -> Result<Vec<(Vec<String>, Vec<bool>)>> {
    (0..count)
        .map(|j| {
            let seed = derive_seed(figure_seed, &format!("{base}/test{j}"));
            let trajectories = world::test_environment(task, seed)?;
            let labels = trajectories.iter().map(|t| task.label(t)).collect();
            Ok((trajectories, labels))
        })
        .collect()
}

fn params(pairs: &[(&str, Value)]) -> BTreeMap<String, Value> {
    pairs.iter().map(|(k, v)| ((*k).to_string(), v.clone())).collect()
}

/// The sweep of figure 2 or 7.
pub fn bars_sweep(figure: FigureName, scale: Scale, figure_seed: u64) -> Result<Sweep<'static>> {
    let config = BarsConfig::new(figure, scale);
    let fig = figure.as_str();
    let mut cells = Vec::new();
    for task_id in &config.tasks {
        let task = world::task(task_id)?;
        for &n in &config.ns {
            for train in 0..config.train_envs {
                for &kind in &config.models {
                    let key = format!("{fig}/{task_id}/n{n}/train{train}/{}", kind.name());
                    let settings = config.settings;
                    let test_count = config.test_envs;
                    let base = env_key(fig, task_id, train);
                    cells.push(Cell {
                        params: params(&[
                            ("world", Value::from(task.world)),
                            ("task", Value::from(task_id.as_str())),
                            ("n", Value::from(n)),
                            ("train", Value::from(train)),
                            ("model", Value::from(kind.name())),
                        ]),
                        seed: derive_seed(figure_seed, &key),
                        key,
                        run: Box::new(move |seed| {
                            let env_seed = derive_seed(figure_seed, &base);
                            let demos = world::demonstrations(&task, n, env_seed)?;
                            let tests = test_envs(&task, figure_seed, &base, test_count)?;
                            let mut model = models::make(kind, &settings, &task.alphabet(), seed);
                            let fit = models::fit(&mut model, &demos, false);
                            let eval = evaluate(&model, &fit, &tests)?;
                            Ok(serde_json::to_value(bars_metrics(eval, &demos, fit))?)
                        }),
                    });
                }
            }
        }
    }
    Ok(Sweep {
        cells,
        config: serde_json::to_value(&config)?,
    })
}

/// Values of one (panel, group, series) bucket.
#[derive(Default)]
struct Buckets {
    ap: BTreeMap<(String, usize, String, String), Vec<f64>>,
    trapezoid: BTreeMap<(String, usize, String, String), Vec<f64>>,
    failed_fits: usize,
}

fn ordered_models(records: &[Record]) -> Vec<String> {
    let present: BTreeSet<String> = records
        .iter()
        .filter_map(|r| r.param_str("model").ok().map(String::from))
        .collect();
    let mut out: Vec<String> = ModelKind::ALL
        .iter()
        .map(|k| k.name().to_string())
        .filter(|n| present.contains(n))
        .collect();
    out.extend(present.into_iter().filter(|n| ModelKind::from_name(n).is_none()));
    out
}

fn ordered_tasks(records: &[Record]) -> Vec<String> {
    let present: BTreeSet<String> = records
        .iter()
        .filter_map(|r| r.param_str("task").ok().map(String::from))
        .collect();
    let known = world::TABLE3.iter().chain(world::TABLE5.iter());
    known
        .map(|t| t.to_string())
        .filter(|t| present.contains(t))
        .collect()
}

fn task_rows(tasks: &[String]) -> String {
    let mut table = Table::new(["task", "world", "intent (regex)", "description"]);
    for id in tasks {
        if let Ok(task) = world::task(id) {
            table.row([
                id.clone(),
                task.world.to_string(),
                format!("`{}`", task.regex.replace('|', "\\|")),
                task.description.to_string(),
            ]);
        }
    }
    table.to_markdown()
}

/// `c1: ISW*S`, the title of a task's panel.
fn panel_title(id: &str) -> String {
    world::task(id).map_or_else(|_| id.to_string(), |t| format!("{id}: {}", t.regex))
}

fn world_title(world: &str) -> &str {
    match world {
        "crafting" => "Crafting",
        "collection" => "Object collection",
        other => other,
    }
}

/// Table and plots of figure 2 or 7.
pub fn render_bars(figure: FigureName, records: &[Record], base: &Path) -> Result<Vec<PathBuf>> {
    let mut buckets = Buckets::default();
    for record in records {
        let m: BarsMetrics = record.metrics_as()?;
        let bucket = (
            record.param_str("world")?.to_string(),
            record.param_u64("n")? as usize,
            record.param_str("task")?.to_string(),
            record.param_str("model")?.to_string(),
        );
        if m.fit.status != "ok" {
            buckets.failed_fits += 1;
        }
        buckets.ap.entry(bucket.clone()).or_default().extend(&m.ap);
        buckets.trapezoid.entry(bucket).or_default().extend(&m.trapezoid);
    }
    let models = ordered_models(records);
    let tasks = ordered_tasks(records);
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
    let (title, columns) = match figure {
        FigureName::Fig7 => ("Figure 7: non-structured crafting tasks (Table 5)", 3),
        _ => ("Figure 2: AUC per task, 2N training demonstrations", 3),
    };
    let legend: Vec<(String, usize, bool)> = models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.clone(), i, false))
        .collect();
    let mut written = plot::bars(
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
         environment). {} fit(s) failed and scored every trajectory 0.\n\n{}",
        buckets.failed_fits,
        task_rows(&tasks)
    );
    let md = document(title, &about, &sections);
    let md_path = base.with_extension("md");
    std::fs::write(&md_path, md).with_context(|| format!("writing {}", md_path.display()))?;
    written.push(md_path);
    Ok(written)
}

// ---------------------------------------------------------------- figure 3

/// The protocol of figure 3.
#[derive(Debug, Clone, Serialize)]
pub struct DataEfficiencyConfig {
    /// Task ids.
    pub tasks: Vec<String>,
    /// The LSTMs get 10 K demonstrations for each K here.
    pub ks: Vec<usize>,
    /// RERL's reference lines: 10 K demonstrations for each K here (1x and 2x).
    pub rerl_ks: Vec<usize>,
    /// Training environments per task.
    pub train_envs: usize,
    /// Test environments per training environment.
    pub test_envs: usize,
    /// Training settings.
    pub settings: ModelSettings,
}

impl DataEfficiencyConfig {
    /// The protocol at `scale`.
    pub fn new(scale: Scale) -> Self {
        match scale {
            // Eight training environments (32 runs, as figure 2) and K up to 4: the LSTMs'
            // training time grows with the data, and K = 8 would take most of an hour here.
            Scale::Paper => DataEfficiencyConfig {
                tasks: world::TABLE3.iter().map(|s| s.to_string()).collect(),
                ks: vec![1, 2, 4],
                rerl_ks: vec![1, 2],
                train_envs: 8,
                test_envs: 4,
                settings: settings(scale),
            },
            Scale::Smoke => DataEfficiencyConfig {
                tasks: vec!["c1".to_string()],
                ks: vec![1, 2],
                rerl_ks: vec![1, 2],
                train_envs: 1,
                test_envs: 1,
                settings: settings(scale),
            },
        }
    }
}

/// The sweep of figure 3.
pub fn data_efficiency_sweep(scale: Scale, figure_seed: u64) -> Result<Sweep<'static>> {
    let config = DataEfficiencyConfig::new(scale);
    let mut cells = Vec::new();
    let mut runs: Vec<(ModelKind, usize)> = Vec::new();
    for &k in &config.rerl_ks {
        runs.push((ModelKind::Rerl, k));
    }
    for kind in [ModelKind::LstmLm, ModelKind::LstmCls] {
        for &k in &config.ks {
            runs.push((kind, k));
        }
    }
    for task_id in &config.tasks {
        let task = world::task(task_id)?;
        for train in 0..config.train_envs {
            for &(kind, k) in &runs {
                let key = format!("fig3/{task_id}/train{train}/k{k}/{}", kind.name());
                let settings = config.settings;
                let test_count = config.test_envs;
                let base = env_key("fig3", task_id, train);
                cells.push(Cell {
                    params: params(&[
                        ("world", Value::from(task.world)),
                        ("task", Value::from(task_id.as_str())),
                        ("k", Value::from(k)),
                        ("train", Value::from(train)),
                        ("model", Value::from(kind.name())),
                    ]),
                    seed: derive_seed(figure_seed, &key),
                    key,
                    run: Box::new(move |seed| {
                        let n = 5 * k;
                        let env_seed = derive_seed(figure_seed, &base);
                        let demos = world::demonstrations(&task, n, env_seed)?;
                        let tests = test_envs(&task, figure_seed, &base, test_count)?;
                        let mut model = models::make(kind, &settings, &task.alphabet(), seed);
                        let fit = models::fit(&mut model, &demos, false);
                        let eval = evaluate(&model, &fit, &tests)?;
                        Ok(serde_json::to_value(bars_metrics(eval, &demos, fit))?)
                    }),
                });
            }
        }
    }
    Ok(Sweep {
        cells,
        config: serde_json::to_value(&config)?,
    })
}

/// Table and plots of figure 3.
pub fn render_data_efficiency(records: &[Record], base: &Path) -> Result<Vec<PathBuf>> {
    // (task, model, k) -> AP values.
    let mut ap: BTreeMap<(String, String, usize), Vec<f64>> = BTreeMap::new();
    let mut trap: BTreeMap<(String, String, usize), Vec<f64>> = BTreeMap::new();
    let mut demos: BTreeMap<(String, String, usize), Vec<f64>> = BTreeMap::new();
    for record in records {
        let m: BarsMetrics = record.metrics_as()?;
        let key = (
            record.param_str("task")?.to_string(),
            record.param_str("model")?.to_string(),
            record.param_u64("k")? as usize,
        );
        ap.entry(key.clone()).or_default().extend(&m.ap);
        trap.entry(key.clone()).or_default().extend(&m.trapezoid);
        demos.entry(key).or_default().push(m.demos as f64);
    }
    let tasks = ordered_tasks(records);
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
        for (colour, model) in ["RERL", "LSTM-LM", "LSTM-CLS"].iter().enumerate() {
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
                if *model == "RERL" {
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
            if *model != "RERL" {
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
            integer_x: true,
        });
    }
    let legend = vec![
        ("RERL 1x".to_string(), 0, true),
        ("RERL 2x".to_string(), 3, true),
        ("LSTM-LM".to_string(), 1, false),
        ("LSTM-CLS".to_string(), 2, false),
    ];
    let title = "Figure 3: the LSTMs with more demonstrations (10 K) against RERL with 10 and 20";
    let mut written = plot::lines(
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
    let md_path = base.with_extension("md");
    std::fs::write(&md_path, md).with_context(|| format!("writing {}", md_path.display()))?;
    written.push(md_path);
    Ok(written)
}

// ---------------------------------------------------------------- figure 4

/// The protocol of figure 4 (appendix B.5).
#[derive(Debug, Clone, Serialize)]
pub struct InteractiveConfig {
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
    /// The models.
    pub models: Vec<ModelKind>,
    /// Training settings (LSTMs: this many iterations at the start and after each query round).
    pub settings: ModelSettings,
}

impl InteractiveConfig {
    /// The protocol at `scale`.
    pub fn new(scale: Scale) -> Self {
        match scale {
            Scale::Paper => InteractiveConfig {
                tasks: world::TABLE3.iter().map(|s| s.to_string()).collect(),
                n: 3,
                w: 4,
                rounds: 3,
                runs: 8,
                models: ModelKind::ALL.to_vec(),
                settings: settings(scale),
            },
            Scale::Smoke => InteractiveConfig {
                tasks: vec!["c1".to_string()],
                n: 3,
                w: 4,
                rounds: 3,
                runs: 1,
                models: ModelKind::ALL.to_vec(),
                settings: settings(scale),
            },
        }
    }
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
    /// Positives among the queried trajectories after each round.
    pub queried_positives: Vec<usize>,
    /// The fit of each round.
    pub fits: Vec<FitNote>,
}

/// The sweep of figure 4.
pub fn interactive_sweep(scale: Scale, figure_seed: u64) -> Result<Sweep<'static>> {
    let config = InteractiveConfig::new(scale);
    let mut cells = Vec::new();
    for task_id in &config.tasks {
        let task = world::task(task_id)?;
        for run in 0..config.runs {
            for &kind in &config.models {
                let key = format!("fig4/{task_id}/run{run}/{}", kind.name());
                let (settings, n, w, rounds) = (config.settings, config.n, config.w, config.rounds);
                let base = env_key("fig4", task_id, run);
                cells.push(Cell {
                    params: params(&[
                        ("world", Value::from(task.world)),
                        ("task", Value::from(task_id.as_str())),
                        ("run", Value::from(run)),
                        ("model", Value::from(kind.name())),
                    ]),
                    seed: derive_seed(figure_seed, &key),
                    key,
                    run: Box::new(move |seed| {
                        let env_seed = derive_seed(figure_seed, &base);
                        let mut data = world::demonstrations(&task, n, env_seed)?;
                        let tests = test_envs(&task, figure_seed, &base, rounds)?;
                        let mut model = models::make(kind, &settings, &task.alphabet(), seed);
                        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, "queries"));
                        let mut metrics = InteractiveMetrics {
                            train_size: Vec::new(),
                            ap: Vec::new(),
                            trapezoid: Vec::new(),
                            queried_positives: Vec::new(),
                            fits: Vec::new(),
                        };
                        for (round, test) in tests.iter().enumerate() {
                            let fit = models::fit(&mut model, &data, round > 0);
                            let eval = evaluate(&model, &fit, std::slice::from_ref(test))?;
                            metrics.train_size.push(data.len());
                            metrics.ap.extend(eval.ap);
                            metrics.trapezoid.extend(eval.trapezoid);
                            if round + 1 < rounds {
                                let exclude: HashSet<String> =
                                    data.iter().map(|d| d.trajectory.clone()).collect();
                                let queries = if fit.status == "ok" {
                                    rerl_reward::propose_queries(
                                        model.as_dyn(),
                                        &test.0,
                                        &exclude,
                                        w,
                                        &mut rng,
                                    )?
                                } else {
                                    uniform_queries(&test.0, &exclude, w, &mut rng)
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
                        Ok(serde_json::to_value(metrics)?)
                    }),
                });
            }
        }
    }
    Ok(Sweep {
        cells,
        config: serde_json::to_value(&config)?,
    })
}

/// Queries drawn uniformly (after a failed fit there are no scores to draw by).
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
pub fn render_interactive(records: &[Record], base: &Path) -> Result<Vec<PathBuf>> {
    // (task, model) -> per round AP values.
    let mut ap: BTreeMap<(String, String), Vec<Vec<f64>>> = BTreeMap::new();
    let mut trap: BTreeMap<(String, String), Vec<Vec<f64>>> = BTreeMap::new();
    let mut sizes: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for record in records {
        let m: InteractiveMetrics = record.metrics_as()?;
        let key = (
            record.param_str("task")?.to_string(),
            record.param_str("model")?.to_string(),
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
    let tasks = ordered_tasks(records);
    let models = ordered_models(records);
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
            integer_x: true,
        });
    }
    let legend: Vec<(String, usize, bool)> = models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.clone(), i, false))
        .collect();
    let title = "Figure 4: AUC with interactive queries (w = 4 after each test environment)";
    let mut written = plot::lines(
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
        "Each run starts with 2N = 6 demonstrations from a training environment, is evaluated on \
         a first test environment, proposes w = 4 of its trajectories (probability proportional \
         to the model's score, sigmoid for LSTM-LM), receives their true labels, refits, and \
         moves to the next test environment. AP = average precision (headline AUC); mean ± 95% \
         interval over n runs.\n\n{}",
        task_rows(&tasks)
    );
    let md = document(title, &about, &[("Results".to_string(), table.to_markdown())]);
    let md_path = base.with_extension("md");
    std::fs::write(&md_path, md).with_context(|| format!("writing {}", md_path.display()))?;
    written.push(md_path);
    Ok(written)
}
