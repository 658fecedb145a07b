//! The public face of the search: options, limits, outcome, and [`synthesize`].

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rerl_lang::{Cost, CostModel, Regex};

use crate::engine::{Engine, Sink, Units};
use crate::prune::Pruner;
use crate::stop::{Deadline, StopReason};
use crate::universe::{Size, Universe};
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
    /// Maximum bytes the search holds (default 768 MiB): the universe's tables, the stored
    /// languages and their transposed copies, the contexts of budgeted searches and their
    /// enumeration, every worker thread's buffers and task logs, and what the allocator keeps
    /// of freed logs and enumerations. The peak resident memory of a search stays within a few
    /// MiB of it (measured on long demonstrations; the program itself comes on top). With a
    /// pool the per-thread part is counted once per thread, so where this limit is reached,
    /// and only there, the outcome depends on the thread count.
    pub max_bytes: Option<usize>,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_cost: None,
            timeout: Some(Duration::from_secs(60)),
            max_languages: None,
            max_bytes: Some(768 << 20),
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
    /// Called when a budgeted search starts, with its cost budget (levels then count up again
    /// from the cheapest).
    pub on_budget: Option<fn(Cost)>,
    /// Switch to budgeted pruning once the plain search holds this many bytes without a
    /// solution (default 256 MiB; None: never). The answer is the same either way (see the
    /// crate doc); only time and memory differ. Not used with noise tolerance.
    pub prune_after_bytes: Option<usize>,
    /// A caller's cancel flag: once it is set (from any thread, for example a Ctrl-C handler),
    /// the search ends at its next check with [`StopReason::Cancelled`], keeping the solutions
    /// found so far. Checked as often as the deadline.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Worker threads building the candidates of a level (None: all cores; 1: the calling
    /// thread only). The outcome (solutions, stop reason, every statistic but `millis`) is the
    /// same for every count: work is split into the same pieces whatever the count, and their
    /// results are merged in a fixed order. (The one exception: a search ended by
    /// [`Limits::max_bytes`], which counts each thread's working memory.)
    pub threads: Option<usize>,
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
            on_budget: None,
            prune_after_bytes: Some(256 << 20),
            cancel: None,
            threads: None,
        }
    }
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
    /// Budgeted searches run after the plain one gave up on memory (0: none).
    #[serde(default)]
    pub budgeted_attempts: u32,
    /// New vectors the budgeted searches left out as fitting no cheap enough context.
    #[serde(default)]
    pub pruned: u64,
    /// Bytes of the universe's split tables, estimated from the infix count before they are
    /// built (a search whose estimate is over [`Limits::max_bytes`] stops at once with
    /// [`StopReason::Memory`], `languages` 0).
    #[serde(default)]
    pub table_bytes: u64,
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
    let deadline = Deadline {
        at: options.limits.timeout.map(|t| started + t),
        cancel: options.cancel.clone(),
    };
    let limits = &options.limits;
    // The universe's size is known before it is built: refuse tables that cannot fit.
    let size = Size::of(
        examples
            .positive()
            .iter()
            .chain(examples.negative())
            .chain(&options.universe)
            .map(|s| s.as_bytes()),
    );
    let table_bytes = size.table_bytes();
    let early = |stop: StopReason| Outcome {
        solutions: Vec::new(),
        stop_reason: stop,
        stats: Stats {
            infixes: size.infixes,
            millis: started.elapsed().as_millis() as u64,
            table_bytes: table_bytes as u64,
            ..Stats::default()
        },
    };
    if limits.max_bytes.is_some_and(|m| table_bytes > m) {
        return Ok(early(StopReason::Memory));
    }
    let universe = match Universe::new(
        examples.positive(),
        examples.negative(),
        &options.universe,
        &deadline,
    ) {
        Ok(u) => Arc::new(u),
        Err(stop) => return Ok(early(stop)),
    };
    // What the stored languages may take: the limit less the tables.
    let language_bytes = |m: usize| m.saturating_sub(universe.bytes());
    let threads = options
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let pool = if threads > 1 {
        // A pool that cannot start leaves the search on the calling thread (same outcome).
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .ok()
            .map(Arc::new)
    } else {
        None
    };
    let new_engine = |soft_bytes: Option<usize>, max_bytes: Option<usize>| {
        let mut sink = Sink::new(options.top_k, options.noise_lambda);
        sink.deadline = deadline.clone();
        sink.max_languages = limits.max_languages;
        sink.soft_bytes = soft_bytes;
        sink.max_bytes = max_bytes;
        Engine::new(
            universe.clone(),
            units,
            examples.alphabet().symbols().to_vec(),
            sink,
            pool.clone(),
        )
    };
    // The plain search first, under a soft memory cap when pruning may take over.
    let soft = options
        .prune_after_bytes
        .filter(|_| options.noise_lambda.is_none())
        .filter(|&s| limits.max_bytes.is_none_or(|m| s < m));
    // The soft cap counts the stored languages only (it picks when pruning starts); the hard
    // limit counts everything the engine holds (see `Engine::held`).
    let hard = limits.max_bytes.map(language_bytes);
    let mut engine = new_engine(soft, hard);
    let mut end = engine.run(limits.max_cost, options.on_level);
    let mut candidates = engine.sink.candidates;
    let (mut attempts, mut pruned) = (0u32, 0u64);
    if soft.is_some() && end.stop == StopReason::Memory && engine.sink.found.len() < options.top_k {
        // Budgeted attempts: every solution of cost <= budget is found exactly; widen the
        // budget until the requested solutions fit under it.
        let checked = (end.max_level / units.gcd) as usize;
        let step = (checked / 8).max(2);
        let mut budget = checked + step;
        let mut last: Option<Pruner> = None;
        loop {
            if let Some(m) = limits.max_cost {
                budget = budget.min((m / units.gcd) as usize);
            }
            if let Some(f) = options.on_budget {
                f((budget as Cost).saturating_mul(units.gcd));
            }
            // The last attempt's languages are dropped before this one stores its own (held
            // together they would take up to twice the limit).
            let (logs_peak, enumeration_peak) = (engine.logs_peak, engine.enumeration_peak);
            engine = new_engine(None, hard);
            engine.logs_peak = logs_peak;
            engine.enumeration_peak = enumeration_peak;
            engine.pruner = Some(match last.take() {
                Some(old) => Pruner::widened(old, budget, &engine.u),
                None => Pruner::new(budget, &engine.u),
            });
            end = engine.run(limits.max_cost, options.on_level);
            candidates += engine.sink.candidates;
            attempts += 1;
            pruned += engine.pruner.as_ref().map_or(0, |p| p.pruned);
            let at_max = limits.max_cost.is_some_and(|m| {
                ((budget + 1) as Cost)
                    .checked_mul(units.gcd)
                    .is_none_or(|c| c > m)
            });
            if !end.over_budget {
                break;
            }
            if at_max {
                end.stop = StopReason::MaxCost;
                break;
            }
            last = engine.pruner.take();
            budget += step;
        }
    }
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
            candidates,
            budgeted_attempts: attempts,
            pruned,
            table_bytes: table_bytes as u64,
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
