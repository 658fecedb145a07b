//! Trial records in JSON Lines: the format `cargo xtask data overcooked` writes from the 2019
//! human-human trials of Overcooked-AI, which the simulator writes too (for fixtures), and
//! labelled windows cut from them.
//!
//! One trial per line:
//!
//! ```text
//! {"split", "layout", "grid": [rows], "worker", "run", "n_timesteps", "score_norm_total",
//!  "players": [{"player": 0, "events": [[t, "O"], ...], "string": "OP..."}, ...],
//!  "events": [[t, player, "O"], ...],
//!  "steps": [{"t", "state": {"players": [{"position": [x, y], "orientation": [dx, dy],
//!                                         "held": OBJ | null}, ...],
//!                            "objects": [OBJ, ...]},
//!             "joint_action": [a0, a1]}, ...]}
//! OBJ = {"name": "onion" | "dish" | "soup", "position": [x, y], "onions": n, "cook_time": c}
//! ```
//!
//! Actions are indices into [`Action::ALL`]; `onions` and `cook_time` appear for soups only.

use std::io::Write;
use std::path::Path;

use super::layout::{Direction, Layout, Pos, Tile};
use super::rollout::Rollout;
use super::sim::{Action, Chef, EventKind, Item, Overcooked, OvercookedState, Pot, SOUP_ONIONS};
use crate::EnvError;

/// An object in a state record.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ObjectRecord {
    /// `onion`, `dish` or `soup`.
    pub name: String,
    /// Where it is (a held object: the chef's cell).
    pub position: [i32; 2],
    /// Onions in a soup.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub onions: Option<u8>,
    /// Ticks a soup has cooked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cook_time: Option<u32>,
}

/// A chef in a state record.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ChefRecord {
    /// Cell `[x, y]`.
    pub position: [i32; 2],
    /// Facing as a unit vector `[dx, dy]`.
    pub orientation: [i32; 2],
    /// The held object.
    pub held: Option<ObjectRecord>,
}

/// A state record.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct StateRecord {
    /// The two chefs.
    pub players: Vec<ChefRecord>,
    /// Objects not held: items on counters and soups in pots.
    pub objects: Vec<ObjectRecord>,
}

/// One timestep of a trial.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct StepRecord {
    /// The timestep.
    pub t: u32,
    /// The state before the joint action.
    pub state: StateRecord,
    /// Both chefs' action indices.
    pub joint_action: [usize; 2],
}

/// One player's events in a trial.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PlayerEvents {
    /// 0 or 1.
    pub player: usize,
    /// `(timestep, letter)` in time order.
    pub events: Vec<(u32, char)>,
    /// The letters, `X` included.
    pub string: String,
}

/// One trial: a whole game of two players on one layout.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrialRecord {
    /// `train`, `test`, or a fixture's name.
    pub split: String,
    /// The layout's name in the data (the 2019 data calls forced_coordination `random0` and
    /// counter_circuit `random3`).
    pub layout: String,
    /// The layout rows.
    pub grid: Vec<String>,
    /// The worker (team) id.
    pub worker: u32,
    /// The run label.
    pub run: String,
    /// Number of timesteps.
    pub n_timesteps: u32,
    /// The normalised score of the game (0 for simulated ones).
    pub score_norm_total: f64,
    /// Per-player events.
    pub players: Vec<PlayerEvents>,
    /// Both players' events `(timestep, player, letter)`, in time order, player 0 first within
    /// a timestep.
    pub events: Vec<(u32, usize, char)>,
    /// The states and joint actions.
    pub steps: Vec<StepRecord>,
}

fn item_name(item: Item) -> &'static str {
    match item {
        Item::Onion => "onion",
        Item::Dish => "dish",
        Item::Soup => "soup",
    }
}

fn item_record(item: Item, pos: Pos, cook_time: u32) -> ObjectRecord {
    let soup = item == Item::Soup;
    ObjectRecord {
        name: item_name(item).into(),
        position: [pos.x, pos.y],
        onions: soup.then_some(SOUP_ONIONS),
        cook_time: soup.then_some(cook_time),
    }
}

impl StateRecord {
    /// The record of a simulator state.
    pub fn from_state(env: &Overcooked, state: &OvercookedState) -> StateRecord {
        let layout = env.layout();
        let players = state
            .chefs
            .iter()
            .map(|c| {
                let (dx, dy) = c.facing.delta();
                ChefRecord {
                    position: [c.pos.x, c.pos.y],
                    orientation: [dx, dy],
                    held: c.held.map(|i| item_record(i, c.pos, env.cook_time())),
                }
            })
            .collect();
        let mut objects = Vec::new();
        for (i, item) in state.counters.iter().enumerate() {
            if let Some(item) = item {
                objects.push(item_record(*item, layout.pos_of(i), env.cook_time()));
            }
        }
        for (pos, pot) in layout.pots().iter().zip(&state.pots) {
            if pot.onions > 0 {
                objects.push(ObjectRecord {
                    name: "soup".into(),
                    position: [pos.x, pos.y],
                    onions: Some(pot.onions),
                    cook_time: Some(pot.ticks.unwrap_or(0)),
                });
            }
        }
        objects.sort_by_key(|o| o.position);
        StateRecord { players, objects }
    }

    /// The simulator state of this record (at `timestep`, with no soups served yet). Cook ticks
    /// beyond the cook time (the 2019 recordings did not cap them) are capped.
    pub fn to_state(&self, env: &Overcooked, timestep: u32) -> Result<OvercookedState, String> {
        let layout = env.layout();
        let item = |o: &ObjectRecord| match o.name.as_str() {
            "onion" => Ok(Item::Onion),
            "dish" => Ok(Item::Dish),
            "soup" => Ok(Item::Soup),
            other => Err(format!("unknown object {other:?}")),
        };
        if self.players.len() != 2 {
            return Err(format!("{} players, expected 2", self.players.len()));
        }
        let mut state = env.initial_state();
        state.timestep = timestep;
        for (i, p) in self.players.iter().enumerate() {
            let facing = Direction::from_delta(p.orientation[0], p.orientation[1])
                .ok_or_else(|| format!("player {i}: bad orientation {:?}", p.orientation))?;
            let held = p.held.as_ref().map(item).transpose()?;
            state.chefs[i] = Chef {
                pos: Pos::new(p.position[0], p.position[1]),
                facing,
                held,
            };
        }
        for o in &self.objects {
            let pos = Pos::new(o.position[0], o.position[1]);
            match layout.tile(pos) {
                Some(Tile::Pot) if o.name == "soup" => {
                    let onions = o.onions.unwrap_or(0).min(SOUP_ONIONS);
                    let pot = layout.pot_index(pos).ok_or("pot index")?;
                    let ticks =
                        (onions == SOUP_ONIONS).then(|| o.cook_time.unwrap_or(0).min(env.cook_time()));
                    state.pots[pot] = Pot { onions, ticks };
                }
                Some(Tile::Counter) => {
                    let i = layout.index(pos).ok_or("counter index")?;
                    state.counters[i] = Some(item(o)?);
                }
                _ => {
                    return Err(format!(
                        "{} at ({}, {}) is neither on a counter nor a soup in a pot",
                        o.name, pos.x, pos.y
                    ))
                }
            }
        }
        env.validate(&state)?;
        Ok(state)
    }
}

impl TrialRecord {
    /// The trial's layout, parsed from its grid rows.
    pub fn layout(&self) -> Result<Layout, EnvError> {
        Layout::from_rows(&self.layout, &self.grid)
    }

    /// The (state, joint action) pairs, converted for `env` (whose layout must be the trial's).
    pub fn transitions(&self, env: &Overcooked) -> Result<Vec<(OvercookedState, [Action; 2])>, EnvError> {
        self.steps
            .iter()
            .map(|s| {
                let bad = |reason: String| EnvError::BadRecord {
                    file: format!("{} worker {} {}", self.layout, self.worker, self.run),
                    line: s.t as usize,
                    reason,
                };
                let state = s.state.to_state(env, s.t).map_err(bad)?;
                let act = |i: usize| Action::from_index(i).ok_or_else(|| bad(format!("action index {i}")));
                Ok((state, [act(s.joint_action[0])?, act(s.joint_action[1])?]))
            })
            .collect()
    }

    /// The record of a simulated rollout (recorded with [`RolloutConfig::record`](super::RolloutConfig)).
    pub fn from_rollout(env: &Overcooked, rollout: &Rollout, split: &str, worker: u32) -> TrialRecord {
        let mut players: Vec<PlayerEvents> = (0..2)
            .map(|player| PlayerEvents {
                player,
                events: Vec::new(),
                string: String::new(),
            })
            .collect();
        for e in &rollout.events {
            players[e.chef].events.push((e.t, e.kind.symbol()));
            players[e.chef].string.push(e.kind.symbol());
        }
        TrialRecord {
            split: split.into(),
            layout: env.layout().name().into(),
            grid: env.layout().rows(),
            worker,
            run: "sim".into(),
            n_timesteps: rollout.steps.len() as u32,
            score_norm_total: 0.0,
            players,
            events: rollout
                .events
                .iter()
                .map(|e| (e.t, e.chef, e.kind.symbol()))
                .collect(),
            steps: rollout
                .steps
                .iter()
                .map(|(s, a)| StepRecord {
                    t: s.timestep,
                    state: StateRecord::from_state(env, s),
                    joint_action: [a[0].index(), a[1].index()],
                })
                .collect(),
        }
    }
}

/// Reads a JSON Lines file of trials.
pub fn load_trials(path: &Path) -> Result<Vec<TrialRecord>, EnvError> {
    let text = std::fs::read_to_string(path).map_err(|e| EnvError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| EnvError::BadRecord {
                file: path.display().to_string(),
                line: i + 1,
                reason: e.to_string(),
            })
        })
        .collect()
}

/// Writes trials as JSON Lines.
pub fn write_trials(path: &Path, trials: &[TrialRecord]) -> Result<(), EnvError> {
    let io = |e: std::io::Error| EnvError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    for t in trials {
        let line = serde_json::to_string(t).map_err(|e| EnvError::BadRecord {
            file: path.display().to_string(),
            line: 0,
            reason: e.to_string(),
        })?;
        writeln!(f, "{line}").map_err(io)?;
    }
    f.flush().map_err(io)
}

/// Whose events a window holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindowScope {
    /// Both players' events (the paper's trajectories).
    Joint,
    /// One player's events (the layout of the reference `windows_50.jsonl`).
    Player(usize),
}

/// A labelled window of a trial.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Window {
    /// The layout's name.
    pub layout: String,
    /// The worker id.
    pub worker: u32,
    /// The run label.
    pub run: String,
    /// Whose events.
    pub scope: WindowScope,
    /// First timestep.
    pub t0: u32,
    /// The events with `t0 <= t < t0 + len`, as letters.
    pub string: String,
    /// Whether the window holds an `S`.
    pub label: bool,
}

/// Cuts a trial into consecutive windows of `len` timesteps (full windows only: a 1204-step
/// trial gives 24 windows of 50), keeping `X` events when `counter` is set.
pub fn windows(trial: &TrialRecord, len: u32, scope: WindowScope, counter: bool) -> Vec<Window> {
    let len = len.max(1);
    (0..trial.n_timesteps / len)
        .map(|k| {
            let t0 = k * len;
            let string: String = trial
                .events
                .iter()
                .filter(|&&(t, p, c)| {
                    (t0..t0 + len).contains(&t)
                        && (counter || c != EventKind::Counter.symbol())
                        && match scope {
                            WindowScope::Joint => true,
                            WindowScope::Player(i) => p == i,
                        }
                })
                .map(|&(_, _, c)| c)
                .collect();
            Window {
                layout: trial.layout.clone(),
                worker: trial.worker,
                run: trial.run.clone(),
                scope,
                t0,
                label: string.contains(EventKind::Serve.symbol()),
                string,
            }
        })
        .collect()
}
