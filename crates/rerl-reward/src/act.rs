//! Acting from a reward: the trajectory that an agent maximising it takes.
//!
//! The paper notes (appendix B.4) that RERL can obtain a policy by interpreting the inferred
//! regex. Here that is exact: a Dijkstra search over the product of the regex's DFA (any
//! [`Automaton`]) with the environment's interaction graph. A node is `(objects removed, agent
//! pose, automaton state, uses of non-consumed objects)`; an edge is one
//! [`Leg`](rerl_envs::Leg) (walk to an object and interact, its cost in grid steps from the
//! planner) followed by the object's symbols through the automaton. Nodes are ordered by
//! `(steps, trajectory string)`, so the first accepting node popped is the cheapest accepted
//! trajectory, and among equally cheap ones the least string; its route is then re-planned with
//! [`GridWorld::route`], which must cost the same.
//!
//! Ordering by the string as well as the cost is sound: every edge costs at least one step, and
//! two paths that reach the same node have removed the same objects and used the station as
//! often, so their strings have equal length and the order of two such strings is kept by any
//! common extension.
//!
//! [`act_scored`] is the same agent for a model without an automaton: of every trajectory of the
//! environment, the best-scoring, ties by fewest steps, then by the string. [`act_model`] picks
//! the one that applies.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use rerl_envs::{AgentState, GridWorld, ObjectSet, Route};
use rerl_lang::Regex;

use crate::{Automaton, RewardError, RewardModel, ScoreKind, Table};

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

/// Most trajectories [`act_scored`] scores (the largest paper environment has 7364).
pub const MAX_SCORED_TRAJECTORIES: u128 = 2_000_000;

/// The trajectory of `world` that `regex` accepts and that is cheapest to carry out in grid
/// steps, the least string among equally cheap ones, with its route; `Ok(None)` when the regex
/// accepts no feasible non-empty trajectory.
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
    let dfa = regex.compile(&world.alphabet()).map_err(|e| RewardError::Act {
        reason: e.to_string(),
    })?;
    act_automaton(world, &dfa)
}

/// [`act`] for any [`Automaton`]: the cheapest feasible non-empty trajectory it accepts (ties by
/// the string), with its route. Symbols the automaton does not read reject.
pub fn act_automaton(world: &dyn GridWorld, automaton: &dyn Automaton) -> Result<Option<Plan>, RewardError> {
    let Some((trajectory, cost)) = cheapest_accepted(world, automaton) else {
        return Ok(None);
    };
    let route = route(world, &trajectory)?;
    debug_assert_eq!(
        route.steps(),
        cost,
        "planner and product search disagree on {trajectory:?}"
    );
    Ok(Some(Plan { trajectory, route }))
}

/// The trajectory that an agent maximising `model`'s reward takes in `world`: with the model's
/// [`automaton`](RewardModel::automaton), [`act_automaton`]; otherwise [`act_scored`].
///
/// ```
/// use rerl_envs::Crafting;
/// use rerl_reward::{act_model, act_scored, Labelled, Rerl, RerlConfig, RewardModel};
/// let world = Crafting::with_counts(1, 1, 1, 0)?;
/// let mut model = Rerl::new(RerlConfig { alphabet: Some(rerl_envs::crafting_alphabet()), ..RerlConfig::default() });
/// model.fit(&[Labelled::new("WISG", true), Labelled::new("WIG", false)])?;
/// let plan = act_model(&world, &model)?.expect("the demonstration is feasible here");
/// // The exact search and the scan of every trajectory agree.
/// assert_eq!(Some(plan), act_scored(&world, &model)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn act_model<M: RewardModel + ?Sized>(
    world: &dyn GridWorld,
    model: &M,
) -> Result<Option<Plan>, RewardError> {
    match model.automaton() {
        // The table marks the dead states, which a learned DFA may not report: the search then
        // prunes them (what it finds is the same).
        Some(automaton) => act_automaton(world, &Table::of(automaton, &world.alphabet())),
        None => act_scored(world, model),
    }
}

/// The best-scoring trajectory of `world` under `model`, ties by fewest steps, then by the
/// string, found by scoring every trajectory. `Ok(None)` when the environment has none, or when
/// the model's scores are probabilities and every trajectory scores 0 (it rewards nothing here).
/// An environment with more than [`MAX_SCORED_TRAJECTORIES`] is an error.
pub fn act_scored<M: RewardModel + ?Sized>(
    world: &dyn GridWorld,
    model: &M,
) -> Result<Option<Plan>, RewardError> {
    let count = world.trajectory_count();
    if count > MAX_SCORED_TRAJECTORIES {
        return Err(RewardError::Act {
            reason: format!(
                "the environment has {count} trajectories, more than the {MAX_SCORED_TRAJECTORIES} \
                 that acting by scores enumerates"
            ),
        });
    }
    let mut trajectories = world.trajectories();
    // Some rules list a string once per visiting order; the agent needs each string once.
    trajectories.sort();
    trajectories.dedup();
    let refs: Vec<&str> = trajectories.iter().map(String::as_str).collect();
    let scores = model.score_all(&refs)?;
    let Some(best) = scores.iter().copied().filter(|s| !s.is_nan()).reduce(f64::max) else {
        return Ok(None);
    };
    if model.score_kind() == ScoreKind::Probability && best <= 0.0 {
        return Ok(None);
    }
    let mut chosen: Option<Plan> = None;
    // `trajectories` is sorted, so the first of the fewest steps is the least string.
    for (trajectory, _) in trajectories.iter().zip(&scores).filter(|(_, &s)| s == best) {
        let route = route(world, trajectory)?;
        if chosen.as_ref().is_none_or(|c| route.steps() < c.steps()) {
            chosen = Some(Plan {
                trajectory: trajectory.clone(),
                route,
            });
        }
    }
    Ok(chosen)
}

fn route(world: &dyn GridWorld, trajectory: &str) -> Result<Route, RewardError> {
    world.route(trajectory).map_err(|e| RewardError::Act {
        reason: e.to_string(),
    })
}

/// The Dijkstra over the product graph: the least `(cost, string)` accepted feasible trajectory.
fn cheapest_accepted(world: &dyn GridWorld, automaton: &dyn Automaton) -> Option<(String, usize)> {
    let objects = world.objects();
    let codes: Vec<String> = objects.iter().map(|o| o.kind.code()).collect();
    let start: Key = (world.grid().removed(), world.grid().agent(), automaton.start(), 0);
    let mut best: HashMap<Key, (usize, String)> = HashMap::from([(start, (0, String::new()))]);
    let mut heap = BinaryHeap::from([Reverse((0usize, String::new(), start))]);
    while let Some(Reverse((cost, prefix, key))) = heap.pop() {
        if best
            .get(&key)
            .is_some_and(|(c, s)| (*c, s.as_str()) < (cost, prefix.as_str()))
        {
            continue;
        }
        let (removed, pose, q, reuses) = key;
        if key != start && automaton.is_accepting(q) {
            return Some((prefix, cost));
        }
        for (o, object) in objects.iter().enumerate() {
            if removed.contains(o) {
                continue;
            }
            // Walk the object's symbols through the automaton; prune dead states early.
            let Some(q2) = codes[o].chars().try_fold(q, |s, c| automaton.next(s, c)) else {
                continue;
            };
            if automaton.is_dead(q2) {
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
                let better = best
                    .get(&key2)
                    .is_none_or(|(c, s)| (cost2, candidate.as_str()) < (*c, s.as_str()));
                if better {
                    best.insert(key2, (cost2, candidate.clone()));
                    heap.push(Reverse((cost2, candidate.clone(), key2)));
                }
            }
        }
    }
    None
}
