//! Figure 6: the contextual bandit of appendix A, regret curves of RERL against the four
//! classifiers and the random policy.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};
use rand::seq::{IndexedRandom, SliceRandom};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_baselines::{
    ContextEncoder, DecisionTreeModel, LogisticRegressionModel, MlpConfig, MlpModel, RandomForestModel,
    RandomModel,
};
use rerl_eval::{mean_ci95_per_index, windowed_average};
use rerl_lang::{Alphabet, CostModel, Dfa, Regex};
use rerl_reward::{Labelled, Rerl, RerlConfig, RewardModel};
use rerl_synth::Limits;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::aggregate::{document, estimate, Table};
use super::seed::derive_seed;
use super::store::Record;
use super::{Cell, Scale, Sweep};
use crate::plot::{self, Layout, LinePanel, LineSeries};

/// Table 1: the arm regexes with their numbers of positive and negative example strings.
const TABLE1: [(&str, usize, usize); 12] = [
    ("0?(1(10)?)*", 7, 7),
    ("1?(01)*0?", 9, 8),
    ("000*0(11)*", 6, 5),
    ("(1?0)*1?1?(01?)*", 5, 5),
    ("0?((01)?10?)*", 9, 9),
    ("(1|01*01*0)*", 8, 7),
    ("(1|01*0)*", 7, 7),
    ("1*0?1*0?1*", 8, 7),
    ("(0?1)*", 7, 6),
    ("(1|011*01)*", 6, 9),
    ("0*(01?|100*)", 6, 9),
    ("(0?1)*00(10?)*", 4, 4),
];

/// Longest example string.
const MAX_CONTEXT_LEN: usize = 7;

/// The models of figure 6, in legend order.
pub const MODELS: [&str; 6] = [
    "RERL",
    "Logistic regression",
    "Decision tree",
    "Random forest",
    "MLP",
    "Random",
];

/// The protocol of figure 6.
#[derive(Debug, Clone, Serialize)]
pub struct BanditConfig {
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
    /// The models.
    pub models: Vec<String>,
    /// Wall-clock limit of one synthesis (seconds).
    pub synth_timeout_s: u64,
}

impl BanditConfig {
    /// The protocol at `scale`.
    pub fn new(scale: Scale) -> Self {
        let models = MODELS.iter().map(|m| m.to_string()).collect();
        match scale {
            Scale::Paper => BanditConfig {
                ks: vec![2, 3, 4],
                rounds_per_arm: 100,
                runs: 75,
                epsilon: 0.1,
                window: 50,
                models,
                synth_timeout_s: 10,
            },
            Scale::Smoke => BanditConfig {
                ks: vec![2],
                rounds_per_arm: 50,
                runs: 1,
                epsilon: 0.1,
                window: 25,
                models,
                synth_timeout_s: 10,
            },
        }
    }
}

/// The arms of Table 1 and the context set: for each regex, its counts of positive and
/// negative binary strings of length at most 7, drawn without replacement from `seed`.
/// (Interim: generated here until `rerl-envs` publishes its bandit; same recipe as its issue.)
fn problem(seed: u64) -> Result<(Vec<Dfa>, Vec<String>)> {
    let alphabet = Alphabet::new("01")?;
    let all: Vec<String> = (0..=MAX_CONTEXT_LEN)
        .flat_map(|len| {
            (0..1u32 << len).map(move |bits| {
                (0..len)
                    .rev()
                    .map(|i| if bits >> i & 1 == 1 { '1' } else { '0' })
                    .collect::<String>()
            })
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut dfas = Vec::new();
    let mut contexts = BTreeSet::new();
    for (regex, positives, negatives) in TABLE1 {
        let dfa = Regex::parse(regex, &alphabet)?.compile(&alphabet)?;
        let (pos, neg): (Vec<&String>, Vec<&String>) = all.iter().partition(|s| dfa.is_match(s));
        contexts.extend(pos.choose_multiple(&mut rng, positives).map(|s| (*s).clone()));
        contexts.extend(neg.choose_multiple(&mut rng, negatives).map(|s| (*s).clone()));
        dfas.push(dfa);
    }
    Ok((dfas, contexts.into_iter().collect()))
}

/// A fresh model of figure 6.
fn make(name: &str, contexts: &[String], seed: u64, synth_timeout_s: u64) -> Result<Box<dyn RewardModel>> {
    let alphabet = Alphabet::new("01")?;
    let encoder = || ContextEncoder::for_contexts(alphabet.clone(), contexts);
    Ok(match name {
        "RERL" => Box::new(Rerl::new(RerlConfig {
            cost: CostModel::table2(),
            k: 1,
            limits: Limits {
                timeout: Some(Duration::from_secs(synth_timeout_s)),
                ..Limits::default()
            },
            alphabet: Some(alphabet.clone()),
            ..RerlConfig::default()
        })),
        "Logistic regression" => Box::new(LogisticRegressionModel::new(encoder(), 1.0)),
        "Decision tree" => Box::new(DecisionTreeModel::new(encoder(), seed)),
        "Random forest" => Box::new(RandomForestModel::new(encoder(), 100, seed)),
        "MLP" => Box::new(MlpModel::new(
            encoder(),
            MlpConfig {
                seed,
                ..MlpConfig::default()
            },
        )),
        "Random" => Box::new(RandomModel::new(seed)),
        other => anyhow::bail!("unknown bandit model {other:?}"),
    })
}

/// One arm's learner: its data, its model, and whether the model is usable.
struct Arm {
    data: Vec<Labelled>,
    model: Box<dyn RewardModel>,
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
        self.model.score(context).unwrap_or(0.5)
    }

    /// Adds an observation and refits. RERL with K = 1 refits only when its regex misclassifies
    /// the new example: a regex of minimal cost that still satisfies the larger example set is
    /// still of minimal cost (every regex satisfying the larger set satisfies the smaller one),
    /// so the skip keeps the fit exact and saves most syntheses.
    fn observe(&mut self, context: &str, reward: bool, is_rerl: bool) {
        self.data.push(Labelled::new(context, reward));
        if is_rerl && self.fitted && self.model.score(context).is_ok_and(|s| (s >= 0.5) == reward) {
            return;
        }
        self.fits += 1;
        self.fitted = self.model.fit(&self.data).is_ok();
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

/// One run: the arms and the context sequence come from `run_seed` (shared by every model of the
/// run, so models are compared on the same contexts), exploration and the models' own
/// randomness from the cell's `seed`.
fn run_bandit(
    name: &str,
    k: usize,
    config: &BanditConfig,
    problem_seed: u64,
    run_seed: u64,
    seed: u64,
) -> Result<BanditMetrics> {
    let (dfas, contexts) = problem(problem_seed)?;
    let mut arm_rng = ChaCha8Rng::seed_from_u64(run_seed);
    let mut context_rng = ChaCha8Rng::seed_from_u64(derive_seed(run_seed, "contexts"));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut table: Vec<usize> = (0..dfas.len()).collect();
    table.shuffle(&mut arm_rng);
    let arms_idx: Vec<usize> = table[..k].to_vec();
    let mut arms = arms_idx
        .iter()
        .enumerate()
        .map(|(a, _)| {
            Ok(Arm {
                data: Vec::new(),
                model: make(
                    name,
                    &contexts,
                    derive_seed(seed, &format!("arm{a}")),
                    config.synth_timeout_s,
                )?,
                fitted: false,
                fits: 0,
                failed_fits: 0,
            })
        })
        .collect::<Result<Vec<Arm>>>()?;
    let is_rerl = name == "RERL";
    let mut regret = Vec::with_capacity(config.rounds_per_arm * k);
    for _ in 0..config.rounds_per_arm * k {
        let context = contexts
            .choose(&mut context_rng)
            .context("empty context set")?
            .clone();
        let rewards: Vec<bool> = arms_idx.iter().map(|&i| dfas[i].is_match(&context)).collect();
        let pulled = if rng.random::<f64>() < config.epsilon {
            rng.random_range(0..k)
        } else {
            let predictions: Vec<f64> = arms.iter().map(|a| a.predict(&context)).collect();
            let best = predictions.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let ties: Vec<usize> = (0..k).filter(|&a| predictions[a] == best).collect();
            *ties.choose(&mut rng).context("no arm")?
        };
        let best = rewards.iter().any(|&r| r);
        regret.push(f64::from(u8::from(best)) - f64::from(u8::from(rewards[pulled])));
        arms[pulled].observe(&context, rewards[pulled], is_rerl);
    }
    Ok(BanditMetrics {
        regret,
        arms: arms_idx,
        fits: arms.iter().map(|a| a.fits).sum(),
        failed_fits: arms.iter().map(|a| a.failed_fits).sum(),
        window: config.window,
    })
}

/// The sweep of figure 6.
pub fn sweep(scale: Scale, figure_seed: u64) -> Result<Sweep<'static>> {
    let config = BanditConfig::new(scale);
    let problem_seed = derive_seed(figure_seed, "fig6/contexts");
    let mut cells = Vec::new();
    for &k in &config.ks {
        for run in 0..config.runs {
            for name in &config.models {
                let key = format!("fig6/k{k}/run{run}/{name}");
                let config = config.clone();
                let name = name.clone();
                // The arms of a run are the same for every model: seeded by (k, run) only.
                let run_seed = derive_seed(figure_seed, &format!("fig6/k{k}/run{run}"));
                cells.push(Cell {
                    params: BTreeMap::from([
                        ("k".to_string(), Value::from(k)),
                        ("run".to_string(), Value::from(run)),
                        ("model".to_string(), Value::from(name.as_str())),
                    ]),
                    seed: derive_seed(figure_seed, &key),
                    key,
                    run: Box::new(move |seed| {
                        let metrics = run_bandit(&name, k, &config, problem_seed, run_seed, seed)?;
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

/// Table and plots of figure 6.
pub fn render(records: &[Record], base: &Path) -> Result<Vec<PathBuf>> {
    let mut window = 50;
    // (k, model) -> windowed regret of each run.
    let mut curves: BTreeMap<(usize, String), Vec<Vec<f64>>> = BTreeMap::new();
    let mut fits: BTreeMap<(usize, String), (usize, usize)> = BTreeMap::new();
    for record in records {
        let m: BanditMetrics = record.metrics_as()?;
        window = m.window.max(1);
        let key = (
            record.param_u64("k")? as usize,
            record.param_str("model")?.to_string(),
        );
        curves
            .entry(key.clone())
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
        for (colour, model) in MODELS.iter().enumerate() {
            let Some(runs) = curves.get(&(k, model.to_string())) else {
                continue;
            };
            let per_window = mean_ci95_per_index(runs);
            let points: Vec<(f64, plot::Estimate)> = per_window
                .iter()
                .enumerate()
                .filter_map(|(i, ci)| estimate(ci).map(|e| (((i + 1) * window) as f64, e)))
                .collect();
            let overall: f64 =
                runs.iter().flatten().sum::<f64>() / runs.iter().map(Vec::len).sum::<usize>().max(1) as f64;
            let windows: Vec<String> = per_window.iter().map(|ci| format!("{:.3}", ci.mean)).collect();
            let (fit_count, failed) = fits[&(k, model.to_string())];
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
            title: format!("k = {k} arms, T = {}", 100 * k),
            x_label: format!("round (end of each window of m = {window})"),
            y_label: "average regret".into(),
            series,
            y_range: None,
            integer_x: true,
        });
    }
    let legend: Vec<(String, usize, bool)> = MODELS
        .iter()
        .enumerate()
        .map(|(i, m)| (m.to_string(), i, false))
        .collect();
    let title = "Figure 6: contextual bandit regret (window means, 95% band)";
    let mut written = plot::lines(
        base,
        &Layout {
            title,
            legend: &legend,
            columns: 3,
            panel_size: (480, 340),
        },
        &panels,
    )?;
    let about = format!(
        "Regret of a round = the best arm's reward minus the pulled arm's; each point is the mean \
         over runs of the regret averaged over a window of m = {window} rounds, with the 95% \
         Student t interval as a band. Epsilon-greedy with epsilon = 0.1 for every model."
    );
    let md = document(title, &about, &[("Results".to_string(), table.to_markdown())]);
    let md_path = base.with_extension("md");
    std::fs::write(&md_path, md).with_context(|| format!("writing {}", md_path.display()))?;
    written.push(md_path);
    Ok(written)
}
