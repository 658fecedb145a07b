//! Figure 6: the contextual bandit of appendix A, regret curves of RERL against the four
//! classifiers and the random policy.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_envs::bandit::{sample_arms, Bandit, ARMS};
use rerl_eval::{mean_ci95_per_index, windowed_average};
use rerl_lang::Alphabet;
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

use crate::aggregate::{estimate, line_figure, Table};
use crate::cell::{Keyed, Measured};
use crate::chart::{self, Canvas, Layout, LinePanel, LineSeries};
use crate::check::{non_empty, positive, probability, valid_models, Check, Invalid, SpecProblem};
use crate::registry::{Model, ModelInput, ModelKind, ModelSpec};
use crate::seed::derive_seed;
use crate::{DataProblem, ExperimentError, Result};

/// `[bandit]`: the protocol of figure 6.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BanditSpec {
    /// Numbers of arms.
    pub ks: Vec<usize>,
    /// Horizon per arm: T = this x k.
    pub rounds_per_arm: usize,
    /// Runs per k and model.
    pub runs: usize,
    /// Exploration rate of epsilon-greedy.
    pub epsilon: f64,
    /// Regret window m.
    pub window: usize,
    /// The models, in legend order.
    pub models: Vec<ModelSpec>,
}

/// A figure-6 cell: one run of epsilon-greedy with one model per arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BanditCell {
    /// Arms.
    pub k: usize,
    /// The run.
    pub run: usize,
    /// The model of every arm.
    pub model: ModelSpec,
    /// Horizon per arm.
    pub rounds_per_arm: usize,
    /// Exploration rate.
    pub epsilon: f64,
    /// Regret window (recorded with the metrics).
    pub window: usize,
    /// The seed of the context set (shared by every cell).
    pub problem_seed: u64,
    /// The seed of the run's arms and contexts (shared by the models of a run).
    pub run_seed: u64,
}

impl BanditSpec {
    pub(crate) fn validate(&self) -> Check {
        non_empty("ks", &self.ks)?;
        for &k in &self.ks {
            if !(1..=ARMS.len()).contains(&k) {
                return Err(Invalid::at(
                    "ks",
                    SpecProblem::Arms {
                        arms: k,
                        max: ARMS.len(),
                    },
                ));
            }
        }
        positive("rounds_per_arm", self.rounds_per_arm)?;
        positive("runs", self.runs)?;
        positive("window", self.window)?;
        probability("epsilon", self.epsilon)?;
        valid_models("models", &self.models)
    }

    /// The cells: run x k x model, runs outermost so that a sweep stopped early (or one shard)
    /// still covers every k.
    pub fn expand(&self, figure: &str, figure_seed: u64) -> Vec<Keyed<BanditCell>> {
        let problem_seed = derive_seed(figure_seed, &format!("{figure}/contexts"));
        let mut cells = Vec::new();
        for run in 0..self.runs {
            for &k in &self.ks {
                // The arms of a run are the same for every model: seeded by (k, run) only.
                let run_seed = derive_seed(figure_seed, &format!("{figure}/k{k}/run{run}"));
                for model in &self.models {
                    let key = format!("{figure}/k{k}/run{run}/{}", model.name());
                    cells.push(Keyed::new(
                        figure_seed,
                        key,
                        BanditCell {
                            k,
                            run,
                            model: model.resolve(),
                            rounds_per_arm: self.rounds_per_arm,
                            epsilon: self.epsilon,
                            window: self.window,
                            problem_seed,
                            run_seed,
                        },
                    ));
                }
            }
        }
        cells
    }
}

/// One arm's learner: its data, its model, and whether the model is usable.
struct Arm {
    data: Vec<Labelled>,
    model: Model,
    fitted: bool,
    fits: usize,
    failed_fits: usize,
}

impl Arm {
    /// The predicted reward of `context`; an arm without a usable fit predicts 0.5.
    fn predict(&self, context: &str) -> f64 {
        if !self.fitted {
            return 0.5;
        }
        self.model.as_dyn().score(context).unwrap_or(0.5)
    }

    /// Adds an observation and refits. With `skip_consistent` (RERL with K = 1) it refits only
    /// when the regex misclassifies the new example: a regex of minimal cost that still
    /// satisfies the larger example set is still of minimal cost (every regex satisfying the
    /// larger set satisfies the smaller one), so the skip keeps the fit exact and saves most
    /// syntheses.
    fn observe(&mut self, context: &str, reward: bool, skip_consistent: bool) {
        self.data.push(Labelled::new(context, reward));
        if skip_consistent
            && self.fitted
            && self
                .model
                .as_dyn()
                .score(context)
                .is_ok_and(|s| (s >= 0.5) == reward)
        {
            return;
        }
        self.fits += 1;
        self.fitted = self.model.fit(&self.data, false).status.is_fitted();
        if !self.fitted {
            self.failed_fits += 1;
        }
    }
}

/// What a figure-6 cell records.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct BanditMetrics {
    /// Regret of each round (the best arm's reward minus the pulled arm's).
    pub regret: Vec<f64>,
    /// The arms' regexes (indices into Table 1).
    pub arms: Vec<usize>,
    /// Fits performed (RERL skips consistent rounds).
    pub fits: usize,
    /// Fits that failed (the arm then predicted 0.5 until its next fit).
    pub failed_fits: usize,
    /// The regret window m of the protocol.
    pub window: usize,
}

impl BanditCell {
    /// One run: the arms and the context sequence come from `run_seed` (shared by every model
    /// of the run, so models are compared on the same contexts), exploration and the models' own
    /// randomness from the cell's `seed`. The context set is the union of every Table 1 regex's
    /// example strings, generated by `rerl-envs` from `problem_seed`.
    pub fn run(&self, seed: u64) -> Result<BanditMetrics> {
        let k = self.k;
        let all = Bandit::new(&ARMS, self.problem_seed)?;
        let contexts = all.contexts().to_vec();
        let alphabet = Alphabet::new("01")?;
        let mut arm_rng = ChaCha8Rng::seed_from_u64(self.run_seed);
        let mut context_rng = ChaCha8Rng::seed_from_u64(derive_seed(self.run_seed, "contexts"));
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Indices into Table 1 (ARMS), so that rewards come from the full bandit's arms.
        let arms_idx: Vec<usize> = sample_arms(k, &mut arm_rng)
            .iter()
            .filter_map(|spec| ARMS.iter().position(|a| a.id == spec.id))
            .collect();
        let input = ModelInput {
            alphabet: &alphabet,
            contexts: &contexts,
            universe: &[],
        };
        let mut arms = (0..arms_idx.len())
            .map(|a| {
                Ok(Arm {
                    data: Vec::new(),
                    model: self.model.build(&input, derive_seed(seed, &format!("arm{a}")))?,
                    fitted: false,
                    fits: 0,
                    failed_fits: 0,
                })
            })
            .collect::<Result<Vec<Arm>>>()?;
        let skip_consistent = matches!(&self.model, ModelSpec::Rerl(r) if r.k == 1);
        let no_arm = || ExperimentError::Data {
            what: "the bandit".into(),
            detail: DataProblem::NoArm,
        };
        let mut regret = Vec::with_capacity(self.rounds_per_arm * k);
        for _ in 0..self.rounds_per_arm * k {
            let context = contexts.choose(&mut context_rng).ok_or_else(no_arm)?.clone();
            let rewards: Vec<bool> = arms_idx.iter().map(|&i| all.reward(i, &context) > 0.0).collect();
            let pulled = if rng.random::<f64>() < self.epsilon {
                rng.random_range(0..k)
            } else {
                let predictions: Vec<f64> = arms.iter().map(|a| a.predict(&context)).collect();
                let best = predictions.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let ties: Vec<usize> = (0..k).filter(|&a| predictions[a] == best).collect();
                *ties.choose(&mut rng).ok_or_else(no_arm)?
            };
            let best = rewards.iter().any(|&r| r);
            regret.push(f64::from(u8::from(best)) - f64::from(u8::from(rewards[pulled])));
            arms[pulled].observe(&context, rewards[pulled], skip_consistent);
        }
        Ok(BanditMetrics {
            regret,
            arms: arms_idx,
            fits: arms.iter().map(|a| a.fits).sum(),
            failed_fits: arms.iter().map(|a| a.failed_fits).sum(),
            window: self.window,
        })
    }
}

/// Table and plots of figure 6.
pub fn render(
    spec: &BanditSpec,
    records: &[Measured<'_, BanditCell>],
    canvas: &Canvas<'_>,
) -> Result<Vec<PathBuf>> {
    // The records are the spec's current cells, whose window (positive, by validation) and
    // rate are the spec's.
    let window = spec.window;
    let epsilon = spec.epsilon;
    let mut rounds_per_arm: BTreeMap<usize, usize> = BTreeMap::new();
    // (k, model) -> windowed regret of each run.
    let mut curves: BTreeMap<(usize, ModelKind), Vec<Vec<f64>>> = BTreeMap::new();
    let mut fits: BTreeMap<(usize, ModelKind), (usize, usize)> = BTreeMap::new();
    for record in records {
        let m: BanditMetrics = record.metrics_as()?;
        let cell = record.cell;
        rounds_per_arm.insert(cell.k, cell.rounds_per_arm);
        let key = (cell.k, cell.model.kind());
        curves
            .entry(key)
            .or_default()
            .push(windowed_average(&m.regret, window));
        let f = fits.entry(key).or_default();
        f.0 += m.fits;
        f.1 += m.failed_fits;
    }
    let ks: BTreeSet<usize> = curves.keys().map(|(k, _)| *k).collect();
    let mut panels = Vec::new();
    let mut table = Table::new([
        "k",
        "model",
        "mean regret per window (first … last)",
        "mean regret, all rounds",
        "runs",
        "fits (failed)",
    ]);
    for &k in &ks {
        let mut series = Vec::new();
        for (colour, model) in spec.models.iter().map(ModelSpec::kind).enumerate() {
            let Some(runs) = curves.get(&(k, model)) else {
                continue;
            };
            let per_window = mean_ci95_per_index(runs);
            let points: Vec<(f64, chart::Estimate)> = per_window
                .iter()
                .enumerate()
                .filter_map(|(i, ci)| estimate(ci).map(|e| (((i + 1) * window) as f64, e)))
                .collect();
            let overall: f64 =
                runs.iter().flatten().sum::<f64>() / runs.iter().map(Vec::len).sum::<usize>().max(1) as f64;
            let windows: Vec<String> = per_window.iter().map(|ci| format!("{:.3}", ci.mean)).collect();
            let (fit_count, failed) = fits[&(k, model)];
            table.row([
                k.to_string(),
                model.to_string(),
                windows.join(" "),
                format!("{overall:.3}"),
                runs.len().to_string(),
                format!("{fit_count} ({failed})"),
            ]);
            series.push(LineSeries {
                points,
                dashed: false,
                colour,
            });
        }
        panels.push(LinePanel {
            title: format!(
                "k = {k} arms, T = {}",
                rounds_per_arm.get(&k).copied().unwrap_or(0) * k
            ),
            x_label: format!("round (end of each window of m = {window})"),
            y_label: "average regret".into(),
            series,
            y_range: None,
            clip: None,
            integer_x: true,
        });
    }
    let legend: Vec<(String, usize, bool)> = spec
        .models
        .iter()
        .map(ModelSpec::name)
        .enumerate()
        .map(|(i, m)| (m.to_string(), i, false))
        .collect();
    let title = canvas
        .heading
        .text("Contextual bandit regret (window means, 95% band)");
    let about = format!(
        "Regret of a round = the best arm's reward minus the pulled arm's; each point is the mean \
         over runs of the regret averaged over a window of m = {window} rounds, with the 95% \
         Student t interval as a band. Epsilon-greedy with epsilon = {epsilon} for every model."
    );
    let layout = Layout {
        title: &title,
        legend: &legend,
        columns: 3,
        panel_size: (480, 340),
    };
    line_figure(canvas.base, &layout, &panels, &about, &table)
}
