//! A MiniGrid-style grid: outer walls, at most one object per cell, one agent, seven actions.
//!
//! Coordinates follow MiniGrid: `x` is the column, `y` the row, `(0, 0)` the top-left wall cell,
//! and the directions are numbered right, down, left, up. The grid is [`SIZE`] x [`SIZE`] with
//! walls on the border, so the agent and the objects live on the 15 x 15 interior.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::EnvError;

/// Side of the grid, walls included (appendix B.2: 17 x 17).
pub const SIZE: usize = 17;

/// Side of the interior, the grid less its outer walls.
pub const INTERIOR: usize = SIZE - 2;

/// Most objects a grid holds: an [`ObjectSet`] is a 64-bit set.
pub const MAX_OBJECTS: usize = 64;

/// How many random layouts [`Grid::random`] tries before giving up.
pub const LAYOUT_TRIES: usize = 1000;

/// A cell of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Position {
    /// Column, 0 at the left wall.
    pub x: usize,
    /// Row, 0 at the top wall.
    pub y: usize,
}

impl Position {
    /// The cell at column `x`, row `y`.
    pub const fn new(x: usize, y: usize) -> Self {
        Position { x, y }
    }

    /// True for the 15 x 15 cells inside the outer walls.
    pub fn is_interior(self) -> bool {
        (1..=INTERIOR).contains(&self.x) && (1..=INTERIOR).contains(&self.y)
    }

    /// The neighbouring cell in direction `dir`, or `None` off the grid.
    pub fn neighbour(self, dir: Direction) -> Option<Position> {
        let (dx, dy) = dir.vector();
        let x = self.x.checked_add_signed(dx)?;
        let y = self.y.checked_add_signed(dy)?;
        (x < SIZE && y < SIZE).then_some(Position { x, y })
    }

    /// Manhattan distance.
    pub fn manhattan(self, other: Position) -> usize {
        self.x.abs_diff(other.x) + self.y.abs_diff(other.y)
    }
}

/// Where the agent faces, in MiniGrid's numbering (0 right, 1 down, 2 left, 3 up).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Direction {
    /// Towards larger `x`.
    Right,
    /// Towards larger `y`.
    Down,
    /// Towards smaller `x`.
    Left,
    /// Towards smaller `y`.
    Up,
}

impl Direction {
    /// The four directions, in MiniGrid's order.
    pub const ALL: [Direction; 4] = [Direction::Right, Direction::Down, Direction::Left, Direction::Up];

    /// The unit step `(dx, dy)`.
    pub fn vector(self) -> (isize, isize) {
        match self {
            Direction::Right => (1, 0),
            Direction::Down => (0, 1),
            Direction::Left => (-1, 0),
            Direction::Up => (0, -1),
        }
    }

    /// MiniGrid's direction number.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The direction after turning left (counter-clockwise on screen).
    pub fn left(self) -> Direction {
        Direction::ALL[(self.index() + 3) % 4]
    }

    /// The direction after turning right (clockwise on screen).
    pub fn right(self) -> Direction {
        Direction::ALL[(self.index() + 1) % 4]
    }

    /// The opposite direction.
    pub fn opposite(self) -> Direction {
        Direction::ALL[(self.index() + 2) % 4]
    }

    /// An arrow for the terminal: `>`, `v`, `<`, `^`.
    pub fn arrow(self) -> char {
        match self {
            Direction::Right => '>',
            Direction::Down => 'v',
            Direction::Left => '<',
            Direction::Up => '^',
        }
    }
}

/// The agent's pose: its cell and the direction it faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct AgentState {
    /// The agent's cell.
    pub pos: Position,
    /// The direction it faces.
    pub dir: Direction,
}

impl AgentState {
    /// The cell in front of the agent (interior agents always have one).
    pub fn front(self) -> Option<Position> {
        self.pos.neighbour(self.dir)
    }
}

/// MiniGrid's seven actions, in MiniGrid's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    /// Turn counter-clockwise.
    TurnLeft,
    /// Turn clockwise.
    TurnRight,
    /// Step into the cell in front when it is free.
    Forward,
    /// Collect the object in front (wood, iron, gem, a featured object).
    PickUp,
    /// MiniGrid's drop. Collected objects are consumed, so there is nothing to drop: a no-op.
    Drop,
    /// Use the object in front: the crafting station.
    Toggle,
    /// End the episode.
    Done,
}

impl Action {
    /// The seven actions, in MiniGrid's order.
    pub const ALL: [Action; 7] = [
        Action::TurnLeft,
        Action::TurnRight,
        Action::Forward,
        Action::PickUp,
        Action::Drop,
        Action::Toggle,
        Action::Done,
    ];

    /// MiniGrid's name for the action.
    pub fn name(self) -> &'static str {
        match self {
            Action::TurnLeft => "left",
            Action::TurnRight => "right",
            Action::Forward => "forward",
            Action::PickUp => "pickup",
            Action::Drop => "drop",
            Action::Toggle => "toggle",
            Action::Done => "done",
        }
    }
}

/// The three binary features of a featured-collection object (section 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Features {
    /// Size: `false` large (`0`), `true` small (`1`).
    pub small: bool,
    /// Colour: `false` red (`0`), `true` blue (`1`).
    pub blue: bool,
    /// Shape: `false` ball (`B`), `true` cube (`C`).
    pub cube: bool,
}

impl Features {
    /// The eight kinds, in code order `00B 00C 01B ... 11C`.
    pub const ALL: [Features; 8] = {
        let mut all = [Features {
            small: false,
            blue: false,
            cube: false,
        }; 8];
        let mut i = 0;
        while i < 8 {
            all[i] = Features {
                small: i & 4 != 0,
                blue: i & 2 != 0,
                cube: i & 1 != 0,
            };
            i += 1;
        }
        all
    };

    /// Reads a 3-character code such as `01C` (size, colour, shape).
    ///
    /// ```
    /// let f = rerl_envs::Features::parse("01C")?;
    /// assert!(!f.small && f.blue && f.cube);
    /// assert_eq!(f.code(), "01C");
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn parse(code: &str) -> Result<Features, EnvError> {
        let bad = |reason| EnvError::BadObjectCode {
            code: code.to_string(),
            reason,
        };
        let chars: Vec<char> = code.chars().collect();
        let [size, colour, shape] = chars[..] else {
            return Err(bad("an object code has 3 characters: size, colour, shape"));
        };
        let bit = |c, reason| match c {
            '0' => Ok(false),
            '1' => Ok(true),
            _ => Err(bad(reason)),
        };
        Ok(Features {
            small: bit(size, "size (1st character) is 0 large or 1 small")?,
            blue: bit(colour, "colour (2nd character) is 0 red or 1 blue")?,
            cube: match shape {
                'B' => false,
                'C' => true,
                _ => return Err(bad("shape (3rd character) is B ball or C cube")),
            },
        })
    }

    /// The 3-character code.
    pub fn code(self) -> String {
        let bit = |b| if b { '1' } else { '0' };
        let shape = if self.cube { 'C' } else { 'B' };
        [bit(self.small), bit(self.blue), shape].iter().collect()
    }

    /// Words for humans: `large blue cube`.
    pub fn describe(self) -> String {
        format!(
            "{} {} {}",
            if self.small { "small" } else { "large" },
            if self.blue { "blue" } else { "red" },
            if self.cube { "cube" } else { "ball" }
        )
    }
}

/// What an object is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ObjectKind {
    /// Crafting wood, `W`.
    Wood,
    /// Crafting iron, `I`.
    Iron,
    /// The crafting station, `S`: it stays and can be used again.
    Station,
    /// Crafting gem, `G`.
    Gem,
    /// A featured-collection object, coded by its three features.
    Item(Features),
}

impl ObjectKind {
    /// The object's code in trajectory strings: `W`, `I`, `S`, `G` or a 3-character feature code.
    pub fn code(self) -> String {
        match self {
            ObjectKind::Wood => "W".into(),
            ObjectKind::Iron => "I".into(),
            ObjectKind::Station => "S".into(),
            ObjectKind::Gem => "G".into(),
            ObjectKind::Item(f) => f.code(),
        }
    }

    /// True when interacting removes the object from the grid (everything but the station).
    pub fn is_consumed(self) -> bool {
        self != ObjectKind::Station
    }

    /// The action that interacts with this kind: `Toggle` for the station, `PickUp` otherwise.
    pub fn interaction(self) -> Action {
        if self.is_consumed() {
            Action::PickUp
        } else {
            Action::Toggle
        }
    }
}

/// An object and its cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Object {
    /// What it is.
    pub kind: ObjectKind,
    /// Where it lies.
    pub pos: Position,
}

/// A set of object indices (indices into [`Grid::objects`]), as a 64-bit mask.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ObjectSet(pub u64);

impl ObjectSet {
    /// The empty set.
    pub const EMPTY: ObjectSet = ObjectSet(0);

    /// True when `object` is in the set.
    pub fn contains(self, object: usize) -> bool {
        object < MAX_OBJECTS && self.0 >> object & 1 == 1
    }

    /// The set with `object` added (objects past [`MAX_OBJECTS`] are ignored).
    pub fn with(self, object: usize) -> ObjectSet {
        if object < MAX_OBJECTS {
            ObjectSet(self.0 | 1 << object)
        } else {
            self
        }
    }

    /// Number of members.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// True when the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The members, ascending.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..MAX_OBJECTS).filter(move |&i| self.contains(i))
    }
}

/// What one [`Grid::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepOutcome {
    /// The object interacted with (picked up or used), if any: one symbol of the trajectory.
    pub event: Option<usize>,
    /// True after [`Action::Done`].
    pub done: bool,
}

/// A grid with its objects and the agent: a small MiniGrid environment.
///
/// A `Grid` is both the layout of an environment (as built) and a running episode: [`Grid::step`]
/// moves the agent and removes the objects it collects. Clone it to simulate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    objects: Vec<Object>,
    /// Index of the object first placed on each cell, `[y][x]`.
    cell_object: [[Option<u8>; SIZE]; SIZE],
    removed: ObjectSet,
    agent: AgentState,
}

impl Grid {
    /// A grid with `objects` and the agent at `agent`; every cell must be interior and distinct.
    pub fn new(objects: Vec<Object>, agent: AgentState) -> Result<Grid, EnvError> {
        let limit = MAX_OBJECTS.min(INTERIOR * INTERIOR - 1);
        if objects.len() > limit {
            return Err(EnvError::TooManyObjects {
                objects: objects.len(),
                limit,
            });
        }
        let mut cell_object = [[None; SIZE]; SIZE];
        let bad = |p: Position| EnvError::BadCell { x: p.x, y: p.y };
        if !agent.pos.is_interior() {
            return Err(bad(agent.pos));
        }
        for (i, o) in objects.iter().enumerate() {
            if !o.pos.is_interior() || o.pos == agent.pos || cell_object[o.pos.y][o.pos.x].is_some() {
                return Err(bad(o.pos));
            }
            cell_object[o.pos.y][o.pos.x] = Some(i as u8);
        }
        Ok(Grid {
            objects,
            cell_object,
            removed: ObjectSet::EMPTY,
            agent,
        })
    }

    /// A random layout: the objects `kinds` (in this order) and the agent at distinct interior
    /// cells drawn uniformly, the agent facing a uniform direction.
    ///
    /// Layouts where some object has no free neighbour that the agent can walk to are drawn again
    /// (it takes an object boxed in by walls and other objects), so that every object can be
    /// reached whatever was collected before. That keeps an environment's trajectories a matter
    /// of counts alone, which the crafting and collection worlds rely on.
    pub fn random<R: Rng>(kinds: &[ObjectKind], rng: &mut R) -> Result<Grid, EnvError> {
        let cells = INTERIOR * INTERIOR;
        let limit = MAX_OBJECTS.min(cells - 1);
        if kinds.len() > limit {
            return Err(EnvError::TooManyObjects {
                objects: kinds.len(),
                limit,
            });
        }
        let interior = |i: usize| Position::new(1 + i % INTERIOR, 1 + i / INTERIOR);
        for _ in 0..LAYOUT_TRIES {
            let picks = rand::seq::index::sample(rng, cells, kinds.len() + 1);
            let mut picks = picks.into_iter().map(interior);
            let Some(agent_pos) = picks.next() else {
                continue;
            };
            let dir = Direction::ALL[rng.random_range(0..4)];
            let objects = kinds
                .iter()
                .zip(picks)
                .map(|(&kind, pos)| Object { kind, pos })
                .collect();
            let grid = Grid::new(objects, AgentState { pos: agent_pos, dir })?;
            if grid.all_reachable() {
                return Ok(grid);
            }
        }
        Err(EnvError::NoLayout {
            objects: kinds.len(),
            tries: LAYOUT_TRIES,
        })
    }

    /// All objects as placed, collected ones included; indices are stable.
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }

    /// The agent's pose.
    pub fn agent(&self) -> AgentState {
        self.agent
    }

    /// The objects collected so far.
    pub fn removed(&self) -> ObjectSet {
        self.removed
    }

    /// The object still on `pos`, if any.
    pub fn object_at(&self, pos: Position) -> Option<usize> {
        self.object_at_given(pos, self.removed)
    }

    /// The object on `pos` once the objects of `removed` are gone.
    pub fn object_at_given(&self, pos: Position, removed: ObjectSet) -> Option<usize> {
        if pos.x >= SIZE || pos.y >= SIZE {
            return None;
        }
        let i = usize::from(self.cell_object[pos.y][pos.x]?);
        (!removed.contains(i)).then_some(i)
    }

    /// True when the agent may stand on `pos` once the objects of `removed` are gone: an interior
    /// cell without an object (the agent's own cell counts as free).
    pub fn is_free_given(&self, pos: Position, removed: ObjectSet) -> bool {
        pos.is_interior() && self.object_at_given(pos, removed).is_none()
    }

    /// The poses from which the agent interacts with `object` once `removed` are gone: on a free
    /// neighbour, facing the object. Empty when the object itself is in `removed`.
    pub fn approaches(&self, object: usize, removed: ObjectSet) -> Vec<AgentState> {
        let Some(o) = self.objects.get(object) else {
            return Vec::new();
        };
        if removed.contains(object) {
            return Vec::new();
        }
        Direction::ALL
            .iter()
            .filter_map(|&dir| {
                let pos = o.pos.neighbour(dir.opposite())?;
                self.is_free_given(pos, removed)
                    .then_some(AgentState { pos, dir })
            })
            .collect()
    }

    /// True when every object has a free neighbour in the agent's walkable region (all objects
    /// present). Collecting objects only frees cells, so this stays true during an episode.
    pub fn all_reachable(&self) -> bool {
        self.walled_in().is_none()
    }

    /// The first object without a free neighbour in the agent's walkable region, if any.
    pub fn walled_in(&self) -> Option<usize> {
        let mut seen = [[false; SIZE]; SIZE];
        let start = self.agent.pos;
        seen[start.y][start.x] = true;
        let mut stack = vec![start];
        while let Some(p) = stack.pop() {
            for dir in Direction::ALL {
                if let Some(q) = p.neighbour(dir) {
                    if !seen[q.y][q.x] && self.is_free_given(q, self.removed) {
                        seen[q.y][q.x] = true;
                        stack.push(q);
                    }
                }
            }
        }
        (0..self.objects.len()).find(|&i| {
            !self
                .approaches(i, self.removed)
                .iter()
                .any(|a| seen[a.pos.y][a.pos.x])
        })
    }

    /// Checks [`walled_in`](Grid::walled_in): the error names the first unreachable object.
    pub fn check_reachable(&self) -> Result<(), EnvError> {
        match self.walled_in() {
            None => Ok(()),
            Some(i) => {
                let o = self.objects[i];
                Err(EnvError::WalledIn {
                    code: o.kind.code(),
                    x: o.pos.x,
                    y: o.pos.y,
                })
            }
        }
    }

    /// Applies one action, MiniGrid style: turning changes the direction; `Forward` moves into a
    /// free cell and does nothing before a wall or an object; `PickUp` collects a consumable
    /// object in front (it disappears); `Toggle` uses a station in front (it stays); `Drop` does
    /// nothing (collected objects are consumed); `Done` ends the episode.
    ///
    /// ```
    /// use rerl_envs::{Action, AgentState, Direction, Grid, Object, ObjectKind, Position};
    /// let wood = Object { kind: ObjectKind::Wood, pos: Position::new(3, 1) };
    /// let start = AgentState { pos: Position::new(1, 1), dir: Direction::Right };
    /// let mut grid = Grid::new(vec![wood], start)?;
    /// assert_eq!(grid.step(Action::PickUp).event, None); // nothing in front yet
    /// grid.step(Action::Forward);
    /// assert_eq!(grid.step(Action::PickUp).event, Some(0));
    /// assert_eq!(grid.object_at(Position::new(3, 1)), None);
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn step(&mut self, action: Action) -> StepOutcome {
        let mut outcome = StepOutcome {
            event: None,
            done: false,
        };
        let front = self.agent.front();
        let front_object = front.and_then(|p| self.object_at(p));
        match action {
            Action::TurnLeft => self.agent.dir = self.agent.dir.left(),
            Action::TurnRight => self.agent.dir = self.agent.dir.right(),
            Action::Forward => {
                if let Some(p) = front.filter(|&p| self.is_free_given(p, self.removed)) {
                    self.agent.pos = p;
                }
            }
            Action::PickUp => {
                if let Some(o) = front_object.filter(|&o| self.objects[o].kind.is_consumed()) {
                    self.removed = self.removed.with(o);
                    outcome.event = Some(o);
                }
            }
            Action::Toggle => {
                if let Some(o) = front_object.filter(|&o| !self.objects[o].kind.is_consumed()) {
                    outcome.event = Some(o);
                }
            }
            Action::Drop => {}
            Action::Done => outcome.done = true,
        }
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn at(x: usize, y: usize, dir: Direction) -> AgentState {
        AgentState {
            pos: Position::new(x, y),
            dir,
        }
    }

    #[test]
    fn features_codes_round_trip_and_name_bad_tokens() {
        for f in Features::ALL {
            assert_eq!(Features::parse(&f.code()).unwrap(), f);
        }
        assert_eq!(Features::ALL[0].code(), "00B");
        assert_eq!(Features::ALL[7].code(), "11C");
        for bad in ["", "01", "01CC", "21C", "0xC", "01D"] {
            match Features::parse(bad) {
                Err(EnvError::BadObjectCode { code, .. }) => assert_eq!(code, bad),
                other => panic!("{bad:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn turning_is_minigrid() {
        assert_eq!(Direction::Right.left(), Direction::Up);
        assert_eq!(Direction::Right.right(), Direction::Down);
        assert_eq!(Direction::Up.opposite(), Direction::Down);
        for d in Direction::ALL {
            assert_eq!(d.left().right(), d);
        }
    }

    #[test]
    fn new_rejects_overlaps_and_walls() {
        let wood = |x, y| Object {
            kind: ObjectKind::Wood,
            pos: Position::new(x, y),
        };
        let a = at(1, 1, Direction::Right);
        assert!(Grid::new(vec![wood(2, 2), wood(3, 3)], a).is_ok());
        assert_eq!(
            Grid::new(vec![wood(2, 2), wood(2, 2)], a),
            Err(EnvError::BadCell { x: 2, y: 2 })
        );
        assert_eq!(
            Grid::new(vec![wood(0, 5)], a),
            Err(EnvError::BadCell { x: 0, y: 5 })
        );
        assert_eq!(
            Grid::new(vec![wood(1, 1)], a),
            Err(EnvError::BadCell { x: 1, y: 1 })
        );
    }

    #[test]
    fn walls_and_objects_block_and_station_stays() {
        let station = Object {
            kind: ObjectKind::Station,
            pos: Position::new(1, 2),
        };
        let mut g = Grid::new(vec![station], at(1, 1, Direction::Up)).unwrap();
        g.step(Action::Forward);
        assert_eq!(g.agent().pos, Position::new(1, 1), "wall blocks");
        g.step(Action::TurnLeft);
        g.step(Action::TurnLeft);
        assert_eq!(g.agent().dir, Direction::Down);
        g.step(Action::Forward);
        assert_eq!(g.agent().pos, Position::new(1, 1), "object blocks");
        assert_eq!(g.step(Action::PickUp).event, None, "the station is not picked up");
        assert_eq!(g.step(Action::Toggle).event, Some(0));
        assert_eq!(g.step(Action::Toggle).event, Some(0), "used twice in a row");
        assert_eq!(g.object_at(Position::new(1, 2)), Some(0));
        assert!(g.step(Action::Done).done);
    }

    #[test]
    fn random_layouts_are_seeded_distinct_and_reachable() {
        let kinds = [ObjectKind::Wood; 8];
        let g1 = Grid::random(&kinds, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
        let g2 = Grid::random(&kinds, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
        let g3 = Grid::random(&kinds, &mut ChaCha8Rng::seed_from_u64(8)).unwrap();
        assert_eq!(g1, g2);
        assert_ne!(g1, g3);
        let mut cells: Vec<Position> = g1.objects().iter().map(|o| o.pos).collect();
        cells.push(g1.agent().pos);
        cells.sort();
        cells.dedup();
        assert_eq!(cells.len(), 9);
        assert!(g1.all_reachable());
    }

    #[test]
    fn boxed_in_objects_are_unreachable() {
        // A gem in the corner (1, 1) boxed in by two woods.
        let o = |kind, x, y| Object {
            kind,
            pos: Position::new(x, y),
        };
        let objects = vec![
            o(ObjectKind::Gem, 1, 1),
            o(ObjectKind::Wood, 2, 1),
            o(ObjectKind::Wood, 1, 2),
        ];
        let g = Grid::new(objects, at(5, 5, Direction::Left)).unwrap();
        assert!(!g.all_reachable());
        assert_eq!(
            g.check_reachable(),
            Err(EnvError::WalledIn {
                code: "G".into(),
                x: 1,
                y: 1
            })
        );
        assert!(g.approaches(0, ObjectSet::EMPTY).is_empty());
        assert_eq!(g.approaches(0, ObjectSet::EMPTY.with(1)).len(), 1);
    }

    #[test]
    fn object_set_basics() {
        let s = ObjectSet::EMPTY.with(3).with(0).with(3);
        assert_eq!(s.len(), 2);
        assert!(s.contains(0) && s.contains(3) && !s.contains(1));
        assert_eq!(s.iter().collect::<Vec<_>>(), vec![0, 3]);
        assert_eq!(ObjectSet::EMPTY.with(MAX_OBJECTS), ObjectSet::EMPTY);
    }
}
