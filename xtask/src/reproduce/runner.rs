//! Runs a figure's cells: skip the recorded ones, take this shard's slice, spread the rest over
//! threads, append each record as it finishes, show progress.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{anyhow, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::Value;

use super::store::{Record, Store};

/// What a cell computes: its metrics from its seed.
pub type CellFn<'a> = Box<dyn Fn(u64) -> Result<Value> + Send + Sync + 'a>;

/// One unit of work with a stable key.
pub struct Cell<'a> {
    /// Unique within the figure and scale; names every parameter that changes the result.
    pub key: String,
    /// The parameters, recorded beside the metrics.
    pub params: BTreeMap<String, Value>,
    /// The seed, derived from the figure seed and the key.
    pub seed: u64,
    /// The computation.
    pub run: CellFn<'a>,
}

/// How to run.
pub struct RunOptions {
    /// The figure.
    pub figure: String,
    /// The scale.
    pub scale: String,
    /// Threads.
    pub jobs: usize,
    /// `(I, N)`: run the cells whose index modulo N is I.
    pub shard: Option<(usize, usize)>,
    /// No progress bar.
    pub quiet: bool,
}

/// What happened.
#[derive(Debug, Clone, Copy)]
pub struct RunSummary {
    /// Cells in this shard's slice.
    pub total: usize,
    /// Already recorded at start.
    pub skipped: usize,
    /// Finished by this run.
    pub run: usize,
}

/// Runs every cell of `cells` in this shard that `store` lacks. The first failing cell stops
/// the run (cells already running finish and are recorded); its error names the cell.
pub fn run_cells(cells: Vec<Cell<'_>>, store: &Store, options: &RunOptions) -> Result<RunSummary> {
    let slice: Vec<Cell<'_>> = cells
        .into_iter()
        .enumerate()
        .filter(|(index, _)| options.shard.is_none_or(|(i, n)| index % n == i))
        .map(|(_, cell)| cell)
        .collect();
    let total = slice.len();
    let pending: Vec<Cell<'_>> = slice.into_iter().filter(|c| !store.is_done(&c.key)).collect();
    let skipped = total - pending.len();

    let bar = ProgressBar::new(total as u64);
    if options.quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} cells (ETA {eta}) {msg}",
        )
        .map_err(|e| anyhow!("progress template: {e}"))?,
    );
    bar.set_prefix(format!("{} {}", options.figure, options.scale));
    bar.set_position(skipped as u64);
    // The ETA should reflect this run's speed, not count the skipped cells as instant.
    bar.reset_eta();

    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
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
                let outcome = (cell.run)(cell.seed).and_then(|metrics| {
                    store.append(&Record {
                        key: cell.key.clone(),
                        figure: options.figure.clone(),
                        scale: options.scale.clone(),
                        seed: cell.seed,
                        params: cell.params.clone(),
                        metrics,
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
                            slot.get_or_insert(e.context(format!("cell {}", cell.key)));
                        }
                        return;
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    if let Some(e) = failure
        .into_inner()
        .map_err(|_| anyhow!("failure lock poisoned"))?
    {
        return Err(e);
    }
    Ok(RunSummary {
        total,
        skipped,
        run: done.into_inner(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::store::load_records;

    fn cells(fail_at: Option<usize>) -> Vec<Cell<'static>> {
        (0..10)
            .map(|i| Cell {
                key: format!("k{i}"),
                params: BTreeMap::new(),
                seed: i as u64,
                run: Box::new(move |seed| {
                    if Some(i) == fail_at {
                        anyhow::bail!("boom");
                    }
                    Ok(Value::from(seed * 2))
                }),
            })
            .collect()
    }

    fn options(jobs: usize, shard: Option<(usize, usize)>) -> RunOptions {
        RunOptions {
            figure: "figX".into(),
            scale: "smoke".into(),
            jobs,
            shard,
            quiet: true,
        }
    }

    #[test]
    fn shards_partition_and_resume_skips() -> Result<()> {
        let dir = tempfile::tempdir()?;
        for i in 0..3 {
            let store = Store::open(dir.path(), Some((i, 3)))?;
            let summary = run_cells(cells(None), &store, &options(2, Some((i, 3))))?;
            assert_eq!(summary.run, [4, 3, 3][i]);
        }
        let store = Store::open(dir.path(), None)?;
        let summary = run_cells(cells(None), &store, &options(3, None))?;
        assert_eq!((summary.total, summary.skipped, summary.run), (10, 10, 0));
        let mut records = load_records(dir.path())?;
        records.sort_by_key(|r| r.seed);
        let metrics: Vec<u64> = records.iter().filter_map(|r| r.metrics.as_u64()).collect();
        assert_eq!(metrics, (0..10).map(|i| i * 2).collect::<Vec<_>>());
        Ok(())
    }

    #[test]
    fn a_failing_cell_is_named_and_the_others_are_kept() -> Result<()> {
        let dir = tempfile::tempdir()?;
        let store = Store::open(dir.path(), None)?;
        let err = run_cells(cells(Some(4)), &store, &options(1, None)).err();
        assert!(err.is_some_and(|e| format!("{e:#}").contains("cell k4: boom")));
        assert_eq!(load_records(dir.path())?.len(), 4);
        Ok(())
    }
}
