//! Runs a spec's cells: take this shard's slice, skip the recorded ones, spread the rest over
//! threads, append each record as it finishes, show progress.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::cell::RunContext;
use crate::protocol::Cell;
use crate::store::{Record, Store};
use crate::{DataProblem, ExperimentError, Result};

/// How to run.
pub struct RunOptions {
    /// The spec's figure.
    pub figure: String,
    /// The spec's name.
    pub name: String,
    /// Threads.
    pub jobs: usize,
    /// `(I, N)`: run the cells whose index modulo N is I.
    pub shard: Option<(usize, usize)>,
    /// No progress bar.
    pub quiet: bool,
}

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSummary {
    /// Cells in this shard's slice.
    pub total: usize,
    /// Already recorded at start.
    pub skipped: usize,
    /// Finished by this run.
    pub run: usize,
}

/// This shard's slice of `cells`.
pub fn shard_slice(cells: &[Cell], shard: Option<(usize, usize)>) -> Vec<&Cell> {
    cells
        .iter()
        .enumerate()
        .filter(|(index, _)| shard.is_none_or(|(i, n)| index % n == i))
        .map(|(_, cell)| cell)
        .collect()
}

/// Runs every cell of this shard that `store` lacks. The first failing cell stops the run (cells
/// already running finish and are recorded); its error names the cell.
pub fn run_cells(
    cells: &[Cell],
    store: &Store,
    context: &RunContext,
    options: &RunOptions,
) -> Result<RunSummary> {
    let slice = shard_slice(cells, options.shard);
    let total = slice.len();
    let pending: Vec<&Cell> = slice.into_iter().filter(|c| !store.is_done(&c.key)).collect();
    let skipped = total - pending.len();

    let bar = ProgressBar::new(total as u64);
    if options.quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    if let Ok(style) = ProgressStyle::with_template(
        "{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} cells (ETA {eta}) {msg}",
    ) {
        bar.set_style(style);
    }
    bar.set_prefix(format!("{} {}", options.figure, options.name));
    bar.set_position(skipped as u64);
    // The ETA should reflect this run's speed, not count the skipped cells as instant.
    bar.reset_eta();

    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let failure: Mutex<Option<ExperimentError>> = Mutex::new(None);
    let jobs = options.jobs.clamp(1, pending.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                if failure.lock().map_or(true, |f| f.is_some()) {
                    return;
                }
                let index = next.fetch_add(1, Ordering::SeqCst);
                let Some(cell) = pending.get(index) else {
                    return;
                };
                let started = Instant::now();
                let outcome = cell.spec.run(cell.seed, context).and_then(|metrics| {
                    store.append(&Record {
                        key: cell.key.clone(),
                        figure: options.figure.clone(),
                        name: options.name.clone(),
                        seed: cell.seed,
                        cell_hash: cell.hash(),
                        params: cell.spec.clone(),
                        metrics: serde_json::to_value(metrics)?,
                        millis: started.elapsed().as_millis() as u64,
                    })
                });
                match outcome {
                    Ok(()) => {
                        done.fetch_add(1, Ordering::SeqCst);
                        bar.inc(1);
                        bar.set_message(cell.key.clone());
                    }
                    Err(e) => {
                        if let Ok(mut slot) = failure.lock() {
                            slot.get_or_insert(ExperimentError::Cell {
                                key: cell.key.clone(),
                                source: Box::new(e),
                            });
                        }
                        return;
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    match failure.into_inner() {
        Ok(Some(e)) => Err(e),
        Ok(None) => Ok(RunSummary {
            total,
            skipped,
            run: done.into_inner(),
        }),
        Err(_) => Err(ExperimentError::Data {
            what: "the runner".into(),
            detail: DataProblem::Panicked("a worker thread"),
        }),
    }
}
