//! Low-level planning: the shortest action sequence that carries out an interaction sequence.
//!
//! The agent interacts with an object from a neighbouring cell while facing it (like MiniGrid's
//! pickup), with [`ObjectKind::interaction`]: `PickUp` removes wood, iron, gems and featured
//! objects; `Toggle` uses the station, which stays. Every object still on the grid, the target
//! included, is an obstacle. Each action costs one step.
//!
//! [`plan`] is an A* search over `(agent pose, interactions done, objects removed)`, so it also
//! chooses *which* wood or which `01C` to take when there are several, and where to stand for
//! each: its route is a shortest one for the whole sequence, not a chain of greedy legs.
//!
//! [`legs`] serves callers that search their own product graph (acting from a regex: a Dijkstra
//! over `(objects removed, agent pose, DFA state)`): from a pose, the cost of every way to
//! interact next with one given object.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, VecDeque};

use serde::{Deserialize, Serialize};

use crate::grid::{Action, AgentState, Grid, ObjectKind, ObjectSet, Position};
use crate::EnvError;

/// A planned route: the actions from the start pose and what they do.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Route {
    /// The pose the route starts from.
    pub start: AgentState,
    /// The actions, in order.
    pub actions: Vec<Action>,
    /// The pose after each action (`states.len() == actions.len()`).
    pub states: Vec<AgentState>,
    /// The object (index into [`Grid::objects`]) of each interaction, in order.
    pub interactions: Vec<usize>,
}

impl Route {
    /// The route's length in steps (actions).
    pub fn steps(&self) -> usize {
        self.actions.len()
    }

    /// The cells the agent occupies, in order, starting with the start cell; a cell appears once
    /// per visit (turning and interacting do not repeat it).
    pub fn cells(&self) -> Vec<Position> {
        let mut cells = vec![self.start.pos];
        for s in &self.states {
            if cells.last() != Some(&s.pos) {
                cells.push(s.pos);
            }
        }
        cells
    }

    /// The pose at the end of the route.
    pub fn end(&self) -> AgentState {
        self.states.last().copied().unwrap_or(self.start)
    }
}

/// One way to interact next with an object: walk to `end`, then interact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Leg {
    /// The object interacted with.
    pub object: usize,
    /// The pose the agent interacts from (and is in afterwards).
    pub end: AgentState,
    /// Steps: the walk plus the one interaction action.
    pub cost: usize,
}

/// A search node of [`plan`]: pose, interactions done, objects removed.
type Node = (AgentState, usize, ObjectSet);

/// The shortest route from the grid's agent pose that interacts with objects of `sequence`'s
/// kinds in order. Objects already collected in `grid` stay collected.
///
/// Fails with [`EnvError::Unreachable`] (naming the furthest interaction any route reaches) when
/// no route exists: the kinds run out, or the objects left are walled in.
///
/// ```
/// use rerl_envs::{plan, AgentState, Direction, Grid, Object, ObjectKind, Position};
/// let wood = Object { kind: ObjectKind::Wood, pos: Position::new(1, 3) };
/// let station = Object { kind: ObjectKind::Station, pos: Position::new(4, 1) };
/// let start = AgentState { pos: Position::new(1, 1), dir: Direction::Right };
/// let grid = Grid::new(vec![wood, station], start)?;
/// let route = plan(&grid, &[ObjectKind::Station, ObjectKind::Wood])?;
/// // forward, forward, toggle; then right, forward, forward, right, forward, pickup.
/// assert_eq!(route.interactions, vec![1, 0]);
/// assert_eq!(route.steps(), 3 + 6);
/// # Ok::<(), rerl_envs::EnvError>(())
/// ```
pub fn plan(grid: &Grid, sequence: &[ObjectKind]) -> Result<Route, EnvError> {
    let candidates: Vec<Vec<usize>> = sequence
        .iter()
        .map(|&k| {
            let objects = grid.objects().iter().enumerate();
            objects.filter(|(_, o)| o.kind == k).map(|(i, _)| i).collect()
        })
        .collect();
    search(grid, &candidates).map_err(|furthest| EnvError::Unreachable {
        trajectory: sequence.iter().map(|k| k.code()).collect(),
        step: furthest,
        symbol: sequence.get(furthest).map(|k| k.code()).unwrap_or_default(),
    })
}

/// The shortest route from the grid's agent pose that interacts with object `object` (an index
/// into [`Grid::objects`]) and with no other: every other object still there is an obstacle, even
/// one of the same kind. `None` when the object is out of range, already removed, or cannot be
/// reached. Walking to one given object is what an "object action" of an agent does.
///
/// ```
/// use rerl_envs::{plan_to, AgentState, Direction, Grid, Object, ObjectKind, Position};
/// let near = Object { kind: ObjectKind::Wood, pos: Position::new(3, 1) };
/// let far = Object { kind: ObjectKind::Wood, pos: Position::new(6, 1) };
/// let start = AgentState { pos: Position::new(1, 1), dir: Direction::Right };
/// let grid = Grid::new(vec![near, far], start)?;
/// let route = plan_to(&grid, 1).expect("around the nearer wood");
/// assert_eq!(route.interactions, vec![1]);
/// assert!(route.steps() > plan_to(&grid, 0).unwrap().steps());
/// # Ok::<(), rerl_envs::EnvError>(())
/// ```
pub fn plan_to(grid: &Grid, object: usize) -> Option<Route> {
    if object >= grid.objects().len() || grid.removed().contains(object) {
        return None;
    }
    search(grid, &[vec![object]]).ok()
}

/// A* from the grid's agent pose for a route whose `k`-th interaction is with one of the objects
/// `candidates[k]`; on failure, the furthest interaction any route reached.
fn search(grid: &Grid, candidates: &[Vec<usize>]) -> Result<Route, usize> {
    let start: Node = (grid.agent(), 0, grid.removed());
    let goal = candidates.len();
    // Admissible: each remaining interaction takes one action, and before the next one the agent
    // must walk next to a remaining candidate (each step moves at most one cell).
    let heuristic = |&(a, k, removed): &Node| -> Option<usize> {
        if k == goal {
            return Some(0);
        }
        let walk = candidates[k]
            .iter()
            .filter(|&&o| !removed.contains(o))
            .map(|&o| grid.objects()[o].pos.manhattan(a.pos).saturating_sub(1))
            .min()?;
        Some(walk + goal - k)
    };

    // Ties: lower f, then lower h (deeper), then first pushed; all deterministic.
    let mut open = BinaryHeap::new();
    let mut best: HashMap<Node, usize> = HashMap::new();
    let mut parent: HashMap<Node, (Node, Action, Option<usize>)> = HashMap::new();
    let mut pushed = 0usize;
    let mut furthest = 0;
    if let Some(h) = heuristic(&start) {
        best.insert(start, 0);
        open.push(Reverse((h, h, pushed, 0usize, start)));
    }
    while let Some(Reverse((_, _, _, g, node))) = open.pop() {
        if best.get(&node).is_some_and(|&b| b < g) {
            continue;
        }
        if node.1 == goal {
            return Ok(reconstruct(grid.agent(), node, &parent));
        }
        for (action, next, event) in successors(grid, node, candidates) {
            let g2 = g + 1;
            furthest = furthest.max(next.1);
            if best.get(&next).is_some_and(|&b| b <= g2) {
                continue;
            }
            let Some(h) = heuristic(&next) else {
                continue;
            };
            best.insert(next, g2);
            parent.insert(next, (node, action, event));
            pushed += 1;
            open.push(Reverse((g2 + h, h, pushed, g2, next)));
        }
    }
    Err(furthest)
}

/// The moves out of a node: turn left, turn right, forward into a free cell, and the next
/// interaction when the object in front is one of its candidates.
fn successors(
    grid: &Grid,
    (agent, k, removed): Node,
    candidates: &[Vec<usize>],
) -> Vec<(Action, Node, Option<usize>)> {
    let mut out = Vec::with_capacity(4);
    if let Some(front) = agent.front() {
        if let Some(o) = grid.object_at_given(front, removed) {
            if candidates.get(k).is_some_and(|c| c.contains(&o)) {
                let kind = grid.objects()[o].kind;
                let removed = if kind.is_consumed() {
                    removed.with(o)
                } else {
                    removed
                };
                out.push((kind.interaction(), (agent, k + 1, removed), Some(o)));
            }
        } else if grid.is_free_given(front, removed) {
            let moved = AgentState { pos: front, ..agent };
            out.push((Action::Forward, (moved, k, removed), None));
        }
    }
    for (action, dir) in [
        (Action::TurnLeft, agent.dir.left()),
        (Action::TurnRight, agent.dir.right()),
    ] {
        out.push((action, (AgentState { dir, ..agent }, k, removed), None));
    }
    out
}

fn reconstruct(
    start: AgentState,
    mut node: Node,
    parent: &HashMap<Node, (Node, Action, Option<usize>)>,
) -> Route {
    let mut actions = Vec::new();
    let mut states = Vec::new();
    let mut interactions = Vec::new();
    while let Some(&(prev, action, event)) = parent.get(&node) {
        actions.push(action);
        states.push(node.0);
        interactions.extend(event);
        node = prev;
    }
    actions.reverse();
    states.reverse();
    interactions.reverse();
    Route {
        start,
        actions,
        states,
        interactions,
    }
}

/// Every way to interact next with `object`, starting from pose `from` with the objects of
/// `removed` gone: one [`Leg`] per pose that interacts with it (a free neighbour, facing it) and
/// that the agent can reach, cheapest first (ties by pose). Empty when `object` is removed, out
/// of range, or walled in.
///
/// Steps cost one each, so this is a breadth-first search over poses. The pose after a leg is
/// `leg.end`; the objects removed afterwards are `removed.with(object)` when the object's kind
/// [`is_consumed`](ObjectKind::is_consumed), else `removed`.
pub fn legs(grid: &Grid, from: AgentState, removed: ObjectSet, object: usize) -> Vec<Leg> {
    let targets = grid.approaches(object, removed);
    if targets.is_empty() {
        return Vec::new();
    }
    let dist = pose_distances(grid, from, removed);
    let mut out: Vec<Leg> = targets
        .into_iter()
        .filter_map(|end| {
            let d = dist.get(&end)?;
            Some(Leg {
                object,
                end,
                cost: d + 1,
            })
        })
        .collect();
    out.sort_by_key(|l| (l.cost, l.end));
    out
}

/// The cheapest [`Leg`]'s cost: steps from `from` to interacting with `object`, if possible.
pub fn step_cost(grid: &Grid, from: AgentState, removed: ObjectSet, object: usize) -> Option<usize> {
    legs(grid, from, removed, object).first().map(|l| l.cost)
}

/// Breadth-first distances from `from` to every reachable pose, with `removed` objects gone.
fn pose_distances(grid: &Grid, from: AgentState, removed: ObjectSet) -> HashMap<AgentState, usize> {
    let mut dist = HashMap::from([(from, 0usize)]);
    let mut queue = VecDeque::from([from]);
    while let Some(a) = queue.pop_front() {
        let d = dist[&a];
        let mut next = vec![
            AgentState {
                dir: a.dir.left(),
                ..a
            },
            AgentState {
                dir: a.dir.right(),
                ..a
            },
        ];
        if let Some(front) = a.front().filter(|&p| grid.is_free_given(p, removed)) {
            next.push(AgentState { pos: front, ..a });
        }
        for b in next {
            dist.entry(b).or_insert_with(|| {
                queue.push_back(b);
                d + 1
            });
        }
    }
    dist
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Direction, Object};
    use ObjectKind::{Gem, Iron, Station, Wood};

    fn start(x: usize, y: usize, dir: Direction) -> AgentState {
        AgentState {
            pos: Position::new(x, y),
            dir,
        }
    }

    /// A grid with `objects` (kind, x, y) and the agent at `agent`.
    fn grid(objects: &[(ObjectKind, usize, usize)], agent: AgentState) -> Grid {
        let objects = objects
            .iter()
            .map(|&(kind, x, y)| Object {
                kind,
                pos: Position::new(x, y),
            })
            .collect();
        Grid::new(objects, agent).unwrap()
    }

    #[test]
    fn empty_sequence_is_empty_route() {
        let g = grid(&[], start(3, 3, Direction::Up));
        let r = plan(&g, &[]).unwrap();
        assert_eq!(r.steps(), 0);
        assert_eq!(r.cells(), vec![Position::new(3, 3)]);
    }

    #[test]
    fn picks_the_nearer_duplicate_and_reuses_the_station() {
        let g = grid(
            &[(Wood, 10, 1), (Wood, 3, 1), (Station, 1, 2)],
            start(1, 1, Direction::Right),
        );
        let r = plan(&g, &[Wood, Station, Station]).unwrap();
        assert_eq!(r.interactions, vec![1, 2, 2]);
        // forward, pickup, right, forward to (2, 2), right (facing the station), toggle, toggle.
        assert_eq!(r.steps(), 7);
        assert_eq!(r.actions[1], Action::PickUp);
        assert_eq!(r.actions[5..], [Action::Toggle, Action::Toggle]);
    }

    #[test]
    fn collected_objects_no_longer_block() {
        // The gem sits in the corner behind a wood: the wood must go first.
        let g = grid(
            &[(Gem, 1, 1), (Wood, 2, 1), (Wood, 1, 2)],
            start(5, 5, Direction::Left),
        );
        let e = plan(&g, &[Gem]).unwrap_err();
        assert!(matches!(e, EnvError::Unreachable { step: 0, ref symbol, .. } if symbol == "G"));
        let r = plan(&g, &[Wood, Gem]).unwrap();
        assert_eq!(r.interactions.len(), 2);
        assert_eq!(r.interactions[1], 0);
    }

    #[test]
    fn running_out_names_the_step() {
        let g = grid(&[(Iron, 4, 4)], start(1, 1, Direction::Up));
        let e = plan(&g, &[Iron, Iron]).unwrap_err();
        assert_eq!(
            e,
            EnvError::Unreachable {
                trajectory: "II".into(),
                step: 1,
                symbol: "I".into()
            }
        );
    }

    #[test]
    fn legs_list_every_side_cheapest_first() {
        let g = grid(&[(Gem, 5, 5)], start(5, 3, Direction::Down));
        let ls = legs(&g, g.agent(), ObjectSet::EMPTY, 0);
        assert_eq!(ls.len(), 4);
        assert_eq!(ls[0].cost, 2, "forward then pickup");
        assert_eq!(ls[0].end, start(5, 4, Direction::Down));
        assert!(ls.windows(2).all(|w| w[0].cost <= w[1].cost));
        assert_eq!(step_cost(&g, g.agent(), ObjectSet::EMPTY, 0), Some(2));
        assert_eq!(step_cost(&g, g.agent(), ObjectSet::EMPTY.with(0), 0), None);
    }

    #[test]
    fn plan_to_takes_the_given_object_and_only_it() {
        // Two woods in a row: the far one is reached around the near one, never through it.
        let g = grid(&[(Wood, 3, 1), (Wood, 6, 1)], start(1, 1, Direction::Right));
        let near = plan_to(&g, 0).unwrap();
        assert_eq!((near.interactions.clone(), near.steps()), (vec![0], 2));
        let far = plan_to(&g, 1).unwrap();
        assert_eq!(far.interactions, vec![1]);
        // right, forward to (1, 2), left, five forwards to (6, 2), left (facing it), pickup.
        assert_eq!(far.steps(), 10);
        assert!(far.cells().iter().all(|&c| c != Position::new(3, 1)));
        assert_eq!(plan_to(&g, 2), None, "out of range");
        let mut taken = g.clone();
        for &a in &near.actions {
            taken.step(a);
        }
        assert_eq!(plan_to(&taken, 0), None, "already collected");
    }
}
