//! The public face of the search: options, limits, outcome, and [`synthesize`].

use std::time::{Duration, Instant};

use rerl_lang::{Cost, CostModel, Regex};

use crate::engine::{Engine, Sink, Units};
use crate::universe::Universe;
use crate::{Examples, SynthError};

/// Limits on one search. Hitting one ends the search with a [`StopReason`], never a crash.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Stop once every regex of cost up to this has been considered.
    pub max_cost: Option<Cost>,
    /// Wall-clock limit (default 60 s).
    pub timeout: Option<Duration>,
    /// Maximum number of distinct stored languages.
    pub max_languages: Option<usize>,
    /// Maximum bytes of stored languages (default 4 GiB).
    pub max_bytes: Option<usize>,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_cost: None,
            timeout: Some(Duration::from_secs(60)),
            max_languages: None,
            max_bytes: Some(4 << 30),
        }
    }
}

/// Options of one search.
#[derive(Debug, Clone)]
pub struct SynthOptions {
    /// Node prices.
    pub cost: CostModel,
    /// Limits.
    pub limits: Limits,
    /// How many solutions, cheapest first, pairwise distinct on the universe (default 1).
    pub top_k: usize,
    /// Extra strings added to the universe (its infix closure joins the examples').
    pub universe: Vec<String>,
    /// Noise tolerance: minimise `cost + lambda * misclassified` instead of requiring consistency.
    pub noise_lambda: Option<Cost>,
    /// Called once per finished cost level with (cost, languages stored so far).
    pub on_level: Option<fn(Cost, usize)>,
}

impl SynthOptions {
    /// Default options under `cost`.
    pub fn new(cost: CostModel) -> Self {
        SynthOptions {
            cost,
            limits: Limits::default(),
            top_k: 1,
            universe: Vec::new(),
            noise_lambda: None,
            on_level: None,
        }
    }
}

/// Why a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// All requested solutions were found (proven minimal).
    Found,
    /// Fewer than `top_k` solutions exist (all were found).
    Exhausted,
    /// `max_cost` reached first.
    MaxCost,
    /// The wall-clock limit was reached first.
    Timeout,
    /// A memory limit was reached first.
    Memory,
}

/// One solution.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Solution {
    /// The regex the search built, with nested concatenations and unions flattened into n-ary
    /// nodes ([`Regex::flatten`], which keeps the cost).
    pub regex: Regex,
    /// Its cost under the search's model.
    pub cost: Cost,
    /// Examples it misclassifies (0 unless noise tolerance is on).
    pub errors: usize,
}

/// Search statistics.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Size of the universe (infix closure).
    pub infixes: usize,
    /// Distinct languages stored.
    pub languages: usize,
    /// Wall-clock milliseconds.
    pub millis: u64,
    /// Highest cost level completed.
    pub max_level: Cost,
    /// Constructions evaluated (checked or built), a machine-independent measure of work.
    #[serde(default)]
    pub candidates: u64,
}

/// The outcome of a search: the solutions found (cheapest first), why it stopped, statistics.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    /// Solutions, cheapest first.
    pub solutions: Vec<Solution>,
    /// Why the search ended.
    pub stop_reason: StopReason,
    /// Statistics.
    pub stats: Stats,
}

/// Finds the cheapest regexes consistent with `examples` (see the crate doc for the algorithm
/// and why the result is minimal).
///
/// Errors only on bad input: a universe string outside the alphabet, or a node price of zero.
/// Running out of a limit is an [`Outcome`] with its [`StopReason`].
///
/// ```
/// use rerl_lang::CostModel;
/// use rerl_synth::{synthesize, Examples, StopReason, SynthOptions};
/// let ex = Examples::from_strings(
///     vec!["".into(), "ab".into(), "abab".into()],
///     vec!["a".into(), "b".into(), "ba".into(), "aba".into()],
/// )?;
/// let out = synthesize(&ex, &SynthOptions::new(CostModel::table2()))?;
/// assert_eq!(out.stop_reason, StopReason::Found);
/// assert_eq!(out.solutions[0].cost, 65); // (ab)*: 20 + 20 + 5 + 20
/// # Ok::<(), rerl_synth::SynthError>(())
/// ```
pub fn synthesize(examples: &Examples, options: &SynthOptions) -> Result<Outcome, SynthError> {
    let started = Instant::now();
    let units = units_of(&options.cost)?;
    for s in &options.universe {
        examples.alphabet().check(s)?;
    }
    let universe = Universe::new(examples.positive(), examples.negative(), &options.universe);
    let mut sink = Sink::new(options.top_k, options.noise_lambda);
    sink.deadline = options.limits.timeout.map(|t| started + t);
    sink.max_languages = options.limits.max_languages;
    sink.max_bytes = options.limits.max_bytes;
    let mut engine = Engine::new(universe, units, examples.alphabet().symbols().to_vec(), sink);
    let end = engine.run(options.limits.max_cost, options.on_level);
    let solutions = engine
        .sink
        .found
        .iter()
        .map(|f| Solution {
            regex: engine.regex(f.node).flatten(),
            cost: f.cost,
            errors: f.errors,
        })
        .collect();
    Ok(Outcome {
        solutions,
        stop_reason: end.stop,
        stats: Stats {
            infixes: engine.u.len(),
            languages: engine.store.len(),
            millis: started.elapsed().as_millis() as u64,
            max_level: end.max_level,
            candidates: engine.sink.candidates,
        },
    })
}

/// Prices in units of their gcd; every price must be at least 1.
fn units_of(m: &CostModel) -> Result<Units, SynthError> {
    let prices = [
        ("symbol", m.symbol),
        ("epsilon", m.epsilon),
        ("empty", m.empty),
        ("concat", m.concat),
        ("union", m.union),
        ("star", m.star),
        ("option", m.option),
    ];
    if let Some((node, _)) = prices.iter().find(|(_, p)| *p == 0) {
        return Err(SynthError::ZeroCost { node });
    }
    let gcd = prices.iter().fold(0, |g, &(_, p)| gcd(g, p));
    let u = |p: Cost| (p / gcd) as usize;
    Ok(Units {
        gcd,
        symbol: u(m.symbol),
        epsilon: u(m.epsilon),
        empty: u(m.empty),
        concat: u(m.concat),
        union: u(m.union),
        star: u(m.star),
        option: u(m.option),
    })
}

fn gcd(a: Cost, b: Cost) -> Cost {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}
