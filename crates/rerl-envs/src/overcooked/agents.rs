//! Scripted chefs: uniformly random, greedy (shortest paths over position and orientation), and
//! greedy with random actions mixed in.

use std::collections::VecDeque;

use rand::{Rng, RngCore};

use super::layout::{Direction, Pos, Tile};
use super::sim::{Action, Chef, Item, Overcooked, OvercookedState};
use crate::Policy;

/// Picks each of the six actions with probability 1/6.
#[derive(Debug, Clone, Copy, Default)]
pub struct RandomAgent;

impl Policy for RandomAgent {
    fn act(&mut self, _: &Overcooked, _: &OvercookedState, _: usize, rng: &mut dyn RngCore) -> Action {
        Action::ALL[rng.random_range(0..Action::ALL.len())]
    }
}

/// What a greedy chef is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Task {
    /// Fetch an onion (dispenser, or one left on a counter).
    FetchOnion,
    /// Fetch a dish (dispenser, or one left on a counter).
    FetchDish,
    /// Pick up a plated soup left on a counter.
    FetchSoup,
    /// Put the held onion into a pot that is not full.
    FillPot,
    /// Stand at this pot (index) with a dish and take the soup once it is ready.
    PlateSoup(usize),
    /// Bring the held soup to a serving window.
    Serve,
    /// Put the held item on an empty counter.
    PutDown,
    /// Nothing useful to do: stay, or step aside if in the partner's way.
    Idle,
}

/// The greedy heuristic chef. Both chefs of a greedy pair compute the same joint assignment of
/// tasks from the state ([`GreedyAgent::assign`]) and each carries out its own part, so they
/// split the work without talking: onions until the pots are (about to be) full, one dish per
/// pot that has onions, plate when ready, serve.
///
/// Moves follow a breadth-first shortest path over (position, orientation) that treats the
/// partner's cell as a wall; when the partner blocks every route, the chef plans through it and,
/// if the next step would bump into the partner, takes a random move instead (this breaks the
/// symmetric standoffs of narrow kitchens). An idle chef steps aside when it blocks the
/// partner's every route.
#[derive(Debug, Clone, Copy, Default)]
pub struct GreedyAgent;

impl GreedyAgent {
    /// The tasks of both chefs in `state`.
    pub fn assign(env: &Overcooked, state: &OvercookedState) -> [Task; 2] {
        let cook = env.cook_time();
        let mut tasks = [Task::Idle; 2];
        let mut free = Vec::new();
        for (i, chef) in state.chefs.iter().enumerate() {
            tasks[i] = match chef.held {
                Some(Item::Onion) if state.pots.iter().any(|p| !p.is_full()) => Task::FillPot,
                Some(Item::Dish) => match best_pot(env, state) {
                    Some(p) => Task::PlateSoup(p),
                    None => Task::Idle,
                },
                Some(Item::Soup) => Task::Serve,
                Some(_) => Task::PutDown,
                None => {
                    free.push(i);
                    Task::Idle
                }
            };
        }
        let held = |item| state.chefs.iter().filter(|c| c.held == Some(item)).count();
        let missing: usize = state
            .pots
            .iter()
            .filter(|p| !p.is_full())
            .map(|p| usize::from(3 - p.onions))
            .sum();
        let onions = missing.saturating_sub(held(Item::Onion));
        let started = state
            .pots
            .iter()
            .filter(|p| p.onions > 0 || p.is_ready(cook))
            .count();
        let dishes = started.saturating_sub(held(Item::Dish));
        let counter_soups = state.counters.iter().filter(|c| **c == Some(Item::Soup)).count();
        let wanted = std::iter::repeat_n(Task::FetchSoup, counter_soups)
            .chain(std::iter::repeat_n(Task::FetchOnion, onions))
            .chain(std::iter::repeat_n(Task::FetchDish, dishes));
        for task in wanted {
            if free.is_empty() {
                break;
            }
            let targets = targets(env, state, task);
            // The free chef closest to the task takes it (ties: lower index).
            let (k, _) = free
                .iter()
                .enumerate()
                .map(|(k, &i)| {
                    (
                        k,
                        plan(env, state.chefs[i], &targets, None).map_or(u32::MAX, |(_, d)| d),
                    )
                })
                .min_by_key(|&(k, d)| (d, k))
                .unwrap_or((0, 0));
            tasks[free.remove(k)] = task;
        }
        tasks
    }
}

/// The pot a dish holder should wait at: ready first, then the one cooked longest, then the
/// fullest; `None` when every pot is empty.
fn best_pot(env: &Overcooked, state: &OvercookedState) -> Option<usize> {
    let cook = env.cook_time();
    (0..state.pots.len())
        .filter(|&i| state.pots[i].onions > 0)
        .max_by_key(|&i| {
            let p = state.pots[i];
            (p.is_ready(cook), p.ticks, p.onions, std::cmp::Reverse(i))
        })
}

/// The tiles a chef must face to carry out `task`.
fn targets(env: &Overcooked, state: &OvercookedState, task: Task) -> Vec<Pos> {
    let layout = env.layout();
    let counters_with = |item: Option<Item>| {
        layout
            .positions_of(Tile::Counter)
            .into_iter()
            .filter(|&p| state.counter(layout, p) == item)
            .collect::<Vec<_>>()
    };
    match task {
        Task::FetchOnion => {
            let mut t = layout.positions_of(Tile::OnionDispenser);
            t.extend(counters_with(Some(Item::Onion)));
            t
        }
        Task::FetchDish => {
            let mut t = layout.positions_of(Tile::DishDispenser);
            t.extend(counters_with(Some(Item::Dish)));
            t
        }
        Task::FetchSoup => counters_with(Some(Item::Soup)),
        Task::FillPot => layout
            .pots()
            .iter()
            .zip(&state.pots)
            .filter(|(_, p)| !p.is_full())
            .map(|(&pos, _)| pos)
            .collect(),
        Task::PlateSoup(i) => layout.pots().get(i).copied().into_iter().collect(),
        Task::Serve => layout.positions_of(Tile::Serve),
        Task::PutDown => counters_with(None),
        Task::Idle => Vec::new(),
    }
}

/// Breadth-first search over (position, orientation) from `chef` to a state facing one of
/// `targets`, with `blocked` treated as a wall. Returns the first action (`Interact` when already
/// facing a target) and the number of actions including the final interact.
pub(crate) fn plan(
    env: &Overcooked,
    chef: Chef,
    targets: &[Pos],
    blocked: Option<Pos>,
) -> Option<(Action, u32)> {
    let layout = env.layout();
    if targets.is_empty() {
        return None;
    }
    if targets.contains(&chef.faced()) {
        return Some((Action::Interact, 1));
    }
    let key = |pos: Pos, dir: Direction| layout.index(pos).map(|i| i * 4 + dir.index());
    let mut first: Vec<Option<(Action, u32)>> = vec![None; layout.cells() * 4];
    let start = key(chef.pos, chef.facing)?;
    let mut queue = VecDeque::new();
    first[start] = Some((Action::Stay, 0));
    queue.push_back((chef.pos, chef.facing));
    while let Some((pos, dir)) = queue.pop_front() {
        let (first_action, dist) = first[key(pos, dir)?]?;
        for d in Direction::ALL {
            let next = pos.step(d);
            let next_pos = if layout.is_floor(next) && Some(next) != blocked {
                next
            } else {
                pos
            };
            let k = key(next_pos, d)?;
            if first[k].is_some() {
                continue;
            }
            let action = if dist == 0 {
                Action::toward(d)
            } else {
                first_action
            };
            first[k] = Some((action, dist + 1));
            if targets.contains(&next_pos.step(d)) {
                return Some((action, dist + 2));
            }
            queue.push_back((next_pos, d));
        }
    }
    None
}

/// The deterministic part of a greedy chef's choice: its planned action, the length of its plan
/// (`u32::MAX` when idle or stuck), and whether the plan runs through the partner's cell.
fn intent(env: &Overcooked, state: &OvercookedState, tasks: &[Task; 2], chef: usize) -> (Action, u32, bool) {
    let me = state.chefs[chef];
    let partner = state.chefs[1 - chef];
    if tasks[chef] == Task::Idle {
        return (Action::Stay, u32::MAX, false);
    }
    let mine = targets(env, state, tasks[chef]);
    if let Some((action, d)) = plan(env, me, &mine, Some(partner.pos)) {
        return (action, d, false);
    }
    match plan(env, me, &mine, None) {
        Some((action, d)) => (action, d, true),
        None => (Action::Stay, u32::MAX, false),
    }
}

/// Where `action` would take `chef`, ignoring the other chef.
fn next_cell(env: &Overcooked, chef: Chef, action: Action) -> Pos {
    match action.direction() {
        Some(d) if env.layout().is_floor(chef.pos.step(d)) => chef.pos.step(d),
        _ => chef.pos,
    }
}

impl Policy for GreedyAgent {
    fn act(
        &mut self,
        env: &Overcooked,
        state: &OvercookedState,
        chef: usize,
        rng: &mut dyn RngCore,
    ) -> Action {
        let tasks = GreedyAgent::assign(env, state);
        let me = state.chefs[chef];
        let partner = state.chefs[1 - chef];
        let random_move = |rng: &mut dyn RngCore| Action::ALL[rng.random_range(0..4)];
        if tasks[chef] == Task::Idle {
            let theirs = targets(env, state, tasks[1 - chef]);
            let blocked_by_me = !theirs.is_empty()
                && plan(env, partner, &theirs, Some(me.pos)).is_none()
                && plan(env, partner, &theirs, None).is_some();
            return if blocked_by_me {
                random_move(rng)
            } else {
                Action::Stay
            };
        }
        let (action, dist, _) = intent(env, state, &tasks, chef);
        let (their_action, their_dist, _) = intent(env, state, &tasks, 1 - chef);
        let mine = next_cell(env, me, action);
        let theirs = next_cell(env, partner, their_action);
        if mine == me.pos {
            return action;
        }
        // Moves that the collision rule would cancel: the chef closer to its goal goes first
        // (ties: chef 1), the other waits; standoffs where waiting cannot help get a random move.
        let i_go_first = (dist, chef) < (their_dist, 1 - chef);
        if mine == partner.pos && theirs == partner.pos {
            return if rng.random_bool(0.5) {
                random_move(rng)
            } else {
                Action::Stay
            };
        }
        if mine == partner.pos && theirs == me.pos {
            return if i_go_first { action } else { random_move(rng) };
        }
        if mine == theirs && !i_go_first {
            return Action::Stay;
        }
        action
    }
}

/// The greedy chef with probability `1 - epsilon`, a uniformly random action otherwise.
#[derive(Debug, Clone, Copy)]
pub struct NoisyGreedyAgent {
    /// Probability of a random action.
    pub epsilon: f64,
}

impl NoisyGreedyAgent {
    /// A noisy greedy chef; `epsilon` is clamped to `[0, 1]`.
    pub fn new(epsilon: f64) -> NoisyGreedyAgent {
        NoisyGreedyAgent {
            epsilon: epsilon.clamp(0.0, 1.0),
        }
    }
}

impl Policy for NoisyGreedyAgent {
    fn act(
        &mut self,
        env: &Overcooked,
        state: &OvercookedState,
        chef: usize,
        rng: &mut dyn RngCore,
    ) -> Action {
        if rng.random_bool(self.epsilon) {
            RandomAgent.act(env, state, chef, rng)
        } else {
            GreedyAgent.act(env, state, chef, rng)
        }
    }
}
