//! The bottom-up enumeration by cost (see the crate doc for the algorithm and its proof).
//!
//! Two passes act on a cost level: *check* generates every construction of the level and tests
//! it against the examples without storing anything (only example rows are computed), *build*
//! generates them again over the whole universe and stores the new distinct vectors. A level is
//! built only once a check needs it as a child, `d` levels later (`d` = the least a parent can
//! cost over its child), so the top levels of a search are never stored.

use rerl_lang::{Cost, Regex};
use std::ops::Range;
use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use rustc_hash::FxHashSet;

use crate::bits::{self, for_each_bit, transpose64};
use crate::prune::{Fixed, PruneScratch, Pruner, Sources, CONTEXT_CAP};
use crate::stop::{Deadline, StopReason};
use crate::store::{flag, Node, Store};
use crate::universe::{Ext, Universe};

/// Node prices divided by their gcd.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Units {
    pub gcd: Cost,
    pub symbol: usize,
    pub epsilon: usize,
    pub empty: usize,
    pub concat: usize,
    pub union: usize,
    pub star: usize,
    pub option: usize,
}

impl Units {
    fn min_leaf(&self) -> usize {
        self.symbol.min(self.epsilon).min(self.empty)
    }

    fn max_leaf(&self) -> usize {
        self.symbol.max(self.epsilon).max(self.empty)
    }

    /// The least a parent costs more than any one of its children.
    fn min_overhead(&self) -> usize {
        let leaf = self.min_leaf();
        self.star
            .min(self.option)
            .min(self.concat + leaf)
            .min(self.union + leaf)
    }
}

/// One built cost level: the ids `start..end` and their bit-sliced copy in groups of 64.
struct Level {
    start: u32,
    end: u32,
    groups: Vec<Group>,
    /// Group `g`'s rows are `trans[g * rows .. (g + 1) * rows]`; row `w`, bit `j`: language
    /// `first + j` contains string `w`.
    trans: Vec<u64>,
    rows: usize,
}

impl Level {
    fn len(&self) -> usize {
        (self.end - self.start) as usize
    }

    fn rows(&self, g: usize) -> &[u64] {
        &self.trans[g * self.rows..(g + 1) * self.rows]
    }
}

/// Lane masks of one group of up to 64 languages.
struct Group {
    first: u32,
    valid: u64,
    star_ok: u64,
    concat: u64,
    union: u64,
    eps: u64,
    neg_free: u64,
    prefix_cover: u64,
    suffix_cover: u64,
}

/// A solution found by the check pass.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    pub node: Node,
    pub cost: Cost,
    pub errors: usize,
    objective: u64,
}

/// Why generation stopped early.
enum Halt {
    /// Enough solutions (exact mode).
    Done,
    /// A limit.
    Limit(StopReason),
}

/// How the lanes of a batch were built.
#[derive(Clone, Copy)]
enum Prov {
    Star(u32),
    Option(u32),
    /// `scalar · (first + j)`.
    ConcatLeft(u32, u32),
    /// `(first + j) · scalar`.
    ConcatRight(u32, u32),
    /// `scalar | (first + j)`.
    Union(u32, u32),
}

impl Prov {
    fn node(self, j: usize) -> Node {
        let j = j as u32;
        match self {
            Prov::Star(f) => Node::Star(f + j),
            Prov::Option(f) => Node::Option(f + j),
            Prov::ConcatLeft(s, f) => Node::Concat(s, f + j),
            Prov::ConcatRight(s, f) => Node::Concat(f + j, s),
            Prov::Union(s, f) => Node::Union(s, f + j),
        }
    }
}

/// Limits and solution bookkeeping.
pub(crate) struct Sink {
    pub top_k: usize,
    pub lambda: Option<Cost>,
    pub found: Vec<Found>,
    seen: FxHashSet<Vec<u64>>,
    /// Largest number of misclassified examples a candidate of the current level may have.
    max_err: usize,
    pub deadline: Deadline,
    pub max_languages: Option<usize>,
    /// A cap on the stored languages alone (store and transposed levels): where the plain
    /// search hands over to budgeted pruning.
    pub soft_bytes: Option<usize>,
    /// The memory limit less the universe, against everything the engine holds
    /// ([`Engine::held`]).
    pub max_bytes: Option<usize>,
    trans_bytes: usize,
    /// Constructions evaluated (64-lane batches count their live lanes).
    pub candidates: u64,
}

impl Sink {
    pub fn new(top_k: usize, lambda: Option<Cost>) -> Sink {
        Sink {
            top_k,
            lambda,
            found: Vec::new(),
            seen: FxHashSet::default(),
            max_err: 0,
            deadline: Deadline::default(),
            max_languages: None,
            soft_bytes: None,
            max_bytes: None,
            trans_bytes: 0,
            candidates: 0,
        }
    }

    fn full(&self) -> bool {
        self.found.len() >= self.top_k
    }

    fn kth_objective(&self) -> u64 {
        self.found.last().map_or(u64::MAX, |f| f.objective)
    }
}

/// Reusable buffers.
struct Buffers {
    /// Bit-sliced rows over the whole universe (padded to whole 64-row blocks, the padding zero).
    out: Vec<u64>,
    /// Bit-sliced rows of the examples only.
    out_ex: Vec<u64>,
    scalar: Vec<u64>,
    lanes: Vec<u64>,
    vector: Vec<u64>,
    active: Vec<Ext>,
    missing: Vec<u32>,
}

impl Buffers {
    /// Most bytes a thread's buffers reach: `active` may hold a whole table of extensions.
    fn max_bytes(u: &Universe) -> usize {
        let words = u.words.max(1);
        let ext = u.ext_left.entries().max(u.ext_right.entries());
        (2 * words * 64 + u.example.len() + 2 * words) * 8 + ext * std::mem::size_of::<Ext>()
    }

    fn new(u: &Universe) -> Buffers {
        let words = u.words.max(1);
        Buffers {
            out: vec![0; words * 64],
            out_ex: vec![0; u.example.len()],
            scalar: vec![0; words],
            lanes: vec![0; words * 64],
            vector: vec![0; words],
            active: Vec::new(),
            missing: Vec::new(),
        }
    }
}

/// The whole search state.
pub(crate) struct Engine {
    pub u: Arc<Universe>,
    pub store: Store,
    levels: Vec<Option<Level>>,
    pub units: Units,
    symbols: Vec<char>,
    pub sink: Sink,
    /// Worker threads (None: the calling thread runs every task).
    pool: Option<Arc<rayon::ThreadPool>>,
    /// Per-thread buffers, taken by a task and put back after it.
    scratch: Mutex<Vec<Scratch>>,
    /// Budgeted pruning (see [`crate::prune`]); None: every new vector is stored.
    pub pruner: Option<Pruner>,
    /// Threads that may each hold a [`Scratch`] at once.
    threads: usize,
    /// Most bytes one [`Scratch`]'s buffers take, the pruner's part left out.
    buffer_bytes: usize,
    /// While a level is built: the id of its first language (its transposed copy is made
    /// when the level ends, and counted from the start).
    building: Option<u32>,
    /// The most bytes of task logs held at once, by this engine or an earlier one of the same
    /// search. The allocator keeps what logs free, in worker threads' arenas out of reach of
    /// the calling thread, or in pieces too small for the store's chunks: that memory stays
    /// resident (measured), so it stays counted.
    pub logs_peak: usize,
    /// The most bytes a context enumeration of this search held at once, its preimage pool
    /// left out. It frees them when it ends, but in pieces the allocator keeps, which the large
    /// blocks of the store cannot reuse (measured): counted as held from then on.
    pub enumeration_peak: usize,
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
    pub fn new(
        u: Arc<Universe>,
        units: Units,
        symbols: Vec<char>,
        sink: Sink,
        pool: Option<Arc<rayon::ThreadPool>>,
    ) -> Engine {
        let words = u.words.max(1);
        let threads = pool.as_ref().map_or(1, |p| p.current_num_threads());
        Engine {
            store: Store::new(words),
            levels: Vec::new(),
            buffer_bytes: Buffers::max_bytes(&u),
            u,
            units,
            symbols,
            sink,
            pool,
            scratch: Mutex::new(Vec::new()),
            pruner: None,
            threads,
            building: None,
            logs_peak: 0,
            enumeration_peak: 0,
        }
    }

    /// Bytes held beyond the universe: the stored languages, the transposed levels (the one
    /// being built included), the pruner's contexts, every thread's working memory (at its
    /// largest), and `logs` bytes of task logs not yet merged. The memory limit is checked
    /// against this; the per-thread part makes the point where it is reached depend on the
    /// thread count.
    fn held(&self, logs: usize) -> usize {
        let words = self.u.words.max(1);
        let pending = self.building.map_or(0, |start| {
            (self.store.len() - start as usize).div_ceil(64) * 64 * words * 8
        });
        let (contexts, prune_scratch) = self
            .pruner
            .as_ref()
            .map_or((0, 0), |p| (p.bytes(), p.scratch_bytes(&self.u)));
        self.store.bytes()
            + self.sink.trans_bytes
            + pending
            + contexts
            + self.threads * (self.buffer_bytes + prune_scratch)
            + logs.max(self.logs_peak)
            + self.enumeration_peak
    }

    /// Runs levels in increasing cost until a stop; `on_level` after each checked level.
    pub fn run(&mut self, max_cost: Option<Cost>, on_level: Option<fn(Cost, usize)>) -> RunEnd {
        let g = self.units.gcd;
        let d = self.units.min_overhead();
        let mut built: usize = 0; // levels 0..built are built
        let mut last_new: Option<usize> = None;
        let mut c = self.units.min_leaf();
        let mut max_level: Cost = 0;
        if self.sink.top_k == 0 {
            return RunEnd::plain(StopReason::Found, max_level);
        }
        loop {
            // Levels with nothing to construct (prices far apart) poll no batch: poll here too.
            if let Some(stop) = self.sink.deadline.reached() {
                return RunEnd::plain(stop, max_level);
            }
            let wide = c as u64 * u64::from(g);
            // With noise tolerance the K-th objective may be proven before `max_cost` is passed.
            if self.sink.lambda.is_some() && self.sink.full() && wide >= self.sink.kth_objective() {
                return RunEnd::plain(StopReason::Found, max_level);
            }
            // A level whose cost a `Cost` cannot hold is past every `max_cost`.
            let Ok(cost) = Cost::try_from(wide) else {
                return RunEnd::plain(StopReason::MaxCost, max_level);
            };
            if max_cost.is_some_and(|m| cost > m) {
                return RunEnd::plain(StopReason::MaxCost, max_level);
            }
            if self.pruner.as_ref().is_some_and(|p| c > p.budget) {
                return RunEnd {
                    stop: StopReason::Exhausted,
                    max_level,
                    over_budget: true,
                };
            }
            while built + d <= c {
                // Empty levels poll no batch either (the same far-apart prices).
                if let Some(stop) = self.sink.deadline.reached() {
                    return RunEnd::plain(stop, max_level);
                }
                if let Err(Halt::Limit(stop)) = self.build_level(built) {
                    return RunEnd::plain(stop, max_level);
                }
                if self.levels[built].as_ref().is_some_and(|l| l.len() > 0) {
                    last_new = Some(built);
                }
                built += 1;
            }
            if let Some(n) = last_new {
                let u = &self.units;
                let bound = (n + u.star.max(u.option))
                    .max(2 * n + u.concat.max(u.union))
                    .max(u.max_leaf());
                if built > bound {
                    let stop = if self.sink.full() {
                        StopReason::Found
                    } else {
                        StopReason::Exhausted
                    };
                    let over_budget = !self.sink.full() && self.pruner.as_ref().is_some_and(|p| p.pruned > 0);
                    return RunEnd {
                        stop,
                        max_level,
                        over_budget,
                    };
                }
            }
            self.sink.max_err = match self.sink.lambda {
                None => 0,
                Some(_) if !self.sink.full() => usize::MAX,
                Some(l) => {
                    // Below the K-th objective (checked at the top of the loop).
                    let kth = self.sink.kth_objective();
                    if l == 0 {
                        usize::MAX
                    } else {
                        ((kth - cost as u64 - 1) / l as u64) as usize
                    }
                }
            };
            match self.check_level(c) {
                Ok(()) => {}
                Err(Halt::Done) => return RunEnd::plain(StopReason::Found, cost),
                Err(Halt::Limit(stop)) => return RunEnd::plain(stop, max_level),
            }
            max_level = cost;
            if let Some(f) = on_level {
                f(cost, self.store.len());
            }
            c += 1;
        }
    }

    /// The context budget for pruning level `m`, enumerating the contexts when first needed.
    fn prune_budget(&mut self, m: usize) -> Option<usize> {
        let units = self.units;
        // Before the contexts exist the pruner holds nothing (its scratch neither). What
        // earlier enumerations left with the allocator stays counted: a new one reuses only
        // part of it (measured).
        let held = self.held(0);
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
                levels: self
                    .levels
                    .iter()
                    .enumerate()
                    .filter_map(|(i, l)| l.as_ref().map(|l| (i, l.start, l.end)))
                    .collect(),
                row: &row,
                concat: units.concat,
                union: units.union,
                star: units.star,
                option: units.option,
                deadline: &self.sink.deadline,
                max_bytes: self.sink.max_bytes.map(|m| m.saturating_sub(held)),
                threads: self.threads,
            };
            p.enumerate(&src, k, CONTEXT_CAP);
            self.enumeration_peak = self.enumeration_peak.max(p.enumeration_peak);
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
        let level = make_level(&self.u, &self.store, start, end);
        self.sink.trans_bytes += level.trans.len() * 8;
        if self.levels.len() <= m {
            self.levels.resize_with(m + 1, || None);
        }
        self.levels[m] = Some(level);
        result
    }

    fn check_level(&mut self, c: usize) -> Result<(), Halt> {
        self.generate(c, false, None)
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
                        .unwrap_or_else(|| Scratch {
                            buf: Buffers::new(u),
                            prune: PruneScratch::default(),
                        });
                    let log = pass.run(task, &mut s);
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
            self.logs_peak = self.logs_peak.max(in_flight);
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
            bound: if sink.full() {
                sink.kth_objective()
            } else {
                u64::MAX
            },
            deadline: &sink.deadline,
        }
    }

    /// Applies one task's log: stores its vectors, takes its candidates, in order, exactly as
    /// if the task had run alone on the current state.
    /// `in_flight`: bytes of the logs not yet merged, this one included.
    fn merge(&mut self, c: usize, log: Log, in_flight: usize) -> Result<(), Halt> {
        let words = self.u.words.max(1);
        let cost = c as Cost * self.units.gcd;
        let stop = |this: &mut Engine, candidates: u64, pruned: u64, halt: Halt| {
            this.sink.candidates += candidates;
            if let Some(p) = this.pruner.as_mut() {
                p.pruned += pruned;
            }
            Err(halt)
        };
        for ev in &log.events {
            match *ev {
                Event::Insert {
                    at,
                    hash,
                    node,
                    candidates,
                    pruned,
                } => {
                    let row = &log.rows[at..at + words];
                    let u = &*self.u;
                    if self
                        .store
                        .insert_hashed(row, hash, node, |r| flags_of(u, r, node))
                    {
                        let n = self.store.len();
                        let stored = self.store.bytes() + self.sink.trans_bytes;
                        if self.sink.max_languages.is_some_and(|m| n > m)
                            || self.sink.soft_bytes.is_some_and(|m| stored > m)
                            || self.sink.max_bytes.is_some_and(|m| self.held(in_flight) > m)
                        {
                            return stop(self, candidates, pruned, Halt::Limit(StopReason::Memory));
                        }
                    }
                }
                Event::Found {
                    node,
                    errors,
                    at,
                    candidates,
                    pruned,
                } => {
                    let sink = &mut self.sink;
                    let objective = cost as u64 + sink.lambda.map_or(0, |l| l as u64 * errors as u64);
                    if sink.full() && objective >= sink.kth_objective() {
                        continue;
                    }
                    if let Some(at) = at {
                        if !sink.seen.insert(log.rows[at..at + words].to_vec()) {
                            continue;
                        }
                    }
                    let found = Found {
                        node,
                        cost,
                        errors,
                        objective,
                    };
                    let i = sink.found.partition_point(|f| f.objective <= objective);
                    sink.found.insert(i, found);
                    sink.found.truncate(sink.top_k);
                    if sink.lambda.is_none() && sink.full() {
                        return stop(self, candidates, pruned, Halt::Done);
                    }
                }
            }
        }
        self.sink.candidates += log.candidates;
        if let Some(p) = self.pruner.as_mut() {
            p.pruned += log.pruned;
        }
        match log.halt {
            Some(h) => Err(Halt::Limit(h)),
            None => Ok(()),
        }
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

fn make_level(u: &Universe, store: &Store, start: u32, end: u32) -> Level {
    let words = u.words.max(1);
    let rows = words * 64;
    let n = (end - start) as usize;
    let n_groups = n.div_ceil(64);
    let mut trans = vec![0u64; n_groups * rows];
    let mut groups = Vec::with_capacity(n_groups);
    let mut block = [0u64; 64];
    for g in 0..n_groups {
        let first = start + (g * 64) as u32;
        let lanes = (end - first).min(64) as usize;
        for b in 0..words {
            for (j, x) in block.iter_mut().enumerate() {
                *x = if j < lanes {
                    store.row(first + j as u32)[b]
                } else {
                    0
                };
            }
            transpose64(&mut block);
            trans[g * rows + b * 64..g * rows + b * 64 + 64].copy_from_slice(&block);
        }
        let mask = |f: u8| -> u64 {
            (0..lanes)
                .filter(|&j| store.flags(first + j as u32) & f != 0)
                .fold(0, |m, j| m | 1 << j)
        };
        let valid = if lanes == 64 { !0 } else { (1u64 << lanes) - 1 };
        groups.push(Group {
            first,
            valid,
            star_ok: valid & !mask(flag::NO_STAR),
            concat: mask(flag::CONCAT),
            union: mask(flag::UNION),
            eps: mask(flag::EPS),
            neg_free: mask(flag::NEG_FREE),
            prefix_cover: mask(flag::PREFIX_COVER),
            suffix_cover: mask(flag::SUFFIX_COVER),
        });
    }
    Level {
        start,
        end,
        groups,
        trans,
        rows,
    }
}

/// The flags of a new language.
fn flags_of(u: &Universe, row: &[u64], node: Node) -> u8 {
    let mut f = 0;
    if bits::get(row, 0) {
        f |= flag::EPS;
    }
    if row.iter().zip(&u.neg_mask).all(|(a, b)| a & b == 0) {
        f |= flag::NEG_FREE;
    }
    if u.pos_prefixes
        .iter()
        .all(|p| p.iter().any(|&x| bits::get(row, x as usize)))
    {
        f |= flag::PREFIX_COVER;
    }
    if u.pos_suffixes
        .iter()
        .all(|p| p.iter().any(|&x| bits::get(row, x as usize)))
    {
        f |= flag::SUFFIX_COVER;
    }
    if matches!(node, Node::Star(_) | Node::Option(_)) {
        f |= flag::NO_STAR;
    }
    match node {
        Node::Concat(..) => f |= flag::CONCAT,
        Node::Union(..) => f |= flag::UNION,
        _ => {}
    }
    f
}

/// One piece of a level's work. A level is cut into the same tasks whatever the thread count;
/// tasks run in parallel, each into its own [`Log`], and the logs are merged in task order, so
/// the outcome does not depend on the number of threads.
#[derive(Clone, Debug)]
enum Task {
    /// The leaves of the level (symbols, `ε`, `∅`).
    Leaves,
    /// `L?` for the groups `groups` of level `m`.
    Option(usize, Range<usize>),
    /// `L*` for the groups `groups` of level `m`.
    Star(usize, Range<usize>),
    /// Unions of levels `c1 <= c2`: the scalar operands `ids` (of the smaller level) against the
    /// groups `groups` of the other.
    Union(usize, usize, Range<u32>, Range<usize>),
    /// Products of levels `c1`, `c2`, split the same way.
    Concat(usize, usize, Range<u32>, Range<usize>),
}

/// Most words of vectors one task may hand to the merge (64 lanes per batch): keeps the logs
/// of a wave of tasks small (they count against the memory limit).
const TASK_WORDS: usize = 1 << 19;
/// Most splits one star task walks.
const TASK_SPLITS: usize = 1 << 24;

/// What a task found, in the order it found it.
enum Event {
    /// A vector not stored before the level began (build): `rows[at..at + words]`.
    Insert {
        at: usize,
        hash: u64,
        node: Node,
        candidates: u64,
        pruned: u64,
    },
    /// A candidate that passed the example test (check), with its vector (`rows[at..]`) when
    /// top-K or noise needs it.
    Found {
        node: Node,
        errors: usize,
        at: Option<usize>,
        candidates: u64,
        pruned: u64,
    },
}

/// The result of one task.
#[derive(Default)]
struct Log {
    events: Vec<Event>,
    rows: Vec<u64>,
    /// Constructions evaluated and vectors pruned by the whole task.
    candidates: u64,
    pruned: u64,
    /// The deadline or the cancel flag stopped the task.
    halt: Option<StopReason>,
}

impl Log {
    fn bytes(&self) -> usize {
        self.rows.capacity() * 8 + self.events.capacity() * std::mem::size_of::<Event>()
    }
}

/// Per-thread buffers, reused from task to task.
struct Scratch {
    buf: Buffers,
    prune: PruneScratch,
}

/// What every task of one pass reads.
struct Pass<'e> {
    u: &'e Universe,
    levels: &'e [Option<Level>],
    store: &'e Store,
    symbols: &'e [char],
    units: Units,
    build: bool,
    c: usize,
    /// Pruning of this build: the pruner and the context budget of the level.
    prune: Option<(&'e Pruner, usize)>,
    top_k: usize,
    lambda: Option<Cost>,
    max_err: usize,
    /// The K-th best objective when the level began (u64::MAX while fewer than K are known):
    /// a candidate at or above it can never be taken.
    bound: u64,
    deadline: &'e Deadline,
}

/// One task's pass: reads the shared state, writes only its log.
struct Gen<'e, 'p> {
    p: &'p Pass<'e>,
    buf: &'p mut Buffers,
    prune: Option<(&'e Pruner, usize, &'p mut PruneScratch)>,
    /// With pruning, the contexts the current scalar operand leaves possible (None: all).
    alive: Option<Vec<u32>>,
    cost: Cost,
    log: Log,
    /// Objectives of the candidates this task took, best first (at most K).
    taken: Vec<u64>,
    /// Vectors of the candidates this task took (top-K and noise only).
    seen: FxHashSet<Vec<u64>>,
    /// Work since the last poll of the deadline.
    work: usize,
}

/// Work between two polls of the deadline.
const POLL_WORK: usize = 1 << 16;

/// Built, non-empty level `m`.
fn level_of(levels: &[Option<Level>], m: usize) -> Option<&Level> {
    levels.get(m).and_then(|l| l.as_ref()).filter(|l| l.len() > 0)
}

impl<'e> Pass<'e> {
    /// The tasks of this pass, in the order their results are merged: leaves, options, stars,
    /// unions, concatenations.
    fn tasks(&self) -> Vec<Task> {
        let (units, c) = (self.units, self.c);
        let words = self.u.words.max(1);
        let mut tasks = Vec::new();
        if units.symbol == c || units.epsilon == c || units.empty == c {
            tasks.push(Task::Leaves);
        }
        let by_groups = |m: usize, per: usize, f: fn(usize, Range<usize>) -> Task, tasks: &mut Vec<Task>| {
            if let Some(l) = level_of(self.levels, m) {
                let n = l.groups.len();
                let per = per.max(1);
                for s in (0..n).step_by(per) {
                    tasks.push(f(m, s..(s + per).min(n)));
                }
            }
        };
        if let Some(m) = c.checked_sub(units.option) {
            by_groups(m, TASK_WORDS / (64 * words), Task::Option, &mut tasks);
        }
        if let Some(m) = c.checked_sub(units.star) {
            let splits = self.u.splits_total().max(1);
            by_groups(
                m,
                (TASK_SPLITS / splits).min(TASK_WORDS / (64 * words)),
                Task::Star,
                &mut tasks,
            );
        }
        let pairs = |c1: usize,
                     c2: usize,
                     f: fn(usize, usize, Range<u32>, Range<usize>) -> Task,
                     tasks: &mut Vec<Task>| {
            let (Some(l1), Some(l2)) = (level_of(self.levels, c1), level_of(self.levels, c2)) else {
                return;
            };
            let (scalars, groups) = if l1.len() <= l2.len() { (l1, l2) } else { (l2, l1) };
            let g = groups.groups.len();
            // Batches per task: bounded by the words they may log.
            let batches = (TASK_WORDS / (64 * words)).max(1);
            let group_step = g.min(batches).max(1);
            let id_step = (batches / g).max(1) as u32;
            let mut id = scalars.start;
            while id < scalars.end {
                let ids = id..(id + id_step).min(scalars.end);
                for s in (0..g).step_by(group_step) {
                    tasks.push(f(c1, c2, ids.clone(), s..(s + group_step).min(g)));
                }
                id = ids.end;
            }
        };
        if let Some(rest) = c.checked_sub(units.union) {
            for c1 in 1..=rest / 2 {
                pairs(c1, rest - c1, Task::Union, &mut tasks);
            }
        }
        if let Some(rest) = c.checked_sub(units.concat) {
            for c1 in 1..rest {
                pairs(c1, rest - c1, Task::Concat, &mut tasks);
            }
        }
        tasks
    }

    /// Runs one task into its log.
    fn run(&self, task: &Task, scratch: &mut Scratch) -> Log {
        let mut g = Gen {
            p: self,
            buf: &mut scratch.buf,
            prune: self.prune.map(|(p, k)| (p, k, &mut scratch.prune)),
            alive: None,
            cost: self.c as Cost * self.units.gcd,
            log: Log::default(),
            taken: Vec::new(),
            seen: FxHashSet::default(),
            work: 0,
        };
        if let Some((p, _, s)) = &mut g.prune {
            s.pruned = 0;
            s.fit(p);
        }
        let r = match task {
            Task::Leaves => g.leaves(),
            Task::Option(m, groups) => g.option(*m, groups.clone()),
            Task::Star(m, groups) => g.star(*m, groups.clone()),
            Task::Union(c1, c2, ids, groups) => g.union(*c1, *c2, ids.clone(), groups.clone()),
            Task::Concat(c1, c2, ids, groups) => g.concat(*c1, *c2, ids.clone(), groups.clone()),
        };
        if let Err(Halt::Limit(stop)) = r {
            g.log.halt = Some(stop);
        }
        g.log.pruned = g.prune.as_ref().map_or(0, |(_, _, s)| s.pruned);
        g.log
    }
}

impl Gen<'_, '_> {
    fn pruned(&self) -> u64 {
        self.prune.as_ref().map_or(0, |(_, _, s)| s.pruned)
    }

    /// Counts `work` steps (table entries walked) and polls the deadline every [`POLL_WORK`]
    /// of them, so that a poll comes at least every few milliseconds however large the
    /// universe.
    #[inline]
    fn spend(&mut self, work: usize) -> Result<(), Halt> {
        self.work += work;
        if self.work >= POLL_WORK {
            self.work = 0;
            if let Some(stop) = self.p.deadline.reached() {
                return Err(Halt::Limit(stop));
            }
        }
        Ok(())
    }

    /// One step of cheap work (a batch over the examples, a scalar skipped).
    #[inline]
    fn tick(&mut self) -> Result<(), Halt> {
        self.spend(64)
    }

    fn leaves(&mut self) -> Result<(), Halt> {
        let (u, units, c) = (self.p.u, self.p.units, self.p.c);
        let words = u.words.max(1);
        if units.symbol == c {
            for (i, &s) in self.p.symbols.iter().enumerate() {
                let mut r = vec![0u64; words];
                let mut b = [0u8; 4];
                if let Some(w) = u.index_of(s.encode_utf8(&mut b).as_bytes()) {
                    bits::set(&mut r, w);
                }
                self.single(&r, Node::Symbol(i as u32))?;
            }
        }
        if units.epsilon == c {
            let mut r = vec![0u64; words];
            bits::set(&mut r, 0);
            self.single(&r, Node::Epsilon)?;
        }
        if units.empty == c {
            self.single(&vec![0u64; words], Node::Empty)?;
        }
        Ok(())
    }

    /// Checks or stores one whole vector.
    fn single(&mut self, row: &[u64], node: Node) -> Result<(), Halt> {
        if self.p.build {
            return self.insert(row, crate::bits::hash_words(row), node);
        }
        let u = self.p.u;
        let mut errors = 0;
        for (e, &w) in u.example.iter().enumerate() {
            if bits::get(row, w as usize) != (e < u.positives) {
                errors += 1;
            }
        }
        if errors <= self.p.max_err {
            self.consider(node, errors, Some(row))?;
        }
        Ok(())
    }

    /// Logs a vector for the store unless it was stored before the level began (the merge
    /// drops the other duplicates, in task order).
    fn insert(&mut self, row: &[u64], hash: u64, node: Node) -> Result<(), Halt> {
        if self.p.store.contains_hashed(row, hash) {
            return Ok(());
        }
        let at = self.log.rows.len();
        self.log.rows.extend_from_slice(row);
        let event = Event::Insert {
            at,
            hash,
            node,
            candidates: self.log.candidates,
            pruned: self.pruned(),
        };
        self.log.events.push(event);
        Ok(())
    }

    /// A candidate that passed the example test with `errors` misclassified examples: logged
    /// unless it can be seen already that the merge would not take it.
    fn consider(&mut self, node: Node, errors: usize, row: Option<&[u64]>) -> Result<(), Halt> {
        let p = self.p;
        let objective = self.cost as u64 + p.lambda.map_or(0, |l| l as u64 * errors as u64);
        let kth = if self.taken.len() >= p.top_k {
            self.taken[p.top_k - 1]
        } else {
            u64::MAX
        };
        if objective >= p.bound.min(kth) {
            return Ok(());
        }
        let mut at = None;
        if p.top_k > 1 || p.lambda.is_some() {
            let vector = match row {
                Some(r) => r.to_vec(),
                None => {
                    let mut v = std::mem::take(&mut self.buf.vector);
                    vector_of(p.u, p.store, node, &mut v);
                    let out = v.clone();
                    self.buf.vector = v;
                    out
                }
            };
            at = Some(self.log.rows.len());
            self.log.rows.extend_from_slice(&vector);
            if !self.seen.insert(vector) {
                self.log.rows.truncate(at.expect("set above"));
                return Ok(());
            }
        }
        let i = self.taken.partition_point(|&o| o <= objective);
        self.taken.insert(i, objective);
        self.taken.truncate(p.top_k);
        let event = Event::Found {
            node,
            errors,
            at,
            candidates: self.log.candidates,
            pruned: self.pruned(),
        };
        self.log.events.push(event);
        // With one solution asked for and no noise, the first one taken here is the first one
        // the merge takes (no earlier task found one, or the level would have ended).
        if p.top_k == 1 && p.lambda.is_none() {
            return Err(Halt::Done);
        }
        Ok(())
    }

    /// Hands a computed batch (`buf.out` when building, `buf.out_ex` when checking) on.
    fn batch(&mut self, lanes: u64, prov: Prov) -> Result<(), Halt> {
        self.tick()?;
        if lanes == 0 {
            return Ok(());
        }
        self.log.candidates += lanes.count_ones() as u64;
        let u = self.p.u;
        if self.p.build {
            let (lanes, work) = match &mut self.prune {
                Some((p, k, s)) => {
                    let useful = p.useful(s, u, &self.buf.out, lanes, *k, self.alive.as_deref());
                    (useful, u.len() + std::mem::take(&mut s.work))
                }
                None => (lanes, 0),
            };
            // A batch's contexts may walk the universe many times over (star inner chains).
            self.spend(work)?;
            if lanes == 0 {
                return Ok(());
            }
            let words = u.words.max(1);
            let mut block = [0u64; 64];
            for b in 0..words {
                block.copy_from_slice(&self.buf.out[b * 64..b * 64 + 64]);
                transpose64(&mut block);
                for (j, &x) in block.iter().enumerate() {
                    self.buf.lanes[j * words + b] = x;
                }
            }
            let rows = std::mem::take(&mut self.buf.lanes);
            let mut hashes = [0u64; 64];
            self.p.store.prefetch(&rows, lanes, &mut hashes);
            let mut result = Ok(());
            for_each_bit(&[lanes], |j| {
                if result.is_ok() {
                    let row = &rows[j * words..(j + 1) * words];
                    result = self.insert(row, hashes[j], prov.node(j));
                }
            });
            self.buf.lanes = rows;
            return result;
        }
        let ex = &self.buf.out_ex;
        if self.p.max_err == 0 {
            let mut m = lanes;
            for &r in &ex[..u.positives] {
                m &= r;
            }
            for &r in &ex[u.positives..] {
                m &= !r;
            }
            let mut result = Ok(());
            for_each_bit(&[m], |j| {
                if result.is_ok() {
                    result = self.consider(prov.node(j), 0, None);
                }
            });
            return result;
        }
        // Bit-sliced counters of misclassified examples per lane.
        let mut counter = [0u64; 33];
        let mut width = 0;
        for (e, &r) in ex.iter().enumerate() {
            let mut carry = if e < u.positives { !r } else { r };
            let mut b = 0;
            while carry != 0 {
                let t = counter[b] & carry;
                counter[b] ^= carry;
                carry = t;
                b += 1;
            }
            width = width.max(b);
        }
        let mut result = Ok(());
        for_each_bit(&[lanes], |j| {
            let errors: usize = (0..width).map(|b| (((counter[b] >> j) & 1) as usize) << b).sum();
            if result.is_ok() && errors <= self.p.max_err {
                result = self.consider(prov.node(j), errors, None);
            }
        });
        result
    }

    /// With pruning, restricts the contexts to those the scalar operand in `buf.scalar` leaves
    /// possible; false when none is left (the scalar's constructions are all useless). Polls the
    /// deadline by the work it did.
    fn narrow(&mut self, side: Fixed) -> Result<bool, Halt> {
        let Some((p, k, _)) = &self.prune else {
            return Ok(true);
        };
        let mut alive = self.alive.take().unwrap_or_default();
        let work = p.alive(&self.buf.scalar, side, *k, &mut alive);
        let any = !alive.is_empty();
        self.alive = Some(alive);
        self.spend(work)?;
        Ok(any)
    }

    fn option(&mut self, m: usize, groups: Range<usize>) -> Result<(), Halt> {
        self.alive = None;
        let Some(level) = level_of(self.p.levels, m) else {
            return Ok(());
        };
        let u = self.p.u;
        for g in groups {
            let group = &level.groups[g];
            let lanes = group.valid & !group.eps;
            if lanes == 0 {
                continue;
            }
            let t = level.rows(g);
            if self.p.build {
                self.buf.out[..u.len()].copy_from_slice(&t[..u.len()]);
                self.buf.out[0] = !0;
            } else {
                for (o, &w) in self.buf.out_ex.iter_mut().zip(&u.example) {
                    *o = if w == 0 { !0 } else { t[w as usize] };
                }
            }
            self.batch(lanes, Prov::Option(group.first))?;
        }
        Ok(())
    }

    fn star(&mut self, m: usize, groups: Range<usize>) -> Result<(), Halt> {
        self.alive = None;
        let Some(level) = level_of(self.p.levels, m) else {
            return Ok(());
        };
        let u = self.p.u;
        for g in groups {
            let group = &level.groups[g];
            let lanes = group.star_ok;
            if lanes == 0 {
                continue;
            }
            self.spend(u.splits_total())?;
            let t = level.rows(g);
            let out = &mut self.buf.out;
            out[0] = !0;
            for w in 1..u.len() {
                let mut acc = 0;
                for &(x, y) in &u.splits(w)[1..] {
                    acc |= t[x as usize] & out[y as usize];
                }
                out[w] = acc;
            }
            if !self.p.build {
                for (o, &w) in self.buf.out_ex.iter_mut().zip(&u.example) {
                    *o = self.buf.out[w as usize];
                }
            }
            self.batch(lanes, Prov::Star(group.first))?;
        }
        Ok(())
    }

    /// Unions of levels `c1 <= c2`: scalars `ids` against groups `range`.
    fn union(&mut self, c1: usize, c2: usize, ids: Range<u32>, range: Range<usize>) -> Result<(), Halt> {
        let p = self.p;
        let (Some(l1), Some(l2)) = (level_of(p.levels, c1), level_of(p.levels, c2)) else {
            return Ok(());
        };
        let groups = if l1.len() <= l2.len() { l2 } else { l1 };
        let same = c1 == c2;
        let u = p.u;
        let fast_check = !p.build && p.max_err == 0;
        for id in ids {
            self.tick()?;
            let fl = p.store.flags(id);
            if fast_check && fl & flag::NEG_FREE == 0 {
                continue;
            }
            self.buf.scalar.copy_from_slice(p.store.row(id));
            if self.buf.scalar.iter().all(|&x| x == 0) {
                continue;
            }
            if !self.narrow(Fixed::Union)? {
                continue;
            }
            let scalar = &self.buf.scalar;
            if fast_check {
                self.buf.missing.clear();
                for &w in &u.example[..u.positives] {
                    if !bits::get(scalar, w as usize) {
                        self.buf.missing.push(w);
                    }
                }
            }
            // (A|B)|(C|D) = A|(B|(C|D)): one operand of a union is never itself a union.
            let not_union = if fl & flag::UNION != 0 { !0u64 } else { 0 };
            for g in range.clone() {
                let group = &groups.groups[g];
                let mut lanes = group.valid & !(group.union & not_union);
                if same {
                    if id >= group.first + 63 {
                        continue;
                    }
                    if id >= group.first {
                        lanes &= !0u64 << (id - group.first + 1);
                    }
                }
                let t = groups.rows(g);
                if fast_check {
                    lanes &= group.neg_free;
                    self.log.candidates += lanes.count_ones() as u64;
                    for &w in &self.buf.missing {
                        if lanes == 0 {
                            break;
                        }
                        lanes &= t[w as usize];
                    }
                    let mut result = Ok(());
                    for_each_bit(&[lanes], |j| {
                        if result.is_ok() {
                            result = self.consider(Node::Union(id, group.first + j as u32), 0, None);
                        }
                    });
                    result?;
                    self.tick()?;
                    continue;
                }
                if p.build {
                    self.spend(u.len())?;
                }
                let scalar = &self.buf.scalar;
                if p.build {
                    let (mut sup, mut sub) = (!0u64, !0u64);
                    let out = &mut self.buf.out;
                    for w in 0..u.len() {
                        if bits::get(scalar, w) {
                            out[w] = !0;
                            sup &= t[w];
                        } else {
                            out[w] = t[w];
                            sub &= !t[w];
                        }
                    }
                    // Lanes containing the scalar, or contained in it, give a stored language.
                    lanes &= !sup & !sub;
                } else {
                    for (o, &w) in self.buf.out_ex.iter_mut().zip(&u.example) {
                        *o = if bits::get(scalar, w as usize) {
                            !0
                        } else {
                            t[w as usize]
                        };
                    }
                }
                self.batch(lanes, Prov::Union(id, group.first))?;
            }
        }
        Ok(())
    }

    /// Concatenations `L1 · L2` with `L1` from level `c1`, `L2` from level `c2`: scalars `ids`
    /// (of the smaller level) against groups `range` of the other.
    fn concat(&mut self, c1: usize, c2: usize, ids: Range<u32>, range: Range<usize>) -> Result<(), Halt> {
        let p = self.p;
        let (Some(l1), Some(l2)) = (level_of(p.levels, c1), level_of(p.levels, c2)) else {
            return Ok(());
        };
        // The smaller level supplies the scalar (one language), the larger the 64-lane groups.
        let scalar_left = l1.len() <= l2.len();
        let groups = if scalar_left { l2 } else { l1 };
        let u = p.u;
        let prune = !p.build && p.max_err == 0;
        let table = match (p.build, scalar_left) {
            (true, true) => &u.ext_left,
            (true, false) => &u.ext_right,
            (false, true) => &u.ext_left_ex,
            (false, false) => &u.ext_right_ex,
        };
        let (cover, need) = if scalar_left {
            (flag::PREFIX_COVER, flag::SUFFIX_COVER)
        } else {
            (flag::SUFFIX_COVER, flag::PREFIX_COVER)
        };
        for id in ids {
            self.tick()?;
            let fl = p.store.flags(id);
            if prune && fl & cover == 0 {
                continue;
            }
            // (A B) C = A (B C): a left factor is never itself a product.
            if scalar_left && fl & flag::CONCAT != 0 {
                continue;
            }
            let row = p.store.row(id);
            // ∅ and {ε} give a stored language.
            if row[0] & !1 == 0 && row[1..].iter().all(|&x| x == 0) {
                continue;
            }
            let mut active = std::mem::take(&mut self.buf.active);
            active.clear();
            for_each_bit(row, |x| active.extend_from_slice(table.row(x)));
            let scalar_eps = fl & flag::EPS != 0;
            if p.build {
                self.buf.scalar.copy_from_slice(row);
                match self.narrow(if scalar_left { Fixed::Left } else { Fixed::Right }) {
                    Ok(true) => {}
                    Ok(false) => {
                        self.buf.active = active;
                        continue;
                    }
                    Err(h) => {
                        self.buf.active = active;
                        return Err(h);
                    }
                }
            }
            for g in range.clone() {
                let group = &groups.groups[g];
                let mut lanes = group.valid;
                if !scalar_left {
                    lanes &= !group.concat;
                }
                if prune {
                    lanes &= if need == flag::SUFFIX_COVER {
                        group.suffix_cover
                    } else {
                        group.prefix_cover
                    };
                    // ε in one factor puts the other factor's strings in the product.
                    if fl & flag::EPS != 0 {
                        lanes &= group.neg_free;
                    }
                    if fl & flag::NEG_FREE == 0 {
                        lanes &= !group.eps;
                    }
                    if lanes == 0 {
                        continue;
                    }
                }
                if let Err(h) = self.spend(active.len()) {
                    self.buf.active = active;
                    return Err(h);
                }
                let t = groups.rows(g);
                let out: &mut [u64] = if p.build {
                    &mut self.buf.out[..u.len()]
                } else {
                    &mut self.buf.out_ex
                };
                out.fill(0);
                for &(o, w) in &active {
                    out[w as usize] |= t[o as usize];
                }
                if p.build && (scalar_eps || group.eps != 0) {
                    // With ε in a factor the product contains the other factor; where it is no
                    // more than that, it is a stored language.
                    let (mut same_group, mut same_scalar) = (!0u64, !0u64);
                    let scalar = &self.buf.scalar;
                    for (w, (&o, &tw)) in out.iter().zip(t).enumerate() {
                        same_group &= !(o ^ tw);
                        same_scalar &= !(o ^ 0u64.wrapping_sub(bits::get(scalar, w) as u64));
                    }
                    lanes &= !same_group & !same_scalar;
                }
                let prov = if scalar_left {
                    Prov::ConcatLeft(id, group.first)
                } else {
                    Prov::ConcatRight(id, group.first)
                };
                if let Err(h) = self.batch(lanes, prov) {
                    self.buf.active = active;
                    return Err(h);
                }
            }
            self.buf.active = active;
        }
        Ok(())
    }
}

/// The full vector of `node` (children stored) into `out`.
fn vector_of(u: &Universe, store: &Store, node: Node, out: &mut [u64]) {
    out.fill(0);
    match node {
        Node::Empty => {}
        Node::Epsilon => bits::set(out, 0),
        Node::Symbol(_) => unreachable!("leaves are checked with their row"),
        Node::Option(a) => {
            out.copy_from_slice(store.row(a));
            bits::set(out, 0);
        }
        Node::Union(a, b) => {
            for ((o, x), y) in out.iter_mut().zip(store.row(a)).zip(store.row(b)) {
                *o = x | y;
            }
        }
        Node::Concat(a, b) => {
            let (ra, rb) = (store.row(a), store.row(b));
            for w in 0..u.len() {
                if u.splits(w)
                    .iter()
                    .any(|&(x, y)| bits::get(ra, x as usize) && bits::get(rb, y as usize))
                {
                    bits::set(out, w);
                }
            }
        }
        Node::Star(a) => {
            let ra = store.row(a);
            bits::set(out, 0);
            for w in 1..u.len() {
                if u.splits(w)[1..]
                    .iter()
                    .any(|&(x, y)| bits::get(ra, x as usize) && bits::get(out, y as usize))
                {
                    bits::set(out, w);
                }
            }
        }
    }
}
