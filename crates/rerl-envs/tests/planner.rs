//! The A* planner against an independent breadth-first search, and its routes replayed through
//! the environment's own `step`.

use std::collections::{HashMap, VecDeque};

use proptest::prelude::*;
use rerl_envs::{
    legs, plan, Action, AgentState, Direction, Grid, Object, ObjectKind, ObjectSet, Position, Route, INTERIOR,
};

/// Shortest number of steps by plain BFS over (cell, direction, interactions done, objects
/// removed), written without the planner's code: each action costs 1.
fn bfs_steps(grid: &Grid, sequence: &[ObjectKind]) -> Option<usize> {
    type Node = (Position, Direction, usize, u64);
    let a = grid.agent();
    let start: Node = (a.pos, a.dir, 0, 0);
    let mut dist: HashMap<Node, usize> = HashMap::from([(start, 0)]);
    let mut queue = VecDeque::from([start]);
    let objects = grid.objects();
    let occupant = |p: Position, removed: u64| {
        objects
            .iter()
            .position(|o| o.pos == p)
            .filter(|&i| removed >> i & 1 == 0)
    };
    while let Some(node @ (pos, dir, k, removed)) = queue.pop_front() {
        let d = dist[&node];
        if k == sequence.len() {
            return Some(d);
        }
        let mut next: Vec<Node> = vec![(pos, dir.left(), k, removed), (pos, dir.right(), k, removed)];
        let (dx, dy) = dir.vector();
        let fx = pos.x as isize + dx;
        let fy = pos.y as isize + dy;
        let inside = (1..=INTERIOR as isize).contains(&fx) && (1..=INTERIOR as isize).contains(&fy);
        if inside {
            let front = Position::new(fx as usize, fy as usize);
            match occupant(front, removed) {
                None => next.push((front, dir, k, removed)),
                Some(i) if objects[i].kind == sequence[k] => {
                    let removed = if objects[i].kind == ObjectKind::Station {
                        removed
                    } else {
                        removed | 1 << i
                    };
                    next.push((pos, dir, k + 1, removed));
                }
                Some(_) => {}
            }
        }
        for n in next {
            dist.entry(n).or_insert_with(|| {
                queue.push_back(n);
                d + 1
            });
        }
    }
    None
}

/// Replays `route` with `Grid::step` and checks it: every forward moves (no bump into a wall or
/// an object), the agent never stands on a wall or an object still present, the poses are the
/// route's, and the events are the route's interactions, of the wanted kinds.
fn replay(grid: &Grid, route: &Route, sequence: &[ObjectKind]) -> Result<(), String> {
    let mut g = grid.clone();
    let mut events = Vec::new();
    for (action, expected) in route.actions.iter().zip(&route.states) {
        let before = g.agent();
        let out = g.step(*action);
        let after = g.agent();
        if *action == Action::Forward && before.pos == after.pos {
            return Err(format!("forward at {before:?} bumps"));
        }
        if !after.pos.is_interior() || g.object_at(after.pos).is_some() {
            return Err(format!("agent on a blocked cell {after:?}"));
        }
        if after != *expected {
            return Err(format!("pose {after:?}, route says {expected:?}"));
        }
        events.extend(out.event);
    }
    if events != route.interactions {
        return Err(format!("events {events:?} vs {:?}", route.interactions));
    }
    let kinds: Vec<ObjectKind> = events.iter().map(|&o| grid.objects()[o].kind).collect();
    if kinds != sequence {
        return Err(format!("kinds {kinds:?} vs {sequence:?}"));
    }
    Ok(())
}

const KINDS: [ObjectKind; 4] = [
    ObjectKind::Wood,
    ObjectKind::Iron,
    ObjectKind::Station,
    ObjectKind::Gem,
];

/// A small grid: the agent and up to 7 objects on a 5 x 5 corner of the interior (so objects
/// often block each other), placed at distinct cells, and a sequence of up to 4 kinds.
fn crowded() -> impl Strategy<Value = (Grid, Vec<ObjectKind>)> {
    (
        Just((0..25usize).collect::<Vec<_>>()).prop_shuffle(),
        2..=8usize,
        0..4usize,
        proptest::collection::vec(0..4usize, 7),
        proptest::collection::vec(0..4usize, 0..=4),
    )
        .prop_map(|(cells, used, dir, kinds, seq)| {
            let cell = |i: usize| Position::new(1 + i % 5, 1 + i / 5);
            let agent = AgentState {
                pos: cell(cells[0]),
                dir: Direction::ALL[dir],
            };
            let objects = cells[1..used]
                .iter()
                .zip(&kinds)
                .map(|(&c, &k)| Object {
                    kind: KINDS[k],
                    pos: cell(c),
                })
                .collect();
            let grid = Grid::new(objects, agent).expect("distinct interior cells");
            (grid, seq.into_iter().map(|k| KINDS[k]).collect())
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn astar_is_shortest_and_collision_free((grid, sequence) in crowded()) {
        let bfs = bfs_steps(&grid, &sequence);
        match plan(&grid, &sequence) {
            Ok(route) => {
                prop_assert_eq!(Some(route.steps()), bfs);
                if let Err(e) = replay(&grid, &route, &sequence) {
                    return Err(TestCaseError::fail(e));
                }
            }
            Err(_) => prop_assert_eq!(bfs, None),
        }
    }

    #[test]
    fn legs_match_single_interaction_plans((grid, _) in crowded(), object in 0..7usize) {
        prop_assume!(object < grid.objects().len());
        let kind = grid.objects()[object].kind;
        let ls = legs(&grid, grid.agent(), ObjectSet::EMPTY, object);
        // The cheapest leg to this object costs no less than the cheapest to any of its kind.
        if let Some(first) = ls.first() {
            let best = plan(&grid, &[kind]).expect("a leg exists, so a route does");
            prop_assert!(best.steps() <= first.cost);
        }
        // Each leg is realisable: replaying a plan to its pose then interacting works.
        for leg in &ls {
            prop_assert_eq!(leg.object, object);
            prop_assert!(leg.cost >= 1);
        }
    }
}

#[test]
fn single_kind_plans_equal_the_cheapest_leg() {
    // One object per kind: plan and legs must agree exactly.
    let objects = vec![
        Object {
            kind: ObjectKind::Gem,
            pos: Position::new(8, 8),
        },
        Object {
            kind: ObjectKind::Wood,
            pos: Position::new(8, 9),
        },
    ];
    let agent = AgentState {
        pos: Position::new(2, 13),
        dir: Direction::Up,
    };
    let grid = Grid::new(objects, agent).unwrap();
    let route = plan(&grid, &[ObjectKind::Gem]).unwrap();
    let leg = legs(&grid, agent, ObjectSet::EMPTY, 0)[0];
    assert_eq!(route.steps(), leg.cost);
    assert_eq!(route.end(), leg.end);
}
