//! One running episode of a gridworld of `rerl-envs` (the engine under `rerl.gym`'s
//! environments), and the paper's tasks and demonstrations.
//!
//! An episode is a [`Grid`] stepped with MiniGrid's seven actions ([`Grid::step`]), or by
//! object: walk to object `i` along the shortest route to it ([`rerl_envs::plan_to`]) and
//! interact with it. An interaction adds its symbol to the trajectory only when the trajectory
//! stays one of the environment's ([`GridWorld::is_feasible`]: in a crafting world, the station
//! serves at most its visit cap, `rerl_envs::DEFAULT_STATION_VISITS`), so every episode's
//! trajectory is one of [`GridWorld::trajectories`].

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rerl_envs::{
    plan_to, Action, Collection, Crafting, Grid, GridWorld, ObjectKind, Task, World, WorldKind, SIZE, TASKS,
};

use crate::guard::guard;

/// Codes of the observation's first channel.
pub mod code {
    /// A free cell.
    pub const EMPTY: u8 = 1;
    /// An outer wall.
    pub const WALL: u8 = 2;
    /// The agent (its direction in channel 2).
    pub const AGENT: u8 = 10;
    /// Wood.
    pub const WOOD: u8 = 11;
    /// Iron.
    pub const IRON: u8 = 12;
    /// The crafting station.
    pub const STATION: u8 = 13;
    /// A gem.
    pub const GEM: u8 = 14;
    /// A featured object (its features in channel 1).
    pub const ITEM: u8 = 15;
}

/// The bytes of one observation: `SIZE * SIZE * 3`, indexed `[y][x][channel]`.
pub const OBSERVATION_BYTES: usize = SIZE * SIZE * 3;

fn env_error(e: rerl_envs::EnvError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// One episode of a crafting or collection environment.
#[pyclass(module = "rerl", name = "GridEpisode")]
pub struct GridEpisode {
    world: World,
    grid: Grid,
    trajectory: String,
    steps: usize,
}

impl GridEpisode {
    /// The code that `event` (an object index) adds to the trajectory: its kind's, when the
    /// trajectory with it is still one of the environment's (a station past its visit cap adds
    /// nothing).
    fn record(&mut self, event: Option<usize>) -> String {
        let Some(object) = event else {
            return String::new();
        };
        let code = self.grid.objects()[object].kind.code();
        let longer = format!("{}{code}", self.trajectory);
        if !self.world.is_feasible(&longer) {
            return String::new();
        }
        self.trajectory = longer;
        code
    }
}

#[pymethods]
impl GridEpisode {
    /// The environment of `seed` in `world` (`crafting` or `collection`), sampled as appendix B.2
    /// says, or with fixed contents: `counts` (`W=2,I=1,G=2`) for crafting, `objects` (codes
    /// such as `01C`) for collection; the layout is then the one of `seed`.
    #[new]
    #[pyo3(signature = (world, seed, *, counts = None, objects = None))]
    fn new(world: &str, seed: u64, counts: Option<&str>, objects: Option<Vec<String>>) -> PyResult<Self> {
        guard(|| {
            let kind: WorldKind = world.parse().map_err(env_error)?;
            let world = match (kind, counts, objects) {
                (WorldKind::Crafting, Some(text), None) => {
                    let c = rerl_envs::Counts::parse(text)
                        .map_err(|e| PyValueError::new_err(format!("counts: {e}")))?;
                    World::Crafting(Crafting::with_counts(c.wood, c.iron, c.gem, seed).map_err(env_error)?)
                }
                (WorldKind::Collection, None, Some(codes)) => World::Collection(
                    Collection::with_objects(&codes, seed)
                        .map_err(|e| PyValueError::new_err(format!("objects: {e}")))?,
                ),
                (_, None, None) => World::sample(kind, seed).map_err(env_error)?,
                (WorldKind::Crafting, _, Some(_)) => {
                    return Err(PyValueError::new_err(
                        "objects: a crafting world takes counts, not objects",
                    ))
                }
                (WorldKind::Collection, Some(_), _) => {
                    return Err(PyValueError::new_err(
                        "counts: a collection world takes objects, not counts",
                    ))
                }
            };
            let grid = world.grid().clone();
            Ok(GridEpisode {
                world,
                grid,
                trajectory: String::new(),
                steps: 0,
            })
        })
    }

    /// Takes MiniGrid action `action` (0 left, 1 right, 2 forward, 3 pickup, 4 drop, 5 toggle,
    /// 6 done); returns the event (the code of the object interacted with, or `""`) and whether
    /// the action was `done`.
    fn step_action(&mut self, action: usize) -> PyResult<(String, bool)> {
        guard(|| {
            let a = *Action::ALL
                .get(action)
                .ok_or_else(|| PyValueError::new_err(format!("action {action} is not one of 0..7")))?;
            let outcome = self.grid.step(a);
            self.steps += 1;
            Ok((self.record(outcome.event), outcome.done))
        })
    }

    /// Walks to object `object` along the shortest route and interacts with it; returns the event
    /// and the number of MiniGrid actions taken (0 when the object is gone or cannot be reached,
    /// and nothing happens).
    fn step_object(&mut self, object: usize) -> PyResult<(String, usize)> {
        guard(|| {
            let objects = self.grid.objects();
            objects.get(object).ok_or_else(|| {
                PyValueError::new_err(format!("object {object} is not one of 0..{}", objects.len()))
            })?;
            let Some(route) = plan_to(&self.grid, object) else {
                // Gone, or walled in: nothing happens.
                return Ok((String::new(), 0));
            };
            let mut event = None;
            for &a in &route.actions {
                event = self.grid.step(a).event.or(event);
            }
            if event != Some(object) {
                return Err(PyRuntimeError::new_err(format!(
                    "internal error in rerl: the route to object {object} interacted with {event:?}"
                )));
            }
            self.steps += route.actions.len();
            Ok((self.record(event), route.actions.len()))
        })
    }

    /// The fully observed grid as `SIZE * SIZE * 3` bytes, `[y][x][channel]`: channel 0 what is
    /// there (see `code`), channel 1 a featured object's features (size * 4 + colour * 2 + shape),
    /// channel 2 the agent's direction (0 right, 1 down, 2 left, 3 up).
    fn observation(&self) -> Vec<u8> {
        let mut obs = vec![0u8; OBSERVATION_BYTES];
        let at = |x: usize, y: usize, c: usize| (y * SIZE + x) * 3 + c;
        for y in 0..SIZE {
            for x in 0..SIZE {
                let wall = x == 0 || y == 0 || x == SIZE - 1 || y == SIZE - 1;
                obs[at(x, y, 0)] = if wall { code::WALL } else { code::EMPTY };
            }
        }
        let removed = self.grid.removed();
        for (i, o) in self.grid.objects().iter().enumerate() {
            if removed.contains(i) {
                continue;
            }
            let (kind, features) = match o.kind {
                ObjectKind::Wood => (code::WOOD, 0),
                ObjectKind::Iron => (code::IRON, 0),
                ObjectKind::Station => (code::STATION, 0),
                ObjectKind::Gem => (code::GEM, 0),
                ObjectKind::Item(f) => (
                    code::ITEM,
                    u8::from(f.small) * 4 + u8::from(f.blue) * 2 + u8::from(f.cube),
                ),
            };
            obs[at(o.pos.x, o.pos.y, 0)] = kind;
            obs[at(o.pos.x, o.pos.y, 1)] = features;
        }
        let agent = self.grid.agent();
        obs[at(agent.pos.x, agent.pos.y, 0)] = code::AGENT;
        obs[at(agent.pos.x, agent.pos.y, 2)] = agent.dir.index() as u8;
        obs
    }

    /// The trajectory so far.
    #[getter]
    fn trajectory(&self) -> String {
        self.trajectory.clone()
    }

    /// MiniGrid actions taken so far.
    #[getter]
    fn steps(&self) -> usize {
        self.steps
    }

    /// Number of objects (of object actions).
    #[getter]
    fn num_objects(&self) -> usize {
        self.grid.objects().len()
    }

    /// The world's alphabet (`WISG` or `01BC`).
    #[getter]
    fn alphabet(&self) -> String {
        self.world.alphabet().to_string()
    }

    /// The objects: `(code, x, y, collected)`.
    fn objects(&self) -> Vec<(String, usize, usize, bool)> {
        let removed = self.grid.removed();
        self.grid
            .objects()
            .iter()
            .enumerate()
            .map(|(i, o)| (o.kind.code(), o.pos.x, o.pos.y, removed.contains(i)))
            .collect()
    }

    /// Every trajectory of the environment, each string once.
    fn trajectories(&self) -> Vec<String> {
        self.world.trajectories()
    }

    /// True when `trajectory` is one of the environment's trajectories.
    fn is_feasible(&self, trajectory: &str) -> bool {
        self.world.is_feasible(trajectory)
    }

    /// The grid as text.
    fn render_ascii(&self) -> String {
        rerl_envs::render::ascii(&self.grid, None)
    }

    /// The grid as an RGB image: `(bytes, height, width)`.
    fn render_rgb(&self) -> PyResult<(Vec<u8>, u32, u32)> {
        guard(|| {
            let (w, h) = rerl_envs::render::image_size();
            let title = format!("{} {}", self.world.kind(), self.trajectory);
            let rgb = rerl_envs::render::rgb(&self.grid, None, &title)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            Ok((rgb, h, w))
        })
    }
}

/// The tasks of Tables 3 and 5: dicts with `id`, `world`, `regex`, `description`, `table`.
#[pyfunction]
pub fn tasks<'py>(py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    TASKS
        .iter()
        .map(|t| {
            let d = PyDict::new(py);
            d.set_item("id", t.id)?;
            d.set_item("world", t.world.name())?;
            d.set_item("regex", t.regex)?;
            d.set_item("description", t.description)?;
            let table = match t.set {
                rerl_envs::TaskSet::Structured => 3,
                rerl_envs::TaskSet::NonStructured => 5,
            };
            d.set_item("table", table)?;
            Ok(d)
        })
        .collect()
}

/// Demonstrations of task `task` as appendix B.4 samples them: `n` per label from the training
/// environment drawn from `seed`. Returns a dict with `trajectories`, `labels` and `env_seed`
/// (the seed of the training environment, for `GridEpisode` and `reset(seed=...)`).
#[pyfunction]
pub fn sample_demos<'py>(py: Python<'py>, task: &str, n: usize, seed: u64) -> PyResult<Bound<'py, PyDict>> {
    let demos = guard(|| {
        let task = Task::get(task).map_err(env_error)?;
        rerl_envs::sample_demos(task, n, seed).map_err(env_error)
    })?;
    let d = PyDict::new(py);
    d.set_item(
        "trajectories",
        demos
            .demos
            .iter()
            .map(|x| x.trajectory.clone())
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "labels",
        demos.demos.iter().map(|x| x.positive).collect::<Vec<_>>(),
    )?;
    d.set_item("env_seed", demos.env_seed)?;
    Ok(d)
}
