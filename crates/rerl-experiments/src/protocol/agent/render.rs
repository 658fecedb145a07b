//! The agent figure drawn from records: success against queries, one panel per world, one line
//! per model and the true reward as the ceiling; a table per task.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rerl_envs::WorldKind;
use rerl_reward::RefineStop;

use super::{AgentCell, AgentMetrics, AgentSpec};
use crate::aggregate::{document, estimate, summarise, write_markdown, Table};
use crate::cell::Measured;
use crate::chart::{self, Heading, Layout, LinePanel, LineSeries};
use crate::protocol::grid::render::{panel_title, task_rows, world_title};
use crate::registry::{FitTally, ModelKind};
use crate::world::{GridTask, TABLE3, TABLE5};
use crate::Result;

/// Successes and test environments with a positive, pooled over a task's training environments.
#[derive(Debug, Clone, Copy, Default)]
struct Pooled {
    successes: usize,
    positives: usize,
}

impl Pooled {
    fn add(&mut self, success: &[bool], positive: &[bool]) {
        for (&s, &p) in success.iter().zip(positive) {
            if p {
                self.positives += 1;
                self.successes += usize::from(s);
            }
        }
    }

    fn rate(&self) -> f64 {
        if self.positives == 0 {
            f64::NAN
        } else {
            self.successes as f64 / self.positives as f64
        }
    }

    fn text(&self) -> String {
        if self.positives == 0 {
            "–".to_string()
        } else {
            format!(
                "{:.1}% ({}/{})",
                100.0 * self.rate(),
                self.successes,
                self.positives
            )
        }
    }
}

/// What one (task, model) recorded.
#[derive(Default)]
struct Line {
    /// Per budget of the spec.
    at: Vec<Pooled>,
    runs: usize,
    /// Queries asked by the whole run (the largest budget), summed over runs.
    queries: usize,
    stops: BTreeMap<&'static str, usize>,
    fits: FitTally,
}

fn stop_name(stop: RefineStop) -> &'static str {
    match stop {
        RefineStop::AllPositive => "all positive",
        RefineStop::Budget => "budget",
        RefineStop::NothingToAsk => "nothing to ask",
        RefineStop::Stopped => "stopped",
    }
}

/// The tasks present, in the order of Tables 3 and 5.
fn ordered_tasks<'a>(cells: impl Iterator<Item = &'a AgentCell>) -> Vec<String> {
    let present: std::collections::BTreeSet<&str> = cells.map(|c| c.task.as_str()).collect();
    TABLE3
        .iter()
        .chain(TABLE5.iter())
        .filter(|t| present.contains(**t))
        .map(|t| t.to_string())
        .collect()
}

/// The records pooled per (task, model), the true reward per task, and the test environments
/// per task and training environment.
struct Tally {
    lines: BTreeMap<(String, ModelKind), Line>,
    truth: BTreeMap<String, Pooled>,
    /// (task) -> (test environments, those without a positive), counted once per training
    /// environment (every model of it sees the same ones).
    environments: BTreeMap<String, BTreeMap<usize, (usize, usize)>>,
}

impl Tally {
    fn of(records: &[Measured<'_, AgentCell>], budgets: usize) -> Result<Tally> {
        let mut lines: BTreeMap<(String, ModelKind), Line> = BTreeMap::new();
        let mut truth: BTreeMap<String, Pooled> = BTreeMap::new();
        let mut environments: BTreeMap<String, BTreeMap<usize, (usize, usize)>> = BTreeMap::new();
        for record in records {
            let m: AgentMetrics = record.metrics_as()?;
            let cell = record.cell;
            let line = lines.entry((cell.task.clone(), cell.model.kind())).or_default();
            line.at.resize(budgets, Pooled::default());
            for (slot, at) in line.at.iter_mut().zip(&m.budgets) {
                slot.add(&at.success, &m.test_positive);
            }
            line.runs += 1;
            line.queries += m.queries.len();
            *line.stops.entry(stop_name(m.stop)).or_default() += 1;
            for fit in &m.fits {
                line.fits.add(&fit.status);
            }
            let without = m.test_positive.iter().filter(|p| !**p).count();
            let seen = environments.entry(cell.task.clone()).or_default();
            if seen
                .insert(cell.train, (m.test_positive.len(), without))
                .is_none()
            {
                truth
                    .entry(cell.task.clone())
                    .or_default()
                    .add(&m.truth, &m.test_positive);
            }
        }
        Ok(Tally {
            lines,
            truth,
            environments,
        })
    }
}

/// Table and plots of the agent figure.
pub fn render(
    spec: &AgentSpec,
    heading: &Heading<'_>,
    records: &[Measured<'_, AgentCell>],
    base: &Path,
) -> Result<Vec<PathBuf>> {
    let budgets = &spec.budgets;
    let Tally {
        lines,
        truth,
        environments,
    } = Tally::of(records, budgets.len())?;
    let tasks = ordered_tasks(records.iter().map(|r| r.cell));
    let models: Vec<ModelKind> = spec
        .models
        .iter()
        .map(|m| m.kind())
        .filter(|k| lines.keys().any(|(_, m)| m == k))
        .collect();
    let ceiling = models.len();
    let world_of = |task: &str| GridTask::get(task).map(|t| t.world()).ok();

    let mut panels = Vec::new();
    let mut summary = Table::new(
        ["world", "model"]
            .into_iter()
            .map(String::from)
            .chain(budgets.iter().map(|b| format!("{b} queries"))),
    );
    for world in [WorldKind::Crafting, WorldKind::Collection] {
        let in_world: Vec<&String> = tasks.iter().filter(|t| world_of(t) == Some(world)).collect();
        if in_world.is_empty() {
            continue;
        }
        let mut series = Vec::new();
        let mut curve = |colour: usize, dashed: bool, rates: &dyn Fn(&str, usize) -> f64| -> Vec<String> {
            let mut points = Vec::new();
            let mut cells = Vec::new();
            for (b, &budget) in budgets.iter().enumerate() {
                let values: Vec<f64> = in_world.iter().map(|t| rates(t, b)).collect();
                let ci = summarise(&values);
                let solved = values.iter().filter(|v| **v >= spec.solved).count();
                cells.push(format!(
                    "{:.1}% ({solved}/{} tasks ≥ {:.0}%)",
                    100.0 * ci.mean,
                    values.len(),
                    100.0 * spec.solved
                ));
                if let Some(e) = estimate(&ci) {
                    points.push((budget as f64, e));
                }
            }
            series.push(LineSeries {
                points,
                dashed,
                colour,
            });
            cells
        };
        for (colour, &model) in models.iter().enumerate() {
            let rate = |t: &str, b: usize| {
                lines
                    .get(&(t.to_string(), model))
                    .and_then(|l| l.at.get(b))
                    .map_or(f64::NAN, Pooled::rate)
            };
            let cells = curve(colour, false, &rate);
            summary.row(
                [world_title(world).to_string(), model.to_string()]
                    .into_iter()
                    .chain(cells),
            );
        }
        let rate = |t: &str, _: usize| truth.get(t).map_or(f64::NAN, Pooled::rate);
        let cells = curve(ceiling, true, &rate);
        summary.row(
            [world_title(world).to_string(), "true reward".to_string()]
                .into_iter()
                .chain(cells),
        );
        panels.push(LinePanel {
            title: format!("{} ({} tasks)", world_title(world), in_world.len()),
            x_label: "queries (labels and demonstrations)".into(),
            y_label: "success in unseen environments".into(),
            series,
            y_range: Some((0.0, 1.05)),
            clip: Some((0.0, 1.0)),
            integer_x: true,
        });
    }
    let mut legend: Vec<(String, usize, bool)> = models
        .iter()
        .enumerate()
        .map(|(i, m)| (m.to_string(), i, false))
        .collect();
    legend.push(("true reward".to_string(), ceiling, true));
    let title = heading.text("An agent on the inferred reward");
    let title = title.as_str();
    let mut written = chart::lines(
        base,
        &Layout {
            title,
            legend: &legend,
            columns: 2,
            panel_size: (420, 320),
        },
        &panels,
    )?;

    let mut sections = vec![("Summary".to_string(), summary.to_markdown())];
    let (per_task, fits) = per_task(&tasks, &models, budgets, &lines, &truth, &environments);
    sections.push(("Per task".to_string(), per_task));
    let about = about(spec, &fits, &tasks);
    let md = document(title, &about, &sections);
    write_markdown(base, &md, &mut written)?;
    Ok(written)
}

/// The per-task tables, and the fits tallied over them.
fn per_task(
    tasks: &[String],
    models: &[ModelKind],
    budgets: &[usize],
    lines: &BTreeMap<(String, ModelKind), Line>,
    truth: &BTreeMap<String, Pooled>,
    environments: &BTreeMap<String, BTreeMap<usize, (usize, usize)>>,
) -> (String, FitTally) {
    let mut fits = FitTally::default();
    let mut per_task = String::new();
    for task in tasks {
        let mut table = Table::new(
            ["model"]
                .into_iter()
                .map(String::from)
                .chain(budgets.iter().map(|b| format!("{b} queries")))
                .chain(["queries asked (mean)".to_string(), "stops".to_string()]),
        );
        for &model in models {
            let Some(line) = lines.get(&(task.clone(), model)) else {
                continue;
            };
            fits.partial += line.fits.partial;
            fits.limit += line.fits.limit;
            fits.failed += line.fits.failed;
            let stops: Vec<String> = line.stops.iter().map(|(s, n)| format!("{s} {n}")).collect();
            table.row(
                [model.to_string()]
                    .into_iter()
                    .chain(line.at.iter().map(Pooled::text))
                    .chain([
                        format!("{:.2}", line.queries as f64 / line.runs.max(1) as f64),
                        stops.join(", "),
                    ]),
            );
        }
        let ceiling = truth.get(task).copied().unwrap_or_default();
        table.row(
            ["true reward".to_string()]
                .into_iter()
                .chain(budgets.iter().map(|_| ceiling.text()))
                .chain(["–".to_string(), "–".to_string()]),
        );
        let (envs, without) = environments.get(task).map_or((0, 0), |e| {
            e.values().fold((0, 0), |(a, b), (c, d)| (a + c, b + d))
        });
        per_task.push_str(&format!(
            "### {}\n\n{envs} test environments, {without} without a positive trajectory (left \
             out).\n\n{}\n",
            panel_title(task),
            table.to_markdown()
        ));
    }
    (per_task, fits)
}

/// The figure's text: what was run and how success is counted.
fn about(spec: &AgentSpec, fits: &FitTally, tasks: &[String]) -> String {
    let fit_note = if fits.unfitted() > 0 {
        format!(
            " {} fit(s) found no model (a search limit or a failed training) and rewarded nothing.",
            fits.unfitted()
        )
    } else {
        String::new()
    };
    let shown = match spec.shown_pool {
        None => format!("{} more that the demonstrator sees", spec.shown_envs),
        Some(pool) => format!(
            "{} more that the demonstrator sees, chosen after the first fit from {pool} candidates \
             by the model's own agent (first where it would do nothing, then where it does \
             something not yet seen, each in the candidates' order)",
            spec.shown_envs
        ),
    };
    format!(
        "Per task and training environment ({} per task), each model is fitted on 2N = {} \
         demonstrations and refined with the task's own regex as the demonstrator: in the \
         training environment and {}, the exact optimal agent on \
         the current reward acts (the cheapest feasible trajectory the reward accepts, for a \
         model with an automaton; otherwise the best-scoring trajectory, ties by fewest steps, \
         then by the string); the first trajectory not yet labelled is labelled and the model \
         refitted, and where the reward accepts nothing feasible a demonstration is asked (a \
         query too); until every agent trajectory is labelled positive or the budget is spent. \
         A budget's numbers are the run's first queries. Success: the share of the {} unseen \
         test environments per training environment, those with a positive trajectory, in which \
         the optimal agent's trajectory does the task; an agent with nothing to do has failed. \
         Per task: pooled over its training environments; per world: the mean over its tasks, \
         with the number of tasks at {:.0}% or more. The true reward's agent is the ceiling.{}{}\n\n{}",
        spec.train_envs,
        2 * spec.n,
        shown,
        spec.test_envs,
        100.0 * spec.solved,
        fits.partial_note(),
        fit_note,
        task_rows(tasks)
    )
}
