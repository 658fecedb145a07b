//! Argument parsers and input reading shared by the subcommands.

use std::io::Read;
use std::path::{Path, PathBuf};

use anyhow::Context;
use rerl_lang::{Alphabet, CostModel};

/// Parses `--cost`: a preset name or the textual form `symbol=20,concat=5,...`.
pub fn cost_model(text: &str) -> Result<CostModel, String> {
    CostModel::parse(text).map_err(|e| e.to_string())
}

/// Parses `--alphabet`: the symbols, in order.
pub fn alphabet(text: &str) -> Result<Alphabet, String> {
    Alphabet::new(text).map_err(|e| e.to_string())
}

/// The help text shared by every `--cost` option.
pub const COST_HELP: &str = "Cost model: table2 (the paper's bandit costs), table4 (gridworld costs), \
    uniform, or the textual form symbol=20,concat=5,union=30,star=20,option=20,epsilon=20";

/// A file to read, or `-` for standard input.
#[derive(Debug, Clone)]
pub struct Source {
    path: Option<PathBuf>,
}

impl Source {
    /// `-` is standard input; anything else a path.
    pub fn new(arg: &Path) -> Self {
        Source {
            path: (arg != Path::new("-")).then(|| arg.to_path_buf()),
        }
    }

    /// How error messages name this source.
    pub fn name(&self) -> String {
        match &self.path {
            Some(p) => p.display().to_string(),
            None => "<stdin>".to_string(),
        }
    }

    /// The whole text.
    pub fn read(&self) -> anyhow::Result<String> {
        match &self.path {
            Some(p) => std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display())),
            None => {
                let mut text = String::new();
                std::io::stdin()
                    .read_to_string(&mut text)
                    .context("cannot read standard input")?;
                Ok(text)
            }
        }
    }
}
