//! # rerl-envs: environments
//!
//! The crafting world, featured object collection, Overcooked and the contextual bandit.
//!
//! **Architecture Invariant:** depends only on `rerl-lang` among rerl crates.

mod error;

pub use error::EnvError;
