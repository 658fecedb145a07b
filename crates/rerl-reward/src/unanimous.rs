//! A reward that needs no demonstrator to stop being gamed: accept only what every one of the K
//! cheapest consistent regexes accepts.

use crate::{Automaton, Intersection, Labelled, Rerl, RerlConfig, RewardError, RewardModel, ScoreKind};

/// RERL that rewards a trajectory only where all of its K cheapest consistent regexes accept it:
/// the intersection of their languages, a score of 1 or 0.
///
/// The cheapest regex consistent with a few demonstrations is often more general than the
/// intent (`I(W|S)*` for `ISW*S`), and an agent then finds the shortest string it accepts, which
/// no demonstration ruled out. The K cheapest regexes that differ on the demonstrations'
/// infixes generalise in different directions; their intersection keeps what they agree on.
/// K is [`RerlConfig::k`] ([`Unanimous::DEFAULT_K`] = 5 in [`Unanimous::with_default_k`]); the
/// strings they must differ on are the training demonstrations' infixes
/// ([`RerlConfig::universe`] left empty: no test data). When fewer than K consistent regexes
/// exist, the intersection is of those there are.
///
/// **When it helps:** the cheapest regex is too general in a way a slightly dearer one is not
/// (`I(W|S)*` for `ISW*S`, whose agent only picks up iron): the dearer regex rejects the
/// shortcut, so the intersection does, and the agent must do more. **When it hurts:** a dearer
/// regex is over-specific where the intent is not (a particular order or count of objects that
/// the demonstrations happen to share): the intersection inherits that restriction, so in
/// environments where the demonstrated pattern is infeasible the agent has nothing rewarded to
/// do, or does something narrower than it needs. It never widens the cheapest regex's language,
/// so an over-specific cheapest regex (`01(B|C)`, one object, for f2's `(01(B|C))*`) stays so;
/// refinement's demonstrations ([`refine`](crate::refine)) are what widens it.
///
/// Measured with `examples/refine_agents.rs` (each task of Tables 3 and 5, 2N = 10
/// demonstrations of one training environment, the exact optimal agent in 20 unseen test
/// environments, those without a positive left out; refinement by the task's regex with the
/// training environment and 4 more shown): success without any label, RERL (K = 1) against
/// this model (K = 5), rises from 0% to 100% on c1, c3, c5, n3 and n4, is equal on c2, c4, f2,
/// f4, f5, n1, n2 and n5, and falls on f1 (100% to 95%) and f3 (100% to 84%), a mean of 44%
/// against 76% over the 15 tasks. Refined, the mean success at 1, 2, 4 and 8 labels is 82%,
/// 84%, 85%, 90% for RERL and 87%, 91%, 98%, 98% for this model; at 8 labels RERL reaches 95% on
/// 10 tasks and this model on 13 (f4 at 88% and f5 at 85% for both: regexes that every
/// environment shown accepts the agent under, but which some test environments do not). It
/// costs more per fit (K = 5 searches, and an intersection), and asks fewer labels: 13 in all
/// against 33.
///
/// ```
/// use rerl_reward::{Labelled, RerlConfig, RewardModel, Unanimous};
/// let data = [Labelled::new("WISG", true), Labelled::new("IWSG", true), Labelled::new("WIG", false)];
/// let mut model = Unanimous::with_default_k(RerlConfig { alphabet: Some(rerl_envs::crafting_alphabet()), ..RerlConfig::default() });
/// model.fit(&data)?;
/// assert_eq!(model.score("WISG")?, 1.0);
/// assert_eq!(model.score("WIG")?, 0.0);
/// // Every string the intersection accepts, each member accepts.
/// let members = model.rerl().dfas();
/// assert!(members.len() > 1);
/// for t in ["S", "WS", "ISG", "WISGG"] {
///     assert_eq!(model.score(t)? == 1.0, members.iter().all(|d| d.is_match(t)));
/// }
/// # Ok::<(), rerl_reward::RewardError>(())
/// ```
pub struct Unanimous {
    rerl: Rerl,
    all: Option<Intersection>,
}

impl Unanimous {
    /// K of [`Unanimous::with_default_k`].
    pub const DEFAULT_K: usize = 5;

    /// An unfitted model; `config.k` is K.
    pub fn new(config: RerlConfig) -> Unanimous {
        Unanimous {
            rerl: Rerl::new(config),
            all: None,
        }
    }

    /// An unfitted model with K = [`Unanimous::DEFAULT_K`].
    pub fn with_default_k(config: RerlConfig) -> Unanimous {
        Unanimous::new(RerlConfig {
            k: Unanimous::DEFAULT_K,
            ..config
        })
    }

    /// The RERL model whose regexes are intersected.
    pub fn rerl(&self) -> &Rerl {
        &self.rerl
    }

    fn install(&mut self) -> Result<(), RewardError> {
        self.all = Intersection::of(&self.rerl.dfas());
        if self.all.is_none() {
            return Err(RewardError::fit(
                self.name(),
                "the fitted regexes have no common alphabet",
            ));
        }
        Ok(())
    }
}

impl RewardModel for Unanimous {
    fn name(&self) -> String {
        "RERL-unanimous".to_string()
    }

    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        self.all = None;
        self.rerl.fit(data)?;
        self.install()
    }

    fn score(&self, trajectory: &str) -> Result<f64, RewardError> {
        let all = self
            .all
            .as_ref()
            .ok_or_else(|| RewardError::NotFitted { model: self.name() })?;
        Ok(if all.accepts(trajectory) { 1.0 } else { 0.0 })
    }

    fn score_kind(&self) -> ScoreKind {
        ScoreKind::Probability
    }

    fn automaton(&self) -> Option<&dyn Automaton> {
        self.all.as_ref().map(|a| a as &dyn Automaton)
    }

    fn regex_strings(&self) -> Option<Vec<String>> {
        self.rerl.regex_strings()
    }
}
