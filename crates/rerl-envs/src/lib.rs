//! # rerl-envs: environments
//!
//! The crafting world, featured object collection, Overcooked and the contextual bandit.
//!
//! **Architecture Invariant:** depends only on `rerl-lang` among rerl crates.

mod collection;
mod crafting;
mod demos;
mod error;
mod grid;
pub mod overcooked;
mod plan;
mod policy;
pub mod render;
mod tasks;

pub use collection::{collection_alphabet, Collection, OBJECTS};
pub use crafting::{crafting_alphabet, Counts, Crafting, DEFAULT_STATION_VISITS};
pub use demos::{sample_demos, sample_demos_in, select_demos, Demo, Demos, MAX_ENV_TRIES};
pub use error::EnvError;
pub use grid::{
    Action, AgentState, Direction, Features, Grid, GridWorld, Object, ObjectKind, ObjectSet, Position,
    StepOutcome, World, WorldKind, INTERIOR, LAYOUT_TRIES, MAX_OBJECTS, SIZE,
};
pub use overcooked::{Overcooked, OvercookedState};
pub use plan::{legs, plan, step_cost, Leg, Route};
pub use policy::Policy;
pub use tasks::{Task, TaskSet, TASKS};
