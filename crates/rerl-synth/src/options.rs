//! What a search is asked to do: its options, limits, and the progress it reports.

use std::fmt;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

use rerl_lang::{Cost, CostModel};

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
    /// Called with each [`Progress`] of the search (None: nothing is reported).
    pub on_progress: Option<OnProgress>,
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
    /// Whether the search may run on a growing subset of the examples first (default
    /// [`Incremental::Auto`]); the cost found is the same either way (see the crate doc, "Long
    /// demonstrations").
    pub incremental: Incremental,
}

/// When [`synthesize`] searches a growing subset of the examples instead of all of them at once:
/// it searches the subset's universe, checks the answer against every example (with its DFA),
/// adds the shortest positive and the shortest negative it gets wrong outside the subset, and
/// searches again until the answer is proven best on every example (consistent with every
/// example; with noise tolerance, of an objective on every example no higher than the least
/// proven on a subset). That answer has the least cost, or objective (see the crate doc); a
/// subset's universe can be far smaller than the whole infix closure, which is what makes long
/// demonstrations fit. Exact only for one solution, so used only there: with `top_k > 1` every
/// mode searches all the examples at once. Searching a subset, the search leaves
/// [`SynthOptions::universe`] out (it only decides which of several solutions are distinct).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Incremental {
    /// When the split tables of all the examples would take more than
    /// [`Incremental::AUTO_ABOVE_BYTES`]; and always for the search of a consistent regex that
    /// a noise-tolerant search with one solution runs first (see the crate doc).
    #[default]
    Auto,
    /// Whenever it is exact (one solution) and there are more than two examples.
    Always,
    /// Never: the universe is the infix closure of every example (and of the universe strings).
    Never,
}

impl Incremental {
    /// [`Incremental::Auto`] searches a subset first when the split tables of every example
    /// together would take more than this (32 MiB; the 10 demonstrations of length 100 of
    /// `cargo run --release -p rerl-synth --example scale` take 42 MiB).
    pub const AUTO_ABOVE_BYTES: usize = 32 << 20;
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
            on_progress: None,
            prune_after_bytes: Some(256 << 20),
            cancel: None,
            threads: None,
            incremental: Incremental::Auto,
        }
    }
}

/// How far a search has come, reported to [`SynthOptions::on_progress`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Progress {
    /// A cost level is done: its cost, and the languages stored so far.
    Level {
        /// The level's cost.
        cost: Cost,
        /// Distinct languages stored so far.
        languages: usize,
    },
    /// A budgeted search starts (levels then count up again from the cheapest).
    Budget {
        /// Its cost budget.
        budget: Cost,
    },
    /// A round of the [`Incremental`] search starts (levels then count up again).
    Round {
        /// The round, from 1.
        round: u32,
        /// The examples it searches.
        searched: usize,
        /// The examples in all.
        examples: usize,
    },
}

/// A caller's progress callback, called on the thread that runs
/// [`synthesize`](crate::synthesize). A closure, so it may hold state (a start time, a
/// counter, a channel).
///
/// ```
/// use std::sync::atomic::{AtomicUsize, Ordering};
/// use std::sync::Arc;
/// use rerl_lang::CostModel;
/// use rerl_synth::{synthesize, Examples, OnProgress, Progress, SynthOptions};
/// let levels = Arc::new(AtomicUsize::new(0));
/// let seen = levels.clone();
/// let mut opts = SynthOptions::new(CostModel::table2());
/// opts.on_progress = Some(OnProgress::new(move |p| {
///     if let Progress::Level { .. } = p {
///         seen.fetch_add(1, Ordering::Relaxed);
///     }
/// }));
/// let ex = Examples::from_strings(vec!["ab".into()], vec!["a".into()])?;
/// synthesize(&ex, &opts)?;
/// assert!(levels.load(Ordering::Relaxed) > 0);
/// # Ok::<(), rerl_synth::SynthError>(())
/// ```
#[derive(Clone)]
pub struct OnProgress(Arc<dyn Fn(&Progress) + Send + Sync>);

impl OnProgress {
    /// A callback calling `f`.
    pub fn new(f: impl Fn(&Progress) + Send + Sync + 'static) -> OnProgress {
        OnProgress(Arc::new(f))
    }

    pub(crate) fn report(&self, progress: &Progress) {
        (self.0)(progress)
    }
}

impl fmt::Debug for OnProgress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("OnProgress(..)")
    }
}
