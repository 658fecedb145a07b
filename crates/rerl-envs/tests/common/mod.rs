//! What the simulator tests share: the cramped_room kitchen, the recorded rollout they cut, and
//! the skip of a test whose reference data is not on this machine.

// Each test file uses its own part of this module.
#![allow(dead_code)]

use std::io::Write;
use std::path::PathBuf;

use rerl_envs::overcooked::{Layout, Overcooked, RolloutConfig};

/// cramped_room of Overcooked-AI, row by row.
pub const CRAMPED_ROOM: [&str; 4] = ["XXPXX", "O  2O", "X1  X", "XDXSX"];

/// The cramped_room kitchen.
pub fn cramped() -> Overcooked {
    Overcooked::new(Layout::from_rows("cramped_room", &CRAMPED_ROOM).expect("cramped_room parses"))
}

/// A rollout of `steps` steps, labelled at the default horizon.
pub fn steps(steps: u32) -> RolloutConfig {
    RolloutConfig {
        steps,
        ..RolloutConfig::default()
    }
}

/// A rollout of `steps` steps that keeps every state and joint action.
pub fn recorded(steps: u32) -> RolloutConfig {
    RolloutConfig {
        record: true,
        ..self::steps(steps)
    }
}

/// The folder the environment variable `var` names, or `None` after a line saying that `what`
/// is skipped. The line is written to the terminal itself: the harness keeps what `eprintln!`
/// prints in a passing test to itself, so a skip would otherwise pass unseen.
pub fn data_dir(var: &str, what: &str) -> Option<PathBuf> {
    let dir = std::env::var_os(var).map(PathBuf::from);
    if dir.is_none() {
        // Nothing to do if the terminal is gone.
        let _ = writeln!(std::io::stderr(), "SKIPPED: {what} ({var} is unset)");
    }
    dir
}
