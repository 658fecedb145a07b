//! Figure 5's second experiment: "the same experiment on windows of the human trials
//! themselves". A window is both chefs' events (O P D S, counter events dropped) in 50
//! consecutive timesteps of a 2019 human trial in cramped_room; it is positive when it holds a
//! serve. The models train on windows of the train split and are tested on every window of the
//! test split.
//!
//! The trials are git-ignored (`cargo xtask data overcooked` imports them); a spec with
//! `[overcooked.human]` lists these cells whether or not they are there, and running one without
//! them is an error naming the missing file (recorded cells need no data to be redrawn).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_envs::overcooked::human::{load_trials, windows, WindowScope};
use rerl_eval::{average_precision, pr_auc_trapezoid, roc_auc};
use rerl_lang::Alphabet;
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

use crate::aggregate::{format_ci, summarise, ByCount, Table};
use crate::cell::{nan, Measured, RunContext};
use crate::chart::LineSeries;
use crate::registry::{FitNote, Model, ModelInput, ModelSpec};
use crate::{DataProblem, ExperimentError, Result};

/// The alphabet of Overcooked interaction strings.
pub(super) fn alphabet() -> Result<Alphabet> {
    Ok(Alphabet::new("OPDS")?)
}

/// A model's areas under its curves on one test set (figure 5's records).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Auc {
    /// Average precision (the headline AUC).
    #[serde(deserialize_with = "nan::f64")]
    pub ap: f64,
    /// Trapezoidal PR-AUC on the same.
    #[serde(deserialize_with = "nan::f64")]
    pub trapezoid: f64,
    /// ROC-AUC on the same (`None` in records made before it was recorded, and where it is
    /// undefined: `null` in the file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roc_auc: Option<f64>,
}

/// AP, trapezoidal PR-AUC and ROC-AUC of a fitted model on `set`.
pub(super) fn auc(model: &Model, fit: &FitNote, set: &[Labelled]) -> Result<Auc> {
    let trajectories: Vec<String> = set.iter().map(|l| l.trajectory.clone()).collect();
    let labels: Vec<bool> = set.iter().map(|l| l.label).collect();
    let scores = model.scores(fit, &trajectories)?;
    Ok(Auc {
        ap: average_precision(&scores, &labels),
        trapezoid: pr_auc_trapezoid(&scores, &labels),
        roc_auc: Some(roc_auc(&scores, &labels)),
    })
}

fn default_window() -> u32 {
    50
}

/// `[overcooked.human]`: the experiment on windows of the human trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanSpec {
    /// Window length in timesteps (the label's horizon).
    #[serde(default = "default_window")]
    pub window: u32,
    /// What a window's trajectory is: both chefs' events (`joint`, the paper's) or one
    /// trajectory per chef (`each_chef`; a window is positive for the chef who serves).
    #[serde(default)]
    pub events: WindowEvents,
    /// Whether counter events (placing an object on a counter) are part of a trajectory.
    #[serde(default)]
    pub counter_events: bool,
}

/// Whose events a window's trajectory holds (`[overcooked.human] events`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WindowEvents {
    /// Both chefs' events in time order: one trajectory per window.
    #[default]
    Joint,
    /// One trajectory per chef and window.
    EachChef,
}

impl WindowEvents {
    fn scopes(self) -> Vec<WindowScope> {
        match self {
            WindowEvents::Joint => vec![WindowScope::Joint],
            WindowEvents::EachChef => vec![WindowScope::Player(0), WindowScope::Player(1)],
        }
    }
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// A human-window cell: `count` windows of the train split, tested on every window of the test
/// split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HumanCell {
    /// Demonstrations.
    pub count: usize,
    /// The run (a demonstration sample).
    pub run: usize,
    /// The model.
    pub model: ModelSpec,
    /// The seed of the demonstration sample.
    pub demo_seed: u64,
    /// The layout whose trials are used.
    pub layout: String,
    /// Window length in timesteps.
    pub window: u32,
    /// Whose events a trajectory holds (left out of the record at its default).
    #[serde(default, skip_serializing_if = "is_default")]
    pub events: WindowEvents,
    /// Whether counter events count (left out of the record at its default).
    #[serde(default, skip_serializing_if = "is_default")]
    pub counter_events: bool,
    /// The trials' folder, relative to the repository root.
    pub trials: PathBuf,
}

/// Labelled windows of the trials of `cell.layout` in `path`.
fn load_windows(path: &Path, cell: &HumanCell) -> Result<Vec<Labelled>> {
    let layout = cell.layout.as_str();
    if !path.exists() {
        return Err(ExperimentError::MissingData {
            what: "fig5 human trials".into(),
            path: path.to_path_buf(),
            how: "run `cargo xtask data overcooked`".into(),
        });
    }
    let trials = load_trials(path)?;
    let out: Vec<Labelled> = trials
        .iter()
        .filter(|t| t.layout == layout)
        .flat_map(|t| {
            cell.events
                .scopes()
                .into_iter()
                .flat_map(move |scope| windows(t, cell.window, scope, cell.counter_events))
        })
        .map(|w| Labelled::new(w.string, w.label))
        .collect();
    if out.is_empty() {
        return Err(ExperimentError::Data {
            what: "fig5 human trials".into(),
            detail: DataProblem::NoWindows {
                file: path.to_path_buf(),
                layout: layout.to_string(),
            },
        });
    }
    Ok(out)
}

impl HumanCell {
    /// Samples the demonstrations, fits, and scores every test window.
    pub fn run(&self, seed: u64, context: &RunContext) -> Result<HumanMetrics> {
        let dir = context.path(&self.trials);
        let data = context.cached(
            &format!(
                "human/{}/{}/{}/{:?}/{}",
                dir.display(),
                self.layout,
                self.window,
                self.events,
                self.counter_events
            ),
            || {
                Ok(Windows {
                    train: load_windows(&dir.join("train_trials.jsonl"), self)?,
                    test: load_windows(&dir.join("test_trials.jsonl"), self)?,
                })
            },
        )?;
        let demos = balanced_sample(&data.train, self.count, self.demo_seed);
        let alphabet = alphabet()?;
        let universe: Vec<String> = data.test.iter().map(|l| l.trajectory.clone()).collect();
        let mut model = self
            .model
            .build(&ModelInput::trajectories(&alphabet, &universe), seed)?;
        let fit = model.fit(&demos, false);
        Ok(HumanMetrics {
            auc: auc(&model, &fit, &data.test)?,
            demos: demos.len(),
            demo_positives: demos.iter().filter(|d| d.label).count(),
            train_windows: data.train.len(),
            test: data.test.len(),
            test_positives: data.test.iter().filter(|d| d.label).count(),
            fit,
        })
    }
}

/// Train and test windows.
struct Windows {
    train: Vec<Labelled>,
    test: Vec<Labelled>,
}

/// `count` windows of `pool`, seeded: half positive where the pool allows, the rest negative
/// (topped up from the other class when one runs short), in random order.
fn balanced_sample(pool: &[Labelled], count: usize, seed: u64) -> Vec<Labelled> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut pos, mut neg): (Vec<&Labelled>, Vec<&Labelled>) = pool.iter().partition(|l| l.label);
    pos.shuffle(&mut rng);
    neg.shuffle(&mut rng);
    let count = count.min(pool.len());
    let p = (count / 2).min(pos.len()).max(count.saturating_sub(neg.len()));
    let mut out: Vec<Labelled> = pos[..p]
        .iter()
        .chain(&neg[..count - p])
        .map(|l| (*l).clone())
        .collect();
    out.shuffle(&mut rng);
    out
}

/// What a human-window cell records.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct HumanMetrics {
    /// The areas over every window of the test split.
    #[serde(flatten)]
    pub auc: Auc,
    /// Demonstrations.
    pub demos: usize,
    /// Positive demonstrations.
    pub demo_positives: usize,
    /// Windows of the train split (the pool the demonstrations are drawn from).
    pub train_windows: usize,
    /// Test windows.
    pub test: usize,
    /// Positive test windows.
    pub test_positives: usize,
    /// The fit.
    pub fit: FitNote,
}

/// The human-window part of figure 5: its table, its panel's lines, and a paragraph.
pub(super) struct Summary {
    /// AP per model and count.
    pub table: Table,
    /// One line per model.
    pub series: Vec<LineSeries>,
    /// What the numbers are.
    pub about: String,
}

/// Summarises the human-window records; `None` when there are none.
pub(super) fn summary(models: &[ModelSpec], records: &[Measured<'_, HumanCell>]) -> Result<Option<Summary>> {
    if records.is_empty() {
        return Ok(None);
    }
    let mut ap = ByCount::new();
    let mut trap = ByCount::new();
    let mut fits = crate::registry::FitTally::default();
    let mut window = default_window();
    let mut layout = String::new();
    let mut events = (WindowEvents::Joint, false);
    let mut sizes = (0, 0, 0);
    let mut regexes: BTreeSet<String> = BTreeSet::new();
    for record in records {
        let m: HumanMetrics = record.metrics_as()?;
        let cell = record.cell;
        window = cell.window;
        layout.clone_from(&cell.layout);
        events = (cell.events, cell.counter_events);
        let key = (cell.model.kind(), cell.count);
        ap.entry(key).or_default().push(m.auc.ap);
        trap.entry(key).or_default().push(m.auc.trapezoid);
        fits.add(&m.fit.status);
        sizes = (m.train_windows, m.test, m.test_positives);
        regexes.extend(m.fit.regex);
    }
    let mut table = Table::new(["model", "demonstrations", "AP (test windows)", "trapezoid", "n"]);
    let mut series = Vec::new();
    for (colour, model) in models.iter().enumerate() {
        series.extend(crate::aggregate::count_curve(
            model.kind(),
            &ap,
            colour,
            &mut table,
            |key| vec![format_ci(&summarise(&trap[key]))],
        ));
    }
    let regex_list: Vec<String> = regexes.iter().take(8).map(|r| format!("`{r}`")).collect();
    let whose = match events.0 {
        WindowEvents::Joint => "both chefs'",
        WindowEvents::EachChef => "each chef's",
    };
    let counters = if events.1 { "kept" } else { "dropped" };
    let about = format!(
        "Windows of {window} timesteps of the 2019 human trials in {layout} ({whose} \
         events, counter events {counters}; positive = the window holds a serve). Demonstrations \
         are drawn from the {} windows of the train split, half positive where possible; the \
         test set is all {} windows of the test split ({} positive). Same models, metric and \
         RERL noise tolerance as above. {} fit(s) failed and scored 0.{} Some RERL \
         regexes: {}",
        sizes.0,
        sizes.1,
        sizes.2,
        fits.unfitted(),
        fits.partial_note(),
        regex_list.join(", ")
    );
    Ok(Some(Summary { table, series, about }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(pos: usize, neg: usize) -> Vec<Labelled> {
        (0..pos)
            .map(|i| Labelled::new(format!("S{i}"), true))
            .chain((0..neg).map(|i| Labelled::new(format!("O{i}"), false)))
            .collect()
    }

    #[test]
    fn sample_is_half_positive_where_possible() {
        let s = balanced_sample(&pool(30, 30), 10, 1);
        assert_eq!((s.len(), s.iter().filter(|l| l.label).count()), (10, 5));
        // Few positives: all of them, negatives fill up.
        let s = balanced_sample(&pool(2, 30), 10, 1);
        assert_eq!((s.len(), s.iter().filter(|l| l.label).count()), (10, 2));
        // Few negatives: positives fill up.
        let s = balanced_sample(&pool(30, 3), 10, 1);
        assert_eq!((s.len(), s.iter().filter(|l| l.label).count()), (10, 7));
        // No duplicates, and seeded.
        let s = balanced_sample(&pool(30, 30), 20, 7);
        let set: std::collections::BTreeSet<_> = s.iter().map(|l| l.trajectory.clone()).collect();
        assert_eq!(set.len(), 20);
        assert_eq!(s, balanced_sample(&pool(30, 30), 20, 7));
        assert_ne!(s, balanced_sample(&pool(30, 30), 20, 8));
    }
}
