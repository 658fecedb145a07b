//! Passive DFA learners as reward models: RPNI and EDSM.
//!
//! The tool a reader would reach for first to learn a non-Markovian reward from labelled traces
//! is passive automata learning: find a small DFA that accepts the positive demonstrations and
//! rejects the negative ones. [`Rpni`] and [`Edsm`] do that by *state merging*, and score a
//! trajectory 1 when the learned DFA accepts it and 0 otherwise
//! ([`ScoreKind::Probability`](rerl_reward::ScoreKind::Probability)); a trajectory that uses a
//! symbol a state never saw in the data runs off the automaton and is rejected. Neither has a
//! notion of cost: they generalise from the prefix tree as far as the merges allow, which with a
//! handful of demonstrations is not far.
//!
//! ## The prefix tree and the red-blue framework
//!
//! Both start from the *augmented prefix tree acceptor* (APTA) of the sample: one state per
//! prefix of a sample string, accepting where the prefix is a positive string, rejecting where it
//! is a negative one, unlabelled elsewhere. Each state is named by the string that reaches it in
//! the tree. Learning keeps the states in three kinds (Lang, Pearlmutter & Price 1998): *red*
//! states are final; *blue* states are the targets of red states' transitions, each the root of
//! a tree of states that hang off the red part; all others are inside those trees. At first the root is the
//! only red state. Each step either *promotes* a blue state to red or *merges* it into a red
//! state: the transition into the blue state is redirected to the red state and the blue subtree
//! is *folded* into the automaton (its labels go to the states it lands on, its transitions fill
//! those that are missing). A merge is *compatible* when no
//! state ends up both accepting and rejecting. When no blue state is left, the red states and
//! their transitions are the DFA; an unlabelled state rejects.
//!
//! Every merge keeps the automaton consistent with the sample, so both learners return a DFA
//! that accepts every positive and rejects every negative demonstration (a test checks this on
//! random samples).
//!
//! ## RPNI (Oncina & García 1992)
//!
//! [`Rpni`] takes the least blue state in the [`MergeOrder`] and tries the red states in that
//! order; the first compatible merge is made, and when none is compatible the blue state is
//! promoted. With [`MergeOrder::ShortLex`] (the default) this is the algorithm as published:
//! the states of the tree are visited in length-lexicographic order of their strings (symbols
//! compared as characters) and each is merged into the least earlier state that allows it, as in
//! Oncina & García's paper and in de la Higuera's *Grammatical Inference* (2010), chapter 12. A
//! state that several tree nodes were merged into goes by the least of their strings, as a block
//! of Oncina & García's partition goes by its least element; with that, the run does not depend
//! on the order in which a fold visits the tree, nor on the order of the sample. A test holds the
//! implementation (a breadth-first fold of transition lists) to a second, naive one that
//! computes the partitions by congruence closure: same steps, same DFA.
//! One difference in form: Oncina & García build the tree of the positive strings only and test
//! a merge by parsing the negative ones. Here, as in Lang et al., de la Higuera's red-blue
//! presentation and AALpy, the tree holds the negative strings too and a merge is tested by the
//! clash of labels. The two can learn different automata: the augmented tree has states on
//! negative-only branches (which take part in the merge order and may become red), and a negative
//! string can no longer be rejected by running off the automaton.
//!
//! ## Where AALpy's order differs ([`MergeOrder::FirstSeen`])
//!
//! AALpy 2.0's `run_RPNI(data, automaton_type='dfa')` (its default GSM implementation, and its
//! `'classic'` one alike) names a merged state by the node the others were folded into, compares
//! blue states by the *length* of that node's string only, and breaks ties by the order in which
//! it meets them: red states in the order they were promoted, and each
//! red state's transitions in the order they were created. That order comes from the data, not
//! from the alphabet: the sample is stably sorted by length and inserted string by string, so a
//! child created by an earlier string comes first, and a fold appends the transitions it adds
//! breadth first. Red states are tried in promotion order, which is by length with the same ties.
//! So AALpy's merge order, and with it the learned DFA, depends on the order of the sample and
//! can differ from the length-lexicographic one whenever two blue states of equal length are
//! both mergeable. [`MergeOrder::FirstSeen`] reproduces AALpy's order exactly:
//! `tests/rpni_aalpy.rs` checks, on 20 seeded samples produced by
//! `scripts/golden_aalpy_rpni.py`, AALpy's sequence of merges and promotions, its number of
//! states and its verdict on 50 probe strings each, and that the default order learns a DFA
//! consistent with the same samples.
//!
//! ## EDSM (Lang, Pearlmutter & Price 1998)
//!
//! [`Edsm`] is the blue-fringe evidence-driven state merging that won the Abbadingo One
//! competition. Each step evaluates every red-blue merge. If some blue state cannot be merged
//! into any red state, the least such (in the [`MergeOrder`]; Lang et al.'s "shallowest") is
//! promoted. Otherwise the merge with the most *evidence* is made: the number of times the fold
//! lands a labelled tree state on a state that already carries the same label (an accepting state
//! on an accepting one, a rejecting on a rejecting one). Ties go to the least blue state, then
//! to the least red state.
//!
//! ## References
//!
//! - J. Oncina, P. García. Inferring regular languages in polynomial update time. *Pattern
//!   Recognition and Image Analysis*, 1992, 49–61.
//! - K. J. Lang, B. A. Pearlmutter, R. A. Price. Results of the Abbadingo One DFA learning
//!   competition and a new evidence-driven state merging algorithm. *ICGI 1998*, LNCS 1433,
//!   1–12.
//! - C. de la Higuera. *Grammatical Inference: Learning Automata and Grammars*. Cambridge
//!   University Press, 2010 (chapters 12 and 14).
//! - AALpy 2.0, `aalpy.learning_algs.run_RPNI` (the golden reference of the tests).

mod edsm;
mod pta;
mod rpni;

use std::cmp::Ordering;

pub use edsm::EdsmConfig;
pub use rpni::RpniConfig;

use rerl_reward::{Labelled, RewardError, RewardModel, ScoreKind};

use pta::{shortlex, Blue, Hypothesis, Merge, Tree};

/// A passive DFA learner: from a labelled sample, a DFA consistent with it and the steps that
/// built it. [`RpniConfig`] and [`EdsmConfig`] are the two; [`DfaReward`] makes either a reward
/// model.
pub trait DfaLearner {
    /// The model's name in tables and records, and in its errors.
    const NAME: &'static str;

    /// Learns a DFA consistent with `data` (no data, or a string labelled both ways, is an
    /// error naming the model).
    fn learn(&self, data: &[Labelled]) -> Result<(LearnedDfa, Vec<Step>), RewardError>;
}

/// A DFA learner as a reward model, scoring 1 where the DFA of the last fit accepts and 0
/// elsewhere ([`ScoreKind::Probability`]). See the [module documentation](self) for the
/// learners.
///
/// ```
/// use rerl_baselines::automata::Rpni;
/// use rerl_reward::{Labelled, RewardModel};
///
/// // Strings over {a, b} with an even number of a's.
/// let data = [
///     Labelled::new("", true),
///     Labelled::new("a", false),
///     Labelled::new("aa", true),
///     Labelled::new("b", true),
///     Labelled::new("ab", false),
///     Labelled::new("aba", true),
/// ];
/// let mut rpni = Rpni::default();
/// rpni.fit(&data)?;
/// assert_eq!(rpni.dfa().map(|d| d.len()), Some(2));
/// assert_eq!(rpni.score("abbab")?, 1.0);
/// assert_eq!(rpni.score("bbba")?, 0.0);
/// assert_eq!(rpni.score("ac")?, 0.0); // a symbol never seen is rejected
/// # Ok::<(), rerl_reward::RewardError>(())
/// ```
///
/// ```
/// use rerl_baselines::automata::Edsm;
/// use rerl_reward::{Labelled, RewardModel};
///
/// // Strings over {a, b} that end in b.
/// let data = [
///     Labelled::new("", false),
///     Labelled::new("a", false),
///     Labelled::new("b", true),
///     Labelled::new("ab", true),
///     Labelled::new("ba", false),
///     Labelled::new("bb", true),
///     Labelled::new("aab", true),
///     Labelled::new("bba", false),
/// ];
/// let mut edsm = Edsm::default();
/// edsm.fit(&data)?;
/// assert_eq!(edsm.dfa().map(|d| d.len()), Some(2));
/// assert_eq!(edsm.score("abab")?, 1.0);
/// assert_eq!(edsm.score("abba")?, 0.0);
/// # Ok::<(), rerl_reward::RewardError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct DfaReward<L> {
    learner: L,
    learned: Option<(LearnedDfa, Vec<Step>)>,
}

/// RPNI (Oncina & García 1992) in the red-blue framework as a reward model.
pub type Rpni = DfaReward<RpniConfig>;

/// Evidence-driven state merging (Lang, Pearlmutter & Price 1998, the blue-fringe version) as a
/// reward model.
pub type Edsm = DfaReward<EdsmConfig>;

impl<L: DfaLearner> DfaReward<L> {
    /// An unfitted model that learns with `learner`.
    pub fn new(learner: L) -> Self {
        DfaReward {
            learner,
            learned: None,
        }
    }

    /// The DFA of the last fit.
    pub fn dfa(&self) -> Option<&LearnedDfa> {
        self.learned.as_ref().map(|(dfa, _)| dfa)
    }

    /// The merges and promotions of the last fit, in the order they were made.
    pub fn steps(&self) -> &[Step] {
        self.learned.as_ref().map_or(&[], |(_, steps)| steps)
    }

    /// Learns a DFA consistent with `data` (a string labelled both ways is an error), leaving
    /// the model as it was.
    pub fn learn(&self, data: &[Labelled]) -> Result<(LearnedDfa, Vec<Step>), RewardError> {
        self.learner.learn(data)
    }
}

impl<L: DfaLearner> RewardModel for DfaReward<L> {
    fn name(&self) -> String {
        L::NAME.into()
    }

    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        self.learned = Some(self.learner.learn(data)?);
        Ok(())
    }

    fn score(&self, trajectory: &str) -> Result<f64, RewardError> {
        let dfa = self
            .dfa()
            .ok_or_else(|| RewardError::NotFitted { model: self.name() })?;
        Ok(if dfa.accepts(trajectory) { 1.0 } else { 0.0 })
    }

    fn score_kind(&self) -> ScoreKind {
        ScoreKind::Probability
    }

    /// The learned DFA: it scores 1 exactly where it accepts, so an agent acts on it by an
    /// exact search (`rerl_reward::act_model`).
    fn automaton(&self) -> Option<&dyn rerl_reward::Automaton> {
        self.dfa().map(|dfa| dfa as &dyn rerl_reward::Automaton)
    }
}

impl rerl_reward::Automaton for LearnedDfa {
    fn start(&self) -> usize {
        0
    }

    fn next(&self, state: usize, symbol: char) -> Option<usize> {
        self.states[state].next(symbol)
    }

    fn is_accepting(&self, state: usize) -> bool {
        self.states[state].is_accepting()
    }
}

/// What a learner does next with a blue state.
enum Choice {
    /// Merge the blue state into the red state, as the merge computed.
    Merge(usize, Blue, Merge),
    /// Make the blue state red.
    Promote(Blue),
}

/// A red-blue run on the prefix tree of `data`: `next` chooses each step until it has none
/// (no blue state is left); each step is recorded in `order`'s names before it is made.
fn run(
    model: &str,
    order: MergeOrder,
    data: &[Labelled],
    mut next: impl FnMut(&Hypothesis<'_>) -> Option<Choice>,
) -> Result<(LearnedDfa, Vec<Step>), RewardError> {
    let tree = Tree::build(model, data)?;
    let mut hypothesis = Hypothesis::new(&tree);
    let mut steps = Vec::new();
    while let Some(choice) = next(&hypothesis) {
        match choice {
            Choice::Merge(red, blue, merge) => {
                steps.push(Step::merge(order, &hypothesis, red, blue.node));
                hypothesis.commit(merge);
            }
            Choice::Promote(blue) => {
                steps.push(Step::promote(order, &hypothesis, blue.node));
                hypothesis.promote(blue);
            }
        }
    }
    Ok((finish(&hypothesis), steps))
}

/// The finished automaton of a run: the red states, numbered in promotion order, an unlabelled
/// state rejecting. Called when no blue state is left.
fn finish(hypothesis: &Hypothesis<'_>) -> LearnedDfa {
    let red = hypothesis.red();
    let index = |node: usize| {
        red.iter()
            .position(|&r| r == node)
            .expect("with no blue state left, every transition of a red state leads to a red state")
    };
    let states = red
        .iter()
        .map(|&r| DfaState {
            prefix: hypothesis.least_member(r).iter().collect(),
            accepting: hypothesis.label(r) == Some(true),
            transitions: hypothesis
                .transitions(r)
                .iter()
                .map(|&(s, n)| (s, index(n)))
                .collect(),
        })
        .collect();
    LearnedDfa { states }
}

/// The order in which blue states are taken and red states tried.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MergeOrder {
    /// Length-lexicographic order of the states' strings, symbols compared as characters: the
    /// published algorithm.
    #[default]
    ShortLex,
    /// AALpy 2.0's order: by length of the states' strings, ties in the order the states were
    /// met (red states in promotion order, their transitions in creation order). Depends on the
    /// order of the sample.
    FirstSeen,
}

impl MergeOrder {
    /// The string a state goes by: the least of its members for the published order, the node
    /// that stands for it (the one the others were folded into) for AALpy's.
    fn name<'h>(self, hypothesis: &'h Hypothesis<'_>, state: usize) -> &'h [char] {
        match self {
            MergeOrder::ShortLex => hypothesis.least_member(state),
            MergeOrder::FirstSeen => hypothesis.prefix(state),
        }
    }

    fn compare(self, hypothesis: &Hypothesis<'_>, a: usize, b: usize) -> Ordering {
        let (a, b) = (self.name(hypothesis, a), self.name(hypothesis, b));
        match self {
            MergeOrder::ShortLex => shortlex(a, b),
            MergeOrder::FirstSeen => a.len().cmp(&b.len()),
        }
    }

    /// The least blue state; among equals the first (`Iterator::min_by` keeps the first).
    fn least<'b>(self, hypothesis: &Hypothesis<'_>, blue: &'b [Blue]) -> Option<&'b Blue> {
        blue.iter()
            .min_by(|a, b| self.compare(hypothesis, a.node, b.node))
    }

    /// Blue states from least to greatest, equals in the order given (a stable sort).
    fn sort(self, hypothesis: &Hypothesis<'_>, blue: &mut [Blue]) {
        blue.sort_by(|a, b| self.compare(hypothesis, a.node, b.node));
    }

    /// The red states in the order merges are tried.
    fn reds(self, hypothesis: &Hypothesis<'_>) -> Vec<usize> {
        let mut red = hypothesis.red().to_vec();
        red.sort_by(|&a, &b| self.compare(hypothesis, a, b));
        red
    }
}

/// One step of a state-merging run. A state is named by a string of the prefix tree: in the
/// published order the least string of the tree nodes merged into it, in AALpy's the string of
/// the node that stands for it.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Step {
    /// The blue state `blue` was merged into the red state `red`.
    Merge {
        /// The red state.
        red: String,
        /// The blue state.
        blue: String,
    },
    /// The blue state `blue` became red.
    Promote {
        /// The blue state.
        blue: String,
    },
}

impl Step {
    fn merge(order: MergeOrder, hypothesis: &Hypothesis<'_>, red: usize, blue: usize) -> Step {
        Step::Merge {
            red: order.name(hypothesis, red).iter().collect(),
            blue: order.name(hypothesis, blue).iter().collect(),
        }
    }

    fn promote(order: MergeOrder, hypothesis: &Hypothesis<'_>, blue: usize) -> Step {
        Step::Promote {
            blue: order.name(hypothesis, blue).iter().collect(),
        }
    }
}

/// One state of a [`LearnedDfa`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DfaState {
    prefix: String,
    accepting: bool,
    transitions: Vec<(char, usize)>,
}

impl DfaState {
    /// The length-lexicographically least string of the prefix tree that leads to the state.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// Whether the state accepts.
    pub fn is_accepting(&self) -> bool {
        self.accepting
    }

    /// The state's transitions `(symbol, target state index)`; a symbol not listed has none.
    pub fn transitions(&self) -> &[(char, usize)] {
        &self.transitions
    }

    fn next(&self, symbol: char) -> Option<usize> {
        self.transitions
            .iter()
            .find(|(s, _)| *s == symbol)
            .map(|&(_, t)| t)
    }
}

/// A DFA learned by state merging, possibly partial: a missing transition rejects. State 0 is
/// the initial state; states are numbered in the order they became red.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LearnedDfa {
    states: Vec<DfaState>,
}

impl LearnedDfa {
    /// The number of states (without a sink state for the missing transitions).
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Never true: a learned DFA has at least its initial state.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The states; index 0 is the initial one.
    pub fn states(&self) -> &[DfaState] {
        &self.states
    }

    /// Whether the DFA accepts `trajectory`; a missing transition rejects.
    pub fn accepts(&self, trajectory: &str) -> bool {
        let mut state = 0;
        for symbol in trajectory.chars() {
            match self.states[state].next(symbol) {
                Some(next) => state = next,
                None => return false,
            }
        }
        self.states[state].accepting
    }
}
