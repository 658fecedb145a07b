//! RPNI: merge the least blue state into the first red state that stays consistent.

use rerl_reward::{Labelled, RewardError, RewardModel, ScoreKind};

use super::pta::{Hypothesis, Tree};
use super::{finish, LearnedDfa, MergeOrder, Step};

/// The settings of [`Rpni`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RpniConfig {
    /// Which blue state is taken next and in which order the red states are tried.
    pub order: MergeOrder,
}

/// RPNI (Oncina & García 1992) in the red-blue framework: a passive DFA learner used as a
/// reward model, scoring 1 where the learned DFA accepts and 0 elsewhere. See the
/// [module documentation](super) for the algorithm.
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
#[derive(Debug, Clone, Default)]
pub struct Rpni {
    config: RpniConfig,
    learned: Option<(LearnedDfa, Vec<Step>)>,
}

impl Rpni {
    /// An unfitted learner.
    pub fn new(config: RpniConfig) -> Self {
        Rpni {
            config,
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

    /// Learns a DFA consistent with `data` (a string labelled both ways is an error).
    pub fn learn(&self, data: &[Labelled]) -> Result<(LearnedDfa, Vec<Step>), RewardError> {
        let tree = Tree::build("RPNI", data)?;
        let order = self.config.order;
        let mut hypothesis = Hypothesis::new(&tree);
        let mut steps = Vec::new();
        loop {
            let blue = hypothesis.blue();
            let Some(&next) = order.least(&hypothesis, &blue) else {
                break;
            };
            let merge = order
                .reds(&hypothesis)
                .into_iter()
                .find_map(|red| hypothesis.try_merge(red, next).map(|merge| (red, merge)));
            match merge {
                Some((red, merge)) => {
                    steps.push(Step::merge(order, &hypothesis, red, next.node));
                    hypothesis.commit(merge);
                }
                None => {
                    steps.push(Step::promote(order, &hypothesis, next.node));
                    hypothesis.promote(next);
                }
            }
        }
        Ok((finish(&hypothesis), steps))
    }
}

impl RewardModel for Rpni {
    fn name(&self) -> String {
        "RPNI".into()
    }

    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        self.learned = Some(self.learn(data)?);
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
}
