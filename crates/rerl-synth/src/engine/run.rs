//! The run loop: cost levels in increasing order, each checked (and built once a later level
//! needs it as a child), its tasks run in waves and their logs merged in task order into the
//! store and the solutions found (see the crate doc for the algorithm and its proof).
//!
//! Two passes act on a cost level: *check* generates every construction of the level and tests
//! it against the examples without storing anything (only example rows are computed), *build*
//! generates them again over the whole universe and stores the new distinct vectors. A level is
//! built only once a check needs it as a child, `d` levels later (`d` = the least a parent can
//! cost over its child), so the top levels of a search are never stored.

use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use rerl_lang::{Cost, Regex};
use rustc_hash::FxHashSet;

use crate::engine::kernel::{run_task, Buffers, Scratch};
use crate::engine::level::{flags_of, Level, Levels, Units};
use crate::engine::task::{Event, Halt, Log, Pass, Task};
use crate::ledger::Ledger;
use crate::options::{OnProgress, Progress};
use crate::prune::{Pruner, Sources, CONTEXT_CAP};
use crate::stop::{Deadline, StopReason};
use crate::store::{Node, Store};
use crate::universe::Universe;

/// A solution found by the check pass.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    pub node: Node,
    pub cost: Cost,
    pub errors: usize,
    pub objective: u64,
}

/// What a noise-tolerant search knows before it starts (see the crate doc on the consistent
/// search that runs first): an answer found outside it and a proven floor on the cost of every
/// regex with no error. The default knows nothing.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Known {
    /// The objective of an answer found outside the search: a candidate must beat it.
    pub outside: Option<u64>,
    /// Every regex that misclassifies no example costs at least this.
    pub floor: u64,
}

/// The solutions found so far, and what the search asked for.
pub(crate) struct Sink {
    pub top_k: usize,
    pub lambda: Option<Cost>,
    /// Best objective first, at most `top_k`.
    pub found: Vec<Found>,
    /// Vectors of the solutions taken (top-K and noise: solutions are distinct on `U`).
    seen: FxHashSet<Vec<u64>>,
    /// Largest number of misclassified examples a candidate of the current level may have.
    max_err: usize,
    pub deadline: Deadline,
    /// Constructions evaluated (64-lane batches count their live lanes).
    pub candidates: u64,
    /// What the search knew before it started (noise tolerance).
    pub known: Known,
}

impl Sink {
    pub fn new(top_k: usize, lambda: Option<Cost>, deadline: Deadline) -> Sink {
        Sink {
            top_k,
            lambda,
            found: Vec::new(),
            seen: FxHashSet::default(),
            max_err: 0,
            deadline,
            candidates: 0,
            known: Known::default(),
        }
    }

    /// The sink, knowing `known` before the search starts.
    pub fn knowing(self, known: Known) -> Sink {
        Sink { known, ..self }
    }

    /// The objective a candidate must beat to be taken: the K-th found once K are, or the
    /// answer known from outside the search, whichever is lower (`u64::MAX`: any).
    fn bar(&self) -> u64 {
        let kth = if self.full() {
            self.kth_objective()
        } else {
            u64::MAX
        };
        kth.min(self.known.outside.unwrap_or(u64::MAX))
    }

    /// With noise tolerance `lambda`: the least objective a regex of cost `>= wide` can have.
    /// With no error it costs at least `known.floor` too; with one or more it pays `lambda`.
    pub fn unseen_floor(&self, wide: u64, lambda: Cost) -> u64 {
        wide.max(self.known.floor).min(wide + u64::from(lambda))
    }

    fn full(&self) -> bool {
        self.found.len() >= self.top_k
    }

    fn kth_objective(&self) -> u64 {
        self.found.last().map_or(u64::MAX, |f| f.objective)
    }
}

/// The whole search state.
pub(crate) struct Engine {
    pub u: Arc<Universe>,
    pub store: Store,
    levels: Levels,
    pub units: Units,
    symbols: Vec<char>,
    pub sink: Sink,
    /// Worker threads (None: the calling thread runs every task).
    pool: Option<Arc<rayon::ThreadPool>>,
    /// Per-thread buffers, taken by a task and put back after it.
    scratch: Mutex<Vec<Scratch>>,
    /// Budgeted pruning (see [`crate::prune`]); None: every new vector is stored.
    pruner: Option<Pruner>,
    /// Threads that may each hold a [`Scratch`] at once.
    threads: usize,
    /// While a level is built: the id of its first language (its transposed copy is made
    /// when the level ends, and counted from the start).
    building: Option<u32>,
    /// What the engine holds, against the memory limits.
    pub ledger: Ledger,
}

/// What [`Engine::run`] reports.
pub(crate) struct RunEnd {
    pub stop: StopReason,
    pub max_level: Cost,
    /// The search ended (budget reached, or nothing new under pruning) without proving that no
    /// cheaper solution exists beyond the budget: a larger budget may still find one.
    pub over_budget: bool,
}

impl RunEnd {
    /// An end that proves what it says (not cut short by a budget).
    fn plain(stop: StopReason, max_level: Cost) -> RunEnd {
        RunEnd {
            stop,
            max_level,
            over_budget: false,
        }
    }
}

impl Engine {
    /// An engine holding nothing yet; `ledger` (from [`Ledger::new`] or the last engine's
    /// [`Ledger::next_attempt`]) counts what it will hold.
    pub fn new(
        u: Arc<Universe>,
        units: Units,
        symbols: Vec<char>,
        sink: Sink,
        pool: Option<Arc<rayon::ThreadPool>>,
        mut ledger: Ledger,
    ) -> Engine {
        let words = u.words.max(1);
        let threads = pool.as_ref().map_or(1, |p| p.current_num_threads());
        let store = Store::new(words);
        ledger.set_store(store.bytes(), 0);
        ledger.set_threads(threads, Buffers::max_bytes(&u));
        Engine {
            store,
            levels: Levels::default(),
            u,
            units,
            symbols,
            sink,
            pool,
            scratch: Mutex::new(Vec::new()),
            pruner: None,
            threads,
            building: None,
            ledger,
        }
    }

    /// Prunes with `pruner` from now on (its contexts, if it took any over, count at once).
    pub fn set_pruner(&mut self, pruner: Pruner) {
        self.ledger
            .set_contexts(pruner.bytes(), pruner.scratch_bytes(&self.u));
        self.pruner = Some(pruner);
    }

    /// The pruner, taken out (for the next, wider budget).
    pub fn take_pruner(&mut self) -> Option<Pruner> {
        self.pruner.take()
    }

    /// Vectors the pruner left out.
    pub fn pruned(&self) -> u64 {
        self.pruner.as_ref().map_or(0, |p| p.pruned)
    }

    /// Runs levels in increasing cost until a stop; reports [`Progress::Level`] after each
    /// checked level.
    pub fn run(&mut self, max_cost: Option<Cost>, progress: Option<&OnProgress>) -> RunEnd {
        let d = self.units.min_overhead();
        // The last built level that stored a new vector.
        let mut last_new: Option<usize> = None;
        let mut c = self.units.min_leaf();
        let mut max_level: Cost = 0;
        if self.sink.top_k == 0 {
            return RunEnd::plain(StopReason::Found, max_level);
        }
        loop {
            let cost = match self.before_level(c, max_cost) {
                Ok(cost) => cost,
                Err(stop) => return RunEnd { max_level, ..stop },
            };
            while self.levels.built() + d <= c {
                // Levels with nothing to construct (prices far apart) poll no batch: poll here.
                if let Some(stop) = self.sink.deadline.reached() {
                    return RunEnd::plain(stop, max_level);
                }
                let m = self.levels.built();
                if let Err(Halt::Limit(stop)) = self.build_level(m) {
                    return RunEnd::plain(stop, max_level);
                }
                if self.levels.get(m).is_some() {
                    last_new = Some(m);
                }
            }
            if let Some(stop) = last_new.and_then(|n| self.exhausted(n)) {
                return RunEnd { max_level, ..stop };
            }
            self.sink.max_err = self.max_errors(cost);
            match self.generate(c, false, None) {
                Ok(()) => {}
                Err(Halt::Done) => return RunEnd::plain(StopReason::Found, cost),
                Err(Halt::Limit(stop)) => return RunEnd::plain(stop, max_level),
            }
            max_level = cost;
            if let Some(f) = progress {
                f.report(&Progress::Level {
                    cost,
                    languages: self.store.len(),
                });
            }
            c += 1;
        }
    }

    /// The cost of level `c`, or why the search ends before it (`max_level` left 0).
    fn before_level(&self, c: usize, max_cost: Option<Cost>) -> Result<Cost, RunEnd> {
        // Levels with nothing to construct (prices far apart) poll no batch: poll here too.
        if let Some(stop) = self.sink.deadline.reached() {
            return Err(RunEnd::plain(stop, 0));
        }
        let wide = c as u64 * u64::from(self.units.gcd);
        // With noise tolerance the K-th objective (or the answer known from outside) may be
        // proven before `max_cost` is passed: no regex left can beat it.
        if let Some(lambda) = self.sink.lambda {
            let bar = self.sink.bar();
            if bar < u64::MAX && self.sink.unseen_floor(wide, lambda) >= bar {
                return Err(RunEnd::plain(StopReason::Found, 0));
            }
        }
        // A level whose cost a `Cost` cannot hold is past every `max_cost`.
        let Ok(cost) = Cost::try_from(wide) else {
            return Err(RunEnd::plain(StopReason::MaxCost, 0));
        };
        if max_cost.is_some_and(|m| cost > m) {
            return Err(RunEnd::plain(StopReason::MaxCost, 0));
        }
        if self.pruner.as_ref().is_some_and(|p| c > p.budget) {
            return Err(RunEnd {
                stop: StopReason::Exhausted,
                max_level: 0,
                over_budget: true,
            });
        }
        Ok(cost)
    }

    /// The end of the search (`max_level` left 0) once every level that children of level
    /// `n`, the last that stored a new vector, can reach is built: nothing new can appear.
    fn exhausted(&self, n: usize) -> Option<RunEnd> {
        let u = &self.units;
        let bound = (n + u.star.max(u.option))
            .max(2 * n + u.concat.max(u.union))
            .max(u.max_leaf());
        if self.levels.built() <= bound {
            return None;
        }
        let full = self.sink.full();
        Some(RunEnd {
            stop: if full {
                StopReason::Found
            } else {
                StopReason::Exhausted
            },
            max_level: 0,
            over_budget: !full && self.pruned() > 0,
        })
    }

    /// Most misclassified examples a candidate of level `cost` may have and still be taken.
    fn max_errors(&self, cost: Cost) -> usize {
        match self.sink.lambda {
            None => 0,
            Some(_) if self.sink.bar() == u64::MAX => usize::MAX,
            Some(0) => usize::MAX,
            Some(l) => {
                // Below the bar (checked before the level, so `cost < bar`).
                let bar = self.sink.bar();
                (bar.saturating_sub(cost as u64 + 1) / l as u64) as usize
            }
        }
    }

    /// The context budget for pruning level `m`, enumerating the contexts when first needed.
    fn prune_budget(&mut self, m: usize) -> Option<usize> {
        let units = self.units;
        // Before the contexts exist the pruner holds nothing (its scratch neither). What
        // earlier enumerations left with the allocator stays counted: a new one reuses only
        // part of it (measured).
        let left = self.ledger.left();
        let p = self.pruner.as_mut()?;
        if m <= units.max_leaf() {
            return None;
        }
        let k = p.budget.saturating_sub(m);
        if !p.enumerated && k < m {
            let store = &self.store;
            let row = |id: u32| store.row(id);
            let src = Sources {
                u: &self.u,
                levels: self.levels.iter().map(|l| (l.m, l.start, l.end)).collect(),
                row: &row,
                concat: units.concat,
                union: units.union,
                star: units.star,
                option: units.option,
                deadline: &self.sink.deadline,
                max_bytes: left,
                threads: self.threads,
            };
            let peak = p.enumerate(&src, k, CONTEXT_CAP);
            self.ledger.enumerated(peak);
            self.ledger.set_contexts(p.bytes(), p.scratch_bytes(&self.u));
        }
        match p.complete {
            Some(kc) if k <= kc => Some(k),
            _ => None,
        }
    }

    fn build_level(&mut self, m: usize) -> Result<(), Halt> {
        let prune_k = self.prune_budget(m);
        let start = self.store.len() as u32;
        self.building = Some(start);
        let result = self.generate(m, true, prune_k);
        self.building = None;
        let end = self.store.len() as u32;
        let level = Level::new(&self.u, &self.store, m, start, end);
        self.ledger.add_level(level.bytes());
        self.levels.push(level);
        result
    }

    /// Every construction of cost level `c` from the built levels: the level's tasks run in
    /// waves (in parallel when there is a pool), and their logs are merged in task order.
    fn generate(&mut self, c: usize, build: bool, prune_k: Option<usize>) -> Result<(), Halt> {
        let threads = self.pool.as_ref().map_or(1, |p| p.current_num_threads());
        let tasks = self.pass(c, build, prune_k).tasks();
        let wave = if threads > 1 { 4 * threads } else { 1 };
        for chunk in tasks.chunks(wave) {
            let logs: Vec<Log> = {
                let pass = self.pass(c, build, prune_k);
                let scratch = &self.scratch;
                let u = &*self.u;
                let run = |task: &Task| {
                    let mut s = scratch
                        .lock()
                        .expect("no task panics")
                        .pop()
                        .unwrap_or_else(|| Scratch::new(u));
                    let log = run_task(&pass, task, &mut s);
                    scratch.lock().expect("no task panics").push(s);
                    log
                };
                match &self.pool {
                    Some(pool) if chunk.len() > 1 => pool.install(|| chunk.par_iter().map(run).collect()),
                    _ => chunk.iter().map(run).collect(),
                }
            };
            // The wave's logs are all held until the merge has taken each.
            let mut in_flight: usize = logs.iter().map(Log::bytes).sum();
            self.ledger.logs(in_flight);
            for log in logs {
                let bytes = log.bytes();
                self.merge(c, log, in_flight)?;
                in_flight -= bytes;
            }
        }
        Ok(())
    }

    /// What the tasks of a pass over level `c` read.
    fn pass(&self, c: usize, build: bool, prune_k: Option<usize>) -> Pass<'_> {
        let sink = &self.sink;
        Pass {
            u: &self.u,
            levels: &self.levels,
            store: &self.store,
            symbols: &self.symbols,
            units: self.units,
            build,
            c,
            prune: match (prune_k, self.pruner.as_ref()) {
                (Some(k), Some(p)) => Some((p, k)),
                _ => None,
            },
            top_k: sink.top_k,
            lambda: sink.lambda,
            max_err: sink.max_err,
            bound: sink.bar(),
            deadline: &sink.deadline,
        }
    }

    /// Applies one task's log: stores its vectors, takes its candidates, in order, exactly as
    /// if the task had run alone on the current state.
    /// `in_flight`: bytes of the logs not yet merged, this one included.
    fn merge(&mut self, c: usize, log: Log, in_flight: usize) -> Result<(), Halt> {
        let words = self.u.words.max(1);
        let cost = c as Cost * self.units.gcd;
        for ev in &log.events {
            let (candidates, pruned, halt) = match *ev {
                Event::Insert {
                    at,
                    hash,
                    node,
                    candidates,
                    pruned,
                } => {
                    let row = &log.rows[at..at + words];
                    match self.insert(row, hash, node, in_flight) {
                        Ok(()) => continue,
                        Err(stop) => (candidates, pruned, Halt::Limit(stop)),
                    }
                }
                Event::Found {
                    node,
                    errors,
                    at,
                    candidates,
                    pruned,
                } => {
                    let row = at.map(|at| &log.rows[at..at + words]);
                    if !self.take(node, cost, errors, row) {
                        continue;
                    }
                    (candidates, pruned, Halt::Done)
                }
            };
            // The search ends inside this log: count the work up to the event that ended it.
            self.count(candidates, pruned);
            return Err(halt);
        }
        self.count(log.candidates, log.pruned);
        match log.halt {
            Some(h) => Err(Halt::Limit(h)),
            None => Ok(()),
        }
    }

    fn count(&mut self, candidates: u64, pruned: u64) {
        self.sink.candidates += candidates;
        if let Some(p) = self.pruner.as_mut() {
            p.pruned += pruned;
        }
    }

    /// Stores a logged vector unless an equal one is stored; a memory limit it passes ends the
    /// search.
    fn insert(&mut self, row: &[u64], hash: u64, node: Node, in_flight: usize) -> Result<(), StopReason> {
        let u = &*self.u;
        if !self
            .store
            .insert_hashed(row, hash, node, |r| flags_of(u, r, node))
        {
            return Ok(());
        }
        let pending = self.building.map_or(0, |start| {
            (self.store.len() - start as usize).div_ceil(64) * 64 * u.words.max(1) * 8
        });
        self.ledger.set_store(self.store.bytes(), pending);
        self.ledger.check(self.store.len(), in_flight)
    }

    /// Takes a logged candidate unless its objective is no better than the K-th known or its
    /// vector (`row`, top-K and noise) was taken before; true when that ends the search
    /// (without noise, once K are known: in level order, nothing later is cheaper).
    fn take(&mut self, node: Node, cost: Cost, errors: usize, row: Option<&[u64]>) -> bool {
        let sink = &mut self.sink;
        let objective = cost as u64 + sink.lambda.map_or(0, |l| l as u64 * errors as u64);
        if objective >= sink.bar() {
            return false;
        }
        if let Some(row) = row {
            if !sink.seen.insert(row.to_vec()) {
                return false;
            }
        }
        let found = Found {
            node,
            cost,
            errors,
            objective,
        };
        // After the solutions of no greater objective: the first taken of equal ones stays.
        let i = sink.found.partition_point(|f| f.objective <= objective);
        sink.found.insert(i, found);
        sink.found.truncate(sink.top_k);
        sink.lambda.is_none() && sink.full()
    }

    /// The regex of a solution, rebuilt from back-pointers.
    pub fn regex(&self, node: Node) -> Regex {
        match node {
            Node::Empty => Regex::Empty,
            Node::Epsilon => Regex::Epsilon,
            Node::Symbol(i) => Regex::Symbol(self.symbols[i as usize]),
            Node::Star(a) => Regex::star(self.regex(self.store.node(a))),
            Node::Option(a) => Regex::opt(self.regex(self.store.node(a))),
            Node::Concat(a, b) => Regex::Concat(vec![
                self.regex(self.store.node(a)),
                self.regex(self.store.node(b)),
            ]),
            Node::Union(a, b) => Regex::Union(vec![
                self.regex(self.store.node(a)),
                self.regex(self.store.node(b)),
            ]),
        }
    }
}
