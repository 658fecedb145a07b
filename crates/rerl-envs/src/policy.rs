//! The [`Policy`] trait: how a chef chooses its action in [`Overcooked`](crate::Overcooked).

use rand::RngCore;

use crate::overcooked::{Action, Overcooked, OvercookedState};

/// What a chef acts on: the world, its state, and which chef (0 or 1) is to act.
#[derive(Debug, Clone, Copy)]
pub struct Turn<'a> {
    /// The world.
    pub env: &'a Overcooked,
    /// The state the chef acts in.
    pub state: &'a OvercookedState,
    /// Which chef acts (0 or 1).
    pub chef: usize,
}

/// A chef's decision rule. Both chefs of a rollout each have one.
///
/// Contract: `act` sees the whole state (it is fully inspectable, and
/// [`Overcooked::features`] turns it into a fixed-length vector for learned policies), returns
/// one of the six actions for chef `turn.chef`, and draws randomness only from `rng`, so a
/// rollout with a seeded `rng` is reproducible.
pub trait Policy {
    /// The action of chef `turn.chef` in `turn.state`.
    fn act(&mut self, turn: Turn<'_>, rng: &mut dyn RngCore) -> Action;
}
