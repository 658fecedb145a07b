//! `cargo xtask records migrate`: rewrites records of the earlier shape (before specs) into the
//! current one, once, without recomputing anything.
//!
//! An earlier record had `scale` instead of `name`, a `params` map of a few strings and numbers,
//! and no cell hash. Migration finds the record's cell by its key among the cells of the specs
//! that write into the same folder, checks that the seed and every earlier parameter agree with
//! that cell (so a record is never relabelled as another cell), and writes `params` as the
//! cell's [`CellSpec`] with its hash. The metrics are carried over byte for byte (checked).

use std::collections::{BTreeMap, HashMap};
use std::fs;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::protocol::{expand, Cell, CellSpec};
use crate::spec::Spec;
use crate::store::{read_lines, records_files, Record};
use crate::{DataProblem, ExperimentError, Result};

/// What a migration did to one folder.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Report {
    /// Records rewritten into the current shape.
    pub migrated: usize,
    /// Records already in the current shape (left as they were).
    pub current: usize,
    /// Files rewritten.
    pub files: Vec<PathBuf>,
}

/// The `params` map an earlier build wrote for `cell`.
pub fn legacy_params(cell: &CellSpec) -> BTreeMap<String, Value> {
    let mut out = BTreeMap::new();
    let mut put = |k: &str, v: Value| {
        out.insert(k.to_string(), v);
    };
    match cell {
        CellSpec::Bars(c) | CellSpec::DataEfficiency(c) => {
            put("world", c.world.name().into());
            put("task", c.task.clone().into());
            put("train", c.train.into());
            put("model", c.model.name().into());
            // What the sweep varies: n for bars (figures 2 and 7), K for data efficiency (figure 3).
            match cell {
                CellSpec::Bars(_) => put("n", c.n.into()),
                _ => put("k", c.k.unwrap_or(0).into()),
            }
        }
        CellSpec::Interactive(c) => {
            put("world", c.cell.world.name().into());
            put("task", c.cell.task.clone().into());
            put("run", c.cell.train.into());
            put("model", c.cell.model.name().into());
        }
        CellSpec::OvercookedRollouts(c) => {
            put("count", c.count.into());
            put("run", c.run.into());
            put("model", c.model.name().into());
        }
        CellSpec::OvercookedHuman(c) => {
            put("data", "human".into());
            put("count", c.count.into());
            put("run", c.run.into());
            put("model", c.model.name().into());
        }
        CellSpec::Bandit(c) => {
            put("k", c.k.into());
            put("run", c.run.into());
            put("model", c.model.name().into());
        }
        // Recorded only in the current shape; the fields an earlier build would have keyed on.
        CellSpec::Agent(c) => {
            put("world", c.world.name().into());
            put("task", c.task.clone().into());
            put("train", c.train.into());
            put("model", c.model.name().into());
        }
    }
    out
}

fn bad(path: &Path, line: usize, detail: DataProblem) -> ExperimentError {
    ExperimentError::Data {
        what: format!("{}:{line}", path.display()),
        detail,
    }
}

/// Migrates one earlier record (as parsed JSON) to `cell`.
fn migrate_record(
    old: &Map<String, Value>,
    cell: &Cell,
    spec: &Spec,
    path: &Path,
    line: usize,
) -> Result<Record> {
    let field = |k: &'static str| old.get(k).ok_or_else(|| bad(path, line, DataProblem::NoField(k)));
    let seed = field("seed")?
        .as_u64()
        .ok_or_else(|| bad(path, line, DataProblem::SeedNotU64))?;
    if seed != cell.seed {
        return Err(bad(
            path,
            line,
            DataProblem::SeedDiffers {
                key: cell.key.clone(),
                recorded: seed,
                expected: cell.seed,
            },
        ));
    }
    let params: BTreeMap<String, Value> = serde_json::from_value(field("params")?.clone())
        .map_err(|e| bad(path, line, DataProblem::Params(e)))?;
    let expected = legacy_params(&cell.spec);
    if params != expected {
        return Err(bad(
            path,
            line,
            DataProblem::ParamsDiffer {
                key: cell.key.clone(),
                recorded: Value::from(Map::from_iter(params)),
                expected: Value::from(Map::from_iter(expected)),
            },
        ));
    }
    Ok(Record {
        key: cell.key.clone(),
        figure: spec.figure.clone(),
        name: spec.name.clone(),
        seed,
        cell_hash: cell.hash(),
        params: cell.spec.clone(),
        metrics: field("metrics")?.clone(),
        millis: field("millis")?.as_u64().unwrap_or(0),
    })
}

/// Migrates every records file in `dir`, whose cells are those of `specs` (all writing into
/// `dir`; the first spec that has a key gives its cell). Records already in the current shape
/// are kept as they are; so running it twice changes nothing.
pub fn migrate_dir(dir: &Path, specs: &[Spec]) -> Result<Report> {
    let mut cells: HashMap<String, (Cell, &Spec)> = HashMap::new();
    for spec in specs {
        for cell in expand(spec)? {
            cells.entry(cell.key.clone()).or_insert((cell, spec));
        }
    }
    let mut report = Report::default();
    for path in records_files(dir)? {
        let mut out = String::new();
        let mut changed = false;
        for (line, text) in read_lines(&path, false)? {
            let value: Value = serde_json::from_str(&text).map_err(|source| ExperimentError::Record {
                path: path.clone(),
                line,
                source,
            })?;
            let Value::Object(old) = value else {
                return Err(bad(&path, line, DataProblem::NotObject));
            };
            if old.contains_key("cell_hash") {
                serde_json::from_str::<Record>(&text).map_err(|source| ExperimentError::Record {
                    path: path.clone(),
                    line,
                    source,
                })?;
                report.current += 1;
                out.push_str(&text);
                out.push('\n');
                continue;
            }
            let key = old.get("key").and_then(Value::as_str).unwrap_or_default();
            let Some((cell, spec)) = cells.get(key) else {
                return Err(bad(
                    &path,
                    line,
                    DataProblem::UnknownKey {
                        key: key.to_string(),
                        dir: dir.to_path_buf(),
                    },
                ));
            };
            let record = migrate_record(&old, cell, spec, &path, line)?;
            // The metrics must survive the rewrite exactly.
            let text = serde_json::to_string(&record)?;
            let back: Record = serde_json::from_str(&text)?;
            if Some(&back.metrics) != old.get("metrics") {
                return Err(bad(&path, line, DataProblem::MetricsChanged(key.to_string())));
            }
            out.push_str(&text);
            out.push('\n');
            changed = true;
            report.migrated += 1;
        }
        if changed {
            let tmp = path.with_extension("jsonl.migrating");
            fs::write(&tmp, &out).map_err(ExperimentError::io(&tmp))?;
            fs::rename(&tmp, &path).map_err(ExperimentError::io(&path))?;
            report.files.push(path);
        }
    }
    Ok(report)
}
