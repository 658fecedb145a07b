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
    /// More objects than free interior cells (plus one for the agent).
    #[error("{objects} objects and the agent do not fit in {cells} interior cells")]
    TooManyObjects {
        /// Number of objects asked for.
        objects: usize,
        /// Number of interior cells available.
        cells: usize,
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
    /// The planner found no collision-free path to an object (it is walled in by other objects).
    #[error("no path to object {object} at ({x}, {y}) for interaction {step} of {trajectory:?}")]
    Unreachable {
        /// The interaction sequence being planned.
        trajectory: String,
        /// Index (0-based) of the interaction that failed.
        step: usize,
        /// Index of the target object in the environment's object list.
        object: usize,
        /// Column of the target.
        x: usize,
        /// Row of the target.
        y: usize,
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
    /// An error from `rerl-lang` (parsing a task regex, checking an alphabet).
    #[error(transparent)]
    Lang(#[from] rerl_lang::LangError),
}
