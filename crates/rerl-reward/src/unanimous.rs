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
/// (a shortcut such as `I` for `ISW*S`): the dearer regex rejects the shortcut, so the
/// intersection does, and the agent must do more. **When it hurts:** the intent is itself among
/// the more general regexes, and a dearer regex is over-specific (a particular order or count
/// of objects that the demonstrations happen to share): the intersection inherits that
/// restriction, so in environments where the demonstrated pattern is infeasible the agent has
/// nothing rewarded to do, or takes a longer route than it needs. It never widens the cheapest
/// regex's language, so an over-specific cheapest regex (`01B` for `(01(B|C))*`) stays so;
/// refinement's demonstrations ([`refine`](crate::refine)) are what widens it.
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
