//! The `Rerl` class: `rerl-reward`'s reward model of equation 1, fitted on labelled
//! trajectories, saved to and loaded from JSON.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rerl_lang::{Alphabet, Cost, CostModel};
use rerl_reward::{Rerl as Model, RerlConfig, RewardModel};
use rerl_synth::Solution;
use serde::{Deserialize, Serialize};

use crate::guard::guard;
use crate::regex::Dfa;
use crate::search::{self, Named};

/// The format tag of a saved model.
pub const FORMAT: &str = "rerl-reward-model";

/// A saved model: its settings and its regexes, cheapest first.
#[derive(Debug, Serialize, Deserialize)]
pub struct Saved {
    /// Always [`FORMAT`].
    pub format: String,
    /// Node prices.
    pub cost: CostModel,
    /// K.
    pub k: usize,
    /// The search's wall-clock limit in seconds (`None`: none).
    pub timeout: Option<f64>,
    /// The search's cost limit.
    pub max_cost: Option<Cost>,
    /// Penalty per misclassified example (`None`: consistency required).
    pub noise: Option<Cost>,
    /// The alphabet the regexes are compiled over.
    pub alphabet: String,
    /// The posterior.
    pub regexes: Vec<SavedRegex>,
}

/// One regex of a saved model.
#[derive(Debug, Serialize, Deserialize)]
pub struct SavedRegex {
    /// In the paper's notation.
    pub regex: String,
    /// Its cost under the model's prices (checked on load).
    pub cost: Cost,
    /// Training examples it misclassifies.
    pub errors: usize,
}

/// RERL (equation 1 of the paper): `fit` synthesizes the `k` cheapest regexes consistent with
/// the labelled trajectories; the score of a trajectory is the `exp(-cost)`-weighted share of them
/// that accept it.
#[pyclass(module = "rerl", name = "Rerl")]
pub struct Rerl {
    config: RerlConfig,
    timeout: Option<f64>,
    fitted: Option<Model>,
}

impl Rerl {
    fn fitted(&self) -> PyResult<&Model> {
        self.fitted
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("Rerl: the model is not fitted (call fit or load first)"))
    }

    fn saved(&self) -> PyResult<Saved> {
        let model = self.fitted()?;
        let alphabet = model.alphabet().map(|a| a.to_string()).unwrap_or_default();
        Ok(Saved {
            format: FORMAT.into(),
            cost: self.config.cost,
            k: self.config.k,
            timeout: self.timeout,
            max_cost: self.config.limits.max_cost,
            noise: self.config.noise_lambda,
            alphabet,
            regexes: model
                .explain()
                .into_iter()
                .map(|e| SavedRegex {
                    regex: e.regex,
                    cost: e.cost,
                    errors: e.errors,
                })
                .collect(),
        })
    }

    /// Reads a saved model from `text`; errors start with `name` (the file).
    fn read(text: &str, name: &str) -> PyResult<Rerl> {
        let saved: Saved = serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("{name}: not a saved Rerl model: {e}")))?;
        if saved.format != FORMAT {
            return Err(PyValueError::new_err(format!(
                "{name}: format {:?} is not {FORMAT:?}",
                saved.format
            )));
        }
        let alphabet = Alphabet::new(&saved.alphabet)
            .map_err(|e| PyValueError::new_err(format!("{name}: alphabet: {e}")))?;
        let mut config = config(
            "table4",
            saved.k,
            None,
            saved.timeout,
            saved.max_cost,
            saved.noise,
        )
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        config.cost = saved.cost;
        config.alphabet = Some(alphabet.clone());
        let regexes: Vec<(String, usize)> = saved
            .regexes
            .iter()
            .map(|r| (r.regex.clone(), r.errors))
            .collect();
        let model = Rerl::with_regexes(
            config,
            saved.timeout,
            &alphabet,
            &regexes,
            &format!("{name}: regexes"),
        )?;
        for (i, (r, m)) in saved.regexes.iter().zip(model.fitted()?.explain()).enumerate() {
            if r.cost != m.cost {
                return Err(PyValueError::new_err(format!(
                    "{name}: regexes[{i}]: {} costs {} under the saved prices, not {}",
                    r.regex, m.cost, r.cost
                )));
            }
        }
        Ok(model)
    }

    /// A fitted model from regexes (costed under `cost`), as `load` and `from_regexes` build it.
    fn with_regexes(
        config: RerlConfig,
        timeout: Option<f64>,
        alphabet: &Alphabet,
        regexes: &[(String, usize)],
        name: &str,
    ) -> PyResult<Rerl> {
        let mut solutions = Vec::with_capacity(regexes.len());
        for (i, (text, errors)) in regexes.iter().enumerate() {
            let regex = rerl_lang::Regex::parse(text, alphabet)
                .map_err(|e| PyValueError::new_err(format!("{name}[{i}]: {e}")))?;
            let cost = config.cost.cost(&regex);
            solutions.push(Solution {
                regex,
                cost,
                errors: *errors,
            });
        }
        if solutions.is_empty() {
            return Err(PyValueError::new_err(format!("{name}: no regex given")));
        }
        let model = Model::from_solutions(config.clone(), alphabet.clone(), solutions)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Rerl {
            config,
            timeout,
            fitted: Some(model),
        })
    }
}

fn config(
    cost: &str,
    k: usize,
    alphabet: Option<&str>,
    timeout: Option<f64>,
    max_cost: Option<Cost>,
    noise: Option<Cost>,
) -> PyResult<RerlConfig> {
    let options = search::options(search::cost_model(cost)?, k, timeout, max_cost, noise)
        .map_err(|e| PyValueError::new_err(e.to_string().replace("top_k", "k")))?;
    Ok(RerlConfig {
        cost: options.cost,
        k,
        limits: options.limits,
        alphabet: search::alphabet(alphabet)?,
        universe: Vec::new(),
        noise_lambda: noise,
        threads: None,
    })
}

fn numpy<'py>(py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
    py.import("numpy")?.getattr("asarray")?.call1((values, "float64"))
}

#[pymethods]
impl Rerl {
    /// An unfitted model; the keywords are those of `rerl.infer` (`k` is its `top_k`).
    #[new]
    #[pyo3(signature = (*, cost = "table4", k = 1, alphabet = None, timeout = Some(60.0), max_cost = None, noise = None))]
    fn new(
        cost: &str,
        k: usize,
        alphabet: Option<&str>,
        timeout: Option<f64>,
        max_cost: Option<Cost>,
        noise: Option<Cost>,
    ) -> PyResult<Self> {
        guard(|| {
            Ok(Rerl {
                config: config(cost, k, alphabet, timeout, max_cost, noise)?,
                timeout,
                fitted: None,
            })
        })
    }

    /// Fits on `trajectories` (strings) and their `labels` (true: rewarding) and returns the
    /// model. The search releases the GIL and stops on Ctrl-C; bad input raises `ValueError`
    /// naming `trajectories[i]`; a search limit reached before any regex raises `RuntimeError`.
    fn fit<'py>(
        slf: Bound<'py, Self>,
        py: Python<'py>,
        trajectories: Vec<String>,
        labels: Vec<bool>,
    ) -> PyResult<Bound<'py, Self>> {
        guard(|| {
            if trajectories.len() != labels.len() {
                return Err(PyValueError::new_err(format!(
                    "fit: {} trajectories but {} labels",
                    trajectories.len(),
                    labels.len()
                )));
            }
            let named: Vec<Named> = trajectories
                .into_iter()
                .zip(labels)
                .enumerate()
                .map(|(i, (string, positive))| Named {
                    positive,
                    string,
                    name: format!("trajectories[{i}]"),
                })
                .collect();
            let config = slf.borrow().config.clone();
            let examples =
                search::examples(&named, config.alphabet.as_ref()).map_err(PyValueError::new_err)?;
            let alphabet = examples.alphabet().clone();
            let mut options = rerl_synth::SynthOptions::new(config.cost);
            options.top_k = config.k;
            options.limits = config.limits.clone();
            options.noise_lambda = config.noise_lambda;
            let outcome = search::run_search(py, examples, options)?;
            if outcome.solutions.is_empty() {
                return Err(PyRuntimeError::new_err(format!(
                    "Rerl.fit: no consistent regex found: the search stopped by {} after cost level {} \
                     ({} infixes, {} languages, {} ms)",
                    search::stop_reason_name(outcome.stop_reason),
                    outcome.stats.max_level,
                    outcome.stats.infixes,
                    outcome.stats.languages,
                    outcome.stats.millis
                )));
            }
            let model = Model::from_solutions(config, alphabet, outcome.solutions)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            slf.borrow_mut().fitted = Some(model);
            Ok(slf.clone())
        })
    }

    /// The scores of `trajectories` (a `numpy.ndarray` of float64 in `[0, 1]`).
    fn score<'py>(&self, py: Python<'py>, trajectories: Vec<String>) -> PyResult<Bound<'py, PyAny>> {
        let values = guard(|| {
            let model = self.fitted()?;
            trajectories
                .iter()
                // `+ 0.0` turns the -0.0 of an empty f64 sum (no regex accepts) into 0.0.
                .map(|t| {
                    model
                        .score(t)
                        .map(|s| s + 0.0)
                        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
                })
                .collect::<PyResult<Vec<f64>>>()
        })?;
        numpy(py, values)
    }

    /// The dense degree of match of `trajectories` (`numpy.ndarray` of float64): 1 when
    /// accepted, 0 when no continuation is, in between closer to 1 the fewer events are missing.
    fn degree_of_match<'py>(
        &self,
        py: Python<'py>,
        trajectories: Vec<String>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let values = guard(|| {
            let model = self.fitted()?;
            trajectories
                .iter()
                .map(|t| {
                    model
                        .degree_of_match(t)
                        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
                })
                .collect::<PyResult<Vec<f64>>>()
        })?;
        numpy(py, values)
    }

    /// The fitted regexes, cheapest first.
    #[getter]
    fn regexes(&self) -> PyResult<Vec<String>> {
        Ok(self.fitted()?.regexes().iter().map(|r| r.to_string()).collect())
    }

    /// The fitted alphabet.
    #[getter]
    fn alphabet(&self) -> PyResult<String> {
        Ok(self
            .fitted()?
            .alphabet()
            .map(|a| a.to_string())
            .unwrap_or_default())
    }

    /// One dict per regex: `regex`, `cost`, `weight`, `errors`.
    fn explain<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for e in self.fitted()?.explain() {
            let d = PyDict::new(py);
            d.set_item("regex", e.regex)?;
            d.set_item("cost", e.cost)?;
            d.set_item("weight", e.weight)?;
            d.set_item("errors", e.errors)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The minimal DFA of each regex over the model's alphabet, cheapest first.
    fn dfas(&self) -> PyResult<Vec<Dfa>> {
        guard(|| {
            let model = self.fitted()?;
            let alphabet = model
                .alphabet()
                .cloned()
                .unwrap_or_else(|| Alphabet::new("").expect("empty"));
            model
                .regexes()
                .into_iter()
                .map(|r| {
                    r.compile(&alphabet)
                        .map(|dfa| Dfa { dfa })
                        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
                })
                .collect()
        })
    }

    /// The model as JSON text (what `save` writes).
    fn to_json(&self) -> PyResult<String> {
        guard(|| {
            serde_json::to_string_pretty(&self.saved()?).map_err(|e| PyRuntimeError::new_err(e.to_string()))
        })
    }

    /// A model from `to_json`'s text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Rerl> {
        guard(|| Rerl::read(text, "<json>"))
    }

    /// Pickling (and `copy.deepcopy`) go through the JSON form.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_json = slf.get_type().getattr("from_json")?;
        Ok((from_json, (slf.borrow().to_json()?,)))
    }

    /// Writes the model as JSON to `path`.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        let text = self.to_json()?;
        std::fs::write(&path, text + "\n")
            .map_err(|e| PyOSError::new_err(format!("cannot write {}: {e}", path.display())))
    }

    /// Reads a model written by `save`; errors name the file and the field.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Rerl> {
        guard(|| {
            let name = path.display().to_string();
            let text = std::fs::read_to_string(&path)
                .map_err(|e| PyOSError::new_err(format!("cannot read {name}: {e}")))?;
            Rerl::read(&text, &name)
        })
    }

    /// A fitted model made of given regexes (for example a task's true regex), weighted by
    /// their costs under `cost`, over `alphabet` (by default the symbols they use).
    #[staticmethod]
    #[pyo3(signature = (regexes, *, cost = "table4", alphabet = None))]
    fn from_regexes(regexes: Vec<String>, cost: &str, alphabet: Option<&str>) -> PyResult<Rerl> {
        guard(|| {
            let config = config(cost, regexes.len().max(1), alphabet, Some(60.0), None, None)?;
            let alphabet = match &config.alphabet {
                Some(a) => a.clone(),
                None => {
                    let mut symbols: Vec<char> = Vec::new();
                    for (i, text) in regexes.iter().enumerate() {
                        let r = rerl_lang::Regex::parse_any(text)
                            .map_err(|e| PyValueError::new_err(format!("regexes[{i}]: {e}")))?;
                        symbols.extend(
                            r.symbols()
                                .into_iter()
                                .filter(|c| !symbols.contains(c))
                                .collect::<Vec<_>>(),
                        );
                    }
                    symbols.sort_unstable();
                    Alphabet::new(&symbols.into_iter().collect::<String>())
                        .map_err(|e| PyValueError::new_err(e.to_string()))?
                }
            };
            let list: Vec<(String, usize)> = regexes.into_iter().map(|r| (r, 0)).collect();
            Rerl::with_regexes(config, Some(60.0), &alphabet, &list, "regexes")
        })
    }

    fn __repr__(&self) -> String {
        match &self.fitted {
            Some(m) => format!(
                "Rerl(regexes={:?})",
                m.regexes().iter().map(|r| r.to_string()).collect::<Vec<_>>()
            ),
            None => "Rerl(unfitted)".to_string(),
        }
    }
}
