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
//!   accepts (equally cheap ones: the least string), with its route; [`act_model`] for any
//!   model: with its [`Automaton`] where [`RewardModel::automaton`] gives one, otherwise the
//!   best-scoring trajectory, ties by fewest steps, then by the string.
//! - [`refine`]: the demonstrator in the loop. The queries are the agent's own behaviour: in
//!   each of a fixed list of environments, the trajectory [`act_model`] takes; the first one not
//!   yet labelled is labelled by a [`Demonstrator`] and the model refitted, one label per refit,
//!   until every agent trajectory is labelled positive or the budget is spent. Where the model
//!   rewards nothing feasible the demonstrator is asked for a demonstration. The [`Refinement`]
//!   records every round and the [`RefineStop`]. With [`RefineOptions::show`] it shows the
//!   training environment and a few chosen from a pool by the first model's agent
//!   ([`choose_shown`]: where it would do nothing, then where it does something not yet seen).
//! - [`Unanimous`]: the alternative that needs no demonstrator: reward only what all of the K
//!   cheapest consistent regexes accept (its docs say when that helps and when it hurts).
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
mod automaton;
mod model;
mod query;
mod refine;
mod rerl;
mod table;
mod unanimous;

pub use act::{act, act_automaton, act_model, act_scored, Plan, MAX_SCORED_TRAJECTORIES};
pub use automaton::{dead_states, Automaton, Intersection};
pub use model::{Labelled, RewardError, RewardModel, ScoreKind};
pub use query::propose_queries;
pub use refine::{
    choose_shown, refine, Ask, Demonstrator, Query, RefineOptions, RefineStop, Refinement, RegexDemonstrator,
    Reply, Round, Snapshot,
};
pub use rerl::{degree_of_match, posterior_weights, Explanation, Rerl, RerlConfig};
pub use table::Table;
pub use unanimous::Unanimous;
