//! EDSM: of all compatible red-blue merges, make the one with the most evidence.

use rerl_reward::{Labelled, RewardError, RewardModel, ScoreKind};

use super::pta::{Blue, Hypothesis, Merge, Tree};
use super::{finish, LearnedDfa, MergeOrder, Step};

/// The settings of [`Edsm`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EdsmConfig {
    /// The order that breaks ties: between blue states that cannot be merged (the least is
    /// promoted) and between merges of equal evidence (the first blue state, then the first red
    /// state, wins).
    pub order: MergeOrder,
}

/// Evidence-driven state merging (Lang, Pearlmutter & Price 1998, the blue-fringe version) as a
/// reward model, scoring 1 where the learned DFA accepts and 0 elsewhere. See the
/// [module documentation](super) for the algorithm.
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
pub struct Edsm {
    config: EdsmConfig,
    learned: Option<(LearnedDfa, Vec<Step>)>,
}

impl Edsm {
    /// An unfitted learner.
    pub fn new(config: EdsmConfig) -> Self {
        Edsm {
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
        let tree = Tree::build("EDSM", data)?;
        let order = self.config.order;
        let mut hypothesis = Hypothesis::new(&tree);
        let mut steps = Vec::new();
        loop {
            let mut blue = hypothesis.blue();
            if blue.is_empty() {
                break;
            }
            order.sort(&hypothesis, &mut blue);
            let reds = order.reds(&hypothesis);
            let mut best: Option<(usize, Blue, Merge)> = None;
            let mut stuck = None;
            for &b in &blue {
                let mut mergeable = false;
                for &red in &reds {
                    let Some(merge) = hypothesis.try_merge(red, b) else {
                        continue;
                    };
                    mergeable = true;
                    if best.as_ref().is_none_or(|(_, _, m)| merge.evidence > m.evidence) {
                        best = Some((red, b, merge));
                    }
                }
                if !mergeable {
                    stuck = Some(b);
                    break;
                }
            }
            if let Some(b) = stuck {
                steps.push(Step::promote(order, &hypothesis, b.node));
                hypothesis.promote(b);
            } else {
                let (red, b, merge) = best.expect("every blue state has a compatible merge");
                steps.push(Step::merge(order, &hypothesis, red, b.node));
                hypothesis.commit(merge);
            }
        }
        Ok((finish(&hypothesis), steps))
    }
}

impl RewardModel for Edsm {
    fn name(&self) -> String {
        "EDSM".into()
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
