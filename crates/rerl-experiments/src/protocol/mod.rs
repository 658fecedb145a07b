//! The protocols: how a spec expands into cells and how a cell runs ([`crate::figure`] draws
//! the records).
//!
//! Data flows one way: [`expand`] turns a [`Spec`] into [`Cell`]s (a key, a seed and a
//! serialisable [`CellSpec`]) and [`CellSpec::run`] turns one cell into [`Metrics`].

use serde::{Deserialize, Serialize};

use crate::cell::{Keyed, RunContext};
use crate::seed::hash_of;
use crate::spec::{Protocol, Spec};
use crate::Result;

pub mod agent;
pub mod bandit;
pub mod grid;
pub mod overcooked;

/// Everything one cell needs to run, and nothing else: no closures, so a record's `params` is
/// the cell itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "protocol", rename_all = "snake_case")]
pub enum CellSpec {
    /// Figures 2 and 7: fit once on 2N demonstrations, evaluate on test environments.
    Bars(grid::FitCell),
    /// Figure 3: the same with 10 K demonstrations.
    DataEfficiency(grid::FitCell),
    /// Figure 4: fit, evaluate, query, refit, round after round.
    Interactive(grid::InteractiveCell),
    /// Figure 5: demonstrations from rollouts.
    OvercookedRollouts(overcooked::RolloutCell),
    /// Figure 5: demonstrations from windows of the human trials.
    OvercookedHuman(overcooked::human::HumanCell),
    /// Figure 6: a contextual bandit run.
    Bandit(bandit::BanditCell),
    /// The agent figure: a refinement run and the optimal agent in test environments.
    Agent(agent::AgentCell),
}

/// A cell of a sweep: its stable key, its seed and what it computes.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Unique within the spec; names every parameter that varies across the sweep.
    pub key: String,
    /// Derived from the figure seed and the key ([`crate::seed::derive_seed`]).
    pub seed: u64,
    /// The computation.
    pub spec: CellSpec,
}

impl Cell {
    /// The hash of the cell's spec (recorded beside its metrics).
    pub fn hash(&self) -> String {
        hash_of(&self.spec)
    }
}

/// What a cell measured, in the shape its protocol records.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Metrics {
    /// Figures 2, 3, 7.
    Bars(grid::BarsMetrics),
    /// Figure 4.
    Interactive(grid::InteractiveMetrics),
    /// Figure 5, rollouts.
    Overcooked(overcooked::OvercookedMetrics),
    /// Figure 5, human windows.
    Human(overcooked::human::HumanMetrics),
    /// Figure 6.
    Bandit(bandit::BanditMetrics),
    /// The agent figure.
    Agent(agent::AgentMetrics),
}

impl CellSpec {
    /// Runs the cell with `seed`.
    pub fn run(&self, seed: u64, context: &RunContext) -> Result<Metrics> {
        match self {
            CellSpec::Bars(c) | CellSpec::DataEfficiency(c) => c.run(seed).map(Metrics::Bars),
            CellSpec::Interactive(c) => c.run(seed).map(Metrics::Interactive),
            CellSpec::OvercookedRollouts(c) => c.run(seed, context).map(Metrics::Overcooked),
            CellSpec::OvercookedHuman(c) => c.run(seed, context).map(Metrics::Human),
            CellSpec::Bandit(c) => c.run(seed).map(Metrics::Bandit),
            CellSpec::Agent(c) => c.run(seed).map(Metrics::Agent),
        }
    }
}

fn wrap<T>(cells: Vec<Keyed<T>>, variant: impl Fn(T) -> CellSpec) -> Vec<Cell> {
    cells
        .into_iter()
        .map(|k| Cell {
            key: k.key,
            seed: k.seed,
            spec: variant(k.cell),
        })
        .collect()
}

/// The cells of `spec`, in a fixed order (shards slice by index).
pub fn expand(spec: &Spec) -> Result<Vec<Cell>> {
    let (figure, seed) = (spec.figure.as_str(), spec.seed);
    Ok(match &spec.protocol {
        Protocol::Bars(p) => wrap(p.expand(figure, seed)?, CellSpec::Bars),
        Protocol::DataEfficiency(p) => wrap(p.expand(figure, seed)?, CellSpec::DataEfficiency),
        Protocol::Interactive(p) => wrap(p.expand(figure, seed)?, CellSpec::Interactive),
        Protocol::Overcooked(p) => {
            let mut cells = wrap(p.expand(figure, seed), CellSpec::OvercookedRollouts);
            cells.extend(wrap(p.expand_human(figure, seed), CellSpec::OvercookedHuman));
            cells
        }
        Protocol::Bandit(p) => wrap(p.expand(figure, seed), CellSpec::Bandit),
        Protocol::Agent(p) => wrap(p.expand(figure, seed)?, CellSpec::Agent),
    })
}
