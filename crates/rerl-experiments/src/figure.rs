//! From records to a figure: keep the records of the spec's current cells (the same
//! [`expand`]), hand their typed parameters to the protocol's drawing code.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use crate::cell::Measured;
use crate::chart::{Canvas, Heading};
use crate::protocol::{agent, bandit, expand, grid, overcooked, CellSpec};
use crate::spec::{Protocol, Spec};
use crate::store::Record;
use crate::{DataProblem, ExperimentError, Result};

/// The records of `spec`'s current cells (same key and same cell hash), in file order; records
/// of cells the spec no longer has (kept for provenance) are left out.
pub fn current_records(spec: &Spec, records: Vec<Record>) -> Result<Vec<Record>> {
    let hashes: HashMap<String, String> = expand(spec)?
        .into_iter()
        .map(|c| (c.hash(), c.key))
        .map(|(h, k)| (k, h))
        .collect();
    Ok(records
        .into_iter()
        .filter(|r| hashes.get(&r.key).is_some_and(|h| *h == r.cell_hash))
        .collect())
}

/// How many of a spec's cells a folder's current records hold.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Completeness {
    /// Cells of the spec.
    pub total: usize,
    /// The keys of the cells without a current record, in the spec's order.
    pub missing: Vec<String>,
}

impl Completeness {
    /// Of `spec`'s cells, those that `records` (already filtered by [`current_records`]) lack.
    pub fn of(spec: &Spec, records: &[Record]) -> Result<Completeness> {
        let recorded: HashSet<&str> = records.iter().map(|r| r.key.as_str()).collect();
        let cells = expand(spec)?;
        Ok(Completeness {
            total: cells.len(),
            missing: cells
                .into_iter()
                .filter(|c| !recorded.contains(c.key.as_str()))
                .map(|c| c.key)
                .collect(),
        })
    }

    /// Whether every cell is recorded.
    pub fn is_complete(&self) -> bool {
        self.missing.is_empty()
    }

    /// `(recorded, total)` when incomplete, for a figure's face.
    pub fn notice(&self) -> Option<(usize, usize)> {
        (!self.is_complete()).then(|| (self.total - self.missing.len(), self.total))
    }

    /// The refusal to draw from these records.
    pub fn refusal(&self, spec: &Spec, dir: &Path) -> ExperimentError {
        ExperimentError::Incomplete {
            dir: dir.to_path_buf(),
            figure: spec.figure.clone(),
            name: spec.name.clone(),
            missing: self.missing.len(),
            total: self.total,
            first: self.missing.iter().take(3).cloned().collect(),
        }
    }
}

/// The records whose cell `pick` accepts, as typed cells with their metrics.
fn measured<'a, T>(
    records: &'a [Record],
    pick: impl Fn(&'a CellSpec) -> Option<&'a T>,
) -> Vec<Measured<'a, T>> {
    records
        .iter()
        .filter_map(|r| {
            pick(&r.params).map(|cell| Measured {
                key: &r.key,
                cell,
                metrics: &r.metrics,
            })
        })
        .collect()
}

/// [`measured`] with the cells of the [`CellSpec`] variants named (of one cell type).
macro_rules! measured_cells {
    ($records:expr, $($variant:ident)|+) => {
        measured($records, |c| match c {
            $(CellSpec::$variant(c))|+ => Some(c),
            _ => None,
        })
    };
}

/// Draws `<figure>.{png,svg,md}` into `figures` from `records` (already filtered by
/// [`current_records`]); returns the paths written. Records that lack some of the spec's cells
/// are drawn with "INCOMPLETE: N of M cells" in the title of the figure and of its markdown:
/// callers refuse them unless asked to draw them ([`crate::redraw`]).
pub fn render(spec: &Spec, records: &[Record], figures: &Path) -> Result<Vec<PathBuf>> {
    if records.is_empty() {
        return Err(ExperimentError::Data {
            what: format!("figure {}", spec.figure),
            detail: DataProblem::NoRecords,
        });
    }
    std::fs::create_dir_all(figures).map_err(ExperimentError::io(figures))?;
    let base = figures.join(&spec.figure);
    let heading = Heading {
        title: spec.title.as_deref(),
        incomplete: Completeness::of(spec, records)?.notice(),
    };
    let canvas = Canvas { heading, base: &base };
    let canvas = &canvas;
    match &spec.protocol {
        Protocol::Bars(p) => grid::render_bars(p, &measured_cells!(records, Bars | DataEfficiency), canvas),
        Protocol::DataEfficiency(p) => {
            grid::render_data_efficiency(p, &measured_cells!(records, Bars | DataEfficiency), canvas)
        }
        Protocol::Interactive(p) => {
            grid::render_interactive(p, &measured_cells!(records, Interactive), canvas)
        }
        Protocol::Overcooked(p) => {
            let rollouts = measured_cells!(records, OvercookedRollouts);
            let human = measured_cells!(records, OvercookedHuman);
            overcooked::render(p, &rollouts, &human, canvas)
        }
        Protocol::Bandit(p) => bandit::render(p, &measured_cells!(records, Bandit), canvas),
        Protocol::Agent(p) => {
            agent::render(p, &canvas.heading, &measured_cells!(records, Agent), canvas.base)
        }
    }
}
