//! Scripted chefs: uniformly random, greedy (shortest paths over position and orientation), and
//! greedy with random actions mixed in.

use std::collections::VecDeque;

use rand::{Rng, RngCore};

use super::layout::{Direction, Pos, Tile};
use super::sim::{Action, Chef, Item, Overcooked, OvercookedState};
use crate::{Policy, Turn};

/// Picks each of the six actions with probability 1/6.
#[derive(Debug, Clone, Copy, Default)]
pub struct RandomAgent;

impl Policy for RandomAgent {
    fn act(&mut self, _: Turn<'_>, rng: &mut dyn RngCore) -> Action {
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
    /// Stand at this cooking pot (index) with a dish and take the soup once it is ready.
    PlateSoup(usize),
    /// Bring the held soup to a serving window.
    Serve,
    /// Put the held item on an empty counter.
    PutDown,
    /// Put the held item on an empty counter the partner can reach, for it to carry on (kitchens
    /// split in two, such as forced_coordination).
    HandOver,
    /// Nothing useful to do: stay, or step aside if in the partner's way.
    Idle,
}

/// The greedy heuristic chef. Both chefs of a greedy pair compute the same joint assignment of
/// tasks from the state ([`GreedyAgent::assign`]) and each carries out its own part, so they
/// split the work without talking: a dish for a pot that is cooking, onions until the pots are
/// (about to be) full, a dish for each other pot with onions, plate when ready, serve. Items
/// left on counters are collected before new ones are fetched; in a kitchen split by counters
/// (forced_coordination) a chef that cannot reach where its item goes hands it over on a
/// counter the partner can reach.
///
/// Moves follow breadth-first shortest paths over (position, orientation). Deadlocks are avoided
/// by right of way: the chef with the more urgent task (serve, plate, fill, dish, onion; then the
/// shorter plan; then chef 1) goes its shortest way; the other plans around the leader's cell
/// and next cell, and steps off the leader's route when standing on it (in a dead end: ahead of
/// the leader, or, when it works at the dead end's far end, it takes the lead). Interacting and
/// turning never collide, so a chef that needs no step does its work whatever its rank. A chef
/// walled in waits, now and then trying a random step.
#[derive(Debug, Clone, Copy, Default)]
pub struct GreedyAgent;

impl GreedyAgent {
    /// The tasks of both chefs in `state`.
    pub fn assign(env: &Overcooked, state: &OvercookedState) -> [Task; 2] {
        let layout = env.layout();
        let regions = [region(env, state.chefs[0].pos), region(env, state.chefs[1].pos)];
        let open_pots: Vec<Pos> = open_pots(env, state);
        let serve = layout.positions_of(Tile::Serve);
        let mut tasks = [Task::Idle; 2];
        let mut free = Vec::new();
        for (i, chef) in state.chefs.iter().enumerate() {
            let (mine, theirs) = (&regions[i], &regions[1 - i]);
            // Work I cannot finish myself goes to the partner over a counter, if it can.
            let finish = |goal: &[Pos], task: Task| {
                if can_face(env, mine, goal) {
                    task
                } else if can_face(env, theirs, goal) {
                    Task::HandOver
                } else {
                    Task::PutDown
                }
            };
            tasks[i] = match chef.held {
                Some(Item::Onion) if !open_pots.is_empty() => finish(&open_pots, Task::FillPot),
                // A dish holder waits away from a pot that is still filling (it would block it).
                Some(Item::Dish) => match best_pot(env, state) {
                    Some(p) if state.pots[p].ticks.is_some() => {
                        finish(&[layout.pots()[p]], Task::PlateSoup(p))
                    }
                    // Holding a dish I could never use would keep my hands from onions.
                    _ => finish(layout.pots(), Task::Idle),
                },
                Some(Item::Soup) => finish(&serve, Task::Serve),
                Some(_) => Task::PutDown,
                None => {
                    free.push(i);
                    Task::Idle
                }
            };
        }
        let count = |item| {
            let held = state.chefs.iter().filter(|c| c.held == Some(item)).count();
            let lying = state.counters.iter().filter(|c| **c == Some(item)).count();
            (held, lying)
        };
        let (onions_held, onions_lying) = count(Item::Onion);
        let (dishes_held, dishes_lying) = count(Item::Dish);
        let missing: usize = state
            .pots
            .iter()
            .filter(|p| !p.is_full())
            .map(|p| usize::from(3 - p.onions))
            .sum();
        let onions = missing.saturating_sub(onions_held);
        let started = state.pots.iter().filter(|p| p.onions > 0).count();
        let dishes = started.saturating_sub(dishes_held);
        // Dishes for pots already cooking come before onions, the rest after; items lying on
        // counters are collected before new ones are fetched.
        let cooking = state.pots.iter().filter(|p| p.ticks.is_some()).count();
        let urgent = dishes.min(cooking.saturating_sub(dishes_held));
        let counter_soups = state.counters.iter().filter(|c| **c == Some(Item::Soup)).count();
        let wanted = std::iter::repeat_n(Task::FetchSoup, counter_soups)
            .chain(std::iter::repeat_n(Task::FetchDish, urgent))
            .chain(std::iter::repeat_n(Task::FetchOnion, onions))
            .chain(std::iter::repeat_n(Task::FetchDish, dishes - urgent));
        let mut lying = [onions_lying, dishes_lying];
        for task in wanted {
            if free.is_empty() {
                break;
            }
            // A counter item counts as one fetched already: only a chef that can use it (its
            // targets include that counter) may take this task, to collect it.
            let collect = match task {
                Task::FetchOnion => &mut lying[0],
                Task::FetchDish => &mut lying[1],
                _ => &mut 0,
            };
            let collecting = *collect > 0;
            *collect = collect.saturating_sub(1);
            // The free chef closest to the task takes it (ties: lower index).
            let best = free
                .iter()
                .enumerate()
                .filter_map(|(k, &i)| {
                    let goal = targets(env, state, task, i);
                    let usable = !collecting || goal.iter().any(|&t| state.counter(layout, t).is_some());
                    if !usable {
                        return None;
                    }
                    plan(env, state.chefs[i], &goal, None).map(|(_, d)| (d, k))
                })
                .min();
            let Some((_, k)) = best else { continue };
            tasks[free.remove(k)] = task;
        }
        tasks
    }
}

/// The floor cells reachable from `from`, chefs ignored.
fn region(env: &Overcooked, from: Pos) -> Vec<bool> {
    let layout = env.layout();
    let mut seen = vec![false; layout.cells()];
    let mut queue = VecDeque::new();
    if let Some(i) = layout.index(from) {
        seen[i] = true;
        queue.push_back(from);
    }
    while let Some(p) = queue.pop_front() {
        for d in Direction::ALL {
            let q = p.step(d);
            if let (true, Some(i)) = (layout.is_floor(q), layout.index(q)) {
                if !seen[i] {
                    seen[i] = true;
                    queue.push_back(q);
                }
            }
        }
    }
    seen
}

/// Whether a chef moving within `region` can face one of `targets`.
fn can_face(env: &Overcooked, region: &[bool], targets: &[Pos]) -> bool {
    let layout = env.layout();
    targets.iter().any(|&t| {
        Direction::ALL.iter().any(|&d| {
            layout
                .index(t.step(d))
                .is_some_and(|i| region.get(i) == Some(&true))
        })
    })
}

/// The pots that are not full.
fn open_pots(env: &Overcooked, state: &OvercookedState) -> Vec<Pos> {
    env.layout()
        .pots()
        .iter()
        .zip(&state.pots)
        .filter(|(_, p)| !p.is_full())
        .map(|(&pos, _)| pos)
        .collect()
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

/// The tiles chef `chef` must face to carry out `task`. Items on counters are fetched only by a
/// chef that can use them (reach an open pot, a pot, a serving window); the other one takes new
/// ones from the dispensers and hands them over.
fn targets(env: &Overcooked, state: &OvercookedState, task: Task, chef: usize) -> Vec<Pos> {
    let layout = env.layout();
    let counters_with = |item: Option<Item>| {
        layout
            .positions_of(Tile::Counter)
            .into_iter()
            .filter(|&p| state.counter(layout, p) == item)
            .collect::<Vec<_>>()
    };
    let mine = || region(env, state.chefs[chef].pos);
    match task {
        Task::FetchOnion => {
            let mut t = layout.positions_of(Tile::OnionDispenser);
            if can_face(env, &mine(), &open_pots(env, state)) {
                t.extend(counters_with(Some(Item::Onion)));
            }
            t
        }
        Task::FetchDish => {
            let mut t = layout.positions_of(Tile::DishDispenser);
            if can_face(env, &mine(), layout.pots()) {
                t.extend(counters_with(Some(Item::Dish)));
            }
            t
        }
        Task::FetchSoup => {
            if can_face(env, &mine(), &layout.positions_of(Tile::Serve)) {
                counters_with(Some(Item::Soup))
            } else {
                Vec::new()
            }
        }
        Task::FillPot => open_pots(env, state),
        Task::PlateSoup(i) => layout.pots().get(i).copied().into_iter().collect(),
        Task::Serve => layout.positions_of(Tile::Serve),
        Task::PutDown => counters_with(None),
        Task::HandOver => {
            let theirs = region(env, state.chefs[1 - chef].pos);
            counters_with(None)
                .into_iter()
                .filter(|&c| can_face(env, &theirs, &[c]))
                .collect()
        }
        Task::Idle => Vec::new(),
    }
}

/// A shortest plan: its first action, its length in actions (the final interact included), and
/// the cells it passes through after the start, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Plan {
    first: Action,
    len: u32,
    cells: Vec<Pos>,
}

/// Breadth-first search over (position, orientation) from `chef` to a state facing one of
/// `targets`, with the `blocked` cells treated as walls.
fn plan_path(env: &Overcooked, chef: Chef, targets: &[Pos], blocked: &[Pos]) -> Option<Plan> {
    let layout = env.layout();
    if targets.is_empty() {
        return None;
    }
    if targets.contains(&chef.faced()) {
        return Some(Plan {
            first: Action::Interact,
            len: 1,
            cells: Vec::new(),
        });
    }
    let key = |pos: Pos, dir: Direction| layout.index(pos).map(|i| i * 4 + dir.index());
    // parent[k] = (previous key, direction moved); the start is its own parent.
    let mut parent: Vec<Option<(usize, Direction)>> = vec![None; layout.cells() * 4];
    let start = key(chef.pos, chef.facing)?;
    parent[start] = Some((start, chef.facing));
    let mut queue = VecDeque::from([(chef.pos, chef.facing, start)]);
    while let Some((pos, _, k0)) = queue.pop_front() {
        for d in Direction::ALL {
            let next = pos.step(d);
            let next_pos = if layout.is_floor(next) && !blocked.contains(&next) {
                next
            } else {
                pos
            };
            let k = key(next_pos, d)?;
            if parent[k].is_some() {
                continue;
            }
            parent[k] = Some((k0, d));
            if targets.contains(&next_pos.step(d)) {
                let mut moves = Vec::new();
                let mut at = k;
                while at != start {
                    let (prev, dir) = parent[at]?;
                    moves.push((layout.pos_of(at / 4), dir));
                    at = prev;
                }
                moves.reverse();
                let first = Action::toward(moves.first()?.1);
                let len = moves.len() as u32 + 1;
                let mut cells: Vec<Pos> = moves.into_iter().map(|(p, _)| p).collect();
                cells.dedup();
                cells.retain(|&p| p != chef.pos);
                return Some(Plan { first, len, cells });
            }
            queue.push_back((next_pos, d, k));
        }
    }
    None
}

/// The first action and length of a shortest plan to face one of `targets`, with `blocked` as a
/// wall (see [`plan_path`]).
pub(crate) fn plan(
    env: &Overcooked,
    chef: Chef,
    targets: &[Pos],
    blocked: Option<Pos>,
) -> Option<(Action, u32)> {
    let blocked: Vec<Pos> = blocked.into_iter().collect();
    plan_path(env, chef, targets, &blocked).map(|p| (p.first, p.len))
}

/// How urgent a task is for right of way (smaller goes first).
fn rank(task: Task) -> u8 {
    match task {
        Task::Serve => 0,
        Task::PlateSoup(_) => 1,
        Task::FillPot => 2,
        Task::FetchDish => 3,
        Task::FetchOnion => 4,
        Task::FetchSoup => 5,
        Task::PutDown | Task::HandOver => 6,
        Task::Idle => 7,
    }
}

/// The plan of the chef with right of way: its shortest plan, avoiding the other chef's cell
/// only when that costs nothing (so the plan does not flip as the other chef moves).
fn leader_plan(env: &Overcooked, state: &OvercookedState, task: Task, chef: usize) -> Option<Plan> {
    let me = state.chefs[chef];
    let other = state.chefs[1 - chef];
    let goal = targets(env, state, task, chef);
    let direct = plan_path(env, me, &goal, &[])?;
    match plan_path(env, me, &goal, &[other.pos]) {
        Some(around) if around.len <= direct.len => Some(around),
        _ => Some(direct),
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
    fn act(&mut self, Turn { env, state, chef }: Turn<'_>, rng: &mut dyn RngCore) -> Action {
        let tasks = GreedyAgent::assign(env, state);
        let other = 1 - chef;
        let me = state.chefs[chef];
        let them = state.chefs[other];
        let dist = |c: usize| {
            plan(env, state.chefs[c], &targets(env, state, tasks[c], c), None).map_or(u32::MAX, |p| p.1)
        };
        let floor_neighbours = |at: Pos, avoid: &[Pos]| -> Vec<Direction> {
            Direction::ALL
                .into_iter()
                .filter(|&d| env.layout().is_floor(at.step(d)) && !avoid.contains(&at.step(d)))
                .collect()
        };
        // The leader's start and every cell its plan passes.
        let route_of = |c: usize| -> Vec<Pos> {
            let mut route = vec![state.chefs[c].pos];
            if tasks[c] != Task::Idle {
                if let Some(p) = leader_plan(env, state, tasks[c], c) {
                    route.extend(p.cells);
                }
            }
            route
        };
        let mut leads = (rank(tasks[chef]), dist(chef), chef) < (rank(tasks[other]), dist(other), other);
        // A working follower at the far end of a dead end on the leader's route cannot give way:
        // it takes the lead instead, and the other chef steps aside.
        let follower = if leads { other } else { chef };
        let route = route_of(1 - follower);
        let at = state.chefs[follower].pos;
        if tasks[follower] != Task::Idle
            && route.last() == Some(&at)
            && route.len() > 1
            && floor_neighbours(at, &route).is_empty()
        {
            leads = !leads;
        }
        if leads {
            return leader_plan(env, state, tasks[chef], chef).map_or(Action::Stay, |p| p.first);
        }
        // Work that needs no step (an interact, a turn) never collides: do it.
        if let Some((action, _)) = plan(env, me, &targets(env, state, tasks[chef], chef), None) {
            if next_cell(env, me, action) == me.pos && action != Action::Stay {
                return action;
            }
        }
        // Give way: if I stand on the leader's route (its start and every cell it will pass), I
        // step off it, or, in a dead end, ahead of the leader; otherwise I plan around its cell
        // and its next cell.
        let route = route_of(other);
        if route[1..].contains(&me.pos) {
            let free = floor_neighbours(me.pos, &route);
            if !free.is_empty() {
                return Action::toward(free[rng.random_range(0..free.len())]);
            }
            let here = route.iter().position(|&p| p == me.pos).unwrap_or(0);
            let ahead = route.get(here + 1).copied();
            return Direction::ALL
                .into_iter()
                .find(|&d| Some(me.pos.step(d)) == ahead)
                .map_or(Action::Stay, Action::toward);
        }
        if tasks[chef] == Task::Idle {
            return Action::Stay;
        }
        let goal = targets(env, state, tasks[chef], chef);
        let next = route.get(1).copied();
        let blocked: Vec<Pos> = [Some(them.pos), next].into_iter().flatten().collect();
        match plan_path(env, me, &goal, &blocked) {
            Some(p) => p.first,
            // Walled in by the leader for now: wait, now and then trying a random step.
            None if rng.random_bool(0.2) => Action::ALL[rng.random_range(0..4)],
            None => Action::Stay,
        }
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
    fn act(&mut self, turn: Turn<'_>, rng: &mut dyn RngCore) -> Action {
        if rng.random_bool(self.epsilon) {
            RandomAgent.act(turn, rng)
        } else {
            GreedyAgent.act(turn, rng)
        }
    }
}
