//! Figure 5: Overcooked (section 3.2, appendix B.6). A trajectory is both chefs' interaction
//! string over `O P D S`; it is positive when a soup is served within 50 timesteps.
//!
//! The paper's demonstrator is a behaviour-cloned policy of human play. Without the imported
//! human data the noisy greedy pair stands in for it (its failures are the negatives, as the
//! cloned policy's are), and the figure's title says so.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use rand::seq::{IndexedRandom, SliceRandom};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_baselines::{ClonedPolicy, CloningConfig};
use rerl_envs::overcooked::human::load_trials;
use rerl_envs::overcooked::{
    rollout, GreedyAgent, Layout, NoisyGreedyAgent, RandomAgent, Rollout, RolloutConfig,
};
use rerl_envs::{Overcooked, Policy};
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

use crate::aggregate::{document, format_ci, summarise, write_markdown, Table};
use crate::cell::{nan, Keyed, Measured, RunContext};
use crate::chart::{self, Heading, Layout as PlotLayout, LinePanel};
use crate::check::{non_empty, positive, valid_models, Check};
use crate::registry::{FitNote, ModelInput, ModelSpec};
use crate::seed::derive_seed;
use crate::seed::hash_of;
use crate::{ExperimentError, Result};

pub mod human;

use human::HumanCell;

/// cramped_room of the Overcooked-AI layouts (NOTES.md section 3), used when `RERL_DATA` does not
/// point at the layout files.
const CRAMPED_ROOM: [&str; 4] = ["XXPXX", "O  2O", "X1  X", "XDXSX"];

fn default_trials() -> PathBuf {
    PathBuf::from("experiments/data/overcooked")
}

/// Which string of a rollout is its trajectory: a choice the paper leaves open (its examples,
/// `OPOPOPDPS`, end at the serve).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RolloutTrajectory {
    /// Every event of the `steps`-timestep window the label is about.
    #[default]
    Window,
    /// Cut at the first serve: a positive's string ends at its first `S`; a negative keeps its
    /// window.
    ToFirstServe,
    /// The whole episode of `episode_steps` timesteps; the label stays "served within `steps`".
    Episode,
}

/// Who demonstrates in figure 5's rollouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Demonstrator {
    /// The policy cloned from the human trials, when they are imported and it serves in time
    /// often enough (`min_serve_rate`); else the noisy greedy ladder stands in.
    #[default]
    Cloned,
    /// The noisy greedy pair with the `demonstrator_epsilon` ladder, whatever is imported.
    GreedyLadder,
}

fn default_episode_steps() -> u32 {
    400
}

fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

fn is_default_episode(steps: &u32) -> bool {
    *steps == default_episode_steps()
}

fn default_min_serve_rate() -> f64 {
    0.05
}

/// `[overcooked]`: the protocol of figure 5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OvercookedSpec {
    /// The layout's name.
    pub layout: String,
    /// Timesteps per rollout: 50, the label's horizon, so that a trajectory is the interaction
    /// string of the labelled window (the paper's examples, `OPOPOPDPS`, end at the serve).
    pub steps: u32,
    /// Demonstrator rollouts.
    pub demonstrator_rollouts: usize,
    /// Random-pair rollouts (more negatives).
    pub random_rollouts: usize,
    /// Probability of a random action of the noisy greedy demonstrator (when it stands in for
    /// the cloned policy): rollout i uses the i-th step (mod 10) of a ladder from the first to
    /// the second value, a demonstrator of varying skill that sometimes fails.
    pub demonstrator_epsilon: [f64; 2],
    /// Out-of-distribution heuristic rollouts added to the test set (greedy chef paired with a
    /// chef of noise `heuristic_epsilon`).
    pub heuristic_rollouts: usize,
    /// Noise of the heuristic policy's second chef (a ladder as for the demonstrator).
    pub heuristic_epsilon: [f64; 2],
    /// Demonstration counts (sampled from the training half).
    pub counts: Vec<usize>,
    /// Runs per count.
    pub runs: usize,
    /// Epochs of behaviour cloning (when the human trials are imported).
    pub cloning_epochs: usize,
    /// Folder of the imported human trials (`cargo xtask data overcooked`), relative to the
    /// repository root. The policy cloned from them is the demonstrator when they are there and
    /// it serves in time often enough; else the noisy greedy pair stands in.
    #[serde(default = "default_trials")]
    pub trials: PathBuf,
    /// The smallest share of served-in-time rollouts for which the cloned policy is used.
    #[serde(default = "default_min_serve_rate")]
    pub min_serve_rate: f64,
    /// Which string of a rollout is its trajectory (default: the labelled window).
    #[serde(default)]
    pub trajectories: RolloutTrajectory,
    /// Timesteps of a whole episode, with `trajectories = "episode"` (default 400, the
    /// Overcooked-AI horizon).
    #[serde(default = "default_episode_steps")]
    pub episode_steps: u32,
    /// Who demonstrates (default: the cloned policy, see [`Demonstrator`]).
    #[serde(default)]
    pub demonstrator: Demonstrator,
    /// The second experiment, on windows of the human trials themselves (absent: not run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub human: Option<human::HumanSpec>,
    /// The models, in legend order (RERL with noise tolerance: human-like demonstrations
    /// contradict each other).
    pub models: Vec<ModelSpec>,
}

/// Everything the data set of figure 5 depends on (cells with the same data share it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RolloutData {
    /// The layout.
    pub layout: String,
    /// Timesteps per rollout.
    pub steps: u32,
    /// Demonstrator rollouts.
    pub demonstrator_rollouts: usize,
    /// Random-pair rollouts.
    pub random_rollouts: usize,
    /// The noisy greedy demonstrator's epsilon ladder.
    pub demonstrator_epsilon: [f64; 2],
    /// Heuristic rollouts.
    pub heuristic_rollouts: usize,
    /// The heuristic partner's epsilon ladder.
    pub heuristic_epsilon: [f64; 2],
    /// Epochs of behaviour cloning.
    pub cloning_epochs: usize,
    /// The human trials' folder.
    pub trials: PathBuf,
    /// The cloned policy's smallest serve rate.
    pub min_serve_rate: f64,
    /// Which string of a rollout is its trajectory (left out of cells at its default, so that
    /// recorded cell hashes stay).
    #[serde(default, skip_serializing_if = "is_default")]
    pub trajectories: RolloutTrajectory,
    /// Timesteps of a whole episode (only with [`RolloutTrajectory::Episode`]).
    #[serde(default = "default_episode_steps", skip_serializing_if = "is_default_episode")]
    pub episode_steps: u32,
    /// Who demonstrates.
    #[serde(default, skip_serializing_if = "is_default")]
    pub demonstrator: Demonstrator,
    /// The data set's seed.
    pub seed: u64,
}

/// A figure-5 cell on rollouts: `count` demonstrations drawn from the training pool.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RolloutCell {
    /// Demonstrations.
    pub count: usize,
    /// The run (a demonstration sample).
    pub run: usize,
    /// The model.
    pub model: ModelSpec,
    /// The seed of the demonstration sample.
    pub demo_seed: u64,
    /// The data set.
    pub data: RolloutData,
}

impl OvercookedSpec {
    pub(crate) fn validate(&self) -> Check {
        non_empty("counts", &self.counts)?;
        positive("runs", self.runs)?;
        positive("steps", self.steps as usize)?;
        if self.trajectories == RolloutTrajectory::Episode && self.episode_steps < self.steps {
            return Err((
                "episode_steps".into(),
                format!(
                    "{} is shorter than the labelled window (steps = {})",
                    self.episode_steps, self.steps
                ),
            ));
        }
        if let Some(h) = &self.human {
            positive("human.window", h.window as usize)?;
        }
        valid_models("models", &self.models)
    }

    /// The rollout cells: count x run x model.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Vec<Keyed<RolloutCell>> {
        let data = RolloutData {
            layout: self.layout.clone(),
            steps: self.steps,
            demonstrator_rollouts: self.demonstrator_rollouts,
            random_rollouts: self.random_rollouts,
            demonstrator_epsilon: self.demonstrator_epsilon,
            heuristic_rollouts: self.heuristic_rollouts,
            heuristic_epsilon: self.heuristic_epsilon,
            cloning_epochs: self.cloning_epochs,
            trials: self.trials.clone(),
            min_serve_rate: self.min_serve_rate,
            trajectories: self.trajectories,
            episode_steps: if self.trajectories == RolloutTrajectory::Episode {
                self.episode_steps
            } else {
                default_episode_steps()
            },
            demonstrator: self.demonstrator,
            seed: derive_seed(figure_seed, &format!("{figure}/data")),
        };
        let mut cells = Vec::new();
        for &count in &self.counts {
            for run in 0..self.runs {
                let demo_seed = derive_seed(figure_seed, &format!("{figure}/m{count}/run{run}"));
                for model in &self.models {
                    let key = format!("{figure}/m{count}/run{run}/{}", model.name());
                    cells.push(Keyed {
                        seed: derive_seed(figure_seed, &key),
                        key,
                        cell: RolloutCell {
                            count,
                            run,
                            model: model.resolve().unwrap_or_else(|_| model.clone()),
                            demo_seed,
                            data: data.clone(),
                        },
                    });
                }
            }
        }
        cells
    }

    /// The human-window cells (keys `<figure>/human/m{count}/run{run}/{model}`), when
    /// `[overcooked.human]` is given.
    pub fn expand_human(&self, figure: &str, figure_seed: u64) -> Vec<Keyed<HumanCell>> {
        let Some(human) = &self.human else {
            return Vec::new();
        };
        let mut cells = Vec::new();
        for &count in &self.counts {
            for run in 0..self.runs {
                let demo_seed = derive_seed(figure_seed, &format!("{figure}/human/m{count}/run{run}"));
                for model in &self.models {
                    let key = format!("{figure}/human/m{count}/run{run}/{}", model.name());
                    cells.push(Keyed {
                        seed: derive_seed(figure_seed, &key),
                        key,
                        cell: HumanCell {
                            count,
                            run,
                            model: model.resolve().unwrap_or_else(|_| model.clone()),
                            demo_seed,
                            layout: self.layout.clone(),
                            window: human.window,
                            events: human.events,
                            counter_events: human.counter_events,
                            trials: self.trials.clone(),
                        },
                    });
                }
            }
        }
        cells
    }
}

fn layout(name: &str) -> Result<Layout> {
    if let Some(dir) = std::env::var_os("RERL_DATA") {
        let path = Path::new(&dir)
            .join("overcooked/layouts")
            .join(format!("{name}.layout"));
        if path.exists() {
            return Ok(Layout::load(&path)?);
        }
    }
    if name != "cramped_room" {
        return Err(ExperimentError::Data {
            what: format!("layout {name}"),
            detail: "only cramped_room is built in; set RERL_DATA to the folder with overcooked/layouts/"
                .into(),
        });
    }
    Ok(Layout::from_rows(name, &CRAMPED_ROOM)?)
}

/// Labelled rollouts of a policy pair, each with its own seed.
fn rollouts(
    env: &Overcooked,
    make: &dyn Fn(usize) -> [Box<dyn Policy>; 2],
    count: usize,
    data: &RolloutData,
    tag: &str,
) -> Vec<Labelled> {
    let config = match data.trajectories {
        RolloutTrajectory::Window | RolloutTrajectory::ToFirstServe => RolloutConfig {
            steps: data.steps,
            ..RolloutConfig::default()
        },
        RolloutTrajectory::Episode => RolloutConfig {
            steps: data.episode_steps,
            label_horizon: data.steps,
            ..RolloutConfig::default()
        },
    };
    (0..count)
        .map(|i| {
            let [mut a, mut b] = make(i);
            let out = rollout(
                env,
                [a.as_mut(), b.as_mut()],
                &config,
                derive_seed(data.seed, &format!("{tag}{i}")),
            );
            Labelled::new(trajectory_of(&out, data.trajectories), out.label)
        })
        .collect()
}

/// The trajectory string of a rollout under `rule`.
fn trajectory_of(out: &Rollout, rule: RolloutTrajectory) -> String {
    let mut string = out.string(false);
    if rule == RolloutTrajectory::ToFirstServe && out.label {
        if let Some(at) = string.find('S') {
            string.truncate(at + 1);
        }
    }
    string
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

/// The paper's demonstrator: a policy cloned from the human trials of the layout, when they are
/// imported.
fn cloned_policy(
    config: &RolloutData,
    context: &RunContext,
    env: &Overcooked,
    seed: u64,
) -> Result<Option<ClonedPolicy>> {
    let path = context.path(&config.trials).join("train_trials.jsonl");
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

fn data_set(config: &RolloutData, context: &RunContext) -> Result<DataSet> {
    let seed = config.seed;
    let env = Overcooked::new(layout(&config.layout)?);
    let eps = (config.demonstrator_epsilon[0], config.demonstrator_epsilon[1]);
    let cloned = match config.demonstrator {
        Demonstrator::Cloned => cloned_policy(config, context, &env, derive_seed(seed, "cloning"))?,
        Demonstrator::GreedyLadder => None,
    };
    let cloned_pool = cloned.as_ref().map(|policy| {
        rollouts(
            &env,
            &|_| [Box::new(policy.clone()), Box::new(policy.clone())],
            config.demonstrator_rollouts,
            config,
            "demonstrator",
        )
    });
    let served = |pool: &[Labelled]| pool.iter().filter(|l| l.label).count();
    // The cloned policy is the paper's demonstrator, but only if it succeeds often enough to
    // give positives; otherwise the noisy greedy pair stands in, and the note says why.
    let (mut pool, demonstrator) = match cloned_pool {
        Some(pool) if served(&pool) as f64 >= config.min_serve_rate * pool.len() as f64 => {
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
                None if config.demonstrator == Demonstrator::GreedyLadder => {
                    "the spec asks for it (`demonstrator = \"greedy_ladder\"`)".into()
                }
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
                config,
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
        config,
        "random",
    ));
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, "split"));
    pool.shuffle(&mut rng);
    let test = pool.split_off(pool.len() / 2);
    let h = (config.heuristic_epsilon[0], config.heuristic_epsilon[1]);
    let heuristic = rollouts(
        &env,
        &|i| {
            [
                Box::new(GreedyAgent),
                Box::new(NoisyGreedyAgent::new(ladder(h, i))),
            ]
        },
        config.heuristic_rollouts,
        config,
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
    /// ROC-AUC on the same (`None` in records made before it was recorded, and where it is
    /// undefined: `null` in the file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roc_auc: Option<f64>,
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

impl RolloutCell {
    /// Draws the demonstrations, fits, and scores the test sets.
    pub fn run(&self, seed: u64, context: &RunContext) -> Result<OvercookedMetrics> {
        // Built once (cloning and rollouts) and shared by every cell with the same data.
        let data = context.cached(&format!("overcooked/{}", hash_of(&self.data)), || {
            data_set(&self.data, context)
        })?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.demo_seed);
        let demos: Vec<Labelled> = data
            .train
            .choose_multiple(&mut rng, self.count)
            .cloned()
            .collect();
        let alphabet = human::alphabet()?;
        let mut test = data.test.clone();
        test.extend(data.heuristic.iter().cloned());
        let universe: Vec<String> = test.iter().map(|l| l.trajectory.clone()).collect();
        let mut model = self.model.build(
            &ModelInput {
                alphabet: &alphabet,
                contexts: &[],
                universe: &universe,
            },
            seed,
        )?;
        let fit = model.fit(&demos, false);
        let (ap, trapezoid, roc) = human::auc(&model, &fit, &test)?;
        let (ap_in_distribution, ..) = human::auc(&model, &fit, &data.test)?;
        let (ap_heuristic, ..) = human::auc(&model, &fit, &data.heuristic)?;
        Ok(OvercookedMetrics {
            ap,
            trapezoid,
            roc_auc: Some(roc),
            ap_in_distribution,
            ap_heuristic,
            demos: demos.len(),
            demo_positives: demos.iter().filter(|d| d.label).count(),
            test: test.len(),
            test_positives: test.iter().filter(|d| d.label).count(),
            demonstrator: data.demonstrator.clone(),
            fit,
        })
    }
}

/// Table and plots of figure 5.
pub fn render(
    spec: &OvercookedSpec,
    heading: &Heading<'_>,
    records: &[Measured<'_, RolloutCell>],
    human_records: &[Measured<'_, HumanCell>],
    base: &Path,
) -> Result<Vec<PathBuf>> {
    type Key = (String, usize);
    let mut ap: BTreeMap<Key, Vec<f64>> = BTreeMap::new();
    let mut trap: BTreeMap<Key, Vec<f64>> = BTreeMap::new();
    let mut ap_in: BTreeMap<Key, Vec<f64>> = BTreeMap::new();
    let mut ap_ood: BTreeMap<Key, Vec<f64>> = BTreeMap::new();
    let mut fits = crate::registry::FitTally::default();
    let mut demonstrator = String::new();
    let mut regexes: BTreeSet<String> = BTreeSet::new();
    for record in records {
        let m: OvercookedMetrics = record.metrics_as()?;
        let cell = record.cell;
        let key = (cell.model.name().to_string(), cell.count);
        ap.entry(key.clone()).or_default().push(m.ap);
        trap.entry(key.clone()).or_default().push(m.trapezoid);
        ap_in.entry(key.clone()).or_default().push(m.ap_in_distribution);
        ap_ood.entry(key).or_default().push(m.ap_heuristic);
        fits.add(&m.fit.status);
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
    for (colour, model) in spec.models.iter().enumerate() {
        series.extend(crate::aggregate::count_curve(
            model.name(),
            &ap,
            colour,
            &mut table,
            |key| {
                [&trap, &ap_in, &ap_ood]
                    .map(|m| format_ci(&summarise(&m[key])))
                    .to_vec()
            },
        ));
    }
    let legend: Vec<(String, usize, bool)> = spec
        .models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.name().to_string(), i, false))
        .collect();
    let title = heading.text(if demonstrator.starts_with("behaviour-cloned") {
        "Figure 5: Overcooked, demonstrations from the behaviour-cloned policy"
    } else {
        "Figure 5: Overcooked (noisy greedy demonstrator standing in for the cloned policy)"
    });
    let title = title.as_str();
    let mut panels = vec![LinePanel {
        title: "cramped_room rollouts, positive = soup served within 50 timesteps".into(),
        x_label: "demonstrations".into(),
        y_label: "AUC (AP)".into(),
        series,
        y_range: Some((0.0, 1.05)),
        clip: Some((0.0, 1.0)),
        integer_x: true,
    }];
    let human = human::summary(&spec.models, human_records)?;
    let mut sections = vec![("Results".to_string(), table.to_markdown())];
    if let Some(h) = &human {
        panels.push(LinePanel {
            title: "windows of the human trials (cramped_room, 50 timesteps)".into(),
            x_label: "demonstrations".into(),
            y_label: "AUC (AP)".into(),
            series: h.series.clone(),
            y_range: Some((0.0, 1.05)),
            clip: Some((0.0, 1.0)),
            integer_x: true,
        });
        sections.push((
            "Windows of the human trials".to_string(),
            format!("{}\n\n{}", h.about, h.table.to_markdown()),
        ));
    }
    let mut written = chart::lines(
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
         tolerance (cost + lambda x misclassified). {} fit(s) failed and scored 0.{} Some \
         RERL regexes: {}",
        fits.unfitted(),
        fits.partial_note(),
        regex_list.join(", ")
    );
    let md = document(title, &about, &sections);
    write_markdown(base, &md, &mut written)?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(trajectories: RolloutTrajectory) -> RolloutData {
        RolloutData {
            layout: "cramped_room".into(),
            steps: 50,
            demonstrator_rollouts: 0,
            random_rollouts: 0,
            demonstrator_epsilon: [0.1, 0.7],
            heuristic_rollouts: 0,
            heuristic_epsilon: [0.0, 0.9],
            cloning_epochs: 0,
            trials: default_trials(),
            min_serve_rate: default_min_serve_rate(),
            trajectories,
            episode_steps: if trajectories == RolloutTrajectory::Episode {
                200
            } else {
                default_episode_steps()
            },
            demonstrator: Demonstrator::GreedyLadder,
            seed: 7,
        }
    }

    #[test]
    fn trajectory_rules_cut_the_same_rollouts() {
        let env = Overcooked::new(layout("cramped_room").unwrap());
        let pool = |rule| {
            rollouts(
                &env,
                &|i| {
                    let e = ladder((0.0, 0.5), i);
                    [
                        Box::new(NoisyGreedyAgent::new(e)),
                        Box::new(NoisyGreedyAgent::new(e)),
                    ]
                },
                20,
                &data(rule),
                "demonstrator",
            )
        };
        let window = pool(RolloutTrajectory::Window);
        let cut = pool(RolloutTrajectory::ToFirstServe);
        let episode = pool(RolloutTrajectory::Episode);
        assert!(window.iter().any(|l| l.label) && window.iter().any(|l| !l.label));
        let mut longer = 0;
        for ((w, c), e) in window.iter().zip(&cut).zip(&episode) {
            // Same seeds, same first 50 timesteps, same labels.
            assert_eq!((w.label, c.label, e.label), (w.label, w.label, w.label));
            assert!(
                e.trajectory.starts_with(&w.trajectory),
                "{} / {}",
                w.trajectory,
                e.trajectory
            );
            assert!(w.trajectory.starts_with(&c.trajectory));
            if w.label {
                assert!(
                    c.trajectory.ends_with('S') && c.trajectory.matches('S').count() == 1,
                    "{}",
                    c.trajectory
                );
            } else {
                assert_eq!(c.trajectory, w.trajectory);
            }
            longer += usize::from(e.trajectory.len() > w.trajectory.len());
        }
        assert!(longer > 0, "no episode went on past its window");
    }

    #[test]
    fn defaults_stay_out_of_the_cell() {
        let mut d = data(RolloutTrajectory::Window);
        d.demonstrator = Demonstrator::Cloned;
        let json = serde_json::to_value(d).unwrap();
        assert!(json.get("trajectories").is_none() && json.get("episode_steps").is_none());
        assert!(json.get("demonstrator").is_none());
        let mut d = data(RolloutTrajectory::Episode);
        d.demonstrator = Demonstrator::Cloned;
        let json = serde_json::to_value(d).unwrap();
        assert_eq!(json["trajectories"], "episode");
        assert_eq!(json["episode_steps"], 200);
        assert!(json.get("demonstrator").is_none());
    }
}
