//! A search's outcome ([`Outcome`], [`Stats`]) and its routes: the incremental search over a
//! growing subset of the examples, and the engines of one search (plain, then budgeted).
//! [`crate::synthesize`] (`entry.rs`) calls them.

use std::sync::Arc;
use std::time::Instant;

use rerl_lang::{Alphabet, Cost, CostModel, Regex};

use crate::engine::{Engine, Known, RunEnd, Sink, Units};
use crate::ledger::{Ledger, MemoryLimits};
use crate::options::{Incremental, Progress, SynthOptions};
use crate::prune::Pruner;
use crate::stop::{Deadline, StopReason};
use crate::universe::{Size, Universe};
use crate::{Examples, SynthError};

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

impl Solution {
    /// Its objective under noise tolerance `lambda`: `cost + lambda · errors`.
    ///
    /// ```
    /// use rerl_synth::Solution;
    /// let s = Solution { regex: "0*".parse()?, cost: 40, errors: 1 };
    /// assert_eq!(s.objective(50), 90);
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn objective(&self, lambda: Cost) -> u64 {
        u64::from(self.cost) + u64::from(lambda) * self.errors as u64
    }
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
    /// Highest cost level completed: every regex up to it was considered. After budgeted
    /// attempts, the widest budget one of them ran to if that is higher (every solution up to
    /// it was found), since a last attempt ended by a limit may have completed fewer levels; on
    /// the subset route without noise, ended by a limit, at least the level below the last
    /// round's answer (no regex consistent with the examples costs less).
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
    /// Searches of a growing subset of the examples ([`Incremental`]); 0 when the one search
    /// took every example at once. The other statistics but `candidates`, `budgeted_attempts`
    /// and `pruned` (summed over the rounds) are those of the last round.
    #[serde(default)]
    pub rounds: u32,
    /// Examples (positive and negative) whose infix closure was the universe of the last
    /// search: all of them unless `rounds > 0`.
    #[serde(default)]
    pub examples_searched: usize,
    /// Which universe the search took: every example at once, or a growing subset of them
    /// ([`Incremental`], `rounds` rounds).
    #[serde(default)]
    pub route: Route,
    /// With noise tolerance: the least objective (`cost + λ · errors`) any regex can have, as
    /// far as the search proved it. Equal to the first solution's objective when the search
    /// ends with [`StopReason::Found`]; below it when a limit ended the search (the solutions
    /// are then the best found, not proven best). None without noise tolerance.
    #[serde(default)]
    pub lower_bound: Option<u64>,
    /// With noise tolerance: the demonstrations every regex gets wrong, `min(p, n)` summed
    /// over the strings demonstrated `p` times positive and `n` times negative. The search
    /// takes them out before it starts (see the crate doc) and counts them back in every
    /// solution's `errors` and in `lower_bound`; 0 when no string carries both labels.
    #[serde(default)]
    pub unavoidable_errors: usize,
    /// With noise tolerance and one solution: the search for a consistent regex that ran
    /// before the noise-tolerant one (see the crate doc); None when it did not run (trimming
    /// left it nothing to find, or a string carries both labels).
    #[serde(default)]
    pub consistent_first: Option<ConsistentFirst>,
    /// With noise tolerance and one solution: trimming, the stage that runs before the
    /// consistent search (see the crate doc); None when it did not run
    /// ([`Incremental::Never`], or a string carries both labels).
    #[serde(default)]
    pub trimmed: Option<Trimmed>,
    /// With noise tolerance and one solution: polishing, the hill climb that runs last when a
    /// limit ended the search unproven (see the crate doc); None when it did not run.
    #[serde(default)]
    pub polished: Option<Polished>,
}

/// Polishing (see the crate doc, "Polishing last"): a hill climb by edits of the best answer's
/// tree, scored on every demonstration, after a limit ended the search unproven.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Polished {
    /// The objective of the answer it started from.
    pub from: u64,
    /// The least objective it reached from any start (`from` when no edit improved one).
    pub objective: u64,
    /// Regexes it started from: the answer, then each other stage's regex while time was left.
    pub starts: u32,
    /// Improving edits taken, over every start.
    pub moves: u32,
    /// Candidate regexes scored.
    pub candidates: u64,
    /// Whether every start ended at a regex no single edit improves (else its time, its
    /// candidate bound or its 64 rounds ran out).
    pub local_optimum: bool,
    /// Its wall-clock milliseconds (counted in the whole search's too).
    pub millis: u64,
    /// Whether its regex is the answer (it improved on the start).
    pub answer: bool,
}

/// Trimming (see the crate doc, "Trimming first"): consistent searches on a growing subset of
/// the examples that set aside each string whose fix would cost at least its errors' `λ`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Trimmed {
    /// [`StopReason::Found`] when it ran to its end; else the limit that ended a round.
    pub stop_reason: StopReason,
    /// Rounds: regexes found, each the least consistent with the subset of its round.
    pub rounds: u32,
    /// Distinct strings set aside (paid for as errors rather than fixed).
    pub set_aside: usize,
    /// The least objective among the rounds' regexes, on every example (None: no round ended).
    pub objective: Option<u64>,
    /// The least cost of any consistent regex, when it proved it (it set nothing aside and ran
    /// to its end; its last regex has that cost): the consistent search is then not run.
    pub consistent_cost: Option<Cost>,
    /// Its wall-clock milliseconds (counted in the whole search's too).
    pub millis: u64,
    /// Whether its regex is the answer.
    pub answer: bool,
}

/// The search for a consistent regex (no misclassified example) that a noise-tolerant search
/// with one solution runs first: its answer is an upper bound of the least objective, and its
/// cost, once proven least, a floor under every regex with no error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ConsistentFirst {
    /// Why it stopped ([`StopReason::Found`]: `cost` is the least of any consistent regex).
    pub stop_reason: StopReason,
    /// The cost of the consistent regex it found, if any.
    pub cost: Option<Cost>,
    /// Its wall-clock milliseconds (counted in the whole search's too).
    pub millis: u64,
    /// Its rounds on a growing subset of the examples ([`Stats::rounds`]; 0: it searched every
    /// example at once, as with [`Incremental::Never`]).
    #[serde(default)]
    pub rounds: u32,
    /// Whether its regex is the answer (no regex with errors had a lower objective).
    pub answer: bool,
}

/// The universe a search took (see [`Stats::route`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Route {
    /// The infix closure of every example (and of the universe strings) at once.
    #[default]
    AllExamples,
    /// The infix closures of a growing subset of the examples, one search per round.
    Subset,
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

/// One search on the examples as given: every example at once, or the growing subset;
/// `known` reaches the search of every example at once, and without noise the subset route's
/// rounds take its floor.
pub(crate) fn synthesize_route(
    examples: &Examples,
    options: &SynthOptions,
    known: Known,
) -> Result<Outcome, SynthError> {
    let started = Instant::now();
    let units = units_of(&options.cost)?;
    for s in &options.universe {
        examples.alphabet().check(s)?;
    }
    let examples_total = examples.positive().len() + examples.negative().len();
    // Exact for one solution, with or without noise tolerance (see the crate doc).
    let exact = options.top_k == 1 && examples_total > 2;
    let subset = exact
        && match options.incremental {
            Incremental::Never => false,
            Incremental::Always => true,
            Incremental::Auto => {
                all_strings(examples, &options.universe).table_bytes() > Incremental::AUTO_ABOVE_BYTES
            }
        };
    if subset {
        incremental(examples, options, started, units, known)
    } else {
        search(examples, options, started, units, known)
    }
}

/// The size of the universe of `examples` and `extra`.
fn all_strings(examples: &Examples, extra: &[String]) -> Size {
    Size::of(
        examples
            .positive()
            .iter()
            .chain(examples.negative())
            .chain(extra)
            .map(|s| s.as_bytes()),
    )
}

/// [`Incremental`]: search a subset, add what its answer gets wrong outside it, again until
/// the answer is proven best on every example (see the crate doc).
fn incremental(
    examples: &Examples,
    options: &SynthOptions,
    started: Instant,
    units: Units,
    known: Known,
) -> Result<Outcome, SynthError> {
    let alphabet = examples.alphabet();
    let (pos, neg) = (examples.positive(), examples.negative());
    let (mut take_pos, mut take_neg) = (vec![false; pos.len()], vec![false; neg.len()]);
    // The shortest string not yet taken among `indices` (the first of equal length).
    fn shortest(strings: &[String], indices: impl Iterator<Item = usize>) -> Option<usize> {
        indices.min_by_key(|&i| (strings[i].len(), i))
    }
    // Start from the shortest positive alone (the shortest negative if there is none): its
    // answer is often right already, and a wrong one brings in what refutes it.
    match shortest(pos, 0..pos.len()) {
        Some(i) => take_pos[i] = true,
        None => take_neg[shortest(neg, 0..neg.len()).expect("more than two examples")] = true,
    }
    let mut round_options = options.clone();
    round_options.universe = Vec::new();
    let mut work = Work::default();
    let mut bounds = Bounds::default();
    // Without noise: no consistent regex costs less than this (the caller's floor, then each
    // round's answer, least on a subset of the next round's examples); with noise, always 0.
    let mut floor = if options.noise_lambda.is_none() {
        known.floor
    } else {
        0
    };
    for round in 1.. {
        let taken = |strings: &[String], take: &[bool]| -> Vec<String> {
            strings
                .iter()
                .zip(take)
                .filter(|(_, &t)| t)
                .map(|(s, _)| s.clone())
                .collect()
        };
        let subset = Examples::new(alphabet.clone(), taken(pos, &take_pos), taken(neg, &take_neg))?;
        if let Some(f) = &options.on_progress {
            f.report(&Progress::Round {
                round,
                searched: subset.positive().len() + subset.negative().len(),
                examples: pos.len() + neg.len(),
            });
        }
        // The budgeted attempts start at the floor (see `Attempts::budgeted`).
        let round_known = Known {
            floor,
            ..Known::default()
        };
        let mut out = search(&subset, &round_options, started, units, round_known)?;
        work.candidates += out.stats.candidates;
        work.attempts += out.stats.budgeted_attempts;
        work.pruned += out.stats.pruned;
        out.stats.rounds = round;
        out.stats.route = Route::Subset;
        out.stats.candidates = work.candidates;
        out.stats.budgeted_attempts = work.attempts;
        out.stats.pruned = work.pruned;
        let Some(answer) = out.solutions.first().cloned() else {
            // No answer within a limit, or none at all, on the subset: then none on every
            // example either (a regex consistent with all of them is consistent with the
            // subset). With noise tolerance every regex is an answer, so only a limit leaves
            // none: the best of the earlier rounds stands, partial. Without noise, no regex
            // consistent with the subset costs less than the floor: every level below it is
            // complete, whatever this round completed.
            bounds.keep(&mut out);
            if floor > 0 {
                let below = Cost::try_from(floor.saturating_sub(u64::from(units.gcd))).unwrap_or(Cost::MAX);
                out.stats.max_level = out.stats.max_level.max(below);
            }
            return Ok(out);
        };
        if options.noise_lambda.is_none() {
            floor = floor.max(u64::from(answer.cost));
        }
        let (wrong_pos, wrong_neg) = misclassified(&answer.regex, alphabet, pos, neg);
        let done = match options.noise_lambda {
            None => noiseless_round(&mut out, &wrong_pos, &wrong_neg),
            Some(lambda) => bounds.round(&mut out, answer, lambda, wrong_pos.len() + wrong_neg.len()),
        };
        if done {
            return Ok(out);
        }
        // The shortest positive and the shortest negative the answer gets wrong outside the
        // subset (inside it, with noise tolerance, it may get some wrong at no loss).
        let mut grew = false;
        for (strings, take, wrong) in [(pos, &mut take_pos, wrong_pos), (neg, &mut take_neg, wrong_neg)] {
            if let Some(i) = shortest(strings, wrong.into_iter().filter(|&i| !take[i])) {
                take[i] = true;
                grew = true;
            }
        }
        if !grew {
            // Never happens: an answer wrong on nothing outside the subset is proven (its
            // objective on every example is its objective on the subset, the lower bound).
            out.solutions.clear();
            return Ok(out);
        }
    }
    unreachable!("the rounds end by returning")
}

/// One round of the noiseless subset route: true when `out` is the final outcome.
fn noiseless_round(out: &mut Outcome, wrong_pos: &[usize], wrong_neg: &[usize]) -> bool {
    if wrong_pos.is_empty() && wrong_neg.is_empty() {
        return true;
    }
    if out.stop_reason != StopReason::Found {
        // Never happens (the search of a subset stops at its first answer with one asked for,
        // and a limit leaves it none); never return an answer some example refutes.
        out.solutions.clear();
        return true;
    }
    false
}

/// The bounds of the subset route with noise tolerance: the answer of least objective on every
/// example found so far (an upper bound of the least), and the least objective proven on a
/// subset (a lower bound: subsets only grow, and an objective on a subset is at most the
/// objective on every example).
#[derive(Default)]
struct Bounds {
    best: Option<(Solution, u64)>,
    lower: Option<u64>,
}

impl Bounds {
    /// Takes a round's outcome, whose answer `answer` gets `errors` examples wrong in all:
    /// true when `out` is the final outcome (the best answer proven, or a limit reached), with
    /// the best answer, its errors on every example, and the lower bound.
    fn round(&mut self, out: &mut Outcome, answer: Solution, lambda: Cost, errors: usize) -> bool {
        let objective = |cost: Cost, errors: usize| cost as u64 + lambda as u64 * errors as u64;
        let on_all = objective(answer.cost, errors);
        if self.best.as_ref().is_none_or(|(_, o)| on_all < *o) {
            self.best = Some((Solution { errors, ..answer }, on_all));
        }
        // What this round proved on its subset (all of it when it found its answer).
        if let Some(proved) = out.stats.lower_bound {
            self.lower = Some(self.lower.map_or(proved, |l| l.max(proved)));
        }
        let upper = self.best.as_ref().expect("set above").1;
        self.keep(out);
        if out.stop_reason != StopReason::Found {
            // A limit: the best answer so far, with only the bound proven (partial).
            return true;
        }
        self.lower.is_some_and(|l| upper <= l)
    }

    /// Puts the best answer so far (if any) and the lower bound into `out`.
    fn keep(&self, out: &mut Outcome) {
        if let Some((best, _)) = &self.best {
            out.solutions = vec![best.clone()];
            out.stats.lower_bound = self.lower;
        }
    }
}

/// Whether `regex` accepts a string: by its DFA, or by the tree matcher where the automaton
/// cannot be built (the same answers).
pub(crate) fn acceptor<'a>(regex: &'a Regex, alphabet: &Alphabet) -> impl Fn(&str) -> bool + 'a {
    let dfa = regex.compile(alphabet).ok();
    move |s: &str| match &dfa {
        Some(d) => d.is_match(s),
        None => regex.matches_naive(s),
    }
}

/// The positives `regex` rejects and the negatives it accepts (indices).
fn misclassified(
    regex: &Regex,
    alphabet: &Alphabet,
    pos: &[String],
    neg: &[String],
) -> (Vec<usize>, Vec<usize>) {
    let accepts = acceptor(regex, alphabet);
    let wrong_pos = (0..pos.len()).filter(|&i| !accepts(&pos[i])).collect();
    let wrong_neg = (0..neg.len()).filter(|&i| accepts(&neg[i])).collect();
    (wrong_pos, wrong_neg)
}

/// The search of every example at once (the crate doc's algorithm).
pub(crate) fn search(
    examples: &Examples,
    options: &SynthOptions,
    started: Instant,
    units: Units,
    known: Known,
) -> Result<Outcome, SynthError> {
    let deadline = Deadline {
        at: options.limits.timeout.map(|t| started + t),
        cancel: options.cancel.clone(),
    };
    let limits = &options.limits;
    // The universe's size is known before it is built: refuse tables that cannot fit.
    let size = all_strings(examples, &options.universe);
    let table_bytes = size.table_bytes();
    let examples_searched = examples.positive().len() + examples.negative().len();
    let early = |stop: StopReason| Outcome {
        solutions: Vec::new(),
        stop_reason: stop,
        stats: Stats {
            infixes: size.infixes,
            millis: started.elapsed().as_millis() as u64,
            table_bytes: table_bytes as u64,
            examples_searched,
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
    let attempts = Attempts {
        examples,
        options,
        units,
        pool: worker_pool(options.threads),
        deadline,
        universe,
        known,
    };
    let (engine, end, mut work) = attempts.run();
    let solutions = work.kept.take().unwrap_or_else(|| solutions_of(&engine));
    Ok(Outcome {
        solutions,
        stop_reason: end.stop,
        stats: Stats {
            infixes: engine.u.len(),
            languages: engine.store.len(),
            millis: started.elapsed().as_millis() as u64,
            max_level: end.max_level,
            candidates: work.candidates,
            budgeted_attempts: work.attempts,
            pruned: work.pruned,
            table_bytes: table_bytes as u64,
            rounds: 0,
            examples_searched,
            route: Route::AllExamples,
            lower_bound: options
                .noise_lambda
                .map(|_| proven_objective(&engine, &end, units)),
            unavoidable_errors: 0,
            consistent_first: None,
            trimmed: None,
            polished: None,
        },
    })
}

/// The solutions `engine` found, best first.
fn solutions_of(engine: &Engine) -> Vec<Solution> {
    engine
        .sink
        .found
        .iter()
        .map(|f| Solution {
            regex: engine.regex(f.node).flatten(),
            cost: f.cost,
            errors: f.errors,
        })
        .collect()
}

/// With noise tolerance, the least objective proven: the first solution's (or the answer known
/// from outside, if lower) once the search found it; else every regex up to the last complete
/// level was considered, so a better one costs at least the next level's cost, and pays an
/// error or costs at least the known floor of the regexes with none.
fn proven_objective(engine: &Engine, end: &RunEnd, units: Units) -> u64 {
    let sink = &engine.sink;
    let best = sink
        .found
        .first()
        .map_or(u64::MAX, |f| f.objective)
        .min(sink.known.outside.unwrap_or(u64::MAX));
    if end.stop == StopReason::Found {
        return best;
    }
    let next = u64::from(end.max_level) + u64::from(units.gcd);
    best.min(sink.unseen_floor(next, sink.lambda.unwrap_or(0)))
}

/// Worker threads for `threads` (None: all cores); None when one thread runs everything.
fn worker_pool(threads: Option<usize>) -> Option<Arc<rayon::ThreadPool>> {
    let threads = threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    if threads == 1 {
        return None;
    }
    // A pool that cannot start leaves the search on the calling thread (same outcome).
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .ok()
        .map(Arc::new)
}

/// The work of the engines of one search, summed.
#[derive(Default)]
struct Work {
    candidates: u64,
    /// Budgeted attempts run.
    attempts: u32,
    pruned: u64,
    /// The solutions an earlier attempt found, where the last one, ended by a limit, found
    /// fewer of them.
    kept: Option<Vec<Solution>>,
}

/// The engines of one search over one universe: the plain one, then budgeted attempts.
struct Attempts<'a> {
    examples: &'a Examples,
    options: &'a SynthOptions,
    units: Units,
    pool: Option<Arc<rayon::ThreadPool>>,
    deadline: Deadline,
    universe: Arc<Universe>,
    /// What the noise-tolerant search knows before it starts.
    known: Known,
}

impl Attempts<'_> {
    fn engine(&self, ledger: Ledger) -> Engine {
        let options = self.options;
        Engine::new(
            self.universe.clone(),
            self.units,
            self.examples.alphabet().symbols().to_vec(),
            Sink::new(options.top_k, options.noise_lambda, self.deadline.clone()).knowing(self.known),
            self.pool.clone(),
            ledger,
        )
    }

    /// The plain search, under a soft memory cap when pruning may take over, then budgeted
    /// attempts if it reaches that cap without the solutions asked for.
    fn run(&self) -> (Engine, RunEnd, Work) {
        let (options, limits) = (self.options, &self.options.limits);
        let soft = options
            .prune_after_bytes
            .filter(|_| options.noise_lambda.is_none())
            .filter(|&s| limits.max_bytes.is_none_or(|m| s < m));
        // The soft cap counts the stored languages only (it picks when pruning starts); the
        // hard limit counts everything the engine holds (see `Ledger::held`), less the tables.
        let mut engine = self.engine(Ledger::new(MemoryLimits {
            max_languages: limits.max_languages,
            soft_bytes: soft,
            max_bytes: limits.max_bytes.map(|m| m.saturating_sub(self.universe.bytes())),
        }));
        let end = engine.run(limits.max_cost, options.on_progress.as_ref());
        let work = Work {
            candidates: engine.sink.candidates,
            ..Work::default()
        };
        if soft.is_some() && end.stop == StopReason::Memory && engine.sink.found.len() < options.top_k {
            return self.budgeted(engine, end, work);
        }
        (engine, end, work)
    }

    /// Budgeted attempts after the plain search `engine` ended on its soft cap: every solution
    /// of cost <= budget is found exactly; widen the budget until the requested solutions fit
    /// under it.
    fn budgeted(&self, mut engine: Engine, mut end: RunEnd, mut work: Work) -> (Engine, RunEnd, Work) {
        let (options, limits, units) = (self.options, &self.options.limits, self.units);
        let checked = (end.max_level / units.gcd) as usize;
        let step = (checked / 8).max(2);
        // No solution costs less than the known floor (a smaller subset's least cost on the
        // subset route): an attempt below it would prove only what is known, so the first
        // budget is the first of `checked + step`, `checked + 2 step`, ... at or above it.
        let floor = match self.known.floor {
            u64::MAX => 0,
            f => usize::try_from(f.div_ceil(u64::from(units.gcd))).unwrap_or(usize::MAX),
        };
        let mut budget = checked + step * floor.saturating_sub(checked).div_ceil(step).max(1);
        let mut last: Option<Pruner> = None;
        // Every solution up to this (units) has been found: by the plain search's complete
        // levels, then by each attempt that ran to its budget.
        let mut cleared = checked;
        // The solutions found so far (fewer than asked for): every one up to the last attempt's
        // budget (the plain search's, up to the level it reached).
        let mut kept = solutions_of(&engine);
        loop {
            if let Some(m) = limits.max_cost {
                budget = budget.min((m / units.gcd) as usize);
            }
            if let Some(f) = &options.on_progress {
                f.report(&Progress::Budget {
                    budget: (budget as Cost).saturating_mul(units.gcd),
                });
            }
            // The last attempt's languages are dropped before this one stores its own (held
            // together they would take up to twice the limit); what stays resident of them,
            // the ledger's peaks, stays counted.
            let ledger = engine.ledger.next_attempt(None);
            engine = self.engine(ledger);
            engine.set_pruner(match last.take() {
                Some(old) => Pruner::widened(old, budget, &engine.u),
                None => Pruner::new(budget, &engine.u),
            });
            end = engine.run(limits.max_cost, options.on_progress.as_ref());
            work.candidates += engine.sink.candidates;
            work.attempts += 1;
            work.pruned += engine.pruned();
            let at_max = limits.max_cost.is_some_and(|m| {
                ((budget + 1) as Cost)
                    .checked_mul(units.gcd)
                    .is_none_or(|c| c > m)
            });
            if !end.over_budget {
                break;
            }
            cleared = cleared.max(budget);
            if engine.sink.found.len() >= kept.len() {
                kept = solutions_of(&engine);
            }
            if at_max {
                end.stop = StopReason::MaxCost;
                break;
            }
            last = engine.take_pruner();
            budget += step;
        }
        // An attempt ended by a limit completed fewer levels than the attempts before it
        // cleared; what they proved still holds.
        if end.stop != StopReason::Found {
            end.max_level = end.max_level.max((cleared as Cost).saturating_mul(units.gcd));
        }
        // A limit may end the last attempt before it finds again what the one before found.
        let limit = !matches!(
            end.stop,
            StopReason::Found | StopReason::MaxCost | StopReason::Exhausted
        );
        if limit && engine.sink.found.len() < kept.len() {
            work.kept = Some(kept);
        }
        (engine, end, work)
    }
}

/// Prices in units of their gcd; every price must be at least 1.
pub(crate) fn units_of(m: &CostModel) -> Result<Units, SynthError> {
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
