//! Refinement and acting from Python: `Rerl.refine` (a Python callable as `rerl-reward`'s
//! [`Demonstrator`], the loop itself `rerl-reward`'s [`refine`](rerl_reward::refine)) and
//! `rerl.act` (`rerl-reward`'s [`act_model`](rerl_reward::act_model), in `model.rs`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rerl_envs::{World, WorldKind};
use rerl_reward::{Ask, Demonstrator, Query, RefineStop, Refinement, Reply, RewardError};

/// The environments of `seeds` in `world` (`crafting` or `collection`), sampled as
/// `GridEpisode(world, seed)` and the gymnasium environments sample them.
pub fn worlds(world: &str, seeds: &[u64]) -> PyResult<Vec<World>> {
    let kind: WorldKind = world
        .parse()
        .map_err(|e: rerl_envs::EnvError| PyValueError::new_err(format!("world: {e}")))?;
    seeds
        .iter()
        .map(|&seed| {
            World::sample(kind, seed).map_err(|e| PyValueError::new_err(format!("seed {seed}: {e}")))
        })
        .collect()
}

/// The JSON name of a [`RefineStop`] (`all_positive`, `budget`, `nothing_to_ask`, `stopped`).
pub fn refine_stop_name(stop: RefineStop) -> &'static str {
    match stop {
        RefineStop::AllPositive => "all_positive",
        RefineStop::Budget => "budget",
        RefineStop::NothingToAsk => "nothing_to_ask",
        RefineStop::Stopped => "stopped",
    }
}

/// Python callables as the demonstrator: `labeler(trajectory) -> bool`, and
/// `demonstrate(env_seed) -> Optional[str]` where the model rewards nothing feasible. They run on
/// the refinement's worker thread, which takes the GIL for each call. The first exception a
/// callable raises is kept in `raised` (to be raised again, whole, from `refine`) and ends the loop.
pub struct PyDemonstrator {
    /// `labeler(trajectory) -> bool`.
    pub labeler: Py<PyAny>,
    /// `demonstrate(env_seed) -> Optional[str]`, or none: such environments are skipped.
    pub demonstrate: Option<Py<PyAny>>,
    /// The seed of each environment, in the loop's order.
    pub seeds: Vec<u64>,
    /// What a callable raised.
    pub raised: Option<PyErr>,
    /// Set on Ctrl-C: ask nothing more.
    pub cancel: Arc<AtomicBool>,
}

impl PyDemonstrator {
    fn fail(&mut self, err: PyErr) -> RewardError {
        let message = Python::attach(|py| err.value(py).to_string());
        self.raised = Some(err);
        RewardError::Demonstrator {
            source: format!("a Python callable raised: {message}").into(),
        }
    }
}

impl Demonstrator for PyDemonstrator {
    fn label(&mut self, _ask: &Ask<'_>, trajectory: &str) -> Result<Reply<bool>, RewardError> {
        if self.cancel.load(Ordering::Relaxed) {
            return Ok(Reply::Stop);
        }
        let answer = Python::attach(|py| -> PyResult<bool> {
            let value = self.labeler.call1(py, (trajectory,))?;
            let value = value.bind(py);
            value.extract::<bool>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "Rerl.refine: the labeler returned {}, not a bool, for {trajectory:?}",
                    value.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })
        });
        answer.map(Reply::Answer).map_err(|e| self.fail(e))
    }

    fn demonstrate(&mut self, ask: &Ask<'_>) -> Result<Reply<Option<String>>, RewardError> {
        if self.cancel.load(Ordering::Relaxed) {
            return Ok(Reply::Stop);
        }
        let Some(demonstrate) = &self.demonstrate else {
            return Ok(Reply::Answer(None));
        };
        let seed = self.seeds[ask.env];
        let answer = Python::attach(|py| -> PyResult<Option<String>> {
            let value = demonstrate.call1(py, (seed,))?;
            let value = value.bind(py);
            value.extract::<Option<String>>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "Rerl.refine: demonstrate({seed}) returned {}, not a str or None",
                    value.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })
        });
        answer.map(Reply::Answer).map_err(|e| self.fail(e))
    }

    /// Without `demonstrate`, an environment where the model rewards nothing feasible is
    /// skipped: nothing is asked and no query counted.
    fn demonstrates(&self) -> bool {
        self.demonstrate.is_some()
    }
}

/// The result of `Rerl.refine`.
#[pyclass(module = "rerl", name = "Refinement", frozen)]
pub struct RefineResult {
    /// The answers in order: each label asked, `(trajectory, label)`, and each demonstration
    /// given, `(trajectory, True)`.
    #[pyo3(get)]
    queries: Vec<(String, bool)>,
    /// One dict per query: `env_seed`, `kind` (`label` or `demonstration`), `trajectory`,
    /// `label`, and the model before the answer: `regexes`, `agent`.
    #[pyo3(get)]
    rounds: Py<PyList>,
    /// Why the loop stopped.
    #[pyo3(get)]
    stop_reason: &'static str,
    /// The refined model's regexes.
    #[pyo3(get)]
    regexes: Option<Vec<String>>,
    /// The refined model's agent trajectory in each environment (`None`: it rewards nothing
    /// feasible there).
    #[pyo3(get)]
    agent: Vec<Option<String>>,
    /// The seeds of the environments shown, in the order asked (all of `env_seeds`, unless
    /// `show` chose some); `agent` and each round's `agent` follow it.
    #[pyo3(get)]
    env_seeds: Vec<u64>,
}

impl RefineResult {
    /// The Python form of `run` over the environments of `seeds`.
    pub fn new(py: Python<'_>, run: &Refinement, seeds: &[u64]) -> PyResult<RefineResult> {
        let rounds = PyList::empty(py);
        let mut queries = Vec::new();
        for round in &run.rounds {
            let d = PyDict::new(py);
            let (env, kind, trajectory, label) = match &round.query {
                Query::Label {
                    env,
                    trajectory,
                    label,
                } => (*env, "label", Some(trajectory.clone()), Some(*label)),
                Query::Demonstration { env, trajectory } => (
                    *env,
                    "demonstration",
                    trajectory.clone(),
                    trajectory.as_ref().map(|_| true),
                ),
            };
            if let (Some(t), Some(l)) = (&trajectory, label) {
                queries.push((t.clone(), l));
            }
            d.set_item("env_seed", seeds[env])?;
            d.set_item("kind", kind)?;
            d.set_item("trajectory", trajectory)?;
            d.set_item("label", label)?;
            d.set_item("regexes", round.before.regexes.clone())?;
            d.set_item("agent", round.before.agent.clone())?;
            rounds.append(d)?;
        }
        Ok(RefineResult {
            queries,
            rounds: rounds.unbind(),
            stop_reason: refine_stop_name(run.stop),
            regexes: run.end.regexes.clone(),
            agent: run.end.agent.clone(),
            env_seeds: run.shown.iter().map(|&e| seeds[e]).collect(),
        })
    }
}

#[pymethods]
impl RefineResult {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let queries = self.queries.clone().into_pyobject(py)?.repr()?;
        let regexes = self.regexes.clone().into_pyobject(py)?.repr()?;
        Ok(format!(
            "Refinement(queries={queries}, stop_reason='{}', regexes={regexes})",
            self.stop_reason
        ))
    }
}
