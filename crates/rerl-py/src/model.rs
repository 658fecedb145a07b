//! The `Rerl` class: `rerl-reward`'s reward model of equation 1, fitted on labelled
//! trajectories, saved to and loaded from JSON.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rerl_envs::GridWorld;
use rerl_lang::{Alphabet, Cost, CostModel};
use rerl_reward::{Labelled, RefineOptions, Rerl as Model, RerlConfig, RewardError, RewardModel};
use rerl_synth::Solution;
use serde::{Deserialize, Serialize};

use crate::guard::{guard, reward_error, run_cancellable};
use crate::refine::{worlds, PyDemonstrator, RefineResult};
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
    /// Strings on which the K regexes must differ (`RerlConfig::universe`); left out when empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub universe: Vec<String>,
    /// Synthesizer threads (`RerlConfig::threads`); left out when `None` (all cores).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
    /// The alphabet the regexes are compiled over.
    pub alphabet: String,
    /// The posterior.
    pub regexes: Vec<SavedRegex>,
    /// The labelled trajectories the model was fitted on (what `refine` refines on); left out,
    /// and absent from files saved before models kept them, for a model made from regexes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub demonstrations: Option<Vec<Labelled>>,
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
    /// The labelled trajectories of the last fit or refinement (`None`: made from regexes).
    data: Option<Vec<Labelled>>,
}

impl Rerl {
    /// The fitted model; a `RuntimeError` before `fit`.
    /// `value` of the fitted model for each of `trajectories`, as a `numpy.ndarray` of float64.
    fn per_trajectory<'py>(
        &self,
        py: Python<'py>,
        trajectories: &[String],
        value: impl Fn(&Model, &str) -> Result<f64, RewardError>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let values = guard(|| {
            let model = self.fitted()?;
            trajectories
                .iter()
                .map(|t| value(model, t).map_err(|e| PyRuntimeError::new_err(e.to_string())))
                .collect::<PyResult<Vec<f64>>>()
        })?;
        numpy(py, values)
    }

    pub(crate) fn fitted(&self) -> PyResult<&Model> {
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
            universe: self.config.universe.clone(),
            threads: self.config.threads,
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
            demonstrations: self.data.clone(),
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
        let settings = Settings {
            cost: "table4",
            k: saved.k,
            alphabet: None,
            timeout: saved.timeout,
            max_cost: saved.max_cost,
            noise: saved.noise,
            universe: saved.universe.clone(),
            threads: saved.threads,
        };
        let mut config = settings
            .config()
            .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        config.cost = saved.cost;
        config.alphabet = Some(alphabet.clone());
        let regexes: Vec<(String, usize)> = saved
            .regexes
            .iter()
            .map(|r| (r.regex.clone(), r.errors))
            .collect();
        let mut model = Rerl::with_regexes(
            config,
            saved.timeout,
            &alphabet,
            &regexes,
            &format!("{name}: regexes"),
        )?;
        if let Some(data) = &saved.demonstrations {
            for (i, d) in data.iter().enumerate() {
                if let Some(c) = d.trajectory.chars().find(|&c| !alphabet.contains(c)) {
                    return Err(PyValueError::new_err(format!(
                        "{name}: demonstrations[{i}]: {c:?} is not a symbol of the alphabet {alphabet}"
                    )));
                }
            }
        }
        model.data = saved.demonstrations;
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
            data: None,
        })
    }
}

/// The keywords of `Rerl(...)`, read into a [`RerlConfig`].
struct Settings<'a> {
    cost: &'a str,
    k: usize,
    alphabet: Option<&'a str>,
    timeout: Option<f64>,
    max_cost: Option<Cost>,
    noise: Option<Cost>,
    universe: Vec<String>,
    threads: Option<usize>,
}

impl Settings<'_> {
    fn config(self) -> PyResult<RerlConfig> {
        let options = search::options(
            search::cost_model(self.cost)?,
            self.k,
            self.timeout,
            self.max_cost,
            self.noise,
        )
        .map_err(|e| PyValueError::new_err(e.to_string().replace("top_k", "k")))?;
        if self.threads == Some(0) {
            return Err(PyValueError::new_err(
                "threads: must be at least 1 (None: all cores)",
            ));
        }
        Ok(RerlConfig {
            cost: options.cost,
            k: self.k,
            limits: options.limits,
            alphabet: search::alphabet(self.alphabet)?,
            universe: self.universe,
            noise_lambda: self.noise,
            threads: self.threads,
        })
    }
}

/// The symbols of `text`, sorted (alphabets compare as sets).
fn sorted(text: &str) -> Vec<char> {
    let mut symbols: Vec<char> = text.chars().collect();
    symbols.sort_unstable();
    symbols
}

fn numpy<'py>(py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
    py.import("numpy")?.getattr("asarray")?.call1((values, "float64"))
}

#[pymethods]
impl Rerl {
    /// An unfitted model; the keywords are those of `rerl.infer` (`k` is its `top_k`), and
    /// those of `rerl-reward`'s `RerlConfig`: `universe` (strings on which the K regexes must
    /// differ) and `threads` (the synthesizer's; `None`: all cores).
    #[new]
    #[pyo3(signature = (*, cost = "table4", k = 1, alphabet = None, timeout = Some(60.0), max_cost = None, noise = None, universe = None, threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        cost: &str,
        k: usize,
        alphabet: Option<&str>,
        timeout: Option<f64>,
        max_cost: Option<Cost>,
        noise: Option<&Bound<'_, PyAny>>,
        universe: Option<Vec<String>>,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        guard(|| {
            let settings = Settings {
                cost,
                k,
                alphabet,
                timeout,
                max_cost,
                noise: search::noise(noise)?,
                universe: universe.unwrap_or_default(),
                threads,
            };
            Ok(Rerl {
                config: settings.config()?,
                timeout,
                fitted: None,
                data: None,
            })
        })
    }

    /// Fits on `trajectories` (strings) and their `labels` (true: rewarding) with
    /// `rerl-reward`'s fit and returns the model. The search releases the GIL and stops on
    /// Ctrl-C; bad input raises `ValueError` naming `trajectories[i]`; a search limit reached
    /// before any regex raises `rerl.SearchLimit` (a `RuntimeError`) with its `stop_reason`.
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
            search::check(&named, config.alphabet.as_ref(), config.noise_lambda.is_some())
                .map_err(PyValueError::new_err)?;
            let data: Vec<Labelled> = named
                .into_iter()
                .map(|n| Labelled::new(n.string, n.positive))
                .collect();
            let cancel = Arc::new(AtomicBool::new(false));
            let mut model = Model::new(config);
            model.set_cancel(Some(cancel.clone()));
            let (mut model, data, fitted) = run_cancellable(py, cancel, move || {
                let fitted = model.fit(&data);
                (model, data, fitted)
            })?;
            fitted.map_err(|e| reward_error(py, e, "Rerl.fit"))?;
            model.set_cancel(None);
            let mut this = slf.borrow_mut();
            this.fitted = Some(model);
            this.data = Some(data);
            drop(this);
            Ok(slf.clone())
        })
    }

    /// Refines the model with `labeler`'s labels of its own agent's trajectories (rerl-reward's
    /// `refine`): in each environment of `env_seeds` in `world`, in order, the agent maximising
    /// the current reward acts (`rerl.act`); the first trajectory not yet labelled goes to
    /// `labeler(trajectory) -> bool`, the answer joins the demonstrations the model was fitted
    /// on, and the model is refitted; until every agent trajectory is labelled positive or
    /// `max_queries` questions were asked. Where the model rewards nothing feasible,
    /// `demonstrate(env_seed) -> Optional[str]` is asked for a trajectory that does the task (a
    /// query too, recorded in `rounds` with `trajectory` None when it gives none); without it
    /// such environments are skipped (nothing asked, no query counted against `max_queries`).
    /// A model made without an alphabet takes the world's. With `show = k`, the agent acts in
    /// the first environment and `k` of the others, chosen after the first fit by the model's
    /// own agent (rerl-reward's `RefineOptions::show`: first where it would do nothing, then where it
    /// does something not yet seen); the result's `env_seeds` are those shown.
    /// Returns a `rerl.Refinement` and leaves the model refined; an exception from a callable
    /// (or Ctrl-C) leaves it unchanged.
    #[pyo3(signature = (labeler, *, world = "crafting", env_seeds, max_queries = 8, demonstrate = None, show = None))]
    #[allow(clippy::too_many_arguments)] // the Python keyword arguments
    fn refine(
        slf: &Bound<'_, Self>,
        py: Python<'_>,
        labeler: Py<PyAny>,
        world: &str,
        env_seeds: Vec<u64>,
        max_queries: usize,
        demonstrate: Option<Py<PyAny>>,
        show: Option<usize>,
    ) -> PyResult<RefineResult> {
        guard(|| {
            // Borrowed only here and at the end: the callables may read the model (unchanged
            // while the loop runs).
            let this = slf.borrow();
            this.fitted()?;
            let Some(demonstrations) = this.data.clone() else {
                return Err(PyValueError::new_err(
                    "Rerl.refine: the model holds no demonstrations to refine on (it was made by \
                     from_regexes, or loaded from a file saved before models kept them); fit it first",
                ));
            };
            if env_seeds.is_empty() {
                return Err(PyValueError::new_err("Rerl.refine: env_seeds is empty"));
            }
            let envs = worlds(world, &env_seeds)?;
            let alphabet = envs[0].alphabet();
            let mut config = this.config.clone();
            drop(this);
            match &config.alphabet {
                Some(a) if sorted(&a.to_string()) != sorted(&alphabet.to_string()) => {
                    return Err(PyValueError::new_err(format!(
                        "Rerl.refine: the model's alphabet {a} is not the {world} world's {alphabet}"
                    )))
                }
                Some(_) => {}
                // The agent acts with every symbol of the world.
                None => config.alphabet = Some(alphabet),
            }
            let cancel = Arc::new(AtomicBool::new(false));
            let mut demonstrator = PyDemonstrator {
                labeler,
                demonstrate,
                seeds: env_seeds.clone(),
                raised: None,
                cancel: cancel.clone(),
            };
            let mut model = Model::new(config.clone());
            model.set_cancel(Some(cancel.clone()));
            let options = RefineOptions { max_queries, show };
            let (mut model, demonstrator, run) = run_cancellable(py, cancel, move || {
                let run =
                    rerl_reward::refine(&mut model, &demonstrations, &envs, &mut demonstrator, &options);
                (model, demonstrator, run)
            })?;
            if let Some(err) = demonstrator.raised {
                return Err(err);
            }
            let run = run.map_err(|e| match e {
                RewardError::Demonstrator { .. } => PyValueError::new_err(format!("Rerl.refine: {e}")),
                e => reward_error(py, e, "Rerl.refine"),
            })?;
            model.set_cancel(None);
            let result = RefineResult::new(py, &run, &env_seeds)?;
            let mut this = slf.borrow_mut();
            this.config = config;
            this.fitted = Some(model);
            this.data = Some(run.data);
            Ok(result)
        })
    }

    /// The labelled trajectories the model was fitted on, `(trajectory, label)` in order (after
    /// `refine`: the demonstrations, then the answers); `None` for a model made from regexes.
    #[getter]
    fn demonstrations(&self) -> Option<Vec<(String, bool)>> {
        self.data
            .as_ref()
            .map(|d| d.iter().map(|l| (l.trajectory.clone(), l.label)).collect())
    }

    /// Why the last fit's search ended (`found`, `exhausted`, or the limit that ended it with
    /// the best regexes found so far); `None` for a model that was loaded or made from regexes.
    #[getter]
    fn stop_reason(&self) -> Option<String> {
        self.fitted
            .as_ref()
            .and_then(|m| m.last_stop_reason())
            .map(crate::stop::stop_reason_name)
    }

    /// The scores of `trajectories` (a `numpy.ndarray` of float64 in `[0, 1]`).
    fn score<'py>(&self, py: Python<'py>, trajectories: Vec<String>) -> PyResult<Bound<'py, PyAny>> {
        // `+ 0.0` turns the -0.0 of an empty f64 sum (no regex accepts) into 0.0.
        self.per_trajectory(py, &trajectories, |model, t| model.score(t).map(|s| s + 0.0))
    }

    /// The dense degree of match of `trajectories` (`numpy.ndarray` of float64): 1 when
    /// accepted, 0 when no continuation is, in between closer to 1 the fewer events are missing.
    fn degree_of_match<'py>(
        &self,
        py: Python<'py>,
        trajectories: Vec<String>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.per_trajectory(py, &trajectories, Model::degree_of_match)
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
            let settings = Settings {
                cost,
                k: regexes.len().max(1),
                alphabet,
                timeout: Some(60.0),
                max_cost: None,
                noise: None,
                universe: Vec::new(),
                threads: None,
            };
            let config = settings.config()?;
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

/// The trajectory that an agent maximising `model`'s reward takes in the environment of `seed`
/// in `world` (rerl-reward's `act_model`: for a regex model, the cheapest feasible accepted
/// trajectory in grid steps, ties by the string); `None` when the model rewards nothing feasible.
#[pyfunction]
#[pyo3(signature = (model, *, world = "crafting", seed))]
pub fn act(py: Python<'_>, model: PyRef<'_, Rerl>, world: &str, seed: u64) -> PyResult<Option<String>> {
    guard(|| {
        let fitted = model.fitted()?;
        let envs = worlds(world, &[seed])?;
        rerl_reward::act_model(&envs[0], fitted)
            .map(|plan| plan.map(|p| p.trajectory))
            .map_err(|e| reward_error(py, e, "act"))
    })
}
