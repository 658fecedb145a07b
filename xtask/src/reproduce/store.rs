//! The records of a sweep: JSON Lines, one record per finished cell, appended and synced line by
//! line so that a run killed at any moment loses at most the line it was writing.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// One finished cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The cell's stable key (unique within a figure and scale).
    pub key: String,
    /// The figure ("fig2", ...).
    pub figure: String,
    /// The scale ("smoke" or "paper").
    pub scale: String,
    /// The seed the cell ran with (derived from the figure seed and the key).
    pub seed: u64,
    /// What the cell is: task, world, N, training environment, model, ...
    pub params: BTreeMap<String, Value>,
    /// What it measured (figure-specific shape).
    pub metrics: Value,
    /// Wall-clock milliseconds the cell took (the only field that differs between reruns).
    pub millis: u64,
}

impl Record {
    /// A string parameter, or an error naming the key and parameter.
    pub fn param_str(&self, name: &str) -> Result<&str> {
        self.params
            .get(name)
            .and_then(Value::as_str)
            .with_context(|| format!("record {}: no string parameter {name:?}", self.key))
    }

    /// An integer parameter, or an error naming the key and parameter.
    pub fn param_u64(&self, name: &str) -> Result<u64> {
        self.params
            .get(name)
            .and_then(Value::as_u64)
            .with_context(|| format!("record {}: no integer parameter {name:?}", self.key))
    }

    /// The metrics as a typed value.
    pub fn metrics_as<T: serde::de::DeserializeOwned>(&self) -> Result<T> {
        serde_json::from_value(self.metrics.clone())
            .with_context(|| format!("record {}: metrics of an unexpected shape", self.key))
    }
}

/// JSON has no NaN: serde_json writes an undefined AUC as `null`. These read it back as NaN.
pub mod nan {
    use serde::{Deserialize, Deserializer};

    /// `null` as NaN.
    pub fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }

    /// Each `null` as NaN.
    pub fn vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Option<f64>>::deserialize(d)?
            .into_iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect())
    }
}

/// The name of the records file a run appends to: one file per shard, so that array jobs on a
/// shared file system never write to the same file; a figure's records are the union of all
/// `records*.jsonl` files in its folder.
pub fn records_file_name(shard: Option<(usize, usize)>) -> String {
    match shard {
        None => "records.jsonl".to_string(),
        Some((i, n)) => format!("records.shard-{i}-of-{n}.jsonl"),
    }
}

/// Every records file in `dir`, sorted by name.
fn records_files(dir: &Path) -> Result<Vec<PathBuf>> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let mut files = Vec::new();
    for entry in fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with("records") && name.ends_with(".jsonl") {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// Reads one records file. A last line without its newline is what a kill leaves behind: it is
/// dropped (and, with `repair`, cut from the file so that appends start on a fresh line). Any
/// other unreadable line is an error naming the file and line.
fn read_file(path: &Path, repair: bool) -> Result<Vec<Record>> {
    let bytes = fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let complete = match bytes.iter().rposition(|&b| b == b'\n') {
        Some(i) => i + 1,
        None => 0,
    };
    if complete < bytes.len() {
        if repair {
            let file = OpenOptions::new()
                .write(true)
                .open(path)
                .with_context(|| format!("opening {} to repair it", path.display()))?;
            file.set_len(complete as u64)
                .with_context(|| format!("truncating the partial last line of {}", path.display()))?;
            file.sync_all()?;
        }
        eprintln!(
            "note: {}: ignored a partial last line ({} bytes) left by an interrupted run",
            path.display(),
            bytes.len() - complete
        );
    }
    let mut records = Vec::new();
    for (index, line) in BufReader::new(&bytes[..complete]).lines().enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let record: Record = serde_json::from_str(&line)
            .with_context(|| format!("{}:{}: not a record", path.display(), index + 1))?;
        records.push(record);
    }
    Ok(records)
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

/// An open records folder: the keys already finished (in any shard's file) and the file this
/// run appends to.
pub struct Store {
    done: BTreeSet<String>,
    file: Mutex<File>,
    path: PathBuf,
}

impl Store {
    /// Opens (creating) `dir` and its records file for `shard`, repairing a partial last line.
    pub fn open(dir: &Path, shard: Option<(usize, usize)>) -> Result<Self> {
        fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let path = dir.join(records_file_name(shard));
        let mut done = BTreeSet::new();
        for other in records_files(dir)? {
            // Only our own file is repaired: another shard's may be being written right now.
            for record in read_file(&other, other == path)? {
                done.insert(record.key);
            }
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .with_context(|| format!("opening {}", path.display()))?;
        Ok(Store {
            done,
            file: Mutex::new(file),
            path,
        })
    }

    /// Whether the cell `key` is already recorded.
    pub fn is_done(&self, key: &str) -> bool {
        self.done.contains(key)
    }

    /// How many keys are recorded.
    #[cfg(test)]
    pub fn done_count(&self) -> usize {
        self.done.len()
    }

    /// Appends `record` as one line, then flushes and syncs it to disk.
    pub fn append(&self, record: &Record) -> Result<()> {
        let mut line = serde_json::to_string(record)?;
        if line.contains('\n') {
            bail!("record {} serialised over several lines", record.key);
        }
        line.push('\n');
        let mut file = self
            .file
            .lock()
            .map_err(|_| anyhow::anyhow!("records file lock poisoned"))?;
        file.write_all(line.as_bytes())
            .and_then(|()| file.flush())
            .and_then(|()| file.sync_data())
            .with_context(|| format!("appending to {}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(key: &str) -> Record {
        Record {
            key: key.to_string(),
            figure: "figX".to_string(),
            scale: "smoke".to_string(),
            seed: 1,
            params: BTreeMap::from([("model".to_string(), Value::from("M"))]),
            metrics: serde_json::json!({"ap": [0.5]}),
            millis: 3,
        }
    }

    #[test]
    fn append_reopen_and_repair() -> Result<()> {
        let dir = tempfile::tempdir()?;
        let store = Store::open(dir.path(), None)?;
        store.append(&record("a"))?;
        store.append(&record("b"))?;
        drop(store);
        let path = dir.path().join("records.jsonl");
        let mut text = fs::read_to_string(&path)?;
        text.push_str("{\"key\":\"c\",\"fig");
        fs::write(&path, &text)?;
        let store = Store::open(dir.path(), None)?;
        assert!(store.is_done("a") && store.is_done("b") && !store.is_done("c"));
        store.append(&record("c"))?;
        drop(store);
        let keys: Vec<String> = load_records(dir.path())?.into_iter().map(|r| r.key).collect();
        assert_eq!(keys, ["a", "b", "c"]);
        Ok(())
    }

    #[test]
    fn a_corrupt_complete_line_is_an_error_naming_it() -> Result<()> {
        let dir = tempfile::tempdir()?;
        fs::write(dir.path().join("records.jsonl"), "not json\n")?;
        let err = load_records(dir.path()).err().map(|e| format!("{e:#}"));
        assert!(err.is_some_and(|e| e.contains("records.jsonl:1")));
        Ok(())
    }

    #[test]
    fn shards_see_each_others_records() -> Result<()> {
        let dir = tempfile::tempdir()?;
        Store::open(dir.path(), Some((0, 2)))?.append(&record("a"))?;
        Store::open(dir.path(), Some((1, 2)))?.append(&record("b"))?;
        let store = Store::open(dir.path(), None)?;
        assert_eq!(store.done_count(), 2);
        Ok(())
    }
}
