//! Acting from a regex: the cheapest feasible trajectory that the regex accepts.
//!
//! The paper notes (appendix B.4) that RERL can obtain a policy by interpreting the inferred
//! regex. Here that is exact: a Dijkstra search over the product of the regex's DFA with the
//! environment's interaction graph. A node is `(objects removed, agent pose, DFA state, uses of
//! non-consumed objects)`; an edge is one [`Leg`](rerl_envs::Leg) (walk to an object and
//! interact, its cost in grid steps from the planner) followed by the object's symbols through
//! the DFA. The first accepting node popped is a cheapest accepted trajectory; its route is then
//! re-planned with [`GridWorld::route`], which must cost the same.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use rerl_envs::{AgentState, GridWorld, ObjectSet, Route};
use rerl_lang::{Dfa, Regex};

use crate::RewardError;

/// A trajectory chosen by [`act`] and the route that carries it out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// The interaction string, accepted by the regex and feasible in the environment.
    pub trajectory: String,
    /// The shortest route for it.
    pub route: Route,
}

impl Plan {
    /// Steps of the route.
    pub fn steps(&self) -> usize {
        self.route.steps()
    }
}

type Key = (ObjectSet, AgentState, usize, usize);

/// Best known cost of each node, with its predecessor and the object used to reach it.
type Settled = HashMap<Key, (usize, Option<(Key, usize)>)>;

/// The trajectory of `world` that `regex` accepts and that is cheapest to carry out in grid
/// steps, with its route; `Ok(None)` when the regex accepts no feasible non-empty trajectory.
///
/// ```
/// use rerl_envs::{Crafting, GridWorld};
/// use rerl_lang::Regex;
/// let world = Crafting::with_counts(2, 1, 1, 3)?;
/// let regex = Regex::parse("(WI|IW)SGG*", &world.alphabet())?;
/// let plan = rerl_reward::act(&world, &regex)?.expect("a pickaxe can be built");
/// assert!(plan.trajectory == "WISG" || plan.trajectory == "IWSG");
/// assert!(world.is_feasible(&plan.trajectory));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn act(world: &dyn GridWorld, regex: &Regex) -> Result<Option<Plan>, RewardError> {
    let alphabet = world.alphabet();
    let dfa = regex.compile(&alphabet).map_err(|e| RewardError::Act {
        reason: e.to_string(),
    })?;
    let Some((trajectory, cost)) = cheapest_accepted(world, &dfa) else {
        return Ok(None);
    };
    let route = world.route(&trajectory).map_err(|e| RewardError::Act {
        reason: e.to_string(),
    })?;
    debug_assert_eq!(
        route.steps(),
        cost,
        "planner and product search disagree on {trajectory:?}"
    );
    Ok(Some(Plan { trajectory, route }))
}

/// The Dijkstra over the product graph: the cheapest accepted feasible trajectory and its cost.
fn cheapest_accepted(world: &dyn GridWorld, dfa: &Dfa) -> Option<(String, usize)> {
    let objects = world.objects();
    let codes: Vec<String> = objects.iter().map(|o| o.kind.code()).collect();
    let start: Key = (world.grid().removed(), world.grid().agent(), dfa.start(), 0);
    let mut best: Settled = HashMap::from([(start, (0, None))]);
    let mut heap = BinaryHeap::from([Reverse((0usize, 0u64, start))]);
    let mut order = 0u64; // FIFO tie-break keeps the search deterministic.
    let trajectory_of = |best: &Settled, mut key: Key| {
        let mut used = Vec::new();
        while let Some((prev, object)) = best[&key].1 {
            used.push(object);
            key = prev;
        }
        used.iter().rev().map(|&o| codes[o].as_str()).collect::<String>()
    };
    while let Some(Reverse((cost, _, key))) = heap.pop() {
        if best.get(&key).is_some_and(|&(c, _)| c < cost) {
            continue;
        }
        let (removed, pose, q, reuses) = key;
        if key != start && dfa.is_accepting(q) {
            return Some((trajectory_of(&best, key), cost));
        }
        let prefix = trajectory_of(&best, key);
        for (o, object) in objects.iter().enumerate() {
            if removed.contains(o) {
                continue;
            }
            // Walk the object's symbols through the DFA; prune dead states early.
            let Some(q2) = codes[o].chars().try_fold(q, |s, c| dfa.next(s, c)) else {
                continue;
            };
            if dfa.is_dead(q2) {
                continue;
            }
            let candidate = format!("{prefix}{}", codes[o]);
            if !world.is_feasible(&candidate) {
                continue;
            }
            let consumed = object.kind.is_consumed();
            let removed2 = if consumed { removed.with(o) } else { removed };
            let reuses2 = reuses + usize::from(!consumed);
            for leg in world.legs(pose, removed, o) {
                let key2: Key = (removed2, leg.end, q2, reuses2);
                let cost2 = cost + leg.cost;
                if best.get(&key2).is_none_or(|&(c, _)| cost2 < c) {
                    best.insert(key2, (cost2, Some((key, o))));
                    order += 1;
                    heap.push(Reverse((cost2, order, key2)));
                }
            }
        }
    }
    None
}
