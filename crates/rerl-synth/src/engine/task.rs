//! Task planning: a cost level's constructions cut into [`Task`]s whose results ([`Log`]s) the
//! run loop merges in task order. The cut depends only on the sizes of the levels, never on the
//! thread count, so the outcome is the same for every count (see the crate doc, "Threads").

use std::ops::Range;

use rerl_lang::Cost;

use crate::engine::level::{Level, Levels, Units};
use crate::prune::Pruner;
use crate::stop::{Deadline, StopReason};
use crate::store::{Node, Store};
use crate::universe::Universe;

/// Why generation stopped early.
pub(crate) enum Halt {
    /// Enough solutions (exact mode).
    Done,
    /// A limit.
    Limit(StopReason),
}

/// One piece of a level's work. A level is cut into the same tasks whatever the thread count;
/// tasks run in parallel, each into its own [`Log`], and the logs are merged in task order, so
/// the outcome does not depend on the number of threads.
#[derive(Clone, Debug)]
pub(crate) enum Task {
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
pub(crate) const TASK_WORDS: usize = 1 << 19;
/// Most splits one star task walks.
const TASK_SPLITS: usize = 1 << 24;

/// What a task found, in the order it found it.
pub(crate) enum Event {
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
pub(crate) struct Log {
    pub events: Vec<Event>,
    pub rows: Vec<u64>,
    /// Constructions evaluated and vectors pruned by the whole task.
    pub candidates: u64,
    pub pruned: u64,
    /// The deadline or the cancel flag stopped the task.
    pub halt: Option<StopReason>,
}

impl Log {
    /// Bytes the log holds (counted against the memory limit until it is merged).
    pub fn bytes(&self) -> usize {
        self.rows.capacity() * 8 + self.events.capacity() * std::mem::size_of::<Event>()
    }
}

/// What every task of one pass reads.
pub(crate) struct Pass<'e> {
    pub u: &'e Universe,
    pub levels: &'e Levels,
    pub store: &'e Store,
    pub symbols: &'e [char],
    pub units: Units,
    /// Build (store the new vectors over the whole universe) or check (test on the examples).
    pub build: bool,
    /// The cost level, in units.
    pub c: usize,
    /// Pruning of this build: the pruner and the context budget of the level.
    pub prune: Option<(&'e Pruner, usize)>,
    pub top_k: usize,
    pub lambda: Option<Cost>,
    /// Most misclassified examples a candidate of this level may have.
    pub max_err: usize,
    /// The K-th best objective when the level began (u64::MAX while fewer than K are known):
    /// a candidate at or above it can never be taken.
    pub bound: u64,
    pub deadline: &'e Deadline,
}

impl<'e> Pass<'e> {
    /// The tasks of this pass, in the order their results are merged: leaves, options, stars,
    /// unions, concatenations.
    pub fn tasks(&self) -> Vec<Task> {
        let (units, c) = (self.units, self.c);
        let words = self.u.words.max(1);
        let mut tasks = Vec::new();
        if units.symbol == c || units.epsilon == c || units.empty == c {
            tasks.push(Task::Leaves);
        }
        let by_groups = |m: usize, per: usize, f: fn(usize, Range<usize>) -> Task, tasks: &mut Vec<Task>| {
            if let Some(l) = self.levels.get(m) {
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
        let pairs = |l1: &Level,
                     l2: &Level,
                     f: fn(usize, usize, Range<u32>, Range<usize>) -> Task,
                     tasks: &mut Vec<Task>| {
            let (c1, c2) = (l1.m, l2.m);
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
        // Both walks step over the non-empty levels only: a cost level of prices far apart may
        // have billions of empty pairs, which took seconds between two polls of the deadline.
        if let Some(rest) = c.checked_sub(units.union) {
            for (l1, l2) in self.levels.pairs(rest, rest / 2) {
                pairs(l1, l2, Task::Union, &mut tasks);
            }
        }
        if let Some(rest) = c.checked_sub(units.concat) {
            for (l1, l2) in self.levels.pairs(rest, rest.saturating_sub(1)) {
                pairs(l1, l2, Task::Concat, &mut tasks);
            }
        }
        tasks
    }
}
