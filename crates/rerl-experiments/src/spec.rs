//! Protocol specs: the TOML files under `experiments/<fig>/`, parsed strictly.
//!
//! A spec names its figure and its records folder (`figure`, `name`), the figure seed, and
//! exactly one protocol table (`[bars]`, `[data_efficiency]`, `[interactive]`, `[overcooked]`,
//! `[bandit]`, `[agent]`). Unknown keys, wrong types and missing required keys are errors that name the key
//! and the file. Its hash ([`Spec::hash`]) is taken over the parsed form, so comments and layout
//! do not count.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::check::{Check, Invalid, SpecProblem};
use crate::protocol::agent::AgentSpec;
use crate::protocol::bandit::BanditSpec;
use crate::protocol::grid::{BarsSpec, DataEfficiencySpec, InteractiveSpec};
use crate::protocol::overcooked::OvercookedSpec;
use crate::seed::hash_of;
use crate::toml_read::{self, Failure};
use crate::{ExperimentError, Result};

/// The default figure seed (any fixed number; recorded in every manifest).
pub const DEFAULT_SEED: u64 = 20_210_000;

/// A parsed spec file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spec {
    /// The figure ("fig2"): the first part of every cell key and of the records folder.
    pub figure: String,
    /// The spec's name ("paper", "smoke"): records go to `experiments/records/<figure>/<name>/`.
    pub name: String,
    /// The figure seed every cell seed derives from.
    pub seed: u64,
    /// The figure's title (a default per protocol when absent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// Where the table and plots go when no `--out` is given, relative to the repository root
    /// (default: the records folder).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub figures: Option<PathBuf>,
    /// The spec's one protocol table (serialised under its table's name).
    #[serde(flatten)]
    pub protocol: Protocol,
}

/// The protocol of a spec: which table it has, with its settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// `[bars]`: figures 2 and 7, fit once on 2N demonstrations, AUC on test environments.
    Bars(BarsSpec),
    /// `[data_efficiency]`: figure 3, more demonstrations for the LSTMs.
    DataEfficiency(DataEfficiencySpec),
    /// `[interactive]`: figure 4, the interactive setting.
    Interactive(InteractiveSpec),
    /// `[overcooked]`: figure 5, Overcooked.
    Overcooked(OvercookedSpec),
    /// `[bandit]`: figure 6, the contextual bandit.
    Bandit(BanditSpec),
    /// `[agent]`: an agent on the inferred reward, refined by the demonstrator (issue 21).
    Agent(AgentSpec),
}

impl Protocol {
    /// The name of its table in a spec file.
    pub fn table(&self) -> &'static str {
        match self {
            Protocol::Bars(_) => "bars",
            Protocol::DataEfficiency(_) => "data_efficiency",
            Protocol::Interactive(_) => "interactive",
            Protocol::Overcooked(_) => "overcooked",
            Protocol::Bandit(_) => "bandit",
            Protocol::Agent(_) => "agent",
        }
    }

    fn validate(&self) -> Check {
        match self {
            Protocol::Bars(p) => p.validate(),
            Protocol::DataEfficiency(p) => p.validate(),
            Protocol::Interactive(p) => p.validate(),
            Protocol::Overcooked(p) => p.validate(),
            Protocol::Bandit(p) => p.validate(),
            Protocol::Agent(p) => p.validate(),
        }
        .map_err(|e| e.under(self.table()))
    }
}

/// A spec file's tables as read, before the check that it has exactly one protocol. Read key
/// by key (not through `#[serde(flatten)]`, which would buffer the protocol's table and lose
/// the key paths and lines its errors point at).
struct Tables {
    figure: String,
    name: String,
    seed: u64,
    title: Option<String>,
    figures: Option<PathBuf>,
    protocols: Vec<Protocol>,
}

impl<'de> Deserialize<'de> for Tables {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> std::result::Result<Tables, D::Error> {
        use serde::de::{Error, MapAccess, Visitor};

        #[derive(Deserialize)]
        #[serde(field_identifier, rename_all = "snake_case")]
        enum Key {
            Figure,
            Name,
            Seed,
            Title,
            Figures,
            Bars,
            DataEfficiency,
            Interactive,
            Overcooked,
            Bandit,
            Agent,
        }

        struct TablesVisitor;

        impl<'de> Visitor<'de> for TablesVisitor {
            type Value = Tables;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a protocol spec")
            }

            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Tables, A::Error> {
                let (mut figure, mut name, mut seed, mut title, mut figures) = (None, None, None, None, None);
                let mut protocols = Vec::new();
                while let Some(key) = map.next_key::<Key>()? {
                    match key {
                        Key::Figure => figure = Some(map.next_value()?),
                        Key::Name => name = Some(map.next_value()?),
                        Key::Seed => seed = Some(map.next_value()?),
                        Key::Title => title = Some(map.next_value()?),
                        Key::Figures => figures = Some(map.next_value()?),
                        Key::Bars => protocols.push(Protocol::Bars(map.next_value()?)),
                        Key::DataEfficiency => protocols.push(Protocol::DataEfficiency(map.next_value()?)),
                        Key::Interactive => protocols.push(Protocol::Interactive(map.next_value()?)),
                        Key::Overcooked => protocols.push(Protocol::Overcooked(map.next_value()?)),
                        Key::Bandit => protocols.push(Protocol::Bandit(map.next_value()?)),
                        Key::Agent => protocols.push(Protocol::Agent(map.next_value()?)),
                    }
                }
                Ok(Tables {
                    figure: figure.ok_or_else(|| A::Error::missing_field("figure"))?,
                    name: name.ok_or_else(|| A::Error::missing_field("name"))?,
                    seed: seed.unwrap_or(DEFAULT_SEED),
                    title,
                    figures,
                    protocols,
                })
            }
        }

        deserializer.deserialize_map(TablesVisitor)
    }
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

/// Reads a `T` from the TOML `text` of `file`; an error names the file, the line and the key.
pub(crate) fn read_toml<T: serde::de::DeserializeOwned>(text: &str, file: &Path) -> Result<T> {
    toml_read::from_str(text).map_err(|failure| {
        let line = |span: Option<std::ops::Range<usize>>| {
            span.map(|span| text[..span.start.min(text.len())].matches('\n').count())
        };
        let (key, problem) = match failure {
            Failure::Syntax(source) => (
                None,
                SpecProblem::Toml {
                    line: line(source.span()),
                    source,
                },
            ),
            Failure::Shape(source) => (
                source.key(),
                SpecProblem::Shape {
                    line: line(source.span.clone()),
                    source,
                },
            ),
        };
        ExperimentError::Spec {
            file: file.to_path_buf(),
            key,
            problem,
        }
    })
}

impl Spec {
    /// Parses and validates spec `text`; errors name `file` and the key.
    pub fn parse(text: &str, file: &Path) -> Result<Spec> {
        let tables: Tables = read_toml(text, file)?;
        let spec = Spec::from_tables(tables).map_err(|e| ExperimentError::spec(file, e))?;
        spec.validate().map_err(|e| ExperimentError::spec(file, e))?;
        Ok(spec)
    }

    fn from_tables(mut tables: Tables) -> std::result::Result<Spec, Invalid> {
        if tables.protocols.len() != 1 {
            return Err(Invalid::at(
                "protocol",
                SpecProblem::Protocols(tables.protocols.len()),
            ));
        }
        Ok(Spec {
            figure: tables.figure,
            name: tables.name,
            seed: tables.seed,
            title: tables.title,
            figures: tables.figures,
            protocol: tables.protocols.remove(0),
        })
    }

    fn validate(&self) -> Check {
        for (key, value) in [("figure", &self.figure), ("name", &self.name)] {
            if value.is_empty() || value.contains(['/', '\\']) || value.starts_with('.') {
                return Err(Invalid::at(key, SpecProblem::FolderName(value.clone())));
            }
        }
        self.protocol.validate()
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
