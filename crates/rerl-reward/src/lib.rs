//! # rerl-reward: reward models
//!
//! The [`RewardModel`] trait every model implements (RERL here; the LSTMs and the bandit
//! classifiers in `rerl-baselines`), and RERL itself:
//!
//! - [`Rerl`]: equation 1 of the paper. Fitting synthesizes the K cheapest regexes consistent with
//!   the demonstrations (exactly, with `rerl-synth`); the score of a trajectory is the
//!   `exp(-cost)`-weighted share of those regexes that accept it. [`Rerl::explain`] shows them.
//! - [`propose_queries`]: the interactive setting's query proposal (appendix B.5).
//! - [`degree_of_match`]: a dense, shaped score from a regex's DFA.
//! - [`act`]: acting from a regex: the cheapest feasible trajectory of a gridworld that the regex
//!   accepts, with its route.
//!
//! ```
//! use rerl_reward::{Labelled, Rerl, RerlConfig, RewardModel};
//! let data = [Labelled::new("WISG", true), Labelled::new("WIG", false)];
//! let mut rerl = Rerl::new(RerlConfig::default());
//! rerl.fit(&data)?;
//! assert!(rerl.score("WISG")? > rerl.score("WIG")?);
//! # Ok::<(), rerl_reward::RewardError>(())
//! ```
//!
//! **Architecture Invariant:** no I/O; depends on `rerl-lang`, `rerl-synth`, `rerl-envs` only.
//! Every model is usable as `Box<dyn RewardModel>`.

mod act;
mod model;
mod query;
mod rerl;

pub use act::{act, Plan};
pub use model::{Labelled, RewardError, RewardModel, ScoreKind};
pub use query::propose_queries;
pub use rerl::{degree_of_match, posterior_weights, Explanation, Rerl, RerlConfig};
