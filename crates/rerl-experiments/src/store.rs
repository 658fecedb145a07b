//! The records of a sweep: JSON Lines, one record per finished cell, appended and synced line by
//! line so that a run killed at any moment loses at most the line it was writing.
//!
//! Each records file (one per shard) has a lock file beside it naming its writer by host and
//! process ([`crate::lock`]): a second writer is refused while the holder lives, a lock left by a
//! dead process on this host is taken over, and one held on another host is refused with the
//! holder named. Shards write different files, so they run in parallel into one folder; the
//! folder remembers its shard count (`sweep.json`) and refuses a run with another.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::lock::{create_whole, Holder, Judgement, Lock};
use crate::protocol::{Cell, CellSpec};
use crate::{DataProblem, ExperimentError, Result};

/// One finished cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The cell's stable key (unique within a spec).
    pub key: String,
    /// The spec's figure ("fig2", ...).
    pub figure: String,
    /// The spec's name ("paper", "smoke").
    pub name: String,
    /// The seed the cell ran with (derived from the figure seed and the key).
    pub seed: u64,
    /// The hash of `params` ([`Cell::hash`]): a rerun reuses this record only for the same
    /// key and the same hash.
    pub cell_hash: String,
    /// The cell that produced the metrics.
    pub params: CellSpec,
    /// What it measured (the shape of the protocol's metrics).
    pub metrics: Value,
    /// Wall-clock milliseconds the cell took (the only field that differs between reruns).
    pub millis: u64,
}

impl Record {
    /// The metrics as a typed value.
    pub fn metrics_as<T: serde::de::DeserializeOwned>(&self) -> Result<T> {
        serde_json::from_value(self.metrics.clone()).map_err(|source| ExperimentError::Metrics {
            key: self.key.clone(),
            source,
        })
    }
}

/// The name of the records file a run appends to: one file per shard, so that array jobs on a
/// shared file system never write to the same file; a folder's records are the union of all
/// `records*.jsonl` files in it.
pub fn records_file_name(shard: Option<(usize, usize)>) -> String {
    match shard {
        None => "records.jsonl".to_string(),
        Some((i, n)) => format!("records.shard-{i}-of-{n}.jsonl"),
    }
}

/// Every records file in `dir`, sorted by name.
pub fn records_files(dir: &Path) -> Result<Vec<PathBuf>> {
    files_named(dir, "records", ".jsonl")
}

/// The files of `dir` whose names start with `prefix` and end with `suffix`, sorted by name
/// (none when `dir` does not exist).
fn files_named(dir: &Path, prefix: &str, suffix: &str) -> Result<Vec<PathBuf>> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let mut files = Vec::new();
    for entry in fs::read_dir(dir).map_err(ExperimentError::io(dir))? {
        let path = entry.map_err(ExperimentError::io(dir))?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with(prefix) && name.ends_with(suffix) {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// The complete lines of a records file, numbered from 1. A last line without its newline is
/// what a kill leaves behind: it is dropped (and, with `repair`, cut from the file so that
/// appends start on a fresh line).
pub fn read_lines(path: &Path, repair: bool) -> Result<Vec<(usize, String)>> {
    let bytes = fs::read(path).map_err(ExperimentError::io(path))?;
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if complete < bytes.len() {
        if repair {
            let file = OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(ExperimentError::io(path))?;
            file.set_len(complete as u64)
                .and_then(|()| file.sync_all())
                .map_err(ExperimentError::io(path))?;
        }
        eprintln!(
            "note: {}: ignored a partial last line ({} bytes) left by an interrupted run",
            path.display(),
            bytes.len() - complete
        );
    }
    let mut lines = Vec::new();
    for (index, line) in BufReader::new(&bytes[..complete]).lines().enumerate() {
        let line = line.map_err(ExperimentError::io(path))?;
        if !line.trim().is_empty() {
            lines.push((index + 1, line));
        }
    }
    Ok(lines)
}

/// Reads one records file; an unreadable complete line is an error naming the file and line.
fn read_file(path: &Path, repair: bool) -> Result<Vec<Record>> {
    read_lines(path, repair)?
        .into_iter()
        .map(|(line, text)| {
            serde_json::from_str(&text).map_err(|source| ExperimentError::Record {
                path: path.to_path_buf(),
                line,
                source,
            })
        })
        .collect()
}

/// Every record under `dir` (all shards), first occurrence of each key kept.
pub fn load_records(dir: &Path) -> Result<Vec<Record>> {
    let mut seen = BTreeSet::new();
    let mut all = Vec::new();
    for path in records_files(dir)? {
        for record in read_file(&path, false)? {
            if seen.insert(record.key.clone()) {
                all.push(record);
            }
        }
    }
    Ok(all)
}

/// The file in a sharded sweep's records folder that remembers its shard count.
pub const SWEEP_FILE: &str = "sweep.json";

/// What `sweep.json` holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Sweep {
    /// The number of shards the sweep's cells are split into.
    pub shards: usize,
}

/// The shard count a records folder remembers, and where: `sweep.json`, else the name of a
/// shard's records file (`records.shard-I-of-N.jsonl`, written before `sweep.json` existed).
pub fn recorded_shards(dir: &Path) -> Result<Option<(usize, String)>> {
    let sweep = dir.join(SWEEP_FILE);
    match fs::read_to_string(&sweep) {
        Ok(text) => {
            let parsed: Sweep = serde_json::from_str(&text).map_err(|e| ExperimentError::Data {
                what: sweep.display().to_string(),
                detail: DataProblem::NotSweepFile(e),
            })?;
            return Ok(Some((parsed.shards, SWEEP_FILE.to_string())));
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(ExperimentError::io(&sweep)(e)),
    }
    for path in records_files(dir)? {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let count = name
            .strip_prefix("records.shard-")
            .and_then(|rest| rest.strip_suffix(".jsonl"))
            .and_then(|rest| rest.split_once("-of-"))
            .and_then(|(_, n)| n.parse::<usize>().ok());
        if let Some(n) = count {
            return Ok(Some((n, name.to_string())));
        }
    }
    Ok(None)
}

/// Checks `shard` against the count `dir` remembers, and makes a sharded run's count remembered
/// (`sweep.json`, created once: the first shard to start writes it). An unsharded run into a
/// sharded folder is refused like a run with another count: it would run other shards' cells,
/// perhaps while they run them.
fn check_shards(dir: &Path, shard: Option<(usize, usize)>) -> Result<()> {
    let refuse = |recorded: usize, how: String| ExperimentError::ShardCount {
        dir: dir.to_path_buf(),
        recorded,
        how,
        requested: shard.map(|(_, n)| n),
    };
    if let Some((recorded, how)) = recorded_shards(dir)? {
        return match shard {
            Some((_, n)) if n == recorded => Ok(()),
            _ => Err(refuse(recorded, how)),
        };
    }
    let Some((_, n)) = shard else {
        return Ok(());
    };
    let path = dir.join(SWEEP_FILE);
    let text = serde_json::to_string(&Sweep { shards: n })? + "\n";
    // Created whole: shards that start together must never read it half written.
    if create_whole(&path, text.as_bytes())? {
        return Ok(());
    }
    // Another shard wrote it first: its count must be ours.
    match recorded_shards(dir)? {
        Some((recorded, how)) if recorded != n => Err(refuse(recorded, how)),
        _ => Ok(()),
    }
}

/// An open records folder: the cells already finished (in any shard's file) and the locked file
/// this run appends to.
pub struct Store {
    dir: PathBuf,
    done: BTreeMap<String, Record>,
    file: Mutex<File>,
    path: PathBuf,
    _lock: Lock,
}

impl Store {
    /// Opens (creating) `dir` and locks its records file for `shard`, repairing a partial last
    /// line.
    pub fn open(dir: &Path, shard: Option<(usize, usize)>) -> Result<Self> {
        fs::create_dir_all(dir).map_err(ExperimentError::io(dir))?;
        check_shards(dir, shard)?;
        let path = dir.join(records_file_name(shard));
        let lock = Lock::take(&path)?;
        let mut done = BTreeMap::new();
        for other in records_files(dir)? {
            // Only our own file is repaired: another shard's may be being written right now.
            for record in read_file(&other, other == path)? {
                done.entry(record.key.clone()).or_insert(record);
            }
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(ExperimentError::io(&path))?;
        Ok(Store {
            dir: dir.to_path_buf(),
            done,
            file: Mutex::new(file),
            path,
            _lock: lock,
        })
    }

    /// Checks that no recorded key now means a different cell; the error names the key and
    /// both cells.
    pub fn check(&self, cells: &[Cell]) -> Result<()> {
        for cell in cells {
            if let Some(record) = self.done.get(&cell.key) {
                let hash = cell.hash();
                if record.cell_hash != hash {
                    return Err(ExperimentError::Refused {
                        dir: self.dir.clone(),
                        key: cell.key.clone(),
                        recorded_hash: record.cell_hash.clone(),
                        spec_hash: hash,
                        recorded: serde_json::to_string(&record.params)?,
                        now: serde_json::to_string(&cell.spec)?,
                    });
                }
            }
        }
        Ok(())
    }

    /// Whether the cell `key` is already recorded.
    pub fn is_done(&self, key: &str) -> bool {
        self.done.contains_key(key)
    }

    /// How many keys are recorded.
    pub fn done_count(&self) -> usize {
        self.done.len()
    }

    /// Appends `record` as one line, then flushes and syncs it to disk.
    pub fn append(&self, record: &Record) -> Result<()> {
        let mut line = serde_json::to_string(record)?;
        line.push('\n');
        let mut file = self.file.lock().map_err(|_| ExperimentError::Data {
            what: self.path.display().to_string(),
            detail: DataProblem::Panicked("a writer"),
        })?;
        file.write_all(line.as_bytes())
            .and_then(|()| file.flush())
            .and_then(|()| file.sync_data())
            .map_err(ExperimentError::io(&self.path))
    }
}

/// One lock file that [`unlock`] removed, and who held it (None when unreadable).
#[derive(Debug)]
pub struct Broken {
    /// The lock file.
    pub path: PathBuf,
    /// Its holder, as written.
    pub holder: Option<Holder>,
    /// How the holder was judged from here.
    pub judgement: Option<Judgement>,
}

/// Removes every records lock in `dir` (`records*.jsonl.lock`). A holder alive on this host is
/// refused unless `force`: breaking the lock of a running writer lets two processes append to one
/// file.
pub fn unlock(dir: &Path, force: bool) -> Result<Vec<Broken>> {
    let mut broken = Vec::new();
    for path in files_named(dir, "records", ".jsonl.lock")? {
        let text = fs::read_to_string(&path).map_err(ExperimentError::io(&path))?;
        let holder = Holder::parse(&text);
        let judgement = holder.as_ref().map(Holder::judge);
        if let (Some(holder), Some(Judgement::Alive), false) = (&holder, &judgement, force) {
            return Err(ExperimentError::Locked {
                path,
                holder: holder.clone(),
            });
        }
        fs::remove_file(&path).map_err(ExperimentError::io(&path))?;
        broken.push(Broken {
            path,
            holder,
            judgement,
        });
    }
    Ok(broken)
}
