//! What the crafting and collection worlds have in common, as a trait over a [`Grid`].

use rerl_lang::Alphabet;

use crate::error::EnvError;
use crate::grid::{AgentState, Grid, Object, ObjectKind, ObjectSet};
use crate::plan::{legs, plan, step_cost, Leg, Route};

/// What the crafting and collection worlds have in common: a grid, an alphabet, trajectories as
/// strings over it, and routes that carry trajectories out.
///
/// # Acting from a regex
///
/// The interaction graph is exposed for callers that search it themselves, for instance a
/// Dijkstra over `(objects removed, agent pose, DFA state)` to find the cheapest trajectory a
/// regex accepts:
///
/// - start node: `(grid().removed(), grid().agent(), dfa.start)`;
/// - from `(removed, pose, q)`, for each object `o` of [`objects`](GridWorld::objects) not in
///   `removed` and each [`Leg`](crate::Leg) of [`legs(pose, removed, o)`](GridWorld::legs): an edge
///   of cost `leg.cost` to `(removed', leg.end, δ(q, code of o))`, where `removed'` adds `o` when
///   its kind [`is_consumed`](ObjectKind::is_consumed);
/// - goal: an accepting DFA state (a non-empty path).
///
/// The station is never consumed: a caller that wants only the enumerated trajectories of a
/// crafting world also counts station visits in its node. Costs are exact (steps), so the
/// cheapest goal is the shortest route of any accepted trajectory.
pub trait GridWorld {
    /// The task alphabet (`WISG` or `01BC`).
    fn alphabet(&self) -> Alphabet;

    /// The layout, with the agent at its start.
    fn grid(&self) -> &Grid;

    /// Reads `trajectory` as the kinds of the objects interacted with, checking that the
    /// environment allows it (symbols, counts); the failure names the position.
    fn tokens(&self, trajectory: &str) -> Result<Vec<ObjectKind>, EnvError>;

    /// Every trajectory of the environment, in a fixed order: each string once, except under
    /// [`TrajectoryRule::Orderings`](crate::TrajectoryRule::Orderings), which lists a string once
    /// per visiting order of the object instances.
    fn trajectories(&self) -> Vec<String>;

    /// How many [`trajectories`](GridWorld::trajectories) there are, counted without listing
    /// them (saturating at `u128::MAX`): check it before enumerating a large environment.
    fn trajectory_count(&self) -> u128;

    /// True when `trajectory` is one of [`trajectories`](GridWorld::trajectories).
    fn is_feasible(&self, trajectory: &str) -> bool {
        self.tokens(trajectory).is_ok()
    }

    /// The shortest route that carries `trajectory` out from the start.
    fn route(&self, trajectory: &str) -> Result<Route, EnvError> {
        plan(self.grid(), &self.tokens(trajectory)?)
    }

    /// The objects, with their cells; indices are the ones [`legs`](GridWorld::legs) takes.
    fn objects(&self) -> &[Object] {
        self.grid().objects()
    }

    /// Every way to interact next with `object` from `from`, with `removed` gone (see
    /// [`legs`](crate::legs)).
    fn legs(&self, from: AgentState, removed: ObjectSet, object: usize) -> Vec<Leg> {
        legs(self.grid(), from, removed, object)
    }

    /// The fewest steps from `from` to interacting with `object`, with `removed` gone.
    fn step_cost(&self, from: AgentState, removed: ObjectSet, object: usize) -> Option<usize> {
        step_cost(self.grid(), from, removed, object)
    }
}
