//! The border with Python: panics become `RuntimeError`, a fit that a search limit ends becomes
//! `rerl.SearchLimit`, long searches run without the GIL and stop on Ctrl-C. The one place where
//! a panic or a limit turns into a Python exception.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rerl_reward::RewardError;
use rerl_synth::StopReason;

use crate::stop::stop_reason_name;

pyo3::create_exception!(
    rerl,
    SearchLimit,
    PyRuntimeError,
    "A search limit (`timeout`, `max_cost`, the memory limit) ended a fit before it found any \
     regex; `stop_reason` names it (`timeout`, `max_cost`, `memory`). Ctrl-C raises \
     `KeyboardInterrupt` instead."
);

/// How often the calling thread looks for a pending signal (Ctrl-C) while a search runs.
pub const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `f`, turning a panic into a `RuntimeError` so that none crosses into Python.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| Err(panic_error(payload.as_ref())))
}

/// The `RuntimeError` for a caught panic.
pub fn panic_error(payload: &(dyn Any + Send)) -> PyErr {
    let message = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_string());
    PyRuntimeError::new_err(format!("internal error in rerl (please report it): {message}"))
}

/// A [`SearchLimit`] with `message`, its `stop_reason` attribute the name of `stop`.
pub fn search_limit(py: Python<'_>, stop: StopReason, message: String) -> PyErr {
    let err = SearchLimit::new_err(message);
    match err.value(py).setattr("stop_reason", stop_reason_name(stop)) {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// The Python exception for a reward model's error, its message prefixed by `context` (the
/// method): a limit that ended the fit before any regex is a [`SearchLimit`], bad input (what
/// `RewardError::Fit` reports) a `ValueError`, the rest (`score` before `fit`) a `RuntimeError`.
pub fn reward_error(py: Python<'_>, e: RewardError, context: &str) -> PyErr {
    match e {
        RewardError::Limit { stop, .. } => search_limit(
            py,
            stop,
            format!(
                "{context}: no consistent regex found: the search stopped by {}",
                stop_reason_name(stop)
            ),
        ),
        RewardError::Fit { .. } => PyValueError::new_err(format!("{context}: {e}")),
        other => PyRuntimeError::new_err(format!("{context}: {other}")),
    }
}

/// Runs `job` on a worker thread with the GIL released, polling for signals every
/// [`SIGNAL_POLL`] in the calling thread. When a signal handler raises (Ctrl-C gives
/// `KeyboardInterrupt`), sets `cancel`, which the job must poll (the search does: it ends with
/// `StopReason::Cancelled` at its next check), waits for the worker and re-raises.
pub fn run_cancellable<T, F>(py: Python<'_>, cancel: Arc<AtomicBool>, job: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    let (tx, mut rx) = mpsc::channel();
    let worker = std::thread::Builder::new()
        .name("rerl-search".into())
        .spawn(move || {
            // A send fails only when the caller has gone; nothing is left to tell then.
            let _ = tx.send(catch_unwind(AssertUnwindSafe(job)));
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a search thread: {e}")))?;
    loop {
        let (received, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
        rx = back;
        match received {
            Ok(done) => {
                // The worker has sent its last message; joining cannot block for long.
                let _ = py.detach(move || worker.join());
                return done.map_err(|payload| panic_error(payload.as_ref()));
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "internal error in rerl: the search thread vanished",
                ))
            }
        }
        if let Err(interrupt) = py.check_signals() {
            cancel.store(true, Ordering::Relaxed);
            let _ = py.detach(move || worker.join());
            return Err(interrupt);
        }
    }
}

/// The private submodule `rerl._rerl._testing`: hooks for rerl's own tests, outside the
/// package's public surface and the stubs' public part.
pub mod testing {
    use super::*;

    /// Panics inside a [`guard`], so that the tests can check that no panic crosses into Python.
    #[pyfunction]
    pub fn panic() -> PyResult<()> {
        guard(|| panic!("a deliberate panic from rerl._rerl._testing.panic"))
    }

    /// Panics on the search worker thread of [`run_cancellable`], for the same tests.
    #[pyfunction]
    pub fn panic_in_worker(py: Python<'_>) -> PyResult<()> {
        run_cancellable(py, Arc::new(AtomicBool::new(false)), || -> () {
            panic!("a deliberate panic on the search thread")
        })
    }

    /// The submodule, to be added to `rerl._rerl`.
    pub fn module(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
        let m = PyModule::new(py, "_testing")?;
        m.add_function(wrap_pyfunction!(panic, &m)?)?;
        m.add_function(wrap_pyfunction!(panic_in_worker, &m)?)?;
        Ok(m)
    }
}
