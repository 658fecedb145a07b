//! The crate's one error type, shared by every environment.

/// Everything that can go wrong in `rerl-envs`; each variant names its culprit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EnvError {
    /// An object code of the featured object collection is not three characters
    /// `size colour shape` with size and colour in `0 1` and shape in `B C`.
    #[error("bad object code {code:?}: {reason}")]
    BadObjectCode {
        /// The offending token.
        code: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A crafting count specification (`W=2`) is malformed or out of range.
    #[error("bad object count {token:?}: {reason}")]
    BadCount {
        /// The offending token.
        token: String,
        /// What is wrong with it.
        reason: String,
    },
    /// More objects than a grid can hold: the interior cells minus the agent's, or the 64 that an
    /// [`ObjectSet`](crate::ObjectSet) can name.
    #[error("{objects} objects exceed the limit of {limit} objects per grid")]
    TooManyObjects {
        /// Number of objects asked for.
        objects: usize,
        /// The limit.
        limit: usize,
    },
    /// Two objects, or an object and the agent, were placed on one cell, or on a wall.
    #[error("cell ({x}, {y}) is not a free interior cell")]
    BadCell {
        /// Column.
        x: usize,
        /// Row.
        y: usize,
    },
    /// A string cannot be read as an interaction sequence of this environment.
    #[error("{trajectory:?} is not a trajectory of this environment: {reason} (at character {position})")]
    NotATrajectory {
        /// The string given.
        trajectory: String,
        /// Character position (0-based) where reading failed.
        position: usize,
        /// Why it fails there.
        reason: String,
    },
    /// The planner found no collision-free route: no reachable object of the wanted kind for one
    /// interaction of the sequence.
    #[error("no route reaches an object {symbol} for interaction {step} of {trajectory:?}")]
    Unreachable {
        /// The interaction sequence being planned.
        trajectory: String,
        /// Index (0-based) of the interaction that no route gets past.
        step: usize,
        /// The code of the wanted object (`W`, `01C`).
        symbol: String,
    },
    /// Random placement kept walling objects in (some object had no reachable free neighbour).
    #[error("no layout with every object reachable for {objects} objects in {tries} tries")]
    NoLayout {
        /// Number of objects to place.
        objects: usize,
        /// Number of layouts tried.
        tries: usize,
    },
    /// A given grid has an object that the agent cannot reach (no free neighbour in its region).
    #[error("object {code} at ({x}, {y}) is walled in: no free neighbour the agent can walk to")]
    WalledIn {
        /// The object's code.
        code: String,
        /// Column.
        x: usize,
        /// Row.
        y: usize,
    },
    /// A world or sampling option is out of range.
    #[error("bad option {option}: {reason}")]
    BadOption {
        /// The option, as `world.field` (`collection.objects`).
        option: String,
        /// What is wrong with its value.
        reason: String,
    },
    /// A task id is not one of the known tasks.
    #[error("unknown task {id:?}; known tasks: {known}")]
    UnknownTask {
        /// The id given.
        id: String,
        /// The known ids, comma separated.
        known: String,
    },
    /// A world name is not `crafting` or `collection`.
    #[error("unknown world {name:?}; expected crafting or collection")]
    UnknownWorld {
        /// The name given.
        name: String,
    },
    /// Demonstration sampling found no environment with a positive trajectory.
    #[error("task {task}: no positive trajectory in {tries} sampled environments")]
    NoPositive {
        /// The task id.
        task: String,
        /// How many environments were tried.
        tries: usize,
    },
    /// An Overcooked layout cannot be read (line 0: the whole text).
    #[error("layout {name:?}, line {line}: {reason}")]
    BadLayout {
        /// The layout's name.
        name: String,
        /// 1-based grid row, 0 when not about one row.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A file cannot be read or written.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        reason: String,
    },
    /// A JSON Lines record (Overcooked trials) is malformed or does not fit its layout.
    #[error("{file}, line {line}: {reason}")]
    BadRecord {
        /// The file, or the trial.
        file: String,
        /// 1-based line (for a trial: the timestep).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A bandit arm id is not one of Table 1's `b1` .. `b12`.
    #[error("unknown bandit arm {id:?}; known arms: {known}")]
    UnknownArm {
        /// The id given.
        id: String,
        /// The known ids, comma separated.
        known: String,
    },
    /// A bandit example file (or example set) is malformed.
    #[error("{file}, line {line}: {reason}")]
    BadExamples {
        /// The file (empty for examples given in memory).
        file: String,
        /// 1-based line, 0 when not about one line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// An error from `rerl-lang` (parsing a task regex, checking an alphabet).
    #[error(transparent)]
    Lang(#[from] rerl_lang::LangError),
}

impl EnvError {
    /// [`EnvError::NotATrajectory`]: `trajectory` cannot be read at character `position`.
    pub(crate) fn not_a_trajectory(trajectory: &str, position: usize, reason: String) -> EnvError {
        EnvError::NotATrajectory {
            trajectory: trajectory.to_string(),
            position,
            reason,
        }
    }
}
