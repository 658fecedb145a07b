//! Protocol specs: the TOML files under `experiments/<fig>/`, parsed strictly.
//!
//! A spec names its figure and its records folder (`figure`, `name`), the figure seed, and
//! exactly one protocol table (`[bars]`, `[data_efficiency]`, `[interactive]`, `[overcooked]`,
//! `[bandit]`). Unknown keys, wrong types and missing required keys are errors that name the key
//! and the file. Its hash ([`Spec::hash`]) is taken over the parsed form, so comments and layout
//! do not count.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::protocol::bandit::BanditSpec;
use crate::protocol::grid::{BarsSpec, DataEfficiencySpec, InteractiveSpec};
use crate::protocol::overcooked::OvercookedSpec;
use crate::seed::hash_of;
use crate::{ExperimentError, Result};

/// The default figure seed (any fixed number; recorded in every manifest).
pub const DEFAULT_SEED: u64 = 20_210_000;

fn default_seed() -> u64 {
    DEFAULT_SEED
}

/// A parsed spec file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// The figure ("fig2"): the first part of every cell key and of the records folder.
    pub figure: String,
    /// The spec's name ("paper", "smoke"): records go to `experiments/records/<figure>/<name>/`.
    pub name: String,
    /// The figure seed every cell seed derives from.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// The figure's title (a default per protocol when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// Where the table and plots go when no `--out` is given, relative to the repository root
    /// (default: the records folder).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub figures: Option<PathBuf>,
    /// Figures 2 and 7: fit once on 2N demonstrations, AUC on test environments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bars: Option<BarsSpec>,
    /// Figure 3: more demonstrations for the LSTMs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data_efficiency: Option<DataEfficiencySpec>,
    /// Figure 4: the interactive setting.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interactive: Option<InteractiveSpec>,
    /// Figure 5: Overcooked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overcooked: Option<OvercookedSpec>,
    /// Figure 6: the contextual bandit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bandit: Option<BanditSpec>,
}

/// The one protocol of a spec.
#[derive(Debug, Clone, Copy)]
pub enum Protocol<'a> {
    /// `[bars]`.
    Bars(&'a BarsSpec),
    /// `[data_efficiency]`.
    DataEfficiency(&'a DataEfficiencySpec),
    /// `[interactive]`.
    Interactive(&'a InteractiveSpec),
    /// `[overcooked]`.
    Overcooked(&'a OvercookedSpec),
    /// `[bandit]`.
    Bandit(&'a BanditSpec),
}

/// A spec as read from a file: the text, verbatim, and its parsed form.
#[derive(Debug, Clone)]
pub struct SpecFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// The text, verbatim (the manifest stores it).
    pub text: String,
    /// The parsed, validated spec.
    pub spec: Spec,
}

impl SpecFile {
    /// Reads and validates the spec at `path`.
    pub fn read(path: &Path) -> Result<SpecFile> {
        let text = std::fs::read_to_string(path).map_err(ExperimentError::io(path))?;
        let spec = Spec::parse(&text, path)?;
        Ok(SpecFile {
            path: path.to_path_buf(),
            text,
            spec,
        })
    }
}

/// The key a TOML error is about: the backquoted name of "unknown field `x`" or "missing field
/// `x`", else the key at the start of the line the error points at.
fn error_key(message: &str, line: Option<&str>) -> Option<String> {
    for marker in ["unknown field `", "missing field `", "duplicate key `"] {
        if let Some(rest) = message.split(marker).nth(1) {
            return rest.split('`').next().map(str::to_string);
        }
    }
    let line = line?.trim();
    let (key, _) = line.split_once('=')?;
    let key = key.trim().trim_matches('"');
    (!key.is_empty() && !key.starts_with('[')).then(|| key.to_string())
}

impl Spec {
    /// Parses and validates spec `text`; errors name `file` and the key.
    pub fn parse(text: &str, file: &Path) -> Result<Spec> {
        let spec: Spec = toml::from_str(text).map_err(|e| {
            let (line_no, line) = match e.span() {
                Some(span) => {
                    let line_no = text[..span.start.min(text.len())].matches('\n').count();
                    (Some(line_no + 1), text.lines().nth(line_no))
                }
                None => (None, None),
            };
            let message = e.message().trim().to_string();
            ExperimentError::Spec {
                file: file.to_path_buf(),
                key: error_key(&message, line),
                message: match line_no {
                    Some(n) => format!("line {n}: {message}"),
                    None => message,
                },
            }
        })?;
        spec.validate().map_err(|(key, message)| ExperimentError::Spec {
            file: file.to_path_buf(),
            key: Some(key),
            message,
        })?;
        Ok(spec)
    }

    fn validate(&self) -> Result<(), (String, String)> {
        let count = [
            self.bars.is_some(),
            self.data_efficiency.is_some(),
            self.interactive.is_some(),
            self.overcooked.is_some(),
            self.bandit.is_some(),
        ]
        .iter()
        .filter(|&&b| b)
        .count();
        if count != 1 {
            return Err((
                "protocol".into(),
                format!(
                    "a spec has exactly one protocol table ([bars], [data_efficiency], \
                     [interactive], [overcooked] or [bandit]); this one has {count}"
                ),
            ));
        }
        for (key, value) in [("figure", &self.figure), ("name", &self.name)] {
            if value.is_empty() || value.contains(['/', '\\']) || value.starts_with('.') {
                return Err((key.into(), format!("{value:?} is not a folder name")));
            }
        }
        match self.protocol() {
            Protocol::Bars(p) => p.validate().map_err(|(k, m)| (format!("bars.{k}"), m)),
            Protocol::DataEfficiency(p) => p.validate().map_err(|(k, m)| (format!("data_efficiency.{k}"), m)),
            Protocol::Interactive(p) => p.validate().map_err(|(k, m)| (format!("interactive.{k}"), m)),
            Protocol::Overcooked(p) => p.validate().map_err(|(k, m)| (format!("overcooked.{k}"), m)),
            Protocol::Bandit(p) => p.validate().map_err(|(k, m)| (format!("bandit.{k}"), m)),
        }
    }

    /// The spec's protocol (exactly one, by validation).
    pub fn protocol(&self) -> Protocol<'_> {
        if let Some(p) = &self.bars {
            Protocol::Bars(p)
        } else if let Some(p) = &self.data_efficiency {
            Protocol::DataEfficiency(p)
        } else if let Some(p) = &self.interactive {
            Protocol::Interactive(p)
        } else if let Some(p) = &self.overcooked {
            Protocol::Overcooked(p)
        } else if let Some(p) = &self.bandit {
            Protocol::Bandit(p)
        } else {
            unreachable!("validated: a spec has one protocol")
        }
    }

    /// The hash of the parsed spec (FNV-1a of its JSON form), as 16 hex digits.
    pub fn hash(&self) -> String {
        hash_of(self)
    }

    /// The records folder under `root` (`<root>/<figure>/<name>`).
    pub fn records_dir(&self, root: &Path) -> PathBuf {
        root.join(&self.figure).join(&self.name)
    }
}
