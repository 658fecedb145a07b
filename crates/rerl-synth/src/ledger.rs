//! What a search holds in memory, counted in one place and checked against its limits.
//!
//! The universe's tables are counted before a search starts (the limit the ledger checks is the
//! memory limit less them); everything else a search holds is a part of the [`Ledger`]: the
//! stored languages, their transposed levels, the contexts of budgeted pruning, every worker
//! thread's buffers and the task logs. Two parts are *peaks* that stay counted once reached:
//! memory the allocator keeps after it is freed, out of reach of what comes later (measured).
//! A search may run several engines (the plain one, then budgeted attempts); the ledger goes
//! from one to the next with [`Ledger::next_attempt`], which drops what the last one held and
//! keeps the peaks.

use crate::stop::StopReason;

/// The memory limits of one search.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct MemoryLimits {
    /// Most distinct stored languages.
    pub max_languages: Option<usize>,
    /// A cap on the stored languages alone (store and transposed levels): where the plain
    /// search hands over to budgeted pruning.
    pub soft_bytes: Option<usize>,
    /// The memory limit less the universe, against everything held ([`Ledger::held`]).
    pub max_bytes: Option<usize>,
}

/// Bytes a search holds beyond the universe, part by part (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct Ledger {
    limits: MemoryLimits,
    /// Threads that may each hold their working memory at once.
    threads: usize,
    /// One thread's buffers at their largest, its pruning scratch left out.
    buffers: usize,
    /// The store: arena chunks, back-pointers, flags, hash table.
    store: usize,
    /// The transposed copies of the built levels.
    levels: usize,
    /// The transposed copy of the level being built (made when it ends, counted from the start).
    pending: usize,
    /// The pruner's contexts and inner chains.
    contexts: usize,
    /// One thread's pruning scratch for those contexts.
    prune_scratch: usize,
    /// The most bytes of task logs held at once, by this engine or an earlier one of the same
    /// search. The allocator keeps what logs free, in worker threads' arenas out of reach of
    /// the calling thread, or in pieces too small for the store's chunks: that memory stays
    /// resident (measured), so it stays counted.
    logs_peak: usize,
    /// The most bytes a context enumeration of this search held at once, its preimage pool
    /// left out. It frees them when it ends, but in pieces the allocator keeps, which the large
    /// blocks of the store cannot reuse (measured): counted as held from then on.
    enumeration_peak: usize,
}

impl Ledger {
    /// A ledger holding nothing yet.
    pub fn new(limits: MemoryLimits) -> Ledger {
        Ledger {
            limits,
            threads: 1,
            buffers: 0,
            store: 0,
            levels: 0,
            pending: 0,
            contexts: 0,
            prune_scratch: 0,
            logs_peak: 0,
            enumeration_peak: 0,
        }
    }

    /// The ledger of the next engine of the same search, under `soft_bytes`: nothing held but
    /// the peaks.
    pub fn next_attempt(&self, soft_bytes: Option<usize>) -> Ledger {
        let mut next = Ledger::new(MemoryLimits {
            soft_bytes,
            ..self.limits
        });
        next.logs_peak = self.logs_peak;
        next.enumeration_peak = self.enumeration_peak;
        next
    }

    /// Everything held, with `logs` bytes of task logs not yet merged. The memory limit is
    /// checked against this; the per-thread part makes the point where it is reached depend on
    /// the thread count.
    pub fn held(&self, logs: usize) -> usize {
        self.store
            + self.levels
            + self.pending
            + self.contexts
            + self.threads * (self.buffers + self.prune_scratch)
            + logs.max(self.logs_peak)
            + self.enumeration_peak
    }

    /// The stored languages alone (what the soft cap counts).
    fn stored(&self) -> usize {
        self.store + self.levels
    }

    /// [`StopReason::Memory`] when `languages` stored languages, with `logs` bytes of logs not
    /// yet merged, pass a limit.
    pub fn check(&self, languages: usize, logs: usize) -> Result<(), StopReason> {
        let l = &self.limits;
        if l.max_languages.is_some_and(|m| languages > m)
            || l.soft_bytes.is_some_and(|m| self.stored() > m)
            || l.max_bytes.is_some_and(|m| self.held(logs) > m)
        {
            return Err(StopReason::Memory);
        }
        Ok(())
    }

    /// Bytes a new part may take before the memory limit (None: no limit).
    pub fn left(&self) -> Option<usize> {
        self.limits.max_bytes.map(|m| m.saturating_sub(self.held(0)))
    }

    /// `threads` threads may each hold `buffers` bytes of working memory at once (their pruning
    /// scratch left out).
    pub fn set_threads(&mut self, threads: usize, buffers: usize) {
        self.threads = threads;
        self.buffers = buffers;
    }

    /// The store now takes `store` bytes, and the level being built `pending`.
    pub fn set_store(&mut self, store: usize, pending: usize) {
        self.store = store;
        self.pending = pending;
    }

    /// A level was built: its transposed copy takes `bytes` (none is pending any more).
    pub fn add_level(&mut self, bytes: usize) {
        self.levels += bytes;
        self.pending = 0;
    }

    /// The pruner's contexts take `contexts` bytes, and each thread's scratch for them
    /// `scratch`.
    pub fn set_contexts(&mut self, contexts: usize, scratch: usize) {
        self.contexts = contexts;
        self.prune_scratch = scratch;
    }

    /// A context enumeration held at most `bytes` at once.
    pub fn enumerated(&mut self, bytes: usize) {
        self.enumeration_peak = self.enumeration_peak.max(bytes);
    }

    /// `bytes` of task logs are held at once.
    pub fn logs(&mut self, bytes: usize) {
        self.logs_peak = self.logs_peak.max(bytes);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_next_attempt_keeps_only_the_peaks() {
        let limits = MemoryLimits {
            max_bytes: Some(10_000),
            soft_bytes: Some(500),
            ..MemoryLimits::default()
        };
        let mut l = Ledger::new(limits);
        l.set_threads(2, 100);
        l.set_store(400, 50);
        l.add_level(200);
        l.set_contexts(30, 10);
        l.logs(70);
        l.enumerated(90);
        assert_eq!(l.held(0), 400 + 200 + 30 + 2 * 110 + 70 + 90);
        assert_eq!(l.held(1000), 400 + 200 + 30 + 2 * 110 + 1000 + 90);
        assert_eq!(
            l.check(1, 0),
            Err(StopReason::Memory),
            "600 stored, over the soft cap"
        );
        let mut next = l.next_attempt(None);
        next.set_threads(2, 100);
        assert_eq!(next.held(0), 2 * 100 + 70 + 90);
        assert_eq!(next.check(1, 0), Ok(()));
        assert_eq!(next.left(), Some(10_000 - 360));
    }
}
