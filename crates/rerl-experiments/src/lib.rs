//! The paper's experiments as data: protocol specs in, records out.
//!
//! An experiment is a TOML file under `experiments/<fig>/` (a [`Spec`]): the figure, the name of
//! its records folder, the figure seed, and one protocol table with every choice a reader of the
//! paper could make differently (tasks, N values, environments, world options, models and their
//! settings). The data flow is pure and one way:
//!
//! ```text
//! spec file ──Spec::parse──► Spec ──expand──► Vec<Cell> ──CellSpec::run(seed)──► Metrics
//!                                                 │                                  │
//!                                                 └── key, seed, CellSpec ───────────┴──► Record
//! records ──current_records (the same expand)──► render ──► <fig>.{png,svg,md}
//! ```
//!
//! A [`Cell`]'s seed derives from the figure seed and its key ([`seed::derive_seed`]), so its
//! result depends on nothing but the cell: not on run order, threads or shards. Each finished
//! cell appends one JSON line to the records folder ([`store`]) with its [`CellSpec`] as
//! `params` and that cell's hash; a rerun reuses a record only when key and hash match, and
//! refuses when a recorded key would now mean a different cell ([`ExperimentError::Refused`]).
//! Models come from one registry, [`ModelSpec`]; fits end in a typed [`FitStatus`].
//!
//! ```
//! use std::path::Path;
//! use rerl_experiments::{expand, Spec};
//!
//! let spec = Spec::parse(
//!     r#"
//!     figure = "fig6"
//!     name = "tiny"
//!     [bandit]
//!     ks = [2]
//!     rounds_per_arm = 5
//!     runs = 1
//!     epsilon = 0.1
//!     window = 5
//!     [[bandit.models]]
//!     model = "Random"
//!     "#,
//!     Path::new("tiny.toml"),
//! )?;
//! let cells = expand(&spec)?;
//! assert_eq!(cells.len(), 1);
//! assert_eq!(cells[0].key, "fig6/k2/run0/Random");
//! # Ok::<(), rerl_experiments::ExperimentError>(())
//! ```
//!
//! Layer: above `rerl-baselines`, `rerl-reward`, `rerl-eval` and `rerl-envs`; `xtask` is its
//! command line (`cargo xtask reproduce`, `cargo xtask plot`, `cargo xtask records migrate`).

// ExperimentError carries whole cells and paths for its messages; it is returned only on the
// cold path of a failed run, so its size does not matter.
#![allow(clippy::result_large_err)]
use std::path::{Path, PathBuf};
use std::time::Instant;

pub mod aggregate;
pub mod cell;
pub mod chart;
pub mod check;
mod error;
pub mod figure;
pub mod fit;
pub mod lock;
pub mod manifest;
pub mod migrate;
pub mod model_kind;
pub mod problem;
pub mod protocol;
pub mod registry;
pub mod runner;
pub mod seed;
pub mod sensitivity;
pub mod spec;
pub mod store;
pub mod toml_read;
pub mod variants;
pub mod world;

pub use cell::RunContext;
pub use error::{DataProblem, ExperimentError, Result};
pub use figure::{current_records, render, Completeness};
pub use protocol::{expand, Cell, CellSpec, Metrics};
pub use registry::{FitNote, FitStatus, ModelSpec};
pub use spec::{Spec, SpecFile, DEFAULT_SEED};

/// What to run: a spec and where its records and figures go.
pub struct Request<'a> {
    /// The spec.
    pub spec: &'a SpecFile,
    /// The records folder (`<records root>/<figure>/<name>` unless given otherwise).
    pub records: PathBuf,
    /// Where the table and plots go when every cell is recorded.
    pub figures: PathBuf,
    /// The repository root: data paths in specs are relative to it; git state is read there.
    pub root: PathBuf,
    /// Cells run in parallel (threads).
    pub jobs: usize,
    /// `(I, N)`: run the cells whose index modulo N is I.
    pub shard: Option<(usize, usize)>,
    /// No progress bar.
    pub quiet: bool,
}

/// What one run of a spec did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The spec's figure.
    pub figure: String,
    /// What the runner did.
    pub summary: runner::RunSummary,
    /// Seconds.
    pub seconds: f64,
    /// Figures written (empty when cells of other shards are still missing).
    pub written: Vec<PathBuf>,
}

/// Runs the cells of a spec that the records folder lacks, writes the manifest, and draws the
/// figure once every cell is recorded.
pub fn reproduce(request: &Request<'_>) -> Result<Outcome> {
    let started = Instant::now();
    let spec = &request.spec.spec;
    let dir = &request.records;
    let cells = expand(spec)?;
    let store = store::Store::open(dir, request.shard)?;
    store.check(&cells)?;
    let manifest_path = dir.join(manifest::manifest_file_name(request.shard));
    let (git_revision, git_dirty) = manifest::git_state(&request.root);
    // A run that finds every cell recorded only redraws: it leaves the manifest as it was.
    let earlier = std::fs::read_to_string(&manifest_path).ok();
    // The spec file relative to the checkout when it lies inside it (records stay portable).
    let spec_file = request
        .spec
        .path
        .strip_prefix(&request.root)
        .unwrap_or(&request.spec.path);
    let mut record = manifest::Manifest {
        figure: spec.figure.clone(),
        name: spec.name.clone(),
        spec_file: spec_file.display().to_string(),
        spec_text: Some(request.spec.text.clone()),
        spec_hash: spec.hash(),
        seed: spec.seed,
        shard: request.shard.map(|(i, n)| format!("{i}/{n}")),
        jobs: request.jobs,
        git_revision,
        git_dirty,
        rustc: manifest::rustc_version(&request.root),
        machine: manifest::machine(),
        command_line: std::env::args().collect(),
        config: Some(serde_json::to_value(spec)?),
        started: manifest::now_rfc3339(),
        finished: String::new(),
        cells_total: 0,
        cells_skipped: 0,
        cells_run: 0,
        wall_seconds: 0.0,
        previous_runs: manifest::previous_runs(&manifest_path),
        earlier: std::collections::BTreeMap::new(),
    };
    manifest::write(&record, &manifest_path)?;
    let context = RunContext::new(&request.root);
    let summary = runner::run_cells(
        &cells,
        &store,
        &context,
        &runner::RunOptions {
            figure: spec.figure.clone(),
            name: spec.name.clone(),
            jobs: request.jobs,
            shard: request.shard,
            quiet: request.quiet,
        },
    )?;
    drop(store);
    let seconds = started.elapsed().as_secs_f64();
    record.finished = manifest::now_rfc3339();
    record.cells_total = summary.total;
    record.cells_skipped = summary.skipped;
    record.cells_run = summary.run;
    record.wall_seconds = seconds;
    match earlier {
        Some(text) if summary.run == 0 => {
            std::fs::write(&manifest_path, text).map_err(ExperimentError::io(&manifest_path))?
        }
        _ => manifest::write(&record, &manifest_path)?,
    }

    // Draw only when every cell of the spec (all shards) is recorded, and in a sharded sweep only
    // once: the shard that finds the records complete first takes the drawing marker.
    let records = current_records(spec, store::load_records(dir)?)?;
    let complete = Completeness::of(spec, &records)?.is_complete();
    let written = if complete && (request.shard.is_none() || take_drawing_marker(dir, spec, request.shard)?) {
        render(spec, &records, &request.figures)?
    } else {
        Vec::new()
    };
    Ok(Outcome {
        figure: spec.figure.clone(),
        summary,
        seconds,
        written,
    })
}

/// The marker a sharded sweep's drawing shard creates (`figure.<spec hash>.drawn`), so that the
/// figure is drawn once however many shards finish after the last record; `cargo xtask plot`
/// redraws at will.
pub fn drawing_marker(dir: &Path, spec: &Spec) -> PathBuf {
    dir.join(format!("figure.{}.drawn", spec.hash()))
}

/// Creates the drawing marker; false when another shard already did.
fn take_drawing_marker(dir: &Path, spec: &Spec, shard: Option<(usize, usize)>) -> Result<bool> {
    let path = drawing_marker(dir, spec);
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&path)
    {
        Ok(mut file) => {
            use std::io::Write;
            let holder = lock::Holder::me();
            let by = shard.map_or_else(String::new, |(i, n)| format!("shard {i} of {n}, "));
            writeln!(file, "drawn by {by}{holder} at {}", manifest::now_rfc3339())
                .map_err(ExperimentError::io(&path))?;
            Ok(true)
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(ExperimentError::io(&path)(e)),
    }
}

/// Draws a spec's figure into `figures` from the records in `dir` (all shards' files). Records
/// that lack some of the spec's cells are refused ([`ExperimentError::Incomplete`], naming how
/// many and the first keys) unless `allow_missing`, which draws them with the count on the
/// figure's face.
pub fn redraw(spec: &Spec, dir: &Path, figures: &Path, allow_missing: bool) -> Result<Vec<PathBuf>> {
    let records = current_records(spec, store::load_records(dir)?)?;
    let completeness = Completeness::of(spec, &records)?;
    if !completeness.is_complete() && !allow_missing {
        return Err(completeness.refusal(spec, dir));
    }
    render(spec, &records, figures)
}
