//! RPNI: merge the least blue state into the first red state that stays consistent.

use rerl_reward::{Labelled, RewardError};

use super::{run, Choice, DfaLearner, LearnedDfa, MergeOrder, Step};

/// RPNI's settings, and the learner [`Rpni`](super::Rpni) runs: take the least blue state and merge it
/// into the first red state that stays consistent, promote it when none does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RpniConfig {
    /// Which blue state is taken next and in which order the red states are tried.
    pub order: MergeOrder,
}

impl DfaLearner for RpniConfig {
    const NAME: &'static str = "RPNI";

    fn learn(&self, data: &[Labelled]) -> Result<(LearnedDfa, Vec<Step>), RewardError> {
        let order = self.order;
        run(Self::NAME, order, data, |hypothesis| {
            let blue = hypothesis.blue();
            let next = *order.least(hypothesis, &blue)?;
            let merge = order
                .reds(hypothesis)
                .into_iter()
                .find_map(|red| hypothesis.try_merge(red, next).map(|merge| (red, merge)));
            Some(match merge {
                Some((red, merge)) => Choice::Merge(red, next, merge),
                None => Choice::Promote(next),
            })
        })
    }
}
