//! RERL: the reward of equation 1.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use rerl_lang::{Alphabet, Cost, CostModel, Dfa, Regex};
use rerl_synth::{synthesize, Examples, Limits, Solution, StopReason, SynthError, SynthOptions};

use crate::{Automaton, Labelled, RewardError, RewardModel, ScoreKind};

/// Settings of [`Rerl`].
#[derive(Debug, Clone)]
pub struct RerlConfig {
    /// Node prices (the gridworlds use [`CostModel::table4`], the bandit [`CostModel::table2`]).
    pub cost: CostModel,
    /// How many of the cheapest satisfying regexes form the posterior (`K`; the paper uses 1).
    pub k: usize,
    /// Search limits for each fit.
    pub limits: Limits,
    /// The alphabet; when `None` it is taken from the training data at each fit.
    pub alphabet: Option<Alphabet>,
    /// Strings on which the K solutions must differ, beyond the examples' infix closure (for
    /// example every trajectory of a test environment).
    pub universe: Vec<String>,
    /// Noise tolerance: minimise `cost + lambda * misclassified` instead of requiring every
    /// example to be classified correctly.
    pub noise_lambda: Option<Cost>,
    /// Synthesizer threads ([`SynthOptions::threads`]; `None`: all cores). A search that ends on
    /// its memory limit depends on the count, so experiments that must give the same answer on
    /// every machine fix it.
    pub threads: Option<usize>,
}

impl Default for RerlConfig {
    fn default() -> Self {
        RerlConfig {
            cost: CostModel::table4(),
            k: 1,
            limits: Limits::default(),
            alphabet: None,
            universe: Vec::new(),
            noise_lambda: None,
            threads: None,
        }
    }
}

/// One member of the fitted posterior, as reported by [`Rerl::explain`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Explanation {
    /// The regex, in the paper's notation.
    pub regex: String,
    /// Its cost.
    pub cost: Cost,
    /// Its normalised weight `exp(-cost) / Σ exp(-cost')`.
    pub weight: f64,
    /// Training examples it misclassifies (0 unless noise tolerance is on).
    pub errors: usize,
}

struct Member {
    regex: Regex,
    cost: Cost,
    weight: f64,
    errors: usize,
    dfa: Dfa,
}

/// Regular expression reward learning (equation 1 of the paper):
/// `R(τ) = Σ_ζ exp(-c_ζ) M(ζ, τ) / Σ_ζ exp(-c_ζ)` over the K cheapest regexes `ζ` that accept every
/// positive and reject every negative demonstration.
///
/// ```
/// use rerl_reward::{Labelled, Rerl, RerlConfig, RewardModel};
/// let data = vec![
///     Labelled::new("WISG", true),
///     Labelled::new("IWSG", true),
///     Labelled::new("WIG", false),
///     Labelled::new("SG", false),
/// ];
/// let mut model = Rerl::new(RerlConfig::default());
/// model.fit(&data)?;
/// assert_eq!(model.score("WISG")?, 1.0);
/// assert_eq!(model.score("SG")?, 0.0);
/// println!("{:?}", model.explain());
/// # Ok::<(), rerl_reward::RewardError>(())
/// ```
pub struct Rerl {
    config: RerlConfig,
    members: Vec<Member>,
    alphabet: Option<Alphabet>,
    last_stop: Option<StopReason>,
    last_bound: Option<u64>,
    cancel: Option<Arc<AtomicBool>>,
}

impl Rerl {
    /// An unfitted model.
    pub fn new(config: RerlConfig) -> Self {
        Rerl {
            config,
            members: Vec::new(),
            alphabet: None,
            last_stop: None,
            last_bound: None,
            cancel: None,
        }
    }

    /// A flag that ends a fit running on another thread once set ([`SynthOptions::cancel`]; the
    /// fit then fails with [`RewardError::Limit`] and [`StopReason::Cancelled`], or keeps what
    /// it found as any limit does). The Python binding sets it on Ctrl-C.
    pub fn set_cancel(&mut self, cancel: Option<Arc<AtomicBool>>) {
        self.cancel = cancel;
    }

    /// The configuration.
    pub fn config(&self) -> &RerlConfig {
        &self.config
    }

    /// Replaces the universe on which the K solutions must differ (takes effect at the next fit).
    pub fn set_universe(&mut self, universe: Vec<String>) {
        self.config.universe = universe;
    }

    /// The fitted regexes with their costs and weights, cheapest first.
    pub fn explain(&self) -> Vec<Explanation> {
        self.members
            .iter()
            .map(|m| Explanation {
                regex: m.regex.to_string(),
                cost: m.cost,
                weight: m.weight,
                errors: m.errors,
            })
            .collect()
    }

    /// The fitted regexes, cheapest first.
    pub fn regexes(&self) -> Vec<&Regex> {
        self.members.iter().map(|m| &m.regex).collect()
    }

    /// The fitted regexes' DFAs over the model's alphabet, cheapest first.
    pub fn dfas(&self) -> Vec<&Dfa> {
        self.members.iter().map(|m| &m.dfa).collect()
    }

    /// Why the last search ended. A fit can succeed with a limit here: with noise tolerance the
    /// search keeps the best regexes found so far, not proven the cheapest, and with K > 1 it
    /// keeps the fewer than K found; see [`Rerl::fit_is_proven`].
    pub fn last_stop_reason(&self) -> Option<StopReason> {
        self.last_stop
    }

    /// With noise tolerance: the least objective (`cost + λ · errors`) the last search proved
    /// any regex has; the answer's own objective when the fit is proven, below it when a limit
    /// ended the search first. None without noise tolerance.
    pub fn last_lower_bound(&self) -> Option<u64> {
        self.last_bound
    }

    /// Whether the last fit's regexes are proven: the search ended having found all K cheapest
    /// (`Found`) or all there are (`Exhausted`), not on a limit with what it had so far.
    pub fn fit_is_proven(&self) -> bool {
        matches!(self.last_stop, Some(StopReason::Found | StopReason::Exhausted))
    }

    /// The alphabet of the fitted model (`None` before a fit).
    pub fn alphabet(&self) -> Option<&Alphabet> {
        self.alphabet.as_ref()
    }

    /// A fitted model from solutions found elsewhere (a search the caller ran itself, for example
    /// with a cancel flag, or regexes read back from a file), over `alphabet`; cheapest first.
    ///
    /// ```
    /// use rerl_lang::{Alphabet, CostModel, Regex};
    /// use rerl_reward::{Rerl, RerlConfig, RewardModel};
    /// use rerl_synth::Solution;
    /// let alphabet = Alphabet::new("WISG")?;
    /// let regex = Regex::parse("(WI|IW)SGG*", &alphabet)?;
    /// let cost = CostModel::table4().cost(&regex);
    /// let model = Rerl::from_solutions(RerlConfig::default(), alphabet, vec![Solution { regex, cost, errors: 0 }])?;
    /// assert_eq!(model.score("IWSG")?, 1.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_solutions(
        config: RerlConfig,
        alphabet: Alphabet,
        solutions: Vec<Solution>,
    ) -> Result<Rerl, RewardError> {
        let mut model = Rerl::new(config);
        model.install(alphabet, solutions)?;
        Ok(model)
    }

    /// Makes `solutions` (cheapest first) the posterior, compiled over `alphabet`.
    fn install(&mut self, alphabet: Alphabet, solutions: Vec<Solution>) -> Result<(), RewardError> {
        if solutions.is_empty() {
            return Err(self.fit_error("no regex given"));
        }
        let costs: Vec<Cost> = solutions.iter().map(|s| s.cost).collect();
        let weights = posterior_weights(&costs);
        let mut members = Vec::with_capacity(costs.len());
        for (solution, weight) in solutions.into_iter().zip(weights) {
            let dfa = solution.regex.compile(&alphabet).map_err(|e| self.fit_error(e))?;
            members.push(Member {
                regex: solution.regex,
                cost: solution.cost,
                weight,
                errors: solution.errors,
                dfa,
            });
        }
        self.members = members;
        self.alphabet = Some(alphabet);
        Ok(())
    }

    /// The dense "degree of match" of `trajectory`: the weighted average over the posterior of
    /// [`degree_of_match`] for each regex. Equals [`RewardModel::score`] on accepted and on
    /// dead-ended trajectories; in between it rewards progress towards acceptance.
    pub fn degree_of_match(&self, trajectory: &str) -> Result<f64, RewardError> {
        self.check_fitted()?;
        Ok(self
            .members
            .iter()
            .map(|m| m.weight * degree_of_match(&m.dfa, trajectory))
            .sum())
    }

    fn check_fitted(&self) -> Result<(), RewardError> {
        if self.members.is_empty() {
            return Err(RewardError::NotFitted { model: self.name() });
        }
        Ok(())
    }

    fn fit_error(&self, source: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> RewardError {
        RewardError::fit(self.name(), source)
    }
}

/// `exp(-c)` weights normalised in log space (costs are in the hundreds, `exp(-300)` underflows
/// nowhere here because only differences to the cheapest cost are exponentiated).
pub fn posterior_weights(costs: &[Cost]) -> Vec<f64> {
    let Some(&min) = costs.iter().min() else {
        return Vec::new();
    };
    let raw: Vec<f64> = costs.iter().map(|&c| (-(f64::from(c - min))).exp()).collect();
    let total: f64 = raw.iter().sum();
    raw.into_iter().map(|w| w / total).collect()
}

/// A dense score in `[0, 1]` from a regex's DFA: 1 when `trajectory` is accepted; 0 when it has
/// left the regex for good (a dead state, or a symbol outside the alphabet); otherwise
/// `1 / (2 + d)`, where `d >= 1` is the fewest further symbols that would lead to acceptance.
/// It is monotone in how close the trajectory's DFA state is to acceptance, and usable as a
/// shaped reward: a prefix of an accepted string scores higher the fewer symbols it lacks.
pub fn degree_of_match(dfa: &Dfa, trajectory: &str) -> f64 {
    let mut state = dfa.start();
    for c in trajectory.chars() {
        match dfa.next(state, c) {
            Some(s) => state = s,
            None => return 0.0,
        }
    }
    if dfa.is_accepting(state) {
        return 1.0;
    }
    match dfa.distance_to_accept(state) {
        Some(d) => 1.0 / (2.0 + d as f64),
        None => 0.0,
    }
}

impl RewardModel for Rerl {
    fn name(&self) -> String {
        "RERL".to_string()
    }

    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        let positive: Vec<String> = data
            .iter()
            .filter(|d| d.label)
            .map(|d| d.trajectory.clone())
            .collect();
        let negative: Vec<String> = data
            .iter()
            .filter(|d| !d.label)
            .map(|d| d.trajectory.clone())
            .collect();
        let alphabet = match &self.config.alphabet {
            Some(a) => a.clone(),
            None => {
                let all: Vec<&String> = positive
                    .iter()
                    .chain(&negative)
                    .chain(&self.config.universe)
                    .collect();
                Alphabet::from_examples(&all).map_err(|e| self.fit_error(e))?
            }
        };
        // Under noise every demonstration counts, with its multiplicity, and one trajectory may
        // carry both labels (its errors are then unavoidable, and counted).
        let examples = match self.config.noise_lambda {
            Some(_) => Examples::with_multiplicity(alphabet.clone(), positive, negative),
            None => Examples::new(alphabet.clone(), positive, negative),
        };
        let examples = examples.map_err(|e| match e {
            SynthError::Contradiction { string } => self.fit_error(format!(
                "the trajectory {string:?} is labelled both rewarding and not; \
                 use noise tolerance (noise_lambda) for inconsistent demonstrations"
            )),
            other => self.fit_error(other),
        })?;
        let mut options = SynthOptions::new(self.config.cost);
        options.limits = self.config.limits.clone();
        options.top_k = self.config.k.max(1);
        options.universe = self.config.universe.clone();
        options.noise_lambda = self.config.noise_lambda;
        options.threads = self.config.threads;
        options.cancel = self.cancel.clone();
        let outcome = synthesize(&examples, &options).map_err(|e| self.fit_error(e))?;
        self.last_stop = Some(outcome.stop_reason);
        self.last_bound = outcome.stats.lower_bound;
        if outcome.solutions.is_empty() {
            if !matches!(outcome.stop_reason, StopReason::Found | StopReason::Exhausted) {
                return Err(RewardError::Limit {
                    model: self.name(),
                    stop: outcome.stop_reason,
                });
            }
            return Err(self.fit_error(format!(
                "no satisfying regex found (search stopped: {:?}, {} infixes, {} languages, {} ms)",
                outcome.stop_reason, outcome.stats.infixes, outcome.stats.languages, outcome.stats.millis
            )));
        }
        self.install(alphabet, outcome.solutions)
    }

    fn score(&self, trajectory: &str) -> Result<f64, RewardError> {
        self.check_fitted()?;
        Ok(self
            .members
            .iter()
            .filter(|m| m.dfa.is_match(trajectory))
            .map(|m| m.weight)
            .sum())
    }

    fn score_kind(&self) -> ScoreKind {
        ScoreKind::Probability
    }

    /// The regex's DFA when the posterior is one regex (K = 1, or fewer solutions exist): its
    /// score is 1 on the language and 0 off it. With several regexes the score has more levels
    /// than a language can express, and `None` is returned.
    fn automaton(&self) -> Option<&dyn Automaton> {
        match self.members.as_slice() {
            [only] => Some(&only.dfa),
            _ => None,
        }
    }

    fn regex_strings(&self) -> Option<Vec<String>> {
        (!self.members.is_empty()).then(|| self.members.iter().map(|m| m.regex.to_string()).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_normalised_and_ordered() {
        let w = posterior_weights(&[300, 305, 320]);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(w[0] > w[1] && w[1] > w[2]);
        // exp(-5) relative weight between the first two.
        assert!((w[1] / w[0] - (-5.0f64).exp()).abs() < 1e-12);
    }
}
