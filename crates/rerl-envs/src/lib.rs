//! # rerl-envs: environments
//!
//! The worlds that demonstrations come from: the two gridworlds of section 3.1 (crafting and
//! featured object collection), Overcooked (section 3.2) and the contextual bandit (appendix A).
//! Each turns behaviour into *strings over a task alphabet*, the form in which the regexes of
//! `rerl-lang` judge it.
//!
//! ## Gridworlds
//!
//! A [`Grid`] is a MiniGrid-style 17 x 17 grid with outer walls, at most one [`Object`] per cell
//! and an agent ([`AgentState`]: cell and [`Direction`]) that takes MiniGrid's seven [`Action`]s
//! through [`Grid::step`]. Two worlds build seeded random grids on it:
//!
//! - [`Crafting`] (alphabet `WISG`): one station, one or two each of wood, iron, gem. The station
//!   stays when used; at most [`DEFAULT_STATION_VISITS`] visits per trajectory, and two
//!   consecutive visits count.
//! - [`Collection`] (alphabet `01BC`): five objects drawn with replacement from the eight
//!   [`Features`] kinds, each written as a 3-character code such as `01C`.
//!
//! Where the paper can be read more than one way, the reading is an option with this crate's
//! choice as its `Default` ([`WorldOptions`]: [`CraftingOptions`] with the station visits and
//! the [`GemRule`], [`CollectionOptions`] with the number of objects and the
//! [`TrajectoryRule`]; [`DemoOptions`] adds whether environments without a positive are
//! redrawn, [`Resample`]). All are serde structs that reject unknown fields, for protocol files.
//!
//! Both implement [`GridWorld`]: [`trajectories`](GridWorld::trajectories) enumerates every
//! distinct interaction string (NOTES.md section 3), [`route`](GridWorld::route) plans the
//! shortest low-level [`Route`] that carries a string out (A*, [`plan`]), and
//! [`legs`](GridWorld::legs) exposes the interaction graph for callers that search it themselves
//! (acting from a regex in `rerl-reward`). [`World`] holds either world, picked by [`WorldKind`].
//! The tasks of Tables 3 and 5 are data ([`TASKS`], [`Task`]); [`sample_demos`] draws labelled
//! demonstrations exactly as appendix B.4 says; [`render`] draws grids and routes as ASCII and,
//! with the default cargo feature `render`, PNG.
//!
//! ```
//! use rerl_envs::{sample_demos, Collection, Crafting, GridWorld, Task};
//! // Appendix B.4's check: five copies of one object give five trajectories.
//! let five = Collection::with_objects(&["01C"; 5], 0)?;
//! assert_eq!(five.trajectories().len(), 5);
//!
//! let env = Crafting::with_counts(1, 1, 1, 3)?;
//! let pickaxe = Task::get("c5")?; // (WI|IW)SGG*
//! let good: Vec<String> = env.trajectories().into_iter().filter(|t| pickaxe.label(t)).collect();
//! assert_eq!(good, ["WISG", "IWSG"]);
//! let route = env.route(&good[0])?;
//! assert_eq!(route.interactions.len(), 4);
//!
//! let demos = sample_demos(pickaxe, 3, 42)?; // N = 3 per label, topped up as B.4 says
//! assert_eq!(demos.demos.len(), 6);
//! # Ok::<(), rerl_envs::EnvError>(())
//! ```
//!
//! ## Overcooked and the bandit
//!
//! [`overcooked`] simulates the Overcooked-AI rules with the old dynamics on parsed layouts and
//! reports each chef's interaction events (`O P D S`); agents implement [`Policy`]. `bandit`
//! is the contextual bandit whose arms are the regexes of Table 1.
//!
//! ## Layers
//!
//! Above `rerl-lang` (alphabets, regexes, DFAs), beside `rerl-synth`; `rerl-reward` and the
//! binaries use it. Randomness is always a `u64` seed into `ChaCha8Rng`.
//!
//! **Architecture Invariant:** depends only on `rerl-lang` among rerl crates, and does no I/O
//! except where asked to (PNG files, Overcooked trial records).

pub mod bandit;
mod bounded;
mod collection;
mod crafting;
mod demos;
mod error;
mod grid;
mod gridworld;
pub mod overcooked;
mod plan;
mod policy;
pub mod render;
mod tasks;
mod world;

pub use collection::{collection_alphabet, Collection, CollectionOptions, TrajectoryRule, OBJECTS};
pub use crafting::{crafting_alphabet, Counts, Crafting, CraftingOptions, GemRule, DEFAULT_STATION_VISITS};
pub use demos::{
    sample_demos, sample_demos_in, sample_demos_with, sample_labelled, select_demos, Demo, DemoOptions,
    Demos, Resample, MAX_ENV_TRIES,
};
pub use error::EnvError;
pub use grid::{
    Action, AgentState, Direction, Features, Grid, Object, ObjectKind, ObjectSet, Position, StepOutcome,
    INTERIOR, LAYOUT_TRIES, MAX_OBJECTS, SIZE,
};
pub use gridworld::GridWorld;
pub use overcooked::{Overcooked, OvercookedState};
pub use plan::{legs, plan, plan_to, step_cost, Leg, Route};
pub use policy::{Policy, Turn};
pub use tasks::{Task, TaskSet, TASKS};
pub use world::{World, WorldKind, WorldOptions};
