//! The bottom-up enumeration by cost (see the crate doc for the algorithm and its proof), in
//! four parts, each depending only on those listed before it:
//!
//! - [`level`]: prices in units of their gcd, the built cost levels and their lane flags;
//! - [`task`]: a level's constructions cut into tasks, and the logs they write;
//! - [`kernel`]: the bit-sliced constructions of one task (checked or built);
//! - [`run`]: the run loop over the levels, running tasks in waves and merging their logs.

mod kernel;
mod level;
mod run;
mod task;

pub(crate) use level::Units;
pub(crate) use run::{Engine, Known, RunEnd, Sink};
