//! What a claim compares, read from the records with the structure the intervals need: each
//! value keeps its cluster (the training environment, or the run, whose values share one fitted
//! model) and its slot in the cluster (which test environment, at which N), so that RERL's value
//! is paired with a rival's on the same test environment.

use std::collections::{BTreeMap, BTreeSet};

use rerl_eval::windowed_average;

use super::{Column, Measure, Metric};
use crate::aggregate::summarise;
use crate::protocol::bandit::BanditMetrics;
use crate::protocol::grid::{BarsMetrics, InteractiveMetrics};
use crate::protocol::overcooked::OvercookedMetrics;
use crate::protocol::CellSpec;
use crate::registry::ModelKind;
use crate::store::Record;
use crate::Result;

/// What one comparison of a claim is about: a task (or a number of arms, or nothing for
/// figure 5) and a number (2N, demonstrations, labels, a window; 0 where the claim has none).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(super) struct Group {
    pub task: String,
    pub at: usize,
}

impl Group {
    pub fn new(task: impl Into<String>, at: usize) -> Group {
        Group {
            task: task.into(),
            at,
        }
    }
}

/// One value of a column in a group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Obs {
    /// The training environment's index (figures 2, 3, 4, 7) or the run's (figures 5, 6).
    pub cluster: usize,
    /// Where in the cluster: (the group's number, the test environment's index).
    pub slot: (usize, usize),
    /// What the record says of that test environment (its size, positives and every area the
    /// model scored there): two test environments of a cluster with the same mark in every
    /// column are copies of one environment (a crafting world's trajectories depend only on
    /// its object counts).
    pub mark: u64,
    pub value: f64,
}

/// Values by (group, column).
pub(super) type Aps = BTreeMap<(Group, Column), Vec<Obs>>;

/// The values of a group's column (NaN where undefined).
pub(super) fn plain(obs: &[Obs]) -> Vec<f64> {
    obs.iter().map(|o| o.value).collect()
}

/// The mean of a group's column, where it has a finite value.
pub(super) fn mean(aps: &Aps, group: &Group, column: Column) -> Option<f64> {
    let ci = summarise(&plain(aps.get(&(group.clone(), column))?));
    ci.mean.is_finite().then_some(ci.mean)
}

/// The groups of `aps`, in order.
pub(super) fn groups(aps: &Aps) -> BTreeSet<&Group> {
    aps.keys().map(|(g, _)| g).collect()
}

/// FNV-1a over 64-bit words (the marks; stable, unlike `std::hash`).
fn fnv(words: impl IntoIterator<Item = u64>) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    for w in words {
        for byte in w.to_le_bytes() {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    hash
}

fn at(values: &[f64], j: usize) -> u64 {
    values.get(j).copied().unwrap_or(f64::NAN).to_bits()
}

/// A figure-2 record's values, one per test environment, with their marks.
fn bars_obs(m: &BarsMetrics, cluster: usize, at_n: usize, metric: Metric) -> Vec<Obs> {
    let a = &m.aucs;
    let area = match metric {
        Metric::Ap => &a.ap,
        Metric::RocAuc => &a.roc_auc,
        Metric::Trapezoid => &a.trapezoid,
    };
    (0..a.ap.len())
        .map(|j| Obs {
            cluster,
            slot: (at_n, j),
            mark: fnv([
                m.test_trajectories.get(j).copied().unwrap_or(0) as u64,
                m.test_positives.get(j).copied().unwrap_or(0) as u64,
                at(&a.ap, j),
                at(&a.roc_auc, j),
                at(&a.trapezoid, j),
            ]),
            value: area.get(j).copied().unwrap_or(f64::NAN),
        })
        .collect()
}

/// One value per cluster (figures 4, 5 and 6 record one per run and slot).
fn single(cluster: usize, at_n: usize, value: f64) -> Obs {
    Obs {
        cluster,
        slot: (at_n, 0),
        mark: value.to_bits(),
        value,
    }
}

/// The values a claim compares, from `records` (already the current cells of their spec).
/// Figure 4's `passive` records are figure 2's paper records: RERL with 2N randomly sampled
/// labelled demonstrations, the baseline the paper compares the interactive rounds with.
pub(super) fn values(records: &[Record], measure: Measure, metric: Metric) -> Result<Aps> {
    let mut out = Aps::new();
    let column = |m: &crate::ModelSpec| Column::Model(m.kind());
    for r in records {
        match (&r.params, measure) {
            (CellSpec::Bars(c), Measure::Bars(w)) if c.world == w => {
                let m: BarsMetrics = r.metrics_as()?;
                out.entry((Group::new(c.task.clone(), 2 * c.n), column(&c.model)))
                    .or_default()
                    .extend(bars_obs(&m, c.train, 2 * c.n, metric));
            }
            (CellSpec::OvercookedRollouts(c), Measure::Overcooked) => {
                let m: OvercookedMetrics = r.metrics_as()?;
                let area = match metric {
                    Metric::Ap => m.auc.ap,
                    Metric::RocAuc => m.auc.roc_auc.unwrap_or(f64::NAN),
                    Metric::Trapezoid => m.auc.trapezoid,
                };
                out.entry((Group::new("", c.count), column(&c.model)))
                    .or_default()
                    .push(single(c.run, c.count, area));
            }
            (CellSpec::DataEfficiency(c), Measure::DataEfficiency) => {
                let m: BarsMetrics = r.metrics_as()?;
                let k = c.k.unwrap_or(1);
                out.entry((Group::new(c.task.clone(), 0), Column::Data(c.model.kind(), k)))
                    .or_default()
                    .extend(bars_obs(&m, c.train, 0, Metric::Ap));
            }
            (CellSpec::Interactive(c), Measure::Interactive(w))
                if c.cell.world == w && c.cell.model.kind() == ModelKind::Rerl =>
            {
                let m: InteractiveMetrics = r.metrics_as()?;
                // The first round has had no queries: it is the passive protocol itself.
                for (&labels, &ap) in m.train_size.iter().zip(&m.aucs.ap).skip(1) {
                    out.entry((Group::new(c.cell.task.clone(), labels), Column::Interactive))
                        .or_default()
                        .push(single(c.cell.train, labels, ap));
                }
            }
            (CellSpec::Bandit(c), Measure::Bandit) => {
                let m: BanditMetrics = r.metrics_as()?;
                for (w, regret) in windowed_average(&m.regret, m.window.max(1))
                    .into_iter()
                    .enumerate()
                {
                    out.entry((Group::new(format!("k = {}", c.k), w + 1), column(&c.model)))
                        .or_default()
                        .push(single(c.run, w + 1, regret));
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

/// Figure 4's baseline: RERL on 2N randomly sampled demonstrations of `world` in figure 2's
/// paper records, at the numbers of labels the interactive rounds reach.
pub(super) fn passive(records: &[Record], interactive: &Aps, world: rerl_envs::WorldKind) -> Result<Aps> {
    let wanted: BTreeSet<&Group> = groups(interactive);
    let mut out = Aps::new();
    for (g, obs) in values(records, Measure::Bars(world), Metric::Ap)? {
        if g.1 == Column::Model(ModelKind::Rerl) && wanted.contains(&g.0) {
            out.insert((g.0, Column::Passive), obs);
        }
    }
    Ok(out)
}

/// The variant's values, with the columns it does not run taken from the paper's for the
/// groups it has.
pub(super) fn merged(paper: &Aps, variant: &Aps) -> Aps {
    let groups = groups(variant);
    let columns: BTreeSet<&Column> = variant.keys().map(|(_, m)| m).collect();
    let mut out = variant.clone();
    for ((g, m), v) in paper {
        if groups.contains(g) && !columns.contains(m) {
            out.insert((g.clone(), *m), v.clone());
        }
    }
    out
}

/// The unit a claim of "most" or "all" counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Each group: a (task, 2N) pair, a demonstration count, a (task, labels) pair, a (k,
    /// window) pair.
    Groups,
    /// Each task, its groups pooled (the clusters are shared: the Ns of a training environment
    /// see the same test environments).
    Tasks,
    /// Each task's last group (figure 6: the last window of each number of arms).
    Last,
}

impl Unit {
    /// Its name in tables, for `measure`.
    pub fn label(self, measure: Measure) -> &'static str {
        match (self, measure) {
            (Unit::Groups, Measure::Bars(_)) => "per (task, 2N)",
            (Unit::Groups, Measure::Overcooked) => "per count",
            (Unit::Groups, Measure::DataEfficiency) => "per task",
            (Unit::Groups, Measure::Interactive(_)) => "per (task, labels)",
            (Unit::Groups, Measure::Bandit) => "per (k, window)",
            (Unit::Tasks, Measure::Bandit) => "per k, windows pooled",
            (Unit::Tasks, _) => "per task, pooled",
            (Unit::Last, _) => "per k, last window",
        }
    }

    /// `aps` regrouped into this unit's groups.
    pub(super) fn regroup(self, aps: &Aps) -> Aps {
        match self {
            Unit::Groups => aps.clone(),
            Unit::Tasks => {
                let mut out = Aps::new();
                for ((g, c), obs) in aps {
                    out.entry((Group::new(g.task.clone(), 0), *c))
                        .or_default()
                        .extend(obs);
                }
                out
            }
            Unit::Last => {
                let mut last: BTreeMap<&str, usize> = BTreeMap::new();
                for g in groups(aps) {
                    let e = last.entry(g.task.as_str()).or_insert(g.at);
                    *e = (*e).max(g.at);
                }
                aps.iter()
                    .filter(|((g, _), _)| last.get(g.task.as_str()) == Some(&g.at))
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect()
            }
        }
    }
}

/// A group's test environments counted once: the slots of each cluster, the first of every
/// set of slots whose marks agree in all of `columns` (and whose number agrees) kept.
pub(super) fn distinct_slots(
    aps: &Aps,
    group: &Group,
    columns: &[Column],
) -> BTreeSet<(usize, (usize, usize))> {
    let mut marks: BTreeMap<(usize, (usize, usize)), Vec<u64>> = BTreeMap::new();
    for c in columns {
        for o in aps
            .get(&(group.clone(), *c))
            .map(Vec::as_slice)
            .unwrap_or_default()
        {
            marks.entry((o.cluster, o.slot)).or_default().push(o.mark);
        }
    }
    let mut seen: BTreeSet<(usize, usize, Vec<u64>)> = BTreeSet::new();
    let mut kept = BTreeSet::new();
    for ((cluster, slot), m) in marks {
        if seen.insert((cluster, slot.0, m)) {
            kept.insert((cluster, slot));
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(cluster: usize, j: usize, mark: u64, value: f64) -> Obs {
        Obs {
            cluster,
            slot: (6, j),
            mark,
            value,
        }
    }

    #[test]
    fn copies_are_counted_once_per_cluster() {
        let g = Group::new("c1", 6);
        let mut aps = Aps::new();
        let rerl = Column::Model(ModelKind::Rerl);
        let lm = Column::Model(ModelKind::LstmLm);
        // Cluster 0: slots 1 and 2 agree in both columns (a copy); cluster 1: slot 1 agrees
        // with slot 0 for RERL only (not a copy); the same marks in another cluster are kept.
        // Both columns observe the same (cluster, slot)s; each gives (mark, value).
        let slots = [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1)];
        for (column, marked) in [
            (rerl, [(1, 0.2), (2, 0.5), (2, 0.5), (1, 0.2), (1, 0.2)]),
            (lm, [(7, 0.1), (8, 0.3), (8, 0.3), (7, 0.1), (9, 0.4)]),
        ] {
            let seen = slots
                .iter()
                .zip(marked)
                .map(|(&(c, j), (mark, value))| obs(c, j, mark, value));
            aps.insert((g.clone(), column), seen.collect());
        }
        let kept = distinct_slots(&aps, &g, &[rerl, lm]);
        assert_eq!(kept.len(), 4, "{kept:?}");
        assert!(!kept.contains(&(0, (6, 2))));
        assert_eq!(distinct_slots(&aps, &g, &[rerl]).len(), 3);
    }

    #[test]
    fn a_variant_borrows_the_models_it_does_not_run() {
        let (rerl, lm) = (Column::Model(ModelKind::Rerl), Column::Model(ModelKind::LstmLm));
        let mut paper = Aps::new();
        for task in ["c1", "c2"] {
            paper.insert((Group::new(task, 6), rerl), vec![obs(0, 0, 1, 0.1)]);
            paper.insert((Group::new(task, 6), lm), vec![obs(0, 0, 2, 0.2)]);
        }
        let mut variant = Aps::new();
        variant.insert((Group::new("c2", 6), rerl), vec![obs(0, 0, 3, 0.9)]);
        let both = merged(&paper, &variant);
        assert_eq!(both.len(), 2);
        assert_eq!(both[&(Group::new("c2", 6), rerl)][0].value, 0.9);
        assert_eq!(both[&(Group::new("c2", 6), lm)][0].value, 0.2);
        assert!(!both.contains_key(&(Group::new("c1", 6), lm)));
    }

    #[test]
    fn tasks_pool_their_groups_and_last_keeps_the_last() {
        let mut aps = Aps::new();
        let rerl = Column::Model(ModelKind::Rerl);
        for (task, at) in [("c1", 6), ("c1", 10), ("c2", 6)] {
            aps.insert((Group::new(task, at), rerl), vec![obs(0, 0, 1, at as f64)]);
        }
        let pooled = Unit::Tasks.regroup(&aps);
        assert_eq!(pooled.len(), 2);
        assert_eq!(pooled[&(Group::new("c1", 0), rerl)].len(), 2);
        let last = Unit::Last.regroup(&aps);
        assert!(last.contains_key(&(Group::new("c1", 10), rerl)));
        assert!(!last.contains_key(&(Group::new("c1", 6), rerl)));
        assert!(last.contains_key(&(Group::new("c2", 6), rerl)));
    }
}
