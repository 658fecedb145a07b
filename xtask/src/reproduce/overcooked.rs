//! (Interim: the overcooked figure waits for its pieces in rerl-envs and rerl-baselines.)

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

use super::store::Record;
use super::{Scale, Sweep};

/// The sweep.
pub fn sweep(_scale: Scale, _seed: u64) -> Result<Sweep<'static>> {
    bail!("the overcooked figure is not wired yet: its environment is missing from rerl-envs")
}

/// Table and plots.
pub fn render(_records: &[Record], _base: &Path) -> Result<Vec<PathBuf>> {
    bail!("the overcooked figure is not wired yet")
}
