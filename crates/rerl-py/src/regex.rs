//! The `Regex` and `Dfa` classes: `rerl-lang`'s regexes and automata.

use std::collections::BTreeMap;
use std::fmt::Write;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rerl_lang::{Alphabet, Cost};

use crate::guard::guard;
use crate::search::{alphabet, cost_model};

/// A regex in the paper's notation (`(W|I)G*`), parsed exactly as written (costs depend on the
/// tree), with its minimal DFA over `alphabet` (by default the symbols it uses).
#[pyclass(frozen, module = "rerl", name = "Regex")]
pub struct Regex {
    regex: rerl_lang::Regex,
    dfa: rerl_lang::Dfa,
}

impl Regex {
    /// The parsed tree.
    pub fn tree(&self) -> &rerl_lang::Regex {
        &self.regex
    }
}

/// The alphabet of the symbols `regex` uses, in their order of first use.
fn own_alphabet(regex: &rerl_lang::Regex) -> Result<Alphabet, rerl_lang::LangError> {
    let symbols: String = regex.symbols().into_iter().collect();
    Alphabet::new(&symbols)
}

#[pymethods]
impl Regex {
    /// Parses `text`; an error (`ValueError`) names the position.
    #[new]
    #[pyo3(signature = (text, alphabet = None))]
    fn new(text: &str, alphabet: Option<&str>) -> PyResult<Self> {
        guard(|| {
            let value = |e: rerl_lang::LangError| PyValueError::new_err(e.to_string());
            let (regex, alphabet) = match self::alphabet(alphabet)? {
                Some(a) => (rerl_lang::Regex::parse(text, &a).map_err(value)?, a),
                None => {
                    let r = rerl_lang::Regex::parse_any(text).map_err(value)?;
                    let a = own_alphabet(&r).map_err(value)?;
                    (r, a)
                }
            };
            let dfa = regex.compile(&alphabet).map_err(value)?;
            Ok(Regex { regex, dfa })
        })
    }

    /// True when the whole of `s` is in the language (a symbol outside the alphabet: False).
    fn matches(&self, s: &str) -> bool {
        self.dfa.is_match(s)
    }

    /// The cost under a cost model (a preset name or the textual form).
    #[pyo3(signature = (cost = "table2"))]
    fn cost(&self, cost: &str) -> PyResult<Cost> {
        Ok(cost_model(cost)?.cost(&self.regex))
    }

    /// The symbols of the alphabet the DFA reads.
    #[getter]
    fn alphabet(&self) -> String {
        self.dfa.alphabet().to_string()
    }

    /// The minimal DFA.
    fn dfa(&self) -> Dfa {
        Dfa {
            dfa: self.dfa.clone(),
        }
    }

    /// The minimal DFA in Graphviz DOT; the dead state and the edges into it are left out.
    fn to_dot(&self) -> String {
        dot(&self.dfa, &self.regex.to_string())
    }

    fn __str__(&self) -> String {
        self.regex.to_string()
    }

    fn __repr__(&self) -> String {
        format!("Regex({:?})", self.regex.to_string())
    }

    fn __eq__(&self, other: &Regex) -> bool {
        self.regex == other.regex
    }
}

/// Graphviz DOT for `dfa`, titled `label`.
pub fn dot(dfa: &rerl_lang::Dfa, label: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph dfa {{");
    let _ = writeln!(out, "  rankdir=LR;");
    let _ = writeln!(out, "  label={label:?};");
    let _ = writeln!(out, "  start [shape=point];");
    let _ = writeln!(out, "  start -> {};", dfa.start());
    let symbols = dfa.alphabet().symbols();
    for state in (0..dfa.num_states()).filter(|&s| !dfa.is_dead(s) || s == dfa.start()) {
        let shape = if dfa.is_accepting(state) {
            "doublecircle"
        } else {
            "circle"
        };
        let _ = writeln!(out, "  {state} [shape={shape}];");
        let mut edges: BTreeMap<usize, String> = BTreeMap::new();
        for (i, &c) in symbols.iter().enumerate() {
            let to = dfa.next_index(state, i);
            if !dfa.is_dead(to) {
                let label = edges.entry(to).or_default();
                if !label.is_empty() {
                    label.push(',');
                }
                label.push(c);
            }
        }
        for (to, label) in edges {
            let _ = writeln!(out, "  {state} -> {to} [label={label:?}];");
        }
    }
    out.push_str("}\n");
    out
}

/// A minimal complete DFA (states are `0..num_states`, `0` the start), for following a
/// trajectory one event at a time, as `rerl.gym.RegexReward` does.
#[pyclass(frozen, module = "rerl", name = "Dfa")]
pub struct Dfa {
    /// The automaton.
    pub dfa: rerl_lang::Dfa,
}

impl Dfa {
    fn check(&self, state: usize) -> PyResult<()> {
        if state >= self.dfa.num_states() {
            return Err(PyValueError::new_err(format!(
                "state {state} is not a state of this DFA (it has {})",
                self.dfa.num_states()
            )));
        }
        Ok(())
    }
}

#[pymethods]
impl Dfa {
    /// Number of states, the dead state included when there is one.
    #[getter]
    fn num_states(&self) -> usize {
        self.dfa.num_states()
    }

    /// The start state.
    #[getter]
    fn start(&self) -> usize {
        self.dfa.start()
    }

    /// The symbols it reads.
    #[getter]
    fn alphabet(&self) -> String {
        self.dfa.alphabet().to_string()
    }

    /// The state after reading `symbols` (any number of them) from `state`; `None` once a
    /// symbol is outside the alphabet.
    fn advance(&self, state: usize, symbols: &str) -> PyResult<Option<usize>> {
        self.check(state)?;
        let mut state = state;
        for c in symbols.chars() {
            match self.dfa.next(state, c) {
                Some(next) => state = next,
                None => return Ok(None),
            }
        }
        Ok(Some(state))
    }

    /// True when `state` accepts.
    fn is_accepting(&self, state: usize) -> PyResult<bool> {
        self.check(state)?;
        Ok(self.dfa.is_accepting(state))
    }

    /// True when no continuation from `state` is accepted.
    fn is_dead(&self, state: usize) -> PyResult<bool> {
        self.check(state)?;
        Ok(self.dfa.is_dead(state))
    }

    /// The fewest symbols from `state` to acceptance; `None` when `state` is dead.
    fn distance_to_accept(&self, state: usize) -> PyResult<Option<usize>> {
        self.check(state)?;
        Ok(self.dfa.distance_to_accept(state))
    }

    /// True when the whole of `s` is accepted.
    fn matches(&self, s: &str) -> bool {
        self.dfa.is_match(s)
    }

    /// Graphviz DOT, without the dead state.
    fn to_dot(&self) -> String {
        dot(&self.dfa, "")
    }
}
