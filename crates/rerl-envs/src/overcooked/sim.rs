//! The simulator: state, actions, one step of the 2019 ("old") Overcooked-AI dynamics, events.

use super::layout::{Direction, Layout, Pos, Tile};

/// The six actions of a chef, in the index order of `overcooked_ai_py`'s `Action.ALL_ACTIONS`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Action {
    /// Face north and move there if it is floor.
    North,
    /// Face south and move there if it is floor.
    South,
    /// Face east and move there if it is floor.
    East,
    /// Face west and move there if it is floor.
    West,
    /// Do nothing.
    Stay,
    /// Interact with the faced tile.
    Interact,
}

impl Action {
    /// All six, in index order.
    pub const ALL: [Action; 6] = [
        Action::North,
        Action::South,
        Action::East,
        Action::West,
        Action::Stay,
        Action::Interact,
    ];

    /// Index 0..6 in [`Action::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The action with index `i`, if `i < 6`.
    pub fn from_index(i: usize) -> Option<Action> {
        Action::ALL.get(i).copied()
    }

    /// The movement action towards `dir`.
    pub fn toward(dir: Direction) -> Action {
        Action::ALL[dir.index()]
    }

    /// The direction of a movement action.
    pub fn direction(self) -> Option<Direction> {
        Direction::ALL.get(self.index()).copied()
    }
}

/// A portable item: held by a chef or lying on a counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Item {
    /// A raw onion.
    Onion,
    /// An empty dish.
    Dish,
    /// A cooked three-onion soup on a dish.
    Soup,
}

/// A pot's contents.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Pot {
    /// Onions inside (0..=3).
    pub onions: u8,
    /// Ticks cooked since the pot filled; `None` until it holds 3 onions. Capped at the cook time.
    pub ticks: Option<u32>,
}

impl Pot {
    /// Whether no more onions fit (full or cooking or done).
    pub fn is_full(&self) -> bool {
        self.onions >= SOUP_ONIONS
    }

    /// Whether the soup is done after `cook_time` ticks.
    pub fn is_ready(&self, cook_time: u32) -> bool {
        self.ticks.is_some_and(|t| t >= cook_time)
    }

    /// Whether the soup is cooking and not yet done.
    pub fn is_cooking(&self, cook_time: u32) -> bool {
        self.ticks.is_some_and(|t| t < cook_time)
    }
}

/// Onions in one soup.
pub const SOUP_ONIONS: u8 = 3;

/// One chef.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Chef {
    /// Where the chef stands (always a floor cell).
    pub pos: Pos,
    /// The direction the chef faces.
    pub facing: Direction,
    /// What the chef carries.
    pub held: Option<Item>,
}

impl Chef {
    /// The position the chef faces.
    pub fn faced(&self) -> Pos {
        self.pos.step(self.facing)
    }
}

/// The full, inspectable state of a kitchen.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct OvercookedState {
    /// Chef 1 and chef 2 (indices 0 and 1).
    pub chefs: [Chef; 2],
    /// The pots, in the order of [`Layout::pots`].
    pub pots: Vec<Pot>,
    /// Items on counters, indexed by row-major cell ([`Layout::index`]); `None` elsewhere.
    pub counters: Vec<Option<Item>>,
    /// Steps taken so far.
    pub timestep: u32,
    /// Soups served so far.
    pub served: u32,
}

impl OvercookedState {
    /// The item on the counter at `pos`, if any.
    pub fn counter(&self, layout: &Layout, pos: Pos) -> Option<Item> {
        layout
            .index(pos)
            .and_then(|i| self.counters.get(i).copied().flatten())
    }
}

/// What an interaction did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum EventKind {
    /// `O`: took an onion from a dispenser.
    Onion,
    /// `P`: used a pot (put an onion in, or took the soup out with a dish).
    Pot,
    /// `D`: took a dish from a dispenser.
    Dish,
    /// `S`: served a soup.
    Serve,
    /// `X`: put an item on a counter or took one from it.
    Counter,
}

impl EventKind {
    /// The event's letter.
    pub fn symbol(self) -> char {
        match self {
            EventKind::Onion => 'O',
            EventKind::Pot => 'P',
            EventKind::Dish => 'D',
            EventKind::Serve => 'S',
            EventKind::Counter => 'X',
        }
    }

    /// The kind of a letter.
    pub fn from_symbol(c: char) -> Option<EventKind> {
        Some(match c {
            'O' => EventKind::Onion,
            'P' => EventKind::Pot,
            'D' => EventKind::Dish,
            'S' => EventKind::Serve,
            'X' => EventKind::Counter,
            _ => return None,
        })
    }
}

/// One interaction event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Event {
    /// The timestep of the state in which the interaction was chosen (0-based).
    pub t: u32,
    /// The chef (0 or 1).
    pub chef: usize,
    /// What happened.
    pub kind: EventKind,
}

/// The event string of a list of events: their letters in list order. `counter` keeps `X` events
/// (the paper's alphabet has only `O P D S`, so callers usually pass `false`).
pub fn event_string(events: &[Event], counter: bool) -> String {
    events
        .iter()
        .filter(|e| counter || e.kind != EventKind::Counter)
        .map(|e| e.kind.symbol())
        .collect()
}

/// The Overcooked simulator: a layout and the rules of the 2019 human-data recordings.
///
/// One step, as in `overcooked_ai_py`'s `get_state_transition`:
/// 1. interactions, chef 1 first then chef 2, on the state before anyone moves;
/// 2. movement: a move faces the chef that way and enters the cell if it is floor; if the two
///    chefs would end on one cell or swap cells, both stay where they were (turning still
///    happens);
/// 3. pots: a pot holding 3 onions starts cooking by itself and every cooking pot advances one
///    tick; a soup is ready after `cook_time` ticks (20).
///
/// So the events of one tick are ordered chef 1 first, then chef 2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Overcooked {
    layout: Layout,
    cook_time: u32,
}

/// The cook time of the 2019 data (the "old dynamics").
pub const OLD_COOK_TIME: u32 = 20;

impl Overcooked {
    /// The simulator for `layout`, with the old dynamics' 20-tick cook time.
    pub fn new(layout: Layout) -> Overcooked {
        Overcooked {
            layout,
            cook_time: OLD_COOK_TIME,
        }
    }

    /// Changes the cook time (at least 1 tick).
    pub fn with_cook_time(mut self, ticks: u32) -> Overcooked {
        self.cook_time = ticks.max(1);
        self
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Ticks a full pot cooks before the soup is ready.
    pub fn cook_time(&self) -> u32 {
        self.cook_time
    }

    /// The start state: chefs on their start cells facing north, empty hands, pots and counters
    /// empty (as Overcooked-AI starts its episodes).
    pub fn initial_state(&self) -> OvercookedState {
        let starts = self.layout.starts();
        let chef = |pos| Chef {
            pos,
            facing: Direction::North,
            held: None,
        };
        OvercookedState {
            chefs: [chef(starts[0]), chef(starts[1])],
            pots: vec![Pot::default(); self.layout.pots().len()],
            counters: vec![None; self.layout.cells()],
            timestep: 0,
            served: 0,
        }
    }

    /// Advances `state` by one joint action and returns the events of this tick (at most one per
    /// chef, chef 1's first). `state` must come from this kitchen ([`Overcooked::initial_state`],
    /// a conversion that [`Overcooked::validate`]s, or earlier steps).
    pub fn step(&self, state: &mut OvercookedState, joint: [Action; 2]) -> Vec<Event> {
        let mut events = Vec::new();
        for (chef, &action) in joint.iter().enumerate() {
            if action == Action::Interact {
                if let Some(kind) = self.interact(state, chef) {
                    events.push(Event {
                        t: state.timestep,
                        chef,
                        kind,
                    });
                }
            }
        }
        self.moves(state, joint);
        for pot in &mut state.pots {
            if pot.is_full() && pot.ticks.is_none() {
                pot.ticks = Some(0);
            }
            if let Some(t) = pot.ticks.as_mut() {
                if *t < self.cook_time {
                    *t += 1;
                }
            }
        }
        state.timestep += 1;
        events
    }

    fn interact(&self, state: &mut OvercookedState, chef: usize) -> Option<EventKind> {
        let target = state.chefs[chef].faced();
        let held = state.chefs[chef].held;
        let tile = self.layout.tile(target)?;
        let (new_held, kind) = match (tile, held) {
            (Tile::Counter, Some(item)) => {
                let slot = state.counters.get_mut(self.layout.index(target)?)?;
                if slot.is_some() {
                    return None;
                }
                *slot = Some(item);
                (None, EventKind::Counter)
            }
            (Tile::Counter, None) => {
                let slot = state.counters.get_mut(self.layout.index(target)?)?;
                (Some(slot.take()?), EventKind::Counter)
            }
            (Tile::OnionDispenser, None) => (Some(Item::Onion), EventKind::Onion),
            (Tile::DishDispenser, None) => (Some(Item::Dish), EventKind::Dish),
            (Tile::Pot, Some(Item::Onion)) => {
                let pot = state.pots.get_mut(self.layout.pot_index(target)?)?;
                if pot.is_full() {
                    return None;
                }
                pot.onions += 1;
                (None, EventKind::Pot)
            }
            (Tile::Pot, Some(Item::Dish)) => {
                let pot = state.pots.get_mut(self.layout.pot_index(target)?)?;
                if !pot.is_ready(self.cook_time) {
                    return None;
                }
                *pot = Pot::default();
                (Some(Item::Soup), EventKind::Pot)
            }
            (Tile::Serve, Some(Item::Soup)) => {
                state.served += 1;
                (None, EventKind::Serve)
            }
            _ => return None,
        };
        state.chefs[chef].held = new_held;
        Some(kind)
    }

    fn moves(&self, state: &mut OvercookedState, joint: [Action; 2]) {
        let old = [state.chefs[0].pos, state.chefs[1].pos];
        let mut new = old;
        for chef in 0..2 {
            if let Some(dir) = joint[chef].direction() {
                state.chefs[chef].facing = dir;
                let next = old[chef].step(dir);
                if self.layout.is_floor(next) {
                    new[chef] = next;
                }
            }
        }
        let collide = new[0] == new[1] || (new[0] == old[1] && new[1] == old[0]);
        if !collide {
            state.chefs[0].pos = new[0];
            state.chefs[1].pos = new[1];
        }
    }

    /// Checks that `state` fits this kitchen: chefs on distinct floor cells, counter items only on
    /// counters, one entry per pot, pot contents and ticks in range. Returns the first violation.
    pub fn validate(&self, state: &OvercookedState) -> Result<(), String> {
        let [a, b] = state.chefs;
        for (i, c) in state.chefs.iter().enumerate() {
            if !self.layout.is_floor(c.pos) {
                return Err(format!(
                    "chef {} stands on non-floor ({}, {})",
                    i + 1,
                    c.pos.x,
                    c.pos.y
                ));
            }
        }
        if a.pos == b.pos {
            return Err("both chefs on one cell".into());
        }
        if state.pots.len() != self.layout.pots().len() {
            return Err(format!(
                "{} pot entries for {} pots",
                state.pots.len(),
                self.layout.pots().len()
            ));
        }
        for (i, p) in state.pots.iter().enumerate() {
            if p.onions > SOUP_ONIONS {
                return Err(format!("pot {i} holds {} onions", p.onions));
            }
            match p.ticks {
                Some(t) if p.onions != SOUP_ONIONS || t > self.cook_time => {
                    return Err(format!("pot {i}: {} onions and {t} ticks", p.onions))
                }
                None if p.onions == SOUP_ONIONS => return Err(format!("pot {i} is full but not cooking")),
                _ => {}
            }
        }
        if state.counters.len() != self.layout.cells() {
            return Err("counter vector has the wrong length".into());
        }
        for (i, item) in state.counters.iter().enumerate() {
            if item.is_some() && self.layout.tile(self.layout.pos_of(i)) != Some(Tile::Counter) {
                return Err(format!("item on a non-counter cell {i}"));
            }
        }
        Ok(())
    }
}
