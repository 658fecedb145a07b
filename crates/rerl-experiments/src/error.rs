//! The crate's one error type; every variant names its culprit (file, line, key, cell).

use std::path::PathBuf;

use crate::problem::SpecProblem;

/// What went wrong in reading a spec, running a cell, or reading and writing records.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A spec file is not valid: an unknown key, a wrong type, a missing key, or a value out of
    /// range. `key` names the key when it is known.
    #[error("{}: {}{problem}", file.display(), key.as_ref().map(|k| format!("key `{k}`: ")).unwrap_or_default())]
    Spec {
        /// The spec file.
        file: PathBuf,
        /// The offending key (dotted path), when known.
        key: Option<String>,
        /// What is wrong (its message is part of this one's, so it is not repeated as a
        /// source; its own sources are).
        problem: SpecProblem,
    },
    /// The tie census of a cell (RERL's `ties` reading) could not be taken: the synthesizer
    /// refused the demonstrations, found no proven least cost within its limits, or a tied
    /// regex did not compile.
    #[error("tie census: {0}")]
    Ties(String),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A complete line of a records file is not a record.
    #[error("{}:{line}: not a record", path.display())]
    Record {
        /// The records file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Why it did not parse.
        #[source]
        source: serde_json::Error,
    },
    /// A manifest file is not a manifest.
    #[error("{}: not a manifest", path.display())]
    Manifest {
        /// The manifest file.
        path: PathBuf,
        /// Why it did not parse.
        #[source]
        source: serde_json::Error,
    },
    /// A record's metrics do not have the shape its protocol writes.
    #[error("record {key}: metrics of an unexpected shape")]
    Metrics {
        /// The record's key.
        key: String,
        /// Why they did not parse.
        #[source]
        source: serde_json::Error,
    },
    /// A key already recorded in the folder now means a different cell: rerunning would mix two
    /// protocols under one key.
    #[error(
        "{}: key {key} is recorded for a different cell (recorded cell hash {recorded_hash}, \
         the spec now gives {spec_hash}).\n  recorded: {recorded}\n  now:      {now}\n\
         Write to another folder (--out, or another `name` in the spec), or move the old records away.",
        dir.display()
    )]
    Refused {
        /// The records folder.
        dir: PathBuf,
        /// The key.
        key: String,
        /// The recorded cell's hash.
        recorded_hash: String,
        /// The spec's cell hash.
        spec_hash: String,
        /// The recorded cell, as JSON.
        recorded: String,
        /// The spec's cell, as JSON.
        now: String,
    },
    /// Another live process on this host holds the lock of a records file.
    #[error(
        "{}: locked by {holder}, which is still running (one writer per records file)",
        path.display()
    )]
    Locked {
        /// The lock file.
        path: PathBuf,
        /// The holder.
        holder: crate::lock::Holder,
    },
    /// A process on another host holds the lock of a records file: whether it still runs cannot
    /// be told from here.
    #[error(
        "{}: locked by {holder}, not this host: refusing to judge it from here. If that process is \
         gone, break the lock with `cargo xtask records unlock {}`",
        path.display(),
        path.parent().map(|p| p.display().to_string()).unwrap_or_default()
    )]
    LockedElsewhere {
        /// The lock file.
        path: PathBuf,
        /// The holder.
        holder: crate::lock::Holder,
    },
    /// A lock file whose holder cannot be read.
    #[error(
        "{}: a lock file that names no holder ({text:?}); remove it with `cargo xtask records unlock` \
         if no run is writing",
        path.display()
    )]
    LockUnreadable {
        /// The lock file.
        path: PathBuf,
        /// Its start.
        text: String,
    },
    /// A sharded sweep's records folder is run with another shard count.
    #[error(
        "{}: this records folder belongs to a sweep of {recorded} shard(s) ({how}); this run asks for {}. \
         Resume with --shards {recorded} --shard-index I, or write to another folder (--out)",
        dir.display(),
        requested.map_or_else(|| "an unsharded run".to_string(), |n| format!("{n} shard(s)"))
    )]
    ShardCount {
        /// The records folder.
        dir: PathBuf,
        /// The count the folder remembers.
        recorded: usize,
        /// Where it remembers it (`sweep.json`, or a shard's file name).
        how: String,
        /// The count asked for (None: unsharded).
        requested: Option<usize>,
    },
    /// A figure was asked of records that lack some of the spec's cells.
    #[error(
        "{}: {missing} of {total} cells of spec {figure}/{name} are not recorded (first: {}); \
         run the missing cells (or shards), or pass --allow-missing to draw the {} that are",
        dir.display(),
        first.join(", "),
        total - missing
    )]
    Incomplete {
        /// The records folder.
        dir: PathBuf,
        /// The spec's figure.
        figure: String,
        /// The spec's name.
        name: String,
        /// Cells without a current record.
        missing: usize,
        /// Cells of the spec.
        total: usize,
        /// The first few missing keys.
        first: Vec<String>,
    },
    /// A cell failed; `source` says how.
    #[error("cell {key}")]
    Cell {
        /// The cell's key.
        key: String,
        /// What failed.
        #[source]
        source: Box<ExperimentError>,
    },
    /// A data set a cell reads is not there: the cell cannot run (it never falls back to other
    /// data, which would record a different computation under the same cell).
    #[error("{what}: {} is missing ({how})", path.display())]
    MissingData {
        /// Which data ("fig5 human trials", "layout asymmetric_advantages").
        what: String,
        /// The file or folder looked for.
        path: PathBuf,
        /// How to get it.
        how: String,
    },
    /// Input data an experiment needs is unusable.
    #[error("{what}: {detail}")]
    Data {
        /// Which data ("fig5 human trials", "layout cramped_room").
        what: String,
        /// What is wrong with it.
        detail: DataProblem,
    },
    /// Drawing a figure failed.
    #[error("drawing {}: {message}", path.display())]
    Plot {
        /// The image file.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
    /// An environment error (a task id, a world, sampling).
    #[error(transparent)]
    Env(#[from] rerl_envs::EnvError),
    /// A reward-model error outside fitting (scoring, queries).
    #[error(transparent)]
    Reward(#[from] rerl_reward::RewardError),
    /// A baseline error (behaviour cloning).
    #[error(transparent)]
    Baseline(#[from] rerl_baselines::BaselineError),
    /// A language error (an alphabet, a cost model).
    #[error(transparent)]
    Lang(#[from] rerl_lang::LangError),
    /// A value did not serialise.
    #[error("serialising: {0}")]
    Json(#[from] serde_json::Error),
}

/// What is wrong with input data ([`ExperimentError::Data`]).
#[derive(Debug, thiserror::Error)]
pub enum DataProblem {
    /// A figure has no records of its spec's current cells.
    #[error("no records of the current protocol")]
    NoRecords,
    /// An agent cell's run did not evaluate the fit that a budget's model is (a bug of the
    /// cell, reported rather than recorded).
    #[error("fit {fit} of the run, budget {budget}'s model, was not evaluated")]
    NotEvaluated {
        /// The fit's index (0: the first fit).
        fit: usize,
        /// The budget.
        budget: usize,
    },
    /// The bandit has no context or no arm.
    #[error("no context or no arm to draw from")]
    NoArm,
    /// A layout that is not built in, with no `layouts` folder to read it from.
    #[error(
        "only {built_in} is built in; name the folder of the Overcooked-AI .layout files with `layouts`"
    )]
    LayoutNotBuiltIn {
        /// The one layout built in.
        built_in: &'static str,
    },
    /// The human trials hold no trial of the layout.
    #[error("{}: no {layout} trials", file.display())]
    NoTrials {
        /// The trials file.
        file: PathBuf,
        /// The layout.
        layout: String,
    },
    /// The human trials hold no window of the layout.
    #[error("{}: no {layout} windows", file.display())]
    NoWindows {
        /// The trials file.
        file: PathBuf,
        /// The layout.
        layout: String,
    },
    /// A records folder's sweep file does not parse.
    #[error("not a sweep file: {0}")]
    NotSweepFile(#[source] serde_json::Error),
    /// A thread panicked while holding what is named (a lock, a worker).
    #[error("{0} panicked")]
    Panicked(&'static str),
    /// A record of an earlier shape lacks a field.
    #[error("no field {0:?}")]
    NoField(&'static str),
    /// A record of an earlier shape has a seed that is not a u64.
    #[error("seed is not a u64")]
    SeedNotU64,
    /// A record's seed is not the one its spec gives the cell.
    #[error("key {key}: recorded seed {recorded}, the spec gives {expected}")]
    SeedDiffers {
        /// The cell key.
        key: String,
        /// The recorded seed.
        recorded: u64,
        /// The spec's seed for the cell.
        expected: u64,
    },
    /// A record's params do not parse.
    #[error("params: {0}")]
    Params(#[source] serde_json::Error),
    /// A record's params are not those of the spec's cell.
    #[error("key {key}: recorded params {recorded} differ from the spec's cell {expected}")]
    ParamsDiffer {
        /// The cell key.
        key: String,
        /// The recorded params.
        recorded: serde_json::Value,
        /// The spec's cell's params.
        expected: serde_json::Value,
    },
    /// A record line is not a JSON object.
    #[error("not a JSON object")]
    NotObject,
    /// A record's key is in none of the specs given.
    #[error("key {key:?} is in none of the specs given for {}", dir.display())]
    UnknownKey {
        /// The key.
        key: String,
        /// The records folder.
        dir: PathBuf,
    },
    /// A record's metrics would change in migration.
    #[error("key {0}: metrics changed in migration")]
    MetricsChanged(String),
}

impl ExperimentError {
    /// A spec error in `file`: `invalid`'s key and problem.
    pub fn spec(file: &std::path::Path, invalid: crate::problem::Invalid) -> ExperimentError {
        ExperimentError::Spec {
            file: file.to_path_buf(),
            key: Some(invalid.key),
            problem: invalid.problem,
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> ExperimentError {
        let path = path.into();
        move |source| ExperimentError::Io { path, source }
    }
}

/// Results of this crate.
pub type Result<T, E = ExperimentError> = std::result::Result<T, E>;
