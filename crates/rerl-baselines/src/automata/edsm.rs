//! EDSM: of all compatible red-blue merges, make the one with the most evidence.

use rerl_reward::{Labelled, RewardError};

use super::pta::{Blue, Merge};
use super::{run, Choice, DfaLearner, LearnedDfa, MergeOrder, Step};

/// EDSM's settings, and the learner [`Edsm`](super::Edsm) runs: of all compatible red-blue merges make the
/// one with the most evidence, promote a blue state that no red state takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EdsmConfig {
    /// The order that breaks ties: between blue states that cannot be merged (the least is
    /// promoted) and between merges of equal evidence (the first blue state, then the first red
    /// state, wins).
    pub order: MergeOrder,
}

impl DfaLearner for EdsmConfig {
    const NAME: &'static str = "EDSM";

    fn learn(&self, data: &[Labelled]) -> Result<(LearnedDfa, Vec<Step>), RewardError> {
        let order = self.order;
        run(Self::NAME, order, data, |hypothesis| {
            let mut blue = hypothesis.blue();
            order.sort(hypothesis, &mut blue);
            let reds = order.reds(hypothesis);
            let mut best: Option<(usize, Blue, Merge)> = None;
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
                    return Some(Choice::Promote(b));
                }
            }
            // No blue state left, or every one has a merge: the best of them.
            best.map(|(red, b, merge)| Choice::Merge(red, b, merge))
        })
    }
}
