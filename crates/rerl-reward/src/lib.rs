//! # rerl-reward: reward models
//!
//! The [`RewardModel`] trait every model implements, and RERL itself.
//!
//! **Architecture Invariant:** no I/O; depends on `rerl-lang`, `rerl-synth`, `rerl-envs`.

mod model;

pub use model::{Labelled, RewardError, RewardModel, ScoreKind};
