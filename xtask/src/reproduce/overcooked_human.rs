//! Figure 5's second experiment: "the same experiment on windows of the human trials
//! themselves". A window is both chefs' events (O P D S, counter events dropped) in 50
//! consecutive timesteps of a 2019 human trial in cramped_room; it is positive when it holds a
//! serve. The models train on windows of the train split and are tested on every window of the
//! test split.
//!
//! The trials are git-ignored (`cargo xtask data overcooked` imports them); without them the
//! variant has no cells, and the sweep's configuration records why.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use anyhow::{Context, Result};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_envs::overcooked::human::{load_trials, windows, WindowScope};
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::super::aggregate::{estimate, format_ci, summarise, Table};
use super::super::models::{self, FitNote, ModelKind};
use super::super::seed::derive_seed;
use super::super::store::{nan, Record};
use super::super::Cell;
use super::{auc, make_model, OvercookedConfig};
use crate::plot::LineSeries;

/// The two splits of the imported trials.
fn trials_path(split: &str) -> PathBuf {
    super::super::repo_root().join(format!("experiments/data/overcooked/{split}_trials.jsonl"))
}

/// Window length: the label's horizon.
const WINDOW: u32 = 50;

/// Labelled windows of the trials of `layout` in `path`.
fn load_windows(path: &Path, layout: &str) -> Result<Vec<Labelled>> {
    let trials = load_trials(path).with_context(|| format!("loading {}", path.display()))?;
    let out: Vec<Labelled> = trials
        .iter()
        .filter(|t| t.layout == layout)
        .flat_map(|t| windows(t, WINDOW, WindowScope::Joint, false))
        .map(|w| Labelled::new(w.string, w.label))
        .collect();
    anyhow::ensure!(!out.is_empty(), "{}: no {layout} windows", path.display());
    Ok(out)
}

/// Train and test windows.
struct Windows {
    train: Vec<Labelled>,
    test: Vec<Labelled>,
}

/// `count` windows of `pool`, seeded: half positive where the pool allows, the rest negative
/// (topped up from the other class when one runs short), in random order.
pub(super) fn balanced_sample(pool: &[Labelled], count: usize, seed: u64) -> Vec<Labelled> {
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
    /// AP over every window of the test split (the headline AUC).
    #[serde(deserialize_with = "nan::f64")]
    pub ap: f64,
    /// Trapezoidal PR-AUC on the same.
    #[serde(deserialize_with = "nan::f64")]
    pub trapezoid: f64,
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

/// The human-window cells of figure 5 (keys `fig5/human/m{count}/run{run}/{model}`), or why
/// there are none.
pub(super) fn cells(config: &OvercookedConfig, figure_seed: u64) -> Result<Vec<Cell<'static>>, String> {
    let (train, test) = (trials_path("train"), trials_path("test"));
    if let Some(missing) = [&train, &test].into_iter().find(|p| !p.exists()) {
        return Err(format!(
            "skipped: {} is missing (run `cargo xtask data overcooked`)",
            missing.display()
        ));
    }
    let shared: Arc<OnceLock<Result<Windows, String>>> = Arc::new(OnceLock::new());
    let mut cells = Vec::new();
    for &count in &config.counts {
        for run in 0..config.runs {
            for kind in ModelKind::ALL {
                let key = format!("fig5/human/m{count}/run{run}/{}", kind.name());
                let config = config.clone();
                let shared = Arc::clone(&shared);
                let (train, test) = (train.clone(), test.clone());
                let demo_seed = derive_seed(figure_seed, &format!("fig5/human/m{count}/run{run}"));
                cells.push(Cell {
                    params: BTreeMap::from([
                        ("data".to_string(), Value::from("human")),
                        ("count".to_string(), Value::from(count)),
                        ("run".to_string(), Value::from(run)),
                        ("model".to_string(), Value::from(kind.name())),
                    ]),
                    seed: derive_seed(figure_seed, &key),
                    key,
                    run: Box::new(move |seed| {
                        let data = shared
                            .get_or_init(|| {
                                let load = || -> Result<Windows> {
                                    Ok(Windows {
                                        train: load_windows(&train, &config.layout)?,
                                        test: load_windows(&test, &config.layout)?,
                                    })
                                };
                                load().map_err(|e| format!("{e:#}"))
                            })
                            .as_ref()
                            .map_err(|e| anyhow::anyhow!("fig5 human windows: {e}"))?;
                        let demos = balanced_sample(&data.train, count, demo_seed);
                        let mut model = make_model(kind, &config, seed)?;
                        let fit = models::fit(&mut model, &demos, false);
                        let (ap, trapezoid) = auc(&model, &fit, &data.test)?;
                        Ok(serde_json::to_value(HumanMetrics {
                            ap,
                            trapezoid,
                            demos: demos.len(),
                            demo_positives: demos.iter().filter(|d| d.label).count(),
                            train_windows: data.train.len(),
                            test: data.test.len(),
                            test_positives: data.test.iter().filter(|d| d.label).count(),
                            fit,
                        })?)
                    }),
                });
            }
        }
    }
    Ok(cells)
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
pub(super) fn summary(records: &[&Record]) -> Result<Option<Summary>> {
    if records.is_empty() {
        return Ok(None);
    }
    let mut ap: BTreeMap<(String, usize), Vec<f64>> = BTreeMap::new();
    let mut trap: BTreeMap<(String, usize), Vec<f64>> = BTreeMap::new();
    let mut failed = 0;
    let mut sizes = (0, 0, 0);
    let mut regexes: BTreeSet<String> = BTreeSet::new();
    for record in records {
        let m: HumanMetrics = record.metrics_as()?;
        let key = (
            record.param_str("model")?.to_string(),
            record.param_u64("count")? as usize,
        );
        ap.entry(key.clone()).or_default().push(m.ap);
        trap.entry(key).or_default().push(m.trapezoid);
        if m.fit.status != "ok" {
            failed += 1;
        }
        sizes = (m.train_windows, m.test, m.test_positives);
        if !m.fit.regex.is_empty() {
            regexes.insert(m.fit.regex.clone());
        }
    }
    let mut table = Table::new(["model", "demonstrations", "AP (test windows)", "trapezoid", "n"]);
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
    let regex_list: Vec<String> = regexes.iter().take(8).map(|r| format!("`{r}`")).collect();
    let about = format!(
        "Windows of {WINDOW} timesteps of the 2019 human trials in cramped_room (both chefs' \
         events, counter events dropped; positive = the window holds a serve). Demonstrations \
         are drawn from the {} windows of the train split, half positive where possible; the \
         test set is all {} windows of the test split ({} positive). Same models, metric and \
         RERL noise tolerance as above. {failed} fit(s) failed and scored 0. Some RERL regexes: \
         {}",
        sizes.0,
        sizes.1,
        sizes.2,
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
