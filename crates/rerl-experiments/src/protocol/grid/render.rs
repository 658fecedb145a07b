//! The gridworld figures drawn from records: 2 and 7 (AUC bars), 3 (AP against the number of
//! demonstrations), 4 (AP round after round of queries).

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use rerl_envs::WorldKind;

use super::ties::{TieCensus, TIE_CAP};
use super::{
    BarsMetrics, BarsSpec, DataEfficiencySpec, FitCell, InteractiveCell, InteractiveMetrics, InteractiveSpec,
};
use crate::aggregate::{document, estimate, format_ci, line_figure, summarise, write_markdown, Table};
use crate::cell::Measured;
use crate::chart::{self, BarPanel, Canvas, Layout, LinePanel, LineSeries};
use crate::registry::{FitTally, ModelKind, ModelSpec};
use crate::world::{GridTask, TABLE3, TABLE5};
use crate::Result;

/// (world, N, task, model).
type BarKey = (WorldKind, usize, String, ModelKind);

#[derive(Default)]
struct Buckets {
    ap: BTreeMap<BarKey, Vec<f64>>,
    trapezoid: BTreeMap<BarKey, Vec<f64>>,
    fits: FitTally,
    /// RERL's least-cost ties per (world, N, task), with a `ties` reading.
    ties: BTreeMap<(WorldKind, usize, String), Vec<TieCensus>>,
}

/// The models of `cells` in the spec's (legend) order.
fn ordered_models<'a>(models: &[ModelSpec], cells: impl Iterator<Item = &'a FitCell>) -> Vec<ModelKind> {
    let present: BTreeSet<ModelKind> = cells.map(|c| c.model.kind()).collect();
    models
        .iter()
        .map(ModelSpec::kind)
        .filter(|k| present.contains(k))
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

pub(crate) fn task_rows(tasks: &[String]) -> String {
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
pub(crate) fn panel_title(id: &str) -> String {
    GridTask::get(id).map_or_else(|_| id.to_string(), |t| format!("{id}: {}", t.regex()))
}

pub(crate) fn world_title(world: WorldKind) -> &'static str {
    match world {
        WorldKind::Crafting => "Crafting",
        WorldKind::Collection => "Object collection",
    }
}

/// Table and plots of figure 2 or 7.
pub fn render_bars(
    spec: &BarsSpec,
    records: &[Measured<'_, FitCell>],
    canvas: &Canvas<'_>,
) -> Result<Vec<PathBuf>> {
    let mut buckets = Buckets::default();
    for record in records {
        let m: BarsMetrics = record.metrics_as()?;
        let cell = record.cell;
        let bucket = (cell.world, cell.n, cell.task.clone(), cell.model.kind());
        buckets.fits.add(&m.fit.status);
        buckets.ap.entry(bucket.clone()).or_default().extend(&m.aucs.ap);
        buckets
            .trapezoid
            .entry(bucket)
            .or_default()
            .extend(&m.aucs.trapezoid);
        if let Some(tie) = m.ties {
            buckets
                .ties
                .entry((cell.world, cell.n, cell.task.clone()))
                .or_default()
                .push(tie);
        }
    }
    let models = ordered_models(&spec.models, records.iter().map(|r| r.cell));
    let tasks = ordered_tasks(records.iter().map(|r| r.cell));
    // Crafting first, then collection (the order of `WorldKind`); N ascending.
    let panel_keys: BTreeSet<(WorldKind, usize)> = buckets.ap.keys().map(|(w, n, _, _)| (*w, *n)).collect();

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
                let key = (*w, *n, task.clone(), *model);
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
        sections.push((
            format!("{}, 2N = {}", world_title(*w), 2 * n),
            table.to_markdown(),
        ));
        panels.push(BarPanel {
            title: format!("{}, 2N = {}", world_title(*w), 2 * n),
            groups,
            values,
        });
    }
    let mut worlds: Vec<WorldKind> = panel_keys.iter().map(|(w, _)| *w).collect();
    worlds.dedup();
    for world in worlds {
        sections.push((
            format!("{}, every 2N pooled", world_title(world)),
            world_summary(&buckets, world, &models, &tasks),
        ));
    }
    if !buckets.ties.is_empty() {
        sections.push((
            "Least-cost ties (RERL, K = 1)".to_string(),
            tie_table(&buckets.ties),
        ));
    }
    let title = canvas.heading.text("AUC per task, 2N training demonstrations");
    let title = title.as_str();
    let columns = 3;
    let legend: Vec<(String, usize, bool)> = models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.to_string(), i, false))
        .collect();
    let mut written = chart::bars(
        canvas.base,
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
    write_markdown(canvas.base, &md, &mut written)?;
    Ok(written)
}

/// The tie census: per task and N, how many regexes share RERL's least cost (distinct on the
/// demonstrations' infixes, counted up to the cap) and the mean AP of the first found, the
/// worst and the best of them, means over the cells.
fn tie_table(ties: &BTreeMap<(WorldKind, usize, String), Vec<TieCensus>>) -> String {
    let mut table = Table::new(
        [
            "world",
            "task",
            "2N",
            "cells",
            "tied (mean)",
            "tied (max)",
            "cells at the cap",
            "AP first",
            "AP worst",
            "AP best",
        ]
        .map(String::from),
    );
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    for ((world, n, task), cells) in ties {
        let counts: Vec<f64> = cells.iter().map(|c| c.count as f64).collect();
        table.row([
            world_title(*world).to_string(),
            task.clone(),
            (2 * n).to_string(),
            cells.len().to_string(),
            format!("{:.1}", mean(&counts)),
            cells.iter().map(|c| c.count).max().unwrap_or(0).to_string(),
            cells.iter().filter(|c| c.capped).count().to_string(),
            format!(
                "{:.3}",
                mean(&cells.iter().map(|c| c.ap_first).collect::<Vec<_>>())
            ),
            format!("{:.3}", mean(&cells.iter().map(|c| c.ap_min).collect::<Vec<_>>())),
            format!("{:.3}", mean(&cells.iter().map(|c| c.ap_max).collect::<Vec<_>>())),
        ]);
    }
    format!(
        "Every regex of RERL's least cost on a cell's demonstrations, pairwise distinct on their \
         infixes, up to {TIE_CAP} (a cell \"at the cap\" has more, or its search for them ended \
         on a limit); AP is the mean over the cell's test environments, averaged over its \
         cells. This figure scores each cell with the tie its `ties` reading picks.\n\n{}",
        table.to_markdown()
    )
}

/// One world's models over every task, N and run: mean AP with its 95% interval, and the tasks
/// each model wins (highest mean AP over the task's runs of every N; a tie counts for each).
fn world_summary(buckets: &Buckets, world: WorldKind, models: &[ModelKind], tasks: &[String]) -> String {
    let pooled = |model: ModelKind, task: Option<&str>| -> Vec<f64> {
        buckets
            .ap
            .iter()
            .filter(|((w, _, t, m), _)| *w == world && *m == model && task.is_none_or(|task| t == task))
            .flat_map(|(_, v)| v.iter().copied())
            .collect()
    };
    let world_tasks: Vec<&String> = tasks
        .iter()
        .filter(|t| buckets.ap.keys().any(|(w, _, bt, _)| *w == world && &bt == t))
        .collect();
    let mut wins = vec![0usize; models.len()];
    for task in &world_tasks {
        let means: Vec<f64> = models
            .iter()
            .map(|&m| summarise(&pooled(m, Some(task))).mean)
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
        let ci = summarise(&pooled(*model, None));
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
            model.to_string(),
            mean,
            interval,
            format!("{won} of {}", world_tasks.len()),
            ci.n.to_string(),
        ]);
    }
    table.to_markdown()
}

// ---------------------------------------------------------------- figure 3

/// Figure 3's values by (task, model, K).
#[derive(Default)]
struct Efficiency {
    ap: BTreeMap<(String, ModelKind, usize), Vec<f64>>,
    trapezoid: BTreeMap<(String, ModelKind, usize), Vec<f64>>,
    demos: BTreeMap<(String, ModelKind, usize), Vec<f64>>,
}

impl Efficiency {
    fn of(records: &[Measured<'_, FitCell>]) -> Result<Efficiency> {
        let mut out = Efficiency::default();
        for record in records {
            let m: BarsMetrics = record.metrics_as()?;
            let key = (
                record.cell.task.clone(),
                record.cell.model.kind(),
                record.cell.k.unwrap_or(1),
            );
            out.ap.entry(key.clone()).or_default().extend(&m.aucs.ap);
            out.trapezoid
                .entry(key.clone())
                .or_default()
                .extend(&m.aucs.trapezoid);
            out.demos.entry(key).or_default().push(m.demos as f64);
        }
        Ok(out)
    }

    /// The Ks recorded for `model` on `task`, ascending.
    fn ks(&self, task: &str, model: ModelKind) -> Vec<usize> {
        self.ap
            .keys()
            .filter(|(t, m, _)| t == task && *m == model)
            .map(|(_, _, k)| *k)
            .collect()
    }
}

/// The palette indices of figure 3: RERL's reference lines keep the palette's first and fourth
/// (as before the registry grew), the curves take the others in legend order.
const REFERENCE_COLOURS: [usize; 2] = [0, 3];
const CURVE_COLOURS: [usize; 6] = [1, 2, 4, 5, 6, 7];

/// `10`, `10 and 20`, `10, 20 and 40`.
fn and_list(values: &[usize]) -> String {
    match values {
        [] => String::new(),
        [one] => one.to_string(),
        [rest @ .., last] => {
            let rest: Vec<String> = rest.iter().map(usize::to_string).collect();
            format!("{} and {last}", rest.join(", "))
        }
    }
}

/// One task's panel of figure 3 and its rows of the table: a curve per model other than
/// RERL, and a dashed reference line across the curves' range per K of RERL.
fn efficiency_panel(
    spec: &DataEfficiencySpec,
    values: &Efficiency,
    task: &str,
    models: &[ModelKind],
    table: &mut Table,
) -> LinePanel {
    let curves: Vec<ModelKind> = models.iter().copied().filter(|m| *m != ModelKind::Rerl).collect();
    let xs: BTreeSet<usize> = values
        .ap
        .keys()
        .filter(|(t, m, _)| t == task && *m != ModelKind::Rerl)
        .map(|(_, _, k)| *k)
        .collect();
    let (x_lo, x_hi) = (
        xs.first().copied().unwrap_or(1) as f64,
        xs.last().copied().unwrap_or(1) as f64,
    );
    let mut series = Vec::new();
    for &model in models {
        let ks = values.ks(task, model);
        for &k in &ks {
            let key = (task.to_string(), model, k);
            let ci = summarise(&values.ap[&key]);
            table.row([
                task.to_string(),
                model.to_string(),
                format!("{k}x"),
                format!("{:.1}", summarise(&values.demos[&key]).mean),
                format_ci(&ci),
                format_ci(&summarise(&values.trapezoid[&key])),
                ci.n.to_string(),
            ]);
            if model == ModelKind::Rerl {
                if let Some(e) = estimate(&ci) {
                    let at = spec.settings.rerl_ks.iter().position(|&r| r == k).unwrap_or(0);
                    series.push(LineSeries {
                        points: vec![(x_lo, e), (x_hi, e)],
                        dashed: true,
                        colour: REFERENCE_COLOURS[at % REFERENCE_COLOURS.len()],
                    });
                }
            }
        }
        if let Some(at) = curves.iter().position(|c| *c == model) {
            let points = ks
                .iter()
                .filter_map(|&k| {
                    estimate(&summarise(&values.ap[&(task.to_string(), model, k)])).map(|e| (k as f64, e))
                })
                .collect();
            series.push(LineSeries {
                points,
                dashed: false,
                colour: CURVE_COLOURS[at % CURVE_COLOURS.len()],
            });
        }
    }
    LinePanel::ap(
        panel_title(task),
        format!("K ({} K demonstrations)", 2 * spec.settings.demos_per_k),
        series,
    )
}

/// Draws the data-efficiency figure (AP against the number of demonstrations) of `records` under `base`.
pub fn render_data_efficiency(
    spec: &DataEfficiencySpec,
    records: &[Measured<'_, FitCell>],
    canvas: &Canvas<'_>,
) -> Result<Vec<PathBuf>> {
    let values = Efficiency::of(records)?;
    let tasks = ordered_tasks(records.iter().map(|r| r.cell));
    let models = ordered_models(&spec.models, records.iter().map(|r| r.cell));
    let per_k = 2 * spec.settings.demos_per_k;
    let mut table = Table::new([
        "task".to_string(),
        "model".to_string(),
        format!("K ({per_k}K demos)"),
        "mean demos".to_string(),
        "AP".to_string(),
        "trapezoid".to_string(),
        "n".to_string(),
    ]);
    let panels: Vec<LinePanel> = tasks
        .iter()
        .map(|task| efficiency_panel(spec, &values, task, &models, &mut table))
        .collect();
    let mut legend = Vec::new();
    if models.contains(&ModelKind::Rerl) {
        legend.extend(spec.settings.rerl_ks.iter().enumerate().map(|(i, k)| {
            (
                format!("{} {k}x", ModelKind::Rerl),
                REFERENCE_COLOURS[i % REFERENCE_COLOURS.len()],
                true,
            )
        }));
    }
    legend.extend(
        models
            .iter()
            .filter(|m| **m != ModelKind::Rerl)
            .enumerate()
            .map(|(i, m)| (m.to_string(), CURVE_COLOURS[i % CURVE_COLOURS.len()], false)),
    );
    let rerl_demos: Vec<usize> = spec.settings.rerl_ks.iter().map(|k| k * per_k).collect();
    let default_title = format!(
        "The LSTMs with more demonstrations ({per_k} K) against RERL with {}",
        and_list(&rerl_demos)
    );
    let title = canvas.heading.text(&default_title);
    let about = format!(
        "AP = average precision (headline AUC), trapezoid = trapezoidal PR-AUC; mean ± 95% \
         interval half-width over n runs. Kx = {per_k} K demonstrations (K x {d} positive, K x {d} \
         negative as appendix B.4 samples them; all trajectories when the environment has \
         fewer).\n\n{}",
        task_rows(&tasks),
        d = spec.settings.demos_per_k,
    );
    let layout = grid_layout(&title, &legend);
    line_figure(canvas.base, &layout, &panels, &about, &table)
}

/// The layout of the gridworld line figures: five panels a row.
fn grid_layout<'a>(title: &'a str, legend: &'a [(String, usize, bool)]) -> Layout<'a> {
    Layout {
        title,
        legend,
        columns: 5,
        panel_size: (330, 280),
    }
}

/// Table and plots of figure 4.
pub fn render_interactive(
    spec: &InteractiveSpec,
    records: &[Measured<'_, InteractiveCell>],
    canvas: &Canvas<'_>,
) -> Result<Vec<PathBuf>> {
    // (task, model) -> per round AP values.
    let mut ap: BTreeMap<(String, ModelKind), Vec<Vec<f64>>> = BTreeMap::new();
    let mut trap: BTreeMap<(String, ModelKind), Vec<Vec<f64>>> = BTreeMap::new();
    let mut sizes: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for record in records {
        let m: InteractiveMetrics = record.metrics_as()?;
        let key = (record.cell.cell.task.clone(), record.cell.cell.model.kind());
        sizes.insert(key.0.clone(), m.train_size.clone());
        let slots = ap
            .entry(key.clone())
            .or_insert_with(|| vec![Vec::new(); m.aucs.ap.len()]);
        for (i, v) in m.aucs.ap.iter().enumerate() {
            if let Some(slot) = slots.get_mut(i) {
                slot.push(*v);
            }
        }
        let slots = trap
            .entry(key)
            .or_insert_with(|| vec![Vec::new(); m.aucs.trapezoid.len()]);
        for (i, v) in m.aucs.trapezoid.iter().enumerate() {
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
        for (colour, &model) in models.iter().enumerate() {
            let Some(rounds) = ap.get(&(task.clone(), model)) else {
                continue;
            };
            let traps = &trap[&(task.clone(), model)];
            let mut points = Vec::new();
            for (i, values) in rounds.iter().enumerate() {
                let ci = summarise(values);
                let x = train_sizes.get(i).copied().unwrap_or(i) as f64;
                table.row([
                    task.clone(),
                    model.to_string(),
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
        panels.push(LinePanel::ap(
            panel_title(task),
            "training examples".into(),
            series,
        ));
    }
    let legend: Vec<(String, usize, bool)> = models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.to_string(), i, false))
        .collect();
    let title = canvas.heading.text("AUC with interactive queries");
    let about = format!(
        "Each run starts with 2N = {} demonstrations from a training environment, is evaluated on \
         a first test environment, proposes w = {} of its trajectories (probability proportional \
         to the model's score, sigmoid for LSTM-LM), receives their true labels, refits, and \
         moves to the next test environment. AP = average precision (headline AUC); mean ± 95% \
         interval over n runs.\n\n{}",
        2 * spec.settings.n,
        spec.settings.w,
        task_rows(&tasks)
    );
    let layout = grid_layout(&title, &legend);
    line_figure(canvas.base, &layout, &panels, &about, &table)
}
