//! `cargo xtask reproduce`: the paper's figures as resumable sweeps.
//!
//! A figure is a list of [`runner::Cell`]s, each with a stable key and a seed derived from the
//! figure seed and that key ([`seed::derive_seed`]), so a cell's result depends on nothing but
//! its key: not on run order, threads or shards. Each finished cell appends one JSON line to
//! `experiments/records/<fig>/<scale>/records.jsonl` ([`store`]); a rerun skips recorded keys,
//! so a killed run restarted loses nothing. When every cell of a figure is recorded, the figure's
//! table and plots are drawn from the records (the same code `cargo xtask plot` runs).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde_json::Value;

mod aggregate;
mod bandit;
mod grid;
mod manifest;
mod models;
mod overcooked;
mod runner;
mod seed;
mod store;
mod world;

pub use runner::Cell;
use store::Store;

/// The figures of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FigureName {
    /// AUC of the models on the ten Table 3 tasks, 2N = 6, 10, 14.
    Fig2,
    /// The LSTMs with many more demonstrations, against RERL with 1x and 2x.
    Fig3,
    /// The interactive setting (appendix B.5).
    Fig4,
    /// Overcooked (appendix B.6).
    Fig5,
    /// The contextual bandit's regret curves (appendix A).
    Fig6,
    /// The non-structured crafting tasks of Table 5.
    Fig7,
}

impl FigureName {
    /// Every figure, in the order `all` runs them.
    pub const ALL: [FigureName; 6] = [
        FigureName::Fig2,
        FigureName::Fig7,
        FigureName::Fig3,
        FigureName::Fig4,
        FigureName::Fig6,
        FigureName::Fig5,
    ];

    /// "fig2", ...
    pub fn as_str(self) -> &'static str {
        match self {
            FigureName::Fig2 => "fig2",
            FigureName::Fig3 => "fig3",
            FigureName::Fig4 => "fig4",
            FigureName::Fig5 => "fig5",
            FigureName::Fig6 => "fig6",
            FigureName::Fig7 => "fig7",
        }
    }
}

/// What `reproduce` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Target {
    /// Figure 2.
    Fig2,
    /// Figure 3.
    Fig3,
    /// Figure 4.
    Fig4,
    /// Figure 5.
    Fig5,
    /// Figure 6.
    Fig6,
    /// Figure 7.
    Fig7,
    /// Every figure.
    All,
}

impl Target {
    fn figures(self) -> Vec<FigureName> {
        match self {
            Target::Fig2 => vec![FigureName::Fig2],
            Target::Fig3 => vec![FigureName::Fig3],
            Target::Fig4 => vec![FigureName::Fig4],
            Target::Fig5 => vec![FigureName::Fig5],
            Target::Fig6 => vec![FigureName::Fig6],
            Target::Fig7 => vec![FigureName::Fig7],
            Target::All => FigureName::ALL.to_vec(),
        }
    }
}

/// How big a sweep is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Scale {
    /// A few cells per figure with short training: checks the pipeline end to end in seconds.
    Smoke,
    /// The paper's protocol.
    Paper,
}

impl Scale {
    /// "smoke" or "paper".
    pub fn as_str(self) -> &'static str {
        match self {
            Scale::Smoke => "smoke",
            Scale::Paper => "paper",
        }
    }
}

/// The default figure seed (any fixed number; recorded in the manifest).
pub const DEFAULT_SEED: u64 = 20_210_000;

/// Options of `cargo xtask reproduce`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The figure to reproduce, or `all`.
    #[arg(value_enum)]
    pub target: Target,
    /// `paper` (the paper's protocol) or `smoke` (seconds, for CI).
    #[arg(long, value_enum, default_value_t = Scale::Paper)]
    pub scale: Scale,
    /// Root folder of the records (default: experiments/records); a figure's records go to
    /// OUT/<fig>/<scale>/, and with OUT given its table and plots too.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Cells run in parallel (threads).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Run only the cells whose index modulo N is I (`I/N`), for array jobs; merge the folders
    /// afterwards by copying the `records.shard-*.jsonl` files together.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// The figure seed from which every cell's seed derives.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let (i, n) = text
        .split_once('/')
        .ok_or_else(|| format!("{text:?}: expected I/N, for example 0/4"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("{text:?}: I is not a number"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("{text:?}: N is not a number"))?;
    if n == 0 || i >= n {
        return Err(format!("{text:?}: need 0 <= I < N"));
    }
    Ok((i, n))
}

/// The workspace root (xtask lives one level below it).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Where a figure's records live.
pub fn records_dir(out: Option<&Path>, figure: FigureName, scale: Scale) -> PathBuf {
    out.map_or_else(|| repo_root().join("experiments/records"), Path::to_path_buf)
        .join(figure.as_str())
        .join(scale.as_str())
}

/// A figure's cells at a scale, and the configuration they were built from (for the manifest).
pub struct Sweep<'a> {
    /// The cells, in a fixed order (shards slice by index).
    pub cells: Vec<Cell<'a>>,
    /// The protocol, serialised.
    pub config: Value,
}

fn sweep(figure: FigureName, scale: Scale, seed: u64) -> Result<Sweep<'static>> {
    match figure {
        FigureName::Fig2 | FigureName::Fig7 => grid::bars_sweep(figure, scale, seed),
        FigureName::Fig3 => grid::data_efficiency_sweep(scale, seed),
        FigureName::Fig4 => grid::interactive_sweep(scale, seed),
        FigureName::Fig5 => overcooked::sweep(scale, seed),
        FigureName::Fig6 => bandit::sweep(scale, seed),
    }
}

/// Draws `<fig>.{png,svg,md}` into `figures` from the records in `dir`; returns the paths.
pub fn render_figure(figure: FigureName, dir: &Path, figures: &Path) -> Result<Vec<PathBuf>> {
    let mut records = store::load_records(dir)?;
    if records.is_empty() {
        bail!("no records in {}", dir.display());
    }
    // Only the cells of the current protocol: records of cells an older protocol had (kept
    // for provenance) do not leak into the figure. Keys do not depend on the seed.
    let scale = if records[0].scale == "smoke" {
        Scale::Smoke
    } else {
        Scale::Paper
    };
    let keys: std::collections::BTreeSet<String> = sweep(figure, scale, DEFAULT_SEED)?
        .cells
        .into_iter()
        .map(|c| c.key)
        .collect();
    records.retain(|r| keys.contains(&r.key));
    if records.is_empty() {
        bail!(
            "no records of the current {} protocol in {}",
            figure.as_str(),
            dir.display()
        );
    }
    std::fs::create_dir_all(figures).with_context(|| format!("creating {}", figures.display()))?;
    let base = figures.join(figure.as_str());
    match figure {
        FigureName::Fig2 | FigureName::Fig7 => grid::render_bars(figure, &records, &base),
        FigureName::Fig3 => grid::render_data_efficiency(&records, &base),
        FigureName::Fig4 => grid::render_interactive(&records, &base),
        FigureName::Fig5 => overcooked::render(&records, &base),
        FigureName::Fig6 => bandit::render(&records, &base),
    }
}

/// What one figure's run did.
#[derive(Debug, Clone)]
pub struct FigureRun {
    /// The figure.
    pub figure: FigureName,
    /// Cells in the slice.
    pub total: usize,
    /// Found recorded.
    pub skipped: usize,
    /// Run now.
    pub run: usize,
    /// Seconds.
    pub seconds: f64,
    /// Figures written (empty when cells of other shards are still missing).
    pub written: Vec<PathBuf>,
}

/// Runs `cargo xtask reproduce`.
pub fn run(args: Args) -> Result<()> {
    for outcome in reproduce(&args)? {
        println!(
            "{}: {} cells ({} already recorded, {} run) in {:.1} s",
            outcome.figure.as_str(),
            outcome.total,
            outcome.skipped,
            outcome.run,
            outcome.seconds
        );
        for path in outcome.written {
            println!("  wrote {}", path.display());
        }
    }
    Ok(())
}

/// Runs the figures of `args`; the library form of [`run`] (the tests call it).
pub fn reproduce(args: &Args) -> Result<Vec<FigureRun>> {
    // Cells run on our own threads; candle's thread pool would only compete with them, and unset
    // it re-reads /proc/cpuinfo on every matrix product (NOTES.md section 4).
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        std::env::set_var("RAYON_NUM_THREADS", "1");
    }
    let root = repo_root();
    let (git_revision, git_dirty) = manifest::git_state(&root);
    let rustc = manifest::rustc_version(&root);
    let machine = manifest::machine();
    let mut outcomes = Vec::new();
    for figure in args.target.figures() {
        let started = Instant::now();
        let dir = records_dir(args.out.as_deref(), figure, args.scale);
        let store = Store::open(&dir, args.shard)?;
        let Sweep { cells, config } = sweep(figure, args.scale, args.seed)?;
        let keys: Vec<String> = cells.iter().map(|c| c.key.clone()).collect();
        let manifest_path = dir.join(manifest::manifest_file_name(args.shard));
        let mut record = manifest::Manifest {
            figure: figure.as_str().to_string(),
            scale: args.scale.as_str().to_string(),
            seed: args.seed,
            shard: args.shard.map(|(i, n)| format!("{i}/{n}")),
            jobs: args.jobs,
            git_revision: git_revision.clone(),
            git_dirty,
            rustc: rustc.clone(),
            machine: machine.clone(),
            command_line: std::env::args().collect(),
            config,
            started: manifest::now_rfc3339(),
            finished: String::new(),
            cells_total: 0,
            cells_skipped: 0,
            cells_run: 0,
            wall_seconds: 0.0,
            previous_runs: manifest::previous_runs(&manifest_path),
        };
        manifest::write(&record, &manifest_path)?;
        let summary = runner::run_cells(
            cells,
            &store,
            &runner::RunOptions {
                figure: figure.as_str().to_string(),
                scale: args.scale.as_str().to_string(),
                jobs: args.jobs,
                shard: args.shard,
                quiet: args.quiet,
            },
        )?;
        let seconds = started.elapsed().as_secs_f64();
        record.finished = manifest::now_rfc3339();
        record.cells_total = summary.total;
        record.cells_skipped = summary.skipped;
        record.cells_run = summary.run;
        record.wall_seconds = seconds;
        manifest::write(&record, &manifest_path)?;

        // Draw only when every cell of the figure (all shards) is recorded.
        let recorded: std::collections::BTreeSet<String> =
            store::load_records(&dir)?.into_iter().map(|r| r.key).collect();
        let complete = keys.iter().all(|k| recorded.contains(k));
        let written = if complete {
            let figures = if args.out.is_none() && args.scale == Scale::Paper {
                root.join("docs/figures")
            } else {
                dir.clone()
            };
            render_figure(figure, &dir, &figures)?
        } else {
            Vec::new()
        };
        outcomes.push(FigureRun {
            figure,
            total: summary.total,
            skipped: summary.skipped,
            run: summary.run,
            seconds,
            written,
        });
    }
    Ok(outcomes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn smoke_args(out: &Path, jobs: usize) -> Args {
        Args {
            target: Target::Fig2,
            scale: Scale::Smoke,
            out: Some(out.to_path_buf()),
            jobs,
            shard: None,
            seed: DEFAULT_SEED,
            quiet: true,
        }
    }

    /// Records without their timings (the one field that differs between runs), sorted by key.
    fn comparable(dir: &Path) -> Result<Vec<store::Record>> {
        let mut records = store::load_records(dir)?;
        for r in &mut records {
            r.millis = 0;
        }
        records.sort_by(|a, b| a.key.cmp(&b.key));
        Ok(records)
    }

    /// CI's check of the reproduction: figure 2 at smoke scale end to end, resumed after a
    /// finished run and after a run killed mid-line.
    #[test]
    fn fig2_smoke_runs_resumes_and_repairs() -> Result<()> {
        let out = tempfile::tempdir()?;
        let first = reproduce(&smoke_args(out.path(), 2))?;
        let dir = records_dir(Some(out.path()), FigureName::Fig2, Scale::Smoke);
        let cells = first[0].total;
        assert!(cells > 0);
        assert_eq!(first[0].run, cells);
        assert!(first[0].written.iter().any(|p| p.ends_with("fig2.png")));
        let reference = comparable(&dir)?;
        assert_eq!(reference.len(), cells);
        for record in &reference {
            let m: grid::BarsMetrics = record.metrics_as()?;
            assert!(m.ap.iter().all(|ap| (0.0..=1.0).contains(ap)), "{}", record.key);
        }

        // A finished sweep rerun adds nothing.
        let second = reproduce(&smoke_args(out.path(), 1))?;
        assert_eq!((second[0].skipped, second[0].run), (cells, 0));
        assert_eq!(comparable(&dir)?, reference);

        // A kill mid-line: keep the first record and half of the second.
        let path = dir.join("records.jsonl");
        let text = std::fs::read_to_string(&path)?;
        let first_end = text.find('\n').map_or(0, |i| i + 1);
        let second_len = text[first_end..].find('\n').unwrap_or(0);
        std::fs::write(&path, &text[..first_end + second_len / 2])?;
        let third = reproduce(&smoke_args(out.path(), 1))?;
        assert_eq!((third[0].skipped, third[0].run), (1, cells - 1));
        assert_eq!(comparable(&dir)?, reference);
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json"))?)?;
        assert_eq!(manifest["previous_runs"].as_array().map(Vec::len), Some(2));
        assert_eq!(manifest["cells_run"], serde_json::json!(cells - 1));
        Ok(())
    }

    #[test]
    fn shard_syntax() {
        assert_eq!(parse_shard("1/4"), Ok((1, 4)));
        assert!(parse_shard("4/4").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("x").is_err());
    }
}
