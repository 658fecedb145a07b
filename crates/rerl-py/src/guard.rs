//! The border with Python: panics become `RuntimeError`, long searches run without the GIL and
//! stop on Ctrl-C.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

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

/// Panics inside a [`guard`], so that the tests can check that no panic crosses into Python.
#[pyfunction]
pub fn _panic_for_test() -> PyResult<()> {
    guard(|| panic!("a deliberate panic from rerl._rerl._panic_for_test"))
}

/// Panics on the search worker thread of [`run_cancellable`], for the same tests.
#[pyfunction]
pub fn _panic_in_worker_for_test(py: Python<'_>) -> PyResult<()> {
    run_cancellable(py, Arc::new(AtomicBool::new(false)), || -> () {
        panic!("a deliberate panic on the search thread")
    })
}
