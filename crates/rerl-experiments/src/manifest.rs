//! `manifest.json`: where and how a run happened, so that a record can be traced to its code.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::{ExperimentError, Result};

/// The machine a run used.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Machine {
    /// `/proc/sys/kernel/hostname`.
    pub hostname: String,
    /// Threads the OS offers this process.
    pub nproc: usize,
    /// The first `model name` of `/proc/cpuinfo`.
    pub cpu: String,
}

/// One run's provenance. Manifests from before spec files lack the spec's name, file, text and
/// hash (read as empty) and have fields since dropped ([`Manifest::earlier`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    /// The spec's figure.
    pub figure: String,
    /// The spec's name.
    #[serde(default)]
    pub name: String,
    /// The spec file, as given.
    #[serde(default)]
    pub spec_file: String,
    /// The spec file's text, verbatim (`None` in [`Manifest::previous_runs`]: the spec's
    /// text is kept once, with the last run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spec_text: Option<String>,
    /// The hash of the parsed spec (comments and layout do not count).
    #[serde(default)]
    pub spec_hash: String,
    /// The figure seed every cell seed derives from.
    pub seed: u64,
    /// `--shard I/N`, if any.
    pub shard: Option<String>,
    /// `--jobs`.
    pub jobs: usize,
    /// `git rev-parse HEAD` of the checkout, or "unknown".
    pub git_revision: String,
    /// Whether the checkout had uncommitted changes.
    pub git_dirty: bool,
    /// `rustc -V`.
    pub rustc: String,
    /// The machine.
    pub machine: Machine,
    /// The command line.
    pub command_line: Vec<String>,
    /// The parsed spec the cells were built from (`None` in [`Manifest::previous_runs`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<Value>,
    /// Start, UTC, RFC 3339.
    pub started: String,
    /// End, UTC, RFC 3339 (empty while running).
    pub finished: String,
    /// Cells in this run's slice, already recorded before it started, and run by it.
    pub cells_total: usize,
    /// Cells of the slice found recorded at start.
    pub cells_skipped: usize,
    /// Cells this run finished.
    pub cells_run: usize,
    /// Seconds from start to end.
    pub wall_seconds: f64,
    /// The manifests of earlier runs into the same folder (resumed runs), oldest first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub previous_runs: Vec<Manifest>,
    /// Fields of manifests of earlier shapes (`scale`), kept as read.
    #[serde(flatten)]
    pub earlier: BTreeMap<String, Value>,
}

/// What the report reads of one run in a manifest, by type. Manifests of earlier shapes
/// (before spec files) lack some of these fields, which read as their defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default)]
pub struct RunSummary {
    /// Cells in the run's slice.
    pub cells_total: usize,
    /// Cells the run finished.
    pub cells_run: usize,
    /// Seconds from start to end.
    pub wall_seconds: f64,
    /// `git rev-parse HEAD` of the checkout, or "unknown".
    pub git_revision: String,
    /// Whether the checkout had uncommitted changes.
    pub git_dirty: bool,
}

impl Default for RunSummary {
    fn default() -> Self {
        RunSummary {
            cells_total: 0,
            cells_run: 0,
            wall_seconds: 0.0,
            git_revision: "unknown".to_string(),
            git_dirty: false,
        }
    }
}

/// A manifest file read back: its last run and the earlier runs it keeps, oldest first.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct History {
    /// The last run into the folder.
    #[serde(flatten)]
    pub last: RunSummary,
    /// The runs before it.
    #[serde(default)]
    pub previous_runs: Vec<RunSummary>,
}

impl History {
    /// The manifest at `path`; `None` when there is none.
    pub fn read(path: &Path) -> Result<Option<History>> {
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => {
                return Err(ExperimentError::Io {
                    path: path.to_path_buf(),
                    source,
                })
            }
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|source| ExperimentError::Manifest {
                path: path.to_path_buf(),
                source,
            })
    }

    /// Every run, oldest first.
    pub fn runs(&self) -> impl Iterator<Item = &RunSummary> {
        self.previous_runs.iter().chain([&self.last])
    }
}

fn command_output(program: &str, args: &[&str], dir: &Path) -> Option<String> {
    let out = Command::new(program).args(args).current_dir(dir).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The machine this process runs on.
pub fn machine() -> Machine {
    let hostname = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".to_string());
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".to_string());
    Machine {
        hostname,
        nproc: std::thread::available_parallelism().map_or(1, |n| n.get()),
        cpu,
    }
}

/// `(revision, dirty)` of the git checkout at `root`.
///
/// "Dirty" is about the code and the specs: the outputs of runs (records folders, their lock
/// files, the drawn figures) do not count, so that the second of two figures reproduced in a
/// row is not marked dirty by the first one's records.
pub fn git_state(root: &Path) -> (String, bool) {
    let revision = command_output("git", &["rev-parse", "HEAD"], root).unwrap_or_else(|| "unknown".into());
    let dirty = command_output(
        "git",
        &[
            "status",
            "--porcelain",
            "--",
            ".",
            ":(exclude)experiments/records",
            ":(exclude)docs/figures",
        ],
        root,
    )
    .is_some_and(|s| !s.is_empty());
    (revision, dirty)
}

/// `rustc -V`.
pub fn rustc_version(root: &Path) -> String {
    command_output("rustc", &["-V"], root).unwrap_or_else(|| "unknown".to_string())
}

/// Now, as RFC 3339 UTC with seconds.
pub fn now_rfc3339() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    rfc3339(secs)
}

/// Seconds since the epoch as RFC 3339 UTC (Howard Hinnant's civil-from-days).
fn rfc3339(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// The manifest file name of a run (one per shard, like the records).
pub fn manifest_file_name(shard: Option<(usize, usize)>) -> String {
    match shard {
        None => "manifest.json".to_string(),
        Some((i, n)) => format!("manifest.shard-{i}-of-{n}.json"),
    }
}

/// Earlier runs' manifests in `path` (the previous file, flattened, without the spec's text and
/// parsed form), for `previous_runs`; none when there is no readable manifest.
pub fn previous_runs(path: &Path) -> Vec<Manifest> {
    let Some(mut last) = std::fs::read_to_string(path)
        .ok()
        .and_then(|text| serde_json::from_str::<Manifest>(&text).ok())
    else {
        return Vec::new();
    };
    let mut runs = std::mem::take(&mut last.previous_runs);
    last.spec_text = None;
    last.config = None;
    runs.push(last);
    runs
}

/// Writes `manifest` to `path` atomically (temporary file, then rename).
pub fn write(manifest: &Manifest, path: &Path) -> Result<()> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_string_pretty(manifest)? + "\n")
        .map_err(ExperimentError::io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(ExperimentError::io(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc3339_known_instants() {
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00Z");
        // `date -u -d @1709251199` = 2024-02-29 23:59:59 (a leap day).
        assert_eq!(rfc3339(1_709_251_199), "2024-02-29T23:59:59Z");
    }
}
