//! Figure 5: Overcooked (section 3.2, appendix B.6). A trajectory is both chefs' interaction
//! string over `O P D S`; it is positive when a soup is served within 50 timesteps.
//!
//! The paper's demonstrator is a behaviour-cloned policy of human play. Without the imported
//! human data the noisy greedy pair stands in for it (its failures are the negatives, as the
//! cloned policy's are), and the figure's title says so.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use anyhow::{Context, Result};
use rand::seq::{IndexedRandom, SliceRandom};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_baselines::{ClonedPolicy, CloningConfig};
use rerl_envs::overcooked::human::load_trials;
use rerl_envs::overcooked::{rollout, GreedyAgent, Layout, NoisyGreedyAgent, RandomAgent, RolloutConfig};
use rerl_envs::{Overcooked, Policy};
use rerl_eval::{average_precision, pr_auc_trapezoid};
use rerl_lang::{Alphabet, CostModel};
use rerl_reward::{Labelled, Rerl, RerlConfig};
use rerl_synth::Limits;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::aggregate::{document, estimate, format_ci, summarise, Table};
use super::models::{self, FitNote, Model, ModelKind, ModelSettings};
use super::seed::derive_seed;
use super::store::{nan, Record};
use super::{Cell, Scale, Sweep};
use crate::plot::{self, Layout as PlotLayout, LinePanel, LineSeries};

#[path = "overcooked_human.rs"]
mod human;

/// cramped_room of the Overcooked-AI layouts (NOTES.md section 3), used when `RERL_DATA` does not
/// point at the layout files.
const CRAMPED_ROOM: [&str; 4] = ["XXPXX", "O  2O", "X1  X", "XDXSX"];

/// The protocol of figure 5.
#[derive(Debug, Clone, Serialize)]
pub struct OvercookedConfig {
    /// The layout's name.
    pub layout: String,
    /// Timesteps per rollout: 50, the label's horizon, so that a trajectory is the interaction
    /// string of the labelled window (the paper's examples, `OPOPOPDPS`, end at the serve).
    pub steps: u32,
    /// Demonstrator rollouts (noisy greedy pair standing in for the cloned policy).
    pub demonstrator_rollouts: usize,
    /// Random-pair rollouts (more negatives).
    pub random_rollouts: usize,
    /// Probability of a random action of the noisy greedy demonstrator: rollout i uses the
    /// i-th step (mod 10) of a ladder from the first to the second value, a demonstrator of
    /// varying skill that sometimes fails.
    pub demonstrator_epsilon: (f64, f64),
    /// Out-of-distribution heuristic rollouts added to the test set (greedy chef paired with a
    /// chef of noise `heuristic_epsilon`).
    pub heuristic_rollouts: usize,
    /// Noise of the heuristic policy's second chef (a ladder as for the demonstrator).
    pub heuristic_epsilon: (f64, f64),
    /// Demonstration counts (sampled from the training half).
    pub counts: Vec<usize>,
    /// Runs per count.
    pub runs: usize,
    /// RERL's penalty per misclassified demonstration (noise tolerance: human-like
    /// demonstrations contradict each other).
    pub noise_lambda: u32,
    /// Epochs of behaviour cloning (when the human trials are imported).
    pub cloning_epochs: usize,
    /// Training settings.
    pub settings: ModelSettings,
}

impl OvercookedConfig {
    /// The protocol at `scale`.
    pub fn new(scale: Scale) -> Self {
        let base = OvercookedConfig {
            layout: "cramped_room".into(),
            steps: 50,
            demonstrator_rollouts: 400,
            random_rollouts: 200,
            demonstrator_epsilon: (0.1, 0.7),
            heuristic_rollouts: 100,
            heuristic_epsilon: (0.0, 0.9),
            counts: vec![10, 20, 50, 100],
            runs: 5,
            noise_lambda: 200,
            cloning_epochs: 100,
            settings: ModelSettings {
                lstm_iterations: 6000,
                synth_timeout_s: 60,
            },
        };
        match scale {
            Scale::Paper => base,
            Scale::Smoke => OvercookedConfig {
                demonstrator_rollouts: 40,
                random_rollouts: 20,
                heuristic_rollouts: 10,
                counts: vec![10],
                runs: 1,
                cloning_epochs: 3,
                settings: ModelSettings {
                    lstm_iterations: 50,
                    synth_timeout_s: 20,
                },
                ..base
            },
        }
    }
}

fn layout(name: &str) -> Result<Layout> {
    if let Some(dir) = std::env::var_os("RERL_DATA") {
        let path = Path::new(&dir)
            .join("overcooked/layouts")
            .join(format!("{name}.layout"));
        if path.exists() {
            return Layout::load(&path).with_context(|| format!("loading {}", path.display()));
        }
    }
    anyhow::ensure!(name == "cramped_room", "layout {name} needs RERL_DATA");
    Ok(Layout::from_rows(name, &CRAMPED_ROOM)?)
}

/// Labelled rollouts of a policy pair, each with its own seed.
fn rollouts(
    env: &Overcooked,
    make: &dyn Fn(usize) -> [Box<dyn Policy>; 2],
    count: usize,
    steps: u32,
    seed: u64,
    tag: &str,
) -> Vec<Labelled> {
    let config = RolloutConfig {
        steps,
        ..RolloutConfig::default()
    };
    (0..count)
        .map(|i| {
            let [mut a, mut b] = make(i);
            let out = rollout(
                env,
                [a.as_mut(), b.as_mut()],
                &config,
                derive_seed(seed, &format!("{tag}{i}")),
            );
            Labelled::new(out.string(false), out.label)
        })
        .collect()
}

/// The data set of figure 5: training pool, in-distribution test set, out-of-distribution set.
struct DataSet {
    train: Vec<Labelled>,
    test: Vec<Labelled>,
    heuristic: Vec<Labelled>,
    demonstrator: String,
}

/// Step `i % 10` of a ladder of ten values from `range.0` to `range.1`.
fn ladder(range: (f64, f64), i: usize) -> f64 {
    range.0 + (range.1 - range.0) * (i % 10) as f64 / 9.0
}

/// The smallest share of served-in-time rollouts for which the cloned policy is used.
const MIN_SERVE_RATE: f64 = 0.05;

/// The human trials imported by `cargo xtask data overcooked` (git-ignored).
fn human_trials_path() -> PathBuf {
    super::repo_root().join("experiments/data/overcooked/train_trials.jsonl")
}

/// The paper's demonstrator: a policy cloned from the human trials of the layout, when they are
/// imported.
fn cloned_policy(config: &OvercookedConfig, env: &Overcooked, seed: u64) -> Result<Option<ClonedPolicy>> {
    let path = human_trials_path();
    if !path.exists() {
        return Ok(None);
    }
    let trials = load_trials(&path)?;
    let mut examples = Vec::new();
    for trial in trials.iter().filter(|t| t.layout == config.layout) {
        let transitions = trial.transitions(env)?;
        examples.extend(rerl_baselines::demonstrations(env, &transitions));
    }
    if examples.is_empty() {
        return Ok(None);
    }
    let policy = ClonedPolicy::fit(
        &examples,
        &CloningConfig {
            seed,
            epochs: config.cloning_epochs,
            ..CloningConfig::default()
        },
    )?;
    Ok(Some(policy))
}

fn data_set(config: &OvercookedConfig, seed: u64) -> Result<DataSet> {
    let env = Overcooked::new(layout(&config.layout)?);
    let eps = config.demonstrator_epsilon;
    let cloned = cloned_policy(config, &env, derive_seed(seed, "cloning"))?;
    let cloned_pool = cloned.as_ref().map(|policy| {
        rollouts(
            &env,
            &|_| [Box::new(policy.clone()), Box::new(policy.clone())],
            config.demonstrator_rollouts,
            config.steps,
            seed,
            "demonstrator",
        )
    });
    let served = |pool: &[Labelled]| pool.iter().filter(|l| l.label).count();
    // The cloned policy is the paper's demonstrator, but only if it succeeds often enough to
    // give positives; otherwise the noisy greedy pair stands in, and the note says why.
    let (mut pool, demonstrator) = match cloned_pool {
        Some(pool) if served(&pool) as f64 >= MIN_SERVE_RATE * pool.len() as f64 => {
            let note = format!(
                "behaviour-cloned policy of the human trials ({} of {} rollouts served within 50 \
                 timesteps)",
                served(&pool),
                pool.len()
            );
            (pool, note)
        }
        other => {
            let why = match &other {
                Some(pool) => format!(
                    "the policy cloned from the human trials served within 50 timesteps in only {} \
                     of {} rollouts",
                    served(pool),
                    pool.len()
                ),
                None => "the human trials are not imported (`cargo xtask data overcooked`)".into(),
            };
            let pool = rollouts(
                &env,
                &|i| {
                    let e = ladder(eps, i);
                    [
                        Box::new(NoisyGreedyAgent::new(e)),
                        Box::new(NoisyGreedyAgent::new(e)),
                    ]
                },
                config.demonstrator_rollouts,
                config.steps,
                seed,
                "demonstrator",
            );
            let note = format!(
                "noisy greedy pair (epsilon {} to {}; {} of {} rollouts served within 50 timesteps) \
                 standing in for the cloned policy, because {why}",
                eps.0,
                eps.1,
                served(&pool),
                pool.len()
            );
            (pool, note)
        }
    };
    pool.extend(rollouts(
        &env,
        &|_| [Box::new(RandomAgent), Box::new(RandomAgent)],
        config.random_rollouts,
        config.steps,
        seed,
        "random",
    ));
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, "split"));
    pool.shuffle(&mut rng);
    let test = pool.split_off(pool.len() / 2);
    let h = config.heuristic_epsilon;
    let heuristic = rollouts(
        &env,
        &|i| {
            [
                Box::new(GreedyAgent),
                Box::new(NoisyGreedyAgent::new(ladder(h, i))),
            ]
        },
        config.heuristic_rollouts,
        config.steps,
        seed,
        "heuristic",
    );
    Ok(DataSet {
        train: pool,
        test,
        heuristic,
        demonstrator,
    })
}

/// What a figure-5 cell records.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct OvercookedMetrics {
    /// AP on the test set (demonstrator and random held out, plus the heuristic rollouts).
    #[serde(deserialize_with = "nan::f64")]
    pub ap: f64,
    /// Trapezoidal PR-AUC on the same.
    #[serde(deserialize_with = "nan::f64")]
    pub trapezoid: f64,
    /// AP on the held-out in-distribution part alone.
    #[serde(deserialize_with = "nan::f64")]
    pub ap_in_distribution: f64,
    /// AP on the heuristic (out-of-distribution) part alone.
    #[serde(deserialize_with = "nan::f64")]
    pub ap_heuristic: f64,
    /// Demonstrations and positives among them.
    pub demos: usize,
    /// Positive demonstrations.
    pub demo_positives: usize,
    /// Test trajectories and positives among them.
    pub test: usize,
    /// Positive test trajectories.
    pub test_positives: usize,
    /// Which policy produced the demonstrations.
    pub demonstrator: String,
    /// The fit.
    pub fit: FitNote,
}

fn make_model(kind: ModelKind, config: &OvercookedConfig, seed: u64) -> Result<Model> {
    let alphabet = Alphabet::new("OPDS")?;
    Ok(match kind {
        ModelKind::Rerl => Model::Rerl(Rerl::new(RerlConfig {
            cost: CostModel::table4(),
            k: 1,
            limits: Limits {
                timeout: Some(Duration::from_secs(config.settings.synth_timeout_s)),
                ..Limits::default()
            },
            alphabet: Some(alphabet),
            noise_lambda: Some(config.noise_lambda),
            ..RerlConfig::default()
        })),
        other => models::make(other, &config.settings, &alphabet, seed),
    })
}

fn auc(model: &Model, fit: &FitNote, set: &[Labelled]) -> Result<(f64, f64)> {
    let trajectories: Vec<String> = set.iter().map(|l| l.trajectory.clone()).collect();
    let labels: Vec<bool> = set.iter().map(|l| l.label).collect();
    let scores = models::scores(model, fit, &trajectories)?;
    Ok((
        average_precision(&scores, &labels),
        pr_auc_trapezoid(&scores, &labels),
    ))
}

/// The sweep of figure 5.
pub fn sweep(scale: Scale, figure_seed: u64) -> Result<Sweep<'static>> {
    let config = OvercookedConfig::new(scale);
    let data_seed = derive_seed(figure_seed, "fig5/data");
    // Built once (cloning and rollouts), shared by every cell; a pure function of the seed.
    let shared: Arc<OnceLock<Result<DataSet, String>>> = Arc::new(OnceLock::new());
    let mut cells = Vec::new();
    for &count in &config.counts {
        for run in 0..config.runs {
            for kind in ModelKind::ALL {
                let key = format!("fig5/m{count}/run{run}/{}", kind.name());
                let config = config.clone();
                let shared = Arc::clone(&shared);
                let demo_seed = derive_seed(figure_seed, &format!("fig5/m{count}/run{run}"));
                cells.push(Cell {
                    params: BTreeMap::from([
                        ("count".to_string(), Value::from(count)),
                        ("run".to_string(), Value::from(run)),
                        ("model".to_string(), Value::from(kind.name())),
                    ]),
                    seed: derive_seed(figure_seed, &key),
                    key,
                    run: Box::new(move |seed| {
                        let data = shared
                            .get_or_init(|| data_set(&config, data_seed).map_err(|e| format!("{e:#}")))
                            .as_ref()
                            .map_err(|e| anyhow::anyhow!("fig5 data set: {e}"))?;
                        let mut rng = ChaCha8Rng::seed_from_u64(demo_seed);
                        let demos: Vec<Labelled> =
                            data.train.choose_multiple(&mut rng, count).cloned().collect();
                        let mut model = make_model(kind, &config, seed)?;
                        let fit = models::fit(&mut model, &demos, false);
                        let mut test = data.test.clone();
                        test.extend(data.heuristic.iter().cloned());
                        let (ap, trapezoid) = auc(&model, &fit, &test)?;
                        let (ap_in_distribution, _) = auc(&model, &fit, &data.test)?;
                        let (ap_heuristic, _) = auc(&model, &fit, &data.heuristic)?;
                        Ok(serde_json::to_value(OvercookedMetrics {
                            ap,
                            trapezoid,
                            ap_in_distribution,
                            ap_heuristic,
                            demos: demos.len(),
                            demo_positives: demos.iter().filter(|d| d.label).count(),
                            test: test.len(),
                            test_positives: test.iter().filter(|d| d.label).count(),
                            demonstrator: data.demonstrator.clone(),
                            fit,
                        })?)
                    }),
                });
            }
        }
    }
    // The second experiment, on windows of the human trials, when they are imported.
    let human_status = match human::cells(&config, figure_seed) {
        Ok(human) => {
            let status = format!("{} cells", human.len());
            cells.extend(human);
            status
        }
        Err(why) => {
            eprintln!("fig5: human-window variant {why}");
            why
        }
    };
    let mut config = serde_json::to_value(&config)?;
    config["human_windows"] = Value::from(human_status);
    Ok(Sweep { cells, config })
}

/// Table and plots of figure 5.
pub fn render(records: &[Record], base: &Path) -> Result<Vec<PathBuf>> {
    type Key = (String, usize);
    let mut ap: BTreeMap<Key, Vec<f64>> = BTreeMap::new();
    let mut trap: BTreeMap<Key, Vec<f64>> = BTreeMap::new();
    let mut ap_in: BTreeMap<Key, Vec<f64>> = BTreeMap::new();
    let mut ap_ood: BTreeMap<Key, Vec<f64>> = BTreeMap::new();
    let mut failed = 0;
    let mut demonstrator = String::new();
    let mut regexes: BTreeSet<String> = BTreeSet::new();
    let (human_records, records): (Vec<&Record>, Vec<&Record>) =
        records.iter().partition(|r| r.key.starts_with("fig5/human/"));
    for record in records {
        let m: OvercookedMetrics = record.metrics_as()?;
        let key = (
            record.param_str("model")?.to_string(),
            record.param_u64("count")? as usize,
        );
        ap.entry(key.clone()).or_default().push(m.ap);
        trap.entry(key.clone()).or_default().push(m.trapezoid);
        ap_in.entry(key.clone()).or_default().push(m.ap_in_distribution);
        ap_ood.entry(key).or_default().push(m.ap_heuristic);
        if m.fit.status != "ok" {
            failed += 1;
        }
        demonstrator.clone_from(&m.demonstrator);
        if !m.fit.regex.is_empty() {
            regexes.insert(m.fit.regex.clone());
        }
    }
    let mut table = Table::new([
        "model",
        "demonstrations",
        "AP (all test)",
        "trapezoid",
        "AP in-distribution",
        "AP heuristic (OOD)",
        "n",
    ]);
    let mut series = Vec::new();
    for (colour, kind) in ModelKind::ALL.iter().enumerate() {
        let name = kind.name().to_string();
        let mut points = Vec::new();
        for (key, values) in ap.range((name.clone(), 0)..=(name.clone(), usize::MAX)) {
            let ci = summarise(values);
            table.row([
                name.clone(),
                key.1.to_string(),
                format_ci(&ci),
                format_ci(&summarise(&trap[key])),
                format_ci(&summarise(&ap_in[key])),
                format_ci(&summarise(&ap_ood[key])),
                ci.n.to_string(),
            ]);
            if let Some(e) = estimate(&ci) {
                points.push((key.1 as f64, e));
            }
        }
        if !points.is_empty() {
            series.push(LineSeries {
                points,
                dashed: false,
                colour,
            });
        }
    }
    let legend: Vec<(String, usize, bool)> = ModelKind::ALL
        .iter()
        .enumerate()
        .map(|(i, k)| (k.name().to_string(), i, false))
        .collect();
    let title = if demonstrator.starts_with("behaviour-cloned") {
        "Figure 5: Overcooked, demonstrations from the behaviour-cloned policy".to_string()
    } else {
        "Figure 5: Overcooked (noisy greedy demonstrator standing in for the cloned policy)".to_string()
    };
    let title = title.as_str();
    let mut panels = vec![LinePanel {
        title: "cramped_room rollouts, positive = soup served within 50 timesteps".into(),
        x_label: "demonstrations".into(),
        y_label: "AUC (AP)".into(),
        series,
        y_range: Some((0.0, 1.05)),
        integer_x: true,
    }];
    let human = human::summary(&human_records)?;
    let mut sections = vec![("Results".to_string(), table.to_markdown())];
    if let Some(h) = &human {
        panels.push(LinePanel {
            title: "windows of the human trials (cramped_room, 50 timesteps)".into(),
            x_label: "demonstrations".into(),
            y_label: "AUC (AP)".into(),
            series: h.series.clone(),
            y_range: Some((0.0, 1.05)),
            integer_x: true,
        });
        sections.push((
            "Windows of the human trials".to_string(),
            format!("{}\n\n{}", h.about, h.table.to_markdown()),
        ));
    }
    let mut written = plot::lines(
        base,
        &PlotLayout {
            title,
            legend: &legend,
            columns: panels.len(),
            panel_size: (720, 420),
        },
        &panels,
    )?;
    let regex_list: Vec<String> = regexes.iter().take(8).map(|r| format!("`{r}`")).collect();
    let about = format!(
        "Demonstrator: {demonstrator}. Its served-in-time rollouts are positives, its \
         failures negatives; a random pair adds negatives. The pool is split in halves, training \
         and test; the test set is augmented with rollouts of a heuristic pair (a greedy chef \
         with a noisier partner), out of distribution. AP = average precision (headline AUC), \
         mean ± 95% interval over n runs (different demonstration samples). RERL runs with noise \
         tolerance (cost + lambda x misclassified). {failed} fit(s) failed and scored 0. Some \
         RERL regexes: {}",
        regex_list.join(", ")
    );
    let md = document(title, &about, &sections);
    let md_path = base.with_extension("md");
    std::fs::write(&md_path, md).with_context(|| format!("writing {}", md_path.display()))?;
    written.push(md_path);
    Ok(written)
}
