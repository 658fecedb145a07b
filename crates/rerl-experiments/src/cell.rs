//! What the protocol modules share: a cell before it is wrapped into a
//! [`crate::protocol::CellSpec`], a recorded cell as a figure reads it, and the context cells
//! run in.

use std::any::Any;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use serde_json::Value;

use crate::{DataProblem, ExperimentError, Result};

/// A protocol's cell with its key and seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Keyed<T> {
    /// The cell's key.
    pub key: String,
    /// The cell's seed.
    pub seed: u64,
    /// The cell.
    pub cell: T,
}

impl<T> Keyed<T> {
    /// `cell` under `key`, with the seed a sweep of `figure_seed` gives that key.
    pub fn new(figure_seed: u64, key: String, cell: T) -> Keyed<T> {
        Keyed {
            seed: crate::seed::derive_seed(figure_seed, &key),
            key,
            cell,
        }
    }
}

/// A recorded cell as a figure reads it: its key, its typed parameters and its metrics.
#[derive(Debug, Clone, Copy)]
pub struct Measured<'a, T> {
    /// The record's key.
    pub key: &'a str,
    /// The cell.
    pub cell: &'a T,
    /// What it measured.
    pub metrics: &'a Value,
}

impl<T> Measured<'_, T> {
    /// The metrics as a typed value.
    pub fn metrics_as<M: serde::de::DeserializeOwned>(&self) -> Result<M> {
        serde_json::from_value(self.metrics.clone()).map_err(|source| ExperimentError::Metrics {
            key: self.key.to_string(),
            source,
        })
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

/// What cells share while a sweep runs: the repository root (data files are named relative to
/// it) and a cache of data sets several cells build from the same parameters (a pure function
/// of them, so caching changes no result).
pub struct RunContext {
    root: PathBuf,
    cache: Mutex<HashMap<String, Arc<dyn Any + Send + Sync>>>,
}

impl RunContext {
    /// A context whose relative data paths start at `root`.
    pub fn new(root: &Path) -> RunContext {
        RunContext {
            root: root.to_path_buf(),
            cache: Mutex::new(HashMap::new()),
        }
    }

    /// `path` under the root.
    pub fn path(&self, path: &Path) -> PathBuf {
        self.root.join(path)
    }

    /// The value cached under `key`, built by `make` the first time (one build at a time).
    pub fn cached<T: Any + Send + Sync>(
        &self,
        key: &str,
        make: impl FnOnce() -> Result<T>,
    ) -> Result<Arc<T>> {
        let mut cache = self.cache.lock().map_err(|_| ExperimentError::Data {
            what: "the data-set cache".into(),
            detail: DataProblem::Panicked("a cell building a data set"),
        })?;
        if let Some(value) = cache.get(key) {
            if let Ok(value) = Arc::clone(value).downcast::<T>() {
                return Ok(value);
            }
        }
        let value = Arc::new(make()?);
        cache.insert(key.to_string(), value.clone());
        Ok(value)
    }
}
