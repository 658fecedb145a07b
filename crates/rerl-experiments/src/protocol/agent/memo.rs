//! An environment that remembers its legs: the agent acts in the same environments after every
//! fit of a run.

use std::cell::RefCell;
use std::collections::HashMap;

use rerl_envs::{AgentState, EnvError, Grid, GridWorld, Leg, Object, ObjectKind, ObjectSet, Route, World};
use rerl_lang::Alphabet;

/// A [`World`] whose [`GridWorld::legs`] are computed once per `(pose, removed, object)`. The
/// agent's search asks for the legs of every node it expands, each a breadth-first search over
/// the grid, and a refinement run searches the same environments after every fit; remembering
/// them changes no answer (a leg is a function of its arguments), only the time.
pub(crate) struct Memo {
    world: World,
    legs: RefCell<HashMap<(AgentState, ObjectSet, usize), Vec<Leg>>>,
}

impl Memo {
    pub(crate) fn new(world: World) -> Memo {
        Memo {
            world,
            legs: RefCell::new(HashMap::new()),
        }
    }
}

impl GridWorld for Memo {
    fn alphabet(&self) -> Alphabet {
        self.world.alphabet()
    }

    fn grid(&self) -> &Grid {
        self.world.grid()
    }

    fn tokens(&self, trajectory: &str) -> Result<Vec<ObjectKind>, EnvError> {
        self.world.tokens(trajectory)
    }

    fn trajectories(&self) -> Vec<String> {
        self.world.trajectories()
    }

    fn trajectory_count(&self) -> u128 {
        self.world.trajectory_count()
    }

    fn is_feasible(&self, trajectory: &str) -> bool {
        self.world.is_feasible(trajectory)
    }

    fn route(&self, trajectory: &str) -> Result<Route, EnvError> {
        self.world.route(trajectory)
    }

    fn objects(&self) -> &[Object] {
        self.world.objects()
    }

    fn legs(&self, from: AgentState, removed: ObjectSet, object: usize) -> Vec<Leg> {
        self.legs
            .borrow_mut()
            .entry((from, removed, object))
            .or_insert_with(|| self.world.legs(from, removed, object))
            .clone()
    }

    fn step_cost(&self, from: AgentState, removed: ObjectSet, object: usize) -> Option<usize> {
        self.legs(from, removed, object).first().map(|l| l.cost)
    }
}

#[cfg(test)]
mod tests {
    use rerl_envs::WorldKind;
    use rerl_lang::Regex;

    use super::*;

    #[test]
    fn acting_in_the_memo_is_acting_in_the_world() {
        for (kind, regex) in [
            (WorldKind::Crafting, "(WI|IW)SGG*"),
            (WorldKind::Crafting, "ISW*S"),
            (WorldKind::Collection, "(01(B|C))*"),
        ] {
            for seed in 0..4 {
                let world = World::sample(kind, seed).unwrap();
                let memo = Memo::new(world.clone());
                let regex = Regex::parse(regex, &world.alphabet()).unwrap();
                let direct = rerl_reward::act(&world, &regex).unwrap();
                // Twice: the second search reads the remembered legs.
                assert_eq!(rerl_reward::act(&memo, &regex).unwrap(), direct);
                assert_eq!(rerl_reward::act(&memo, &regex).unwrap(), direct);
                assert!(!memo.legs.borrow().is_empty() || direct.is_none());
            }
        }
    }
}
