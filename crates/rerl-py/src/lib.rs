//! # rerl-py: rerl for Python
//!
//! The extension module `rerl._rerl` behind the Python package `rerl` (its Python half lives in
//! `rerl/` beside this crate: `rerl/__init__.py` re-exports this module and registers the
//! gymnasium environments, `rerl/gym.py` holds the environments and the `RegexReward` wrapper).
//! Built by maturin: `pip install ./crates/rerl-py`.
//!
//! ```text
//! >>> import rerl
//! >>> res = rerl.infer(["WISG", "IWSGG"], ["WSG", "GIW"], cost="table4", top_k=3)
//! >>> res.found, res.regex, res.cost
//! >>> rerl.Regex("(W|I)G*").matches("WGG")
//! True
//! ```
//!
//! What lives where:
//!
//! - [`search`]: `infer` and `infer_file`, building [`rerl_synth::SynthOptions`] the way the CLI's
//!   `rerl infer` does, with its error messages (an example's index in its list stands where the
//!   CLI names a line).
//! - [`regex`]: the `Regex` and `Dfa` classes over `rerl-lang`.
//! - [`model`]: the `Rerl` reward model of `rerl-reward` (equation 1), saved as JSON with the
//!   demonstrations it was fitted on, and refined on them (`Rerl.refine`).
//! - [`refine`]: Python callables as `rerl-reward`'s `Demonstrator`, the `Refinement` result,
//!   and `act` (the optimal agent's trajectory under a model).
//! - [`world`]: one running episode of a crafting or collection gridworld of `rerl-envs`, the
//!   engine under `rerl.gym`'s environments, and the tasks and demonstrations of the paper.
//! - [`guard`]: the rules at the border: no Rust panic reaches Python (it becomes a
//!   `RuntimeError`), a fit that a search limit ends raises `rerl.SearchLimit`, and a search runs
//!   on a worker thread without the GIL while the calling thread polls for Ctrl-C and cancels the
//!   search through its cancel flag. Its submodule `_testing` holds the test hooks.
//!
//! The module also exports constants of Rust as Python names (`SIZE`, `STATION_VISITS`,
//! `ACTIONS`, `STOP_REASONS`), and `rerl/_rerl.pyi` types everything it exports; a test holds
//! the two equal.
//!
//! Layer: a top layer like `rerl-cli`, a thin binding with no algorithm of its own; pyo3 lives
//! here and nowhere else.
//!
//! **Architecture Invariant:** no algorithm here: every result comes from `rerl-lang`,
//! `rerl-synth`, `rerl-reward` or `rerl-envs`; this crate converts, validates and reports.

// pyo3's macros expand to `unsafe` FFI glue; this crate's own code has none.
#![allow(unsafe_code)]

pub mod guard;
pub mod model;
pub mod refine;
pub mod regex;
pub mod search;
pub mod stop;
pub mod world;

use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The extension module `rerl._rerl`.
#[pymodule]
fn _rerl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(search::infer, m)?)?;
    m.add_function(wrap_pyfunction!(search::infer_file, m)?)?;
    m.add_class::<search::InferResult>()?;
    m.add_class::<regex::Regex>()?;
    m.add_class::<regex::Dfa>()?;
    m.add_class::<model::Rerl>()?;
    m.add_class::<refine::RefineResult>()?;
    m.add_function(wrap_pyfunction!(model::act, m)?)?;
    m.add_class::<world::GridEpisode>()?;
    m.add_function(wrap_pyfunction!(world::tasks, m)?)?;
    m.add_function(wrap_pyfunction!(world::sample_demos, m)?)?;
    m.add("SearchLimit", m.py().get_type::<guard::SearchLimit>())?;
    m.add("SIZE", rerl_envs::SIZE)?;
    m.add("STATION_VISITS", rerl_envs::DEFAULT_STATION_VISITS)?;
    let actions: Vec<&str> = rerl_envs::Action::ALL.iter().map(|a| a.name()).collect();
    m.add("ACTIONS", PyTuple::new(m.py(), actions)?)?;
    let reasons: Vec<String> = stop::STOP_REASONS
        .iter()
        .map(|&r| stop::stop_reason_name(r))
        .collect();
    m.add("STOP_REASONS", PyTuple::new(m.py(), reasons)?)?;
    m.add_submodule(&guard::testing::module(m.py())?)?;
    Ok(())
}
