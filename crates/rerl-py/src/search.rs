//! `rerl.infer` and `rerl.infer_file`: the `rerl infer` command as functions.
//!
//! Options are built as the CLI builds them (`crates/rerl-cli/src/infer.rs`); bad input raises
//! `ValueError` with the CLI's message, an example's index in its list (`positive[2]`) standing
//! where the CLI names a line.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt};
use rerl_lang::{Alphabet, Cost, CostModel};
use rerl_synth::{
    parse_demonstrations, parse_examples, synthesize, Examples, Format, Outcome, StopReason, SynthOptions,
};

use crate::guard::{guard, run_cancellable};

/// One example as given from Python: its label, its string and how messages name it.
#[derive(Debug, Clone)]
pub struct Named {
    /// True for a positive example.
    pub positive: bool,
    /// The example string.
    pub string: String,
    /// How an error names it: `positive[2]`, `trajectories[0]`.
    pub name: String,
}

/// The examples of two lists, each named by its index (`positive[i]`, `negative[i]`).
pub fn from_lists(positive: Vec<String>, negative: Vec<String>) -> Vec<Named> {
    let mut out = Vec::with_capacity(positive.len() + negative.len());
    for (is_positive, list, strings) in [(true, "positive", positive), (false, "negative", negative)] {
        out.extend(strings.into_iter().enumerate().map(|(i, string)| Named {
            positive: is_positive,
            string,
            name: format!("{list}[{i}]"),
        }));
    }
    out
}

/// Checks `examples` as the CLI checks an example file (symbols, then contradictions) and
/// builds the example set over `alphabet` (the symbols seen, sorted, when `None`). Every error
/// names the example. With `noisy` (noise tolerance on, as `rerl infer --noise`), every
/// demonstration is kept with its multiplicity and a string may carry both labels.
pub fn examples(named: &[Named], alphabet: Option<&Alphabet>, noisy: bool) -> Result<Examples, String> {
    check(named, alphabet, noisy)?;
    let (positive, negative): (Vec<&Named>, Vec<&Named>) = named.iter().partition(|e| e.positive);
    let strings = |v: Vec<&Named>| v.into_iter().map(|e| e.string.clone()).collect::<Vec<_>>();
    let (positive, negative) = (strings(positive), strings(negative));
    let result = match (alphabet, noisy) {
        (Some(a), false) => Examples::new(a.clone(), positive, negative),
        (None, false) => Examples::from_strings(positive, negative),
        (Some(a), true) => Examples::with_multiplicity(a.clone(), positive, negative),
        (None, true) => Examples::from_strings_with_multiplicity(positive, negative),
    };
    result.map_err(|e| e.to_string())
}

/// The checks of [`examples`] alone, for callers that hand the strings on (`Rerl.fit` to
/// `rerl-reward`), so that an error names the example as the caller knows it. A string with
/// both labels is an error unless `noisy`.
pub fn check(named: &[Named], alphabet: Option<&Alphabet>, noisy: bool) -> Result<(), String> {
    for example in named {
        for symbol in example.string.chars() {
            match alphabet {
                Some(a) if !a.contains(symbol) => {
                    return Err(format!(
                        "{}: symbol {symbol:?} of {:?} is not in the alphabet {:?}",
                        example.name,
                        example.string,
                        a.to_string()
                    ))
                }
                Some(_) => {}
                None => {
                    if let Err(e) = Alphabet::new(symbol.encode_utf8(&mut [0; 4])) {
                        return Err(format!("{}: example {:?}: {e}", example.name, example.string));
                    }
                }
            }
        }
    }
    if noisy {
        return Ok(());
    }
    for negative in named.iter().filter(|e| !e.positive) {
        if let Some(positive) = named.iter().find(|e| e.positive && e.string == negative.string) {
            return Err(format!(
                "the string {:?} is both a positive example ({}) and a negative example ({})",
                negative.string, positive.name, negative.name
            ));
        }
    }
    Ok(())
}

/// Reads a cost model: a preset name or the textual form, with `CostModel::parse`'s message.
pub fn cost_model(text: &str) -> PyResult<CostModel> {
    CostModel::parse(text).map_err(|e| PyValueError::new_err(format!("cost: {e}")))
}

/// Reads an alphabet, with `Alphabet::new`'s message.
pub fn alphabet(text: Option<&str>) -> PyResult<Option<Alphabet>> {
    text.map(|t| Alphabet::new(t).map_err(|e| PyValueError::new_err(format!("alphabet: {e}"))))
        .transpose()
}

/// Reads `noise` (the penalty per misclassified example, in cost units): an int, or a float
/// with a whole value (`200.0`); a fractional, negative or too large one is a `ValueError`.
pub fn noise(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Cost>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    let bad = |what: String| PyValueError::new_err(format!("noise: {what}"));
    if value.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(
            "noise: expected a number of cost units, not a bool",
        ));
    }
    let whole: i128 = if value.is_instance_of::<PyFloat>() {
        let f: f64 = value.extract()?;
        if !f.is_finite() || f.fract() != 0.0 {
            return Err(bad(format!("{f} is not a whole number of cost units")));
        }
        if f.abs() > 1e30 {
            return Err(bad(format!("{f} is larger than the largest cost {}", Cost::MAX)));
        }
        f as i128
    } else if value.is_instance_of::<PyInt>() {
        // Past i128 the value is far beyond any cost either way, and is reported as such below.
        value.extract().unwrap_or_else(|_| {
            if value.lt(0).unwrap_or(false) {
                i128::MIN
            } else {
                i128::MAX
            }
        })
    } else {
        // Anything with `__index__` (a numpy integer) is an integer too.
        value.extract().map_err(|_| {
            let kind = value
                .get_type()
                .name()
                .map_or_else(|_| "?".to_string(), |n| n.to_string());
            PyTypeError::new_err(format!("noise: expected a number of cost units, not {kind}"))
        })?
    };
    if whole < 0 {
        return Err(bad(format!("{whole} is negative")));
    }
    Cost::try_from(whole)
        .map(Some)
        .map_err(|_| bad(format!("{whole} is larger than the largest cost {}", Cost::MAX)))
}

/// The search limits and options the keyword arguments ask for, as the CLI's `options` builds
/// them (`timeout` of 0 or `None`: no limit).
pub fn options(
    cost: CostModel,
    top_k: usize,
    timeout: Option<f64>,
    max_cost: Option<Cost>,
    noise: Option<Cost>,
) -> PyResult<SynthOptions> {
    if top_k == 0 {
        return Err(PyValueError::new_err("top_k: must be at least 1"));
    }
    let mut options = SynthOptions::new(cost);
    options.top_k = top_k;
    options.limits.max_cost = max_cost;
    options.noise_lambda = noise;
    options.limits.timeout = match timeout.filter(|&t| t != 0.0) {
        None => None,
        Some(t) => Some(
            Duration::try_from_secs_f64(t)
                .map_err(|_| PyValueError::new_err(format!("timeout: {t} is not a number of seconds")))?,
        ),
    };
    Ok(options)
}

/// Runs the search without the GIL; Ctrl-C cancels it (see [`run_cancellable`]).
pub fn run_search(py: Python<'_>, examples: Examples, mut options: SynthOptions) -> PyResult<Outcome> {
    let cancel = Arc::new(AtomicBool::new(false));
    options.cancel = Some(cancel.clone());
    let outcome = run_cancellable(py, cancel, move || synthesize(&examples, &options))?;
    outcome.map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The result of `rerl.infer`: the cheapest consistent regexes, why the search stopped, and
/// its statistics (the fields of `rerl infer --json`).
#[pyclass(frozen, module = "rerl", name = "InferResult")]
pub struct InferResult {
    /// True when every requested solution was found, or all that exist (the CLI's exit 0).
    #[pyo3(get)]
    pub found: bool,
    /// The cheapest regex found, in the paper's notation (`None` when none was).
    #[pyo3(get)]
    pub regex: Option<String>,
    /// Its cost.
    #[pyo3(get)]
    pub cost: Option<Cost>,
    /// The examples it misclassifies, repeats counted (0 without noise tolerance).
    #[pyo3(get)]
    pub errors: Option<usize>,
    /// With noise tolerance, what the search minimises: `cost + noise * errors` (else `None`).
    #[pyo3(get)]
    pub objective: Option<u64>,
    /// `(regex, cost)` pairs, cheapest first.
    #[pyo3(get)]
    pub solutions: Vec<(String, Cost)>,
    /// `found`, `exhausted`, `max_cost`, `timeout`, `memory` or `cancelled` (`STOP_REASONS`).
    #[pyo3(get)]
    pub stop_reason: String,
    infixes: usize,
    languages: usize,
    millis: u64,
    lower_bound: Option<u64>,
    polished: Option<rerl_synth::Polished>,
}

impl InferResult {
    /// Converts a search outcome; `noise` is the search's λ.
    pub fn new(outcome: &Outcome, noise: Option<Cost>) -> Self {
        let complete = matches!(outcome.stop_reason, StopReason::Found | StopReason::Exhausted);
        let solutions: Vec<(String, Cost)> = outcome
            .solutions
            .iter()
            .map(|s| (s.regex.to_string(), s.cost))
            .collect();
        InferResult {
            found: complete && !solutions.is_empty(),
            regex: solutions.first().map(|s| s.0.clone()),
            cost: solutions.first().map(|s| s.1),
            errors: outcome.solutions.first().map(|s| s.errors),
            objective: noise.and_then(|l| Some(outcome.solutions.first()?.objective(l))),
            solutions,
            stop_reason: crate::stop::stop_reason_name(outcome.stop_reason),
            infixes: outcome.stats.infixes,
            languages: outcome.stats.languages,
            millis: outcome.stats.millis,
            lower_bound: outcome.stats.lower_bound,
            polished: outcome.stats.polished,
        }
    }
}

#[pymethods]
impl InferResult {
    /// `{"infixes": ..., "languages": ..., "millis": ..., "lower_bound": ..., "polished": ...}`
    /// (`lower_bound`: with noise tolerance the least objective `cost + noise * errors` proven,
    /// the answer's when `found`; `None` without noise tolerance. `polished`: with noise
    /// tolerance, when a limit ended the search unproven, what polishing did, as a dict
    /// `{"from", "objective", "starts", "moves", "candidates", "local_optimum", "millis",
    /// "answer"}`; else `None`).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("infixes", self.infixes)?;
        d.set_item("languages", self.languages)?;
        d.set_item("millis", self.millis)?;
        d.set_item("lower_bound", self.lower_bound)?;
        match &self.polished {
            Some(p) => {
                let q = PyDict::new(py);
                q.set_item("from", p.from)?;
                q.set_item("objective", p.objective)?;
                q.set_item("starts", p.starts)?;
                q.set_item("moves", p.moves)?;
                q.set_item("candidates", p.candidates)?;
                q.set_item("local_optimum", p.local_optimum)?;
                q.set_item("millis", p.millis)?;
                q.set_item("answer", p.answer)?;
                d.set_item("polished", q)?;
            }
            None => d.set_item("polished", py.None())?,
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let regex = self
            .regex
            .as_ref()
            .map_or("None".to_string(), |r| format!("{r:?}"));
        let cost = self.cost.map_or("None".to_string(), |c| c.to_string());
        format!(
            "InferResult(found={}, regex={regex}, cost={cost}, stop_reason={:?}, solutions={})",
            if self.found { "True" } else { "False" },
            self.stop_reason,
            self.solutions.len()
        )
    }
}

/// Synthesizes the cheapest regexes that accept every `positive` and reject every `negative`
/// string (`rerl infer` on two lists).
#[pyfunction]
#[pyo3(signature = (positive, negative, *, cost = "table2", top_k = 1, alphabet = None, timeout = Some(60.0), max_cost = None, noise = None))]
#[allow(clippy::too_many_arguments)]
pub fn infer(
    py: Python<'_>,
    positive: Vec<String>,
    negative: Vec<String>,
    cost: &str,
    top_k: usize,
    alphabet: Option<&str>,
    timeout: Option<f64>,
    max_cost: Option<Cost>,
    noise: Option<&Bound<'_, PyAny>>,
) -> PyResult<InferResult> {
    guard(|| {
        let options = options(cost_model(cost)?, top_k, timeout, max_cost, self::noise(noise)?)?;
        let alphabet = self::alphabet(alphabet)?;
        let named = from_lists(positive, negative);
        let lambda = options.noise_lambda;
        let examples =
            examples(&named, alphabet.as_ref(), lambda.is_some()).map_err(PyValueError::new_err)?;
        Ok(InferResult::new(&run_search(py, examples, options)?, lambda))
    })
}

/// `rerl.infer` on an example file in one of `rerl infer`'s formats (`lines`, `sections`,
/// `jsonl`; detected when `format` is `None`).
#[pyfunction]
#[pyo3(signature = (path, *, format = None, cost = "table2", top_k = 1, alphabet = None, timeout = Some(60.0), max_cost = None, noise = None))]
#[allow(clippy::too_many_arguments)]
pub fn infer_file(
    py: Python<'_>,
    path: std::path::PathBuf,
    format: Option<&str>,
    cost: &str,
    top_k: usize,
    alphabet: Option<&str>,
    timeout: Option<f64>,
    max_cost: Option<Cost>,
    noise: Option<&Bound<'_, PyAny>>,
) -> PyResult<InferResult> {
    guard(|| {
        let options = options(cost_model(cost)?, top_k, timeout, max_cost, self::noise(noise)?)?;
        let alphabet = self::alphabet(alphabet)?;
        let format = format
            .map(|f| match f {
                "lines" => Ok(Format::Lines),
                "sections" => Ok(Format::Sections),
                "jsonl" => Ok(Format::JsonLines),
                other => Err(PyValueError::new_err(format!(
                    "format: unknown format {other:?} (known: lines, sections, jsonl)"
                ))),
            })
            .transpose()?;
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| PyOSError::new_err(format!("cannot read {name}: {e}")))?;
        // With noise tolerance every demonstration counts, as `rerl infer --noise` reads them.
        let examples = match options.noise_lambda {
            Some(_) => parse_demonstrations(&text, format, alphabet.as_ref()).map(|d| d.examples),
            None => parse_examples(&text, format, alphabet.as_ref()),
        }
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        let lambda = options.noise_lambda;
        Ok(InferResult::new(&run_search(py, examples, options)?, lambda))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_example_by_index() {
        let named = from_lists(vec!["WG".into(), "Wx*".into()], vec![]);
        let e = examples(&named, None, false).unwrap_err();
        assert!(e.starts_with("positive[1]: example \"Wx*\""), "{e}");

        let wisg = Alphabet::new("WISG").unwrap();
        let named = from_lists(vec!["WG".into()], vec!["Wx".into()]);
        let e = examples(&named, Some(&wisg), false).unwrap_err();
        assert_eq!(
            e,
            "negative[0]: symbol 'x' of \"Wx\" is not in the alphabet \"WISG\""
        );

        let named = from_lists(vec!["WG".into(), "IG".into()], vec!["S".into(), "IG".into()]);
        let e = examples(&named, None, false).unwrap_err();
        assert_eq!(
            e,
            "the string \"IG\" is both a positive example (positive[1]) and a negative example (negative[1])"
        );
    }

    #[test]
    fn consistent_lists_become_examples() {
        let named = from_lists(vec!["0".into(), "00".into()], vec!["".into(), "1".into()]);
        let ex = examples(&named, None, false).unwrap();
        assert_eq!(ex.positive(), ["0", "00"]);
        assert_eq!(ex.negative(), ["", "1"]);
        assert_eq!(ex.alphabet().to_string(), "01");
    }
}
