//! Figure 5: Overcooked (section 3.2, appendix B.6). A trajectory is both chefs' interaction
//! string over `O P D S`; it is positive when a soup is served within `steps` (50) timesteps.
//!
//! The paper's demonstrator is a behaviour-cloned policy of human play ([`data`]). When it
//! serves too rarely, or the spec asks for it, the noisy greedy pair stands in for it (its
//! failures are the negatives, as the cloned policy's are), and the figure's title says so;
//! human trials that are not imported are an error naming them.

use std::collections::BTreeSet;
use std::path::PathBuf;

use rand::seq::IndexedRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

use crate::aggregate::{document, format_ci, summarise, write_markdown, ByCount, Table};
use crate::cell::{nan, Keyed, Measured, RunContext};
use crate::chart::{self, Canvas, Layout as PlotLayout, LinePanel};
use crate::check::{
    no_unknown_keys, non_empty, positive, valid_models, Check, Invalid, SpecProblem, UnknownKeys,
};
use crate::registry::{FitNote, FitTally, ModelInput, ModelSpec};
use crate::seed::derive_seed;
use crate::seed::hash_of;
use crate::Result;

pub mod data;
pub mod human;

use data::default_episode_steps;
pub use data::{DemonstratorNote, RolloutData, RolloutSettings};
pub use human::Auc;
use human::HumanCell;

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

fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

/// `[overcooked]`: the protocol of figure 5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OvercookedSpec {
    /// The settings of the data set, keys of the table itself.
    #[serde(flatten)]
    pub rollouts: RolloutSettings,
    /// Demonstration counts (sampled from the training half).
    pub counts: Vec<usize>,
    /// Runs per count.
    pub runs: usize,
    /// The second experiment, on windows of the human trials themselves (absent: not run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub human: Option<human::HumanSpec>,
    /// The models, in legend order (RERL with noise tolerance: human-like demonstrations
    /// contradict each other).
    pub models: Vec<ModelSpec>,
    /// Keys none of the above takes (refused by validation).
    #[serde(flatten, skip_serializing)]
    pub unknown: UnknownKeys,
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
        no_unknown_keys(&self.unknown)?;
        non_empty("counts", &self.counts)?;
        positive("runs", self.runs)?;
        positive("steps", self.rollouts.steps as usize)?;
        if self.rollouts.trajectories == RolloutTrajectory::Episode
            && self.rollouts.episode_steps < self.rollouts.steps
        {
            return Err(Invalid::at(
                "episode_steps",
                SpecProblem::ShortEpisode {
                    episode: self.rollouts.episode_steps,
                    steps: self.rollouts.steps,
                },
            ));
        }
        if self.rollouts.ladder_steps < 2 {
            return Err(Invalid::at(
                "ladder_steps",
                SpecProblem::Ladder(self.rollouts.ladder_steps),
            ));
        }
        if let Some(h) = &self.human {
            positive("human.window", h.window as usize)?;
        }
        valid_models("models", &self.models)
    }

    /// The rollout cells: count x run x model.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Vec<Keyed<RolloutCell>> {
        let mut settings = self.rollouts.clone();
        if settings.trajectories != RolloutTrajectory::Episode {
            settings.episode_steps = default_episode_steps();
        }
        let data = RolloutData {
            settings,
            seed: derive_seed(figure_seed, &format!("{figure}/data")),
        };
        self.samples(figure, figure_seed, |sample| RolloutCell {
            count: sample.count,
            run: sample.run,
            model: sample.model.resolve(),
            demo_seed: sample.demo_seed,
            data: data.clone(),
        })
    }

    /// The human-window cells (keys `<figure>/human/m{count}/run{run}/{model}`), when
    /// `[overcooked.human]` is given.
    pub fn expand_human(&self, figure: &str, figure_seed: u64) -> Vec<Keyed<HumanCell>> {
        let Some(human) = &self.human else {
            return Vec::new();
        };
        self.samples(&format!("{figure}/human"), figure_seed, |sample| HumanCell {
            count: sample.count,
            run: sample.run,
            model: sample.model.resolve(),
            demo_seed: sample.demo_seed,
            layout: self.rollouts.layout.clone(),
            window: human.window,
            events: human.events,
            counter_events: human.counter_events,
            trials: self.rollouts.trials.clone(),
        })
    }

    /// A cell per count x run x model, keyed `<prefix>/m{count}/run{run}/{model}`: the models of
    /// a run share the demonstration sample's seed.
    fn samples<T>(&self, prefix: &str, figure_seed: u64, cell: impl Fn(Sample<'_>) -> T) -> Vec<Keyed<T>> {
        let mut cells = Vec::new();
        for &count in &self.counts {
            for run in 0..self.runs {
                let demo_seed = derive_seed(figure_seed, &format!("{prefix}/m{count}/run{run}"));
                for model in &self.models {
                    let key = format!("{prefix}/m{count}/run{run}/{}", model.name());
                    let sample = Sample {
                        count,
                        run,
                        model,
                        demo_seed,
                    };
                    cells.push(Keyed::new(figure_seed, key, cell(sample)));
                }
            }
        }
        cells
    }
}

/// One demonstration sample of a figure-5 experiment, for one model.
struct Sample<'a> {
    count: usize,
    run: usize,
    model: &'a ModelSpec,
    demo_seed: u64,
}

/// What a figure-5 cell records.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct OvercookedMetrics {
    /// The areas on the test set (demonstrator and random held out, plus the heuristic
    /// rollouts).
    #[serde(flatten)]
    pub auc: Auc,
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
    pub demonstrator: DemonstratorNote,
    /// The fit.
    pub fit: FitNote,
}

impl RolloutCell {
    /// Draws the demonstrations, fits, and scores the test sets.
    pub fn run(&self, seed: u64, context: &RunContext) -> Result<OvercookedMetrics> {
        // Built once (cloning and rollouts) and shared by every cell with the same data.
        let data = context.cached(&format!("overcooked/{}", hash_of(&self.data)), || {
            data::data_set(&self.data, context)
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
        let mut model = self
            .model
            .build(&ModelInput::trajectories(&alphabet, &universe), seed)?;
        let fit = model.fit(&demos, false);
        Ok(OvercookedMetrics {
            auc: human::auc(&model, &fit, &test)?,
            ap_in_distribution: human::auc(&model, &fit, &data.test)?.ap,
            ap_heuristic: human::auc(&model, &fit, &data.heuristic)?.ap,
            demos: demos.len(),
            demo_positives: demos.iter().filter(|d| d.label).count(),
            test: test.len(),
            test_positives: test.iter().filter(|d| d.label).count(),
            demonstrator: data.demonstrator.clone(),
            fit,
        })
    }
}

/// Figure 5's rollout records by (model, count), with what the figure's text says of them.
#[derive(Default)]
struct Rollouts {
    ap: ByCount,
    trapezoid: ByCount,
    ap_in: ByCount,
    ap_ood: ByCount,
    fits: FitTally,
    demonstrator: Option<DemonstratorNote>,
    regexes: BTreeSet<String>,
}

impl Rollouts {
    fn of(records: &[Measured<'_, RolloutCell>]) -> Result<Rollouts> {
        let mut out = Rollouts::default();
        for record in records {
            let m: OvercookedMetrics = record.metrics_as()?;
            let key = (record.cell.model.kind(), record.cell.count);
            for (values, value) in [
                (&mut out.ap, m.auc.ap),
                (&mut out.trapezoid, m.auc.trapezoid),
                (&mut out.ap_in, m.ap_in_distribution),
                (&mut out.ap_ood, m.ap_heuristic),
            ] {
                values.entry(key).or_default().push(value);
            }
            out.fits.add(&m.fit.status);
            out.regexes.extend(m.fit.regex);
            out.demonstrator = Some(m.demonstrator);
        }
        Ok(out)
    }

    /// The results table and a curve per model, in legend order.
    fn table_and_series(&self, spec: &OvercookedSpec) -> (Table, Vec<chart::LineSeries>) {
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
                model.kind(),
                &self.ap,
                colour,
                &mut table,
                |key| {
                    [&self.trapezoid, &self.ap_in, &self.ap_ood]
                        .map(|m| format_ci(&summarise(&m[key])))
                        .to_vec()
                },
            ));
        }
        (table, series)
    }
}

/// A panel of AP against the number of demonstrations.
fn count_panel(title: String, series: Vec<chart::LineSeries>) -> LinePanel {
    LinePanel::ap(title, "demonstrations".into(), series)
}

/// Table and plots of figure 5.
pub fn render(
    spec: &OvercookedSpec,
    records: &[Measured<'_, RolloutCell>],
    human_records: &[Measured<'_, HumanCell>],
    canvas: &Canvas<'_>,
) -> Result<Vec<PathBuf>> {
    let rollouts = Rollouts::of(records)?;
    let (table, series) = rollouts.table_and_series(spec);
    let legend: Vec<(String, usize, bool)> = spec
        .models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.name().to_string(), i, false))
        .collect();
    let cloned = rollouts.demonstrator.as_ref().is_some_and(|d| d.cloned);
    let title = canvas.heading.text(if cloned {
        "Figure 5: Overcooked, demonstrations from the behaviour-cloned policy"
    } else {
        "Figure 5: Overcooked (noisy greedy demonstrator standing in for the cloned policy)"
    });
    let title = title.as_str();
    let mut panels = vec![count_panel(
        format!(
            "{} rollouts, positive = soup served within {} timesteps",
            spec.rollouts.layout, spec.rollouts.steps
        ),
        series,
    )];
    let human = human::summary(&spec.models, human_records)?;
    let mut sections = vec![("Results".to_string(), table.to_markdown())];
    if let Some(h) = &human {
        let window = spec.human.as_ref().map_or(spec.rollouts.steps, |h| h.window);
        panels.push(count_panel(
            format!(
                "windows of the human trials ({}, {window} timesteps)",
                spec.rollouts.layout
            ),
            h.series.clone(),
        ));
        sections.push((
            "Windows of the human trials".to_string(),
            format!("{}\n\n{}", h.about, h.table.to_markdown()),
        ));
    }
    let mut written = chart::lines(
        canvas.base,
        &PlotLayout {
            title,
            legend: &legend,
            columns: panels.len(),
            panel_size: (720, 420),
        },
        &panels,
    )?;
    let regex_list: Vec<String> = rollouts
        .regexes
        .iter()
        .take(8)
        .map(|r| format!("`{r}`"))
        .collect();
    let about = format!(
        "Demonstrator: {}. Its served-in-time rollouts are positives, its \
         failures negatives; a random pair adds negatives. The pool is split in halves, training \
         and test; the test set is augmented with rollouts of a heuristic pair (a greedy chef \
         with a noisier partner), out of distribution. AP = average precision (headline AUC), \
         mean ± 95% interval over n runs (different demonstration samples). RERL runs with noise \
         tolerance (cost + lambda x misclassified). {} fit(s) failed and scored 0.{} Some \
         RERL regexes: {}",
        rollouts.demonstrator.as_ref().map_or("", |d| d.text.as_str()),
        rollouts.fits.unfitted(),
        rollouts.fits.partial_note(),
        regex_list.join(", ")
    );
    let md = document(title, &about, &sections);
    write_markdown(canvas.base, &md, &mut written)?;
    Ok(written)
}
