//! The [`Policy`] trait: how a chef chooses its action in [`Overcooked`](crate::Overcooked).

use rand::RngCore;

use crate::overcooked::{Action, Overcooked, OvercookedState};

/// A chef's decision rule. Both chefs of a rollout each have one.
///
/// Contract: `act` sees the whole state (it is fully inspectable, and
/// [`Overcooked::features`] turns it into a fixed-length vector for learned policies), returns
/// one of the six actions for chef `chef` (0 or 1), and draws randomness only from `rng`, so a
/// rollout with a seeded `rng` is reproducible.
pub trait Policy {
    /// The action of chef `chef` in `state`.
    fn act(
        &mut self,
        env: &Overcooked,
        state: &OvercookedState,
        chef: usize,
        rng: &mut dyn RngCore,
    ) -> Action;
}
