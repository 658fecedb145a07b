//! The sensitivity report: the paper's claims under every reading of `experiments/sensitivity.toml`.
//!
//! Each claim is measured from the records of the paper spec and of every variant of its
//! figure. A variant that runs only some models (say RERL with K = 3) borrows the other models'
//! numbers from the paper records of the same cells (same keys, same seeds); a variant that runs
//! only some tasks is judged on those. A verdict follows a rule stated once per claim from the
//! claim's own words (see [`Claim::rule`]); the claims are about RERL against the LSTM
//! baselines, and a line per claim adds RERL against the DFA learners where they ran.

use std::collections::{BTreeMap, BTreeSet};

use rerl_envs::WorldKind;

use crate::aggregate::{format_ci, summarise};
use crate::protocol::grid::{BarsMetrics, PAPER_DEMOS_PER_K};
use crate::protocol::overcooked::OvercookedMetrics;
use crate::protocol::CellSpec;
use crate::registry::ModelKind;
use crate::variants::Rules;
use crate::Result;

mod report;

pub use report::report;

/// A column of a claim's table: a model's values, or what the claim derives from them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Column {
    /// The model's values.
    Model(ModelKind),
    /// The model trained on K times the data (figure 3's `Kx`).
    Data(ModelKind, usize),
    /// RERL after the first round of figure 4.
    FirstRound,
    /// RERL after the last round of figure 4.
    LastRound,
}

impl std::fmt::Display for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Column::Model(m) => write!(f, "{m}"),
            Column::Data(m, k) => write!(f, "{m} {k}x"),
            Column::FirstRound => write!(f, "{} first round", ModelKind::Rerl),
            Column::LastRound => write!(f, "{} last round", ModelKind::Rerl),
        }
    }
}

const RERL: Column = Column::Model(ModelKind::Rerl);

/// The columns of `models`.
fn of_models(models: &[ModelKind]) -> Vec<Column> {
    models.iter().copied().map(Column::Model).collect()
}

/// How a claim fares under one reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The claim holds, by its rule.
    Holds,
    /// It holds in part.
    Partly,
    /// It does not hold.
    DoesNot,
    /// The reading's records are not there yet.
    NotRun,
}

impl Verdict {
    /// The word in tables.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Partly => "partly",
            Verdict::DoesNot => "does not",
            Verdict::NotRun => "not run",
        }
    }
}

/// A share as the rules say it: "half", "a third", else a percentage.
fn share_words(share: f64) -> String {
    const WORDS: [(f64, &str); 5] = [
        (1.0 / 2.0, "half"),
        (1.0 / 3.0, "a third"),
        (2.0 / 3.0, "two thirds"),
        (1.0 / 4.0, "a quarter"),
        (3.0 / 4.0, "three quarters"),
    ];
    WORDS
        .iter()
        .find(|(x, _)| (x - share).abs() < 1e-9)
        .map_or_else(|| format!("{:.0}%", share * 100.0), |(_, w)| w.to_string())
}

/// What a claim compares, in its figure's records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Figures 2 and 7: per (task, 2N) of a world, RERL's mean AP above both LSTMs'.
    Bars(WorldKind),
    /// Figure 5: per demonstration count, RERL's mean AP above both LSTMs'.
    Overcooked,
    /// Figure 3: per task, RERL with 1x data at least both LSTMs with 2x.
    DataEfficiency,
    /// Figure 4: per task of a world, RERL's mean AP after the last round of queries above the
    /// first round's by more than the first round's 95% half-width.
    Interactive(WorldKind),
    /// Figure 6: per number of arms, RERL's mean regret over the last window below every
    /// baseline's.
    Bandit,
}

/// Which area under a curve a table compares: the grid and Overcooked records keep all three, so
/// a reading of the metric needs no rerun.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Average precision (the paper's "AUC", the headline).
    Ap,
    /// ROC-AUC.
    RocAuc,
    /// The trapezoidal area under the precision-recall curve.
    Trapezoid,
}

impl Metric {
    /// Every metric, the headline first.
    pub const ALL: [Metric; 3] = [Metric::Ap, Metric::RocAuc, Metric::Trapezoid];

    /// Its name in tables.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Ap => "AP",
            Metric::RocAuc => "ROC-AUC",
            Metric::Trapezoid => "trapezoid",
        }
    }
}

/// A claim of the paper, measured on one figure.
#[derive(Debug, Clone)]
pub struct Claim {
    /// The figure whose records measure it.
    pub figure: &'static str,
    /// What it compares.
    pub measure: Measure,
    /// The paper's words.
    pub quote: &'static str,
}

/// The claims the sweep measures.
pub const CLAIMS: [Claim; 7] = [
    Claim {
        figure: "fig2",
        measure: Measure::Bars(WorldKind::Crafting),
        quote: "RERL outperforms baseline models in most tasks. (Figure 2, crafting world)",
    },
    Claim {
        figure: "fig2",
        measure: Measure::Bars(WorldKind::Collection),
        quote: "RERL outperforms baseline models in most tasks. (Figure 2, object collection)",
    },
    Claim {
        figure: "fig7",
        measure: Measure::Bars(WorldKind::Crafting),
        quote: "Figure 7 shows that even though the performance of all the methods drop, RERL \
                outperforms all the baseline models. (Figure 7, non-structured crafting tasks)",
    },
    Claim {
        figure: "fig5",
        measure: Measure::Overcooked,
        quote: "RERL outperforms LSTM models at all numbers of demonstration. (Figure 5, Overcooked)",
    },
    Claim {
        figure: "fig3",
        measure: Measure::DataEfficiency,
        quote: "In more than half of the tasks, baseline models do not perform better than RERL, \
                even with a double amount of RERL's training data. (Figure 3)",
    },
    Claim {
        figure: "fig4",
        measure: Measure::Interactive(WorldKind::Crafting),
        quote: "For the crafting tasks, the benefit of using interactive learning is salient. \
                [...] the performance of RERL improves significantly when the trajectories are \
                proposed and labeled. (Figure 4)",
    },
    Claim {
        figure: "fig6",
        measure: Measure::Bandit,
        quote: "RERL learns the fastest and achieves the lowest regret compared to all the \
                baselines. (Figure 6)",
    },
];

impl Claim {
    /// The rule, stated once.
    pub fn rule(&self, rules: &Rules) -> String {
        let most = format!(
            "in more than {} of the {{}}; partly: in at least {p}; does not: below {p}.",
            share_words(rules.most_holds),
            p = share_words(rules.most_partly)
        );
        let every = |cases: &str| {
            format!(
                "Holds: at every {cases}; partly: at more than {} of them; does not: otherwise.",
                share_words(rules.every_partly)
            )
        };
        match self.measure {
            Measure::Bars(_) => format!(
                "A (task, 2N) pair counts for RERL when its mean AP is above both LSTMs'. Holds: \
                 RERL is best {}",
                most.replace("{}", "pairs")
            ),
            Measure::Overcooked => format!(
                "A demonstration count counts for RERL when its mean AP is above both LSTMs'. {}",
                every("count")
            ),
            Measure::DataEfficiency => {
                let demos = |times: usize| 2 * PAPER_DEMOS_PER_K * times;
                format!(
                    "A task counts for RERL when its mean AP with {}x data ({} demonstrations) is \
                     at least both LSTMs' with {}x ({}). Holds: {}",
                    rules.rerl_data,
                    demos(rules.rerl_data),
                    rules.lstm_data,
                    demos(rules.lstm_data),
                    most.replace("{}", "tasks")
                )
            }
            Measure::Interactive(_) => format!(
                "A task counts when RERL's mean AP after the last round of queries is above the \
                 first round's by more than the first round's 95% half-width. Holds: {}",
                most.replace("{}", "tasks")
            ),
            Measure::Bandit => format!(
                "A number of arms counts for RERL when its mean regret over the last window is \
                 below every baseline's. {}",
                every("number of arms")
            ),
        }
    }

    /// `won` of `of` cases by the rules: a claim about most cases against the shares of
    /// `most_holds` (more than) and `most_partly` (at least), one about every case against all of
    /// them and `every_partly` (more than).
    fn verdict(&self, rules: &Rules, won: usize, of: usize) -> Verdict {
        if of == 0 {
            return Verdict::NotRun;
        }
        let share = won as f64 / of as f64;
        let (holds, partly) = match self.measure {
            Measure::Bars(_) | Measure::DataEfficiency | Measure::Interactive(_) => {
                (share > rules.most_holds, share >= rules.most_partly)
            }
            Measure::Overcooked | Measure::Bandit => (won == of, share > rules.every_partly),
        };
        if holds {
            Verdict::Holds
        } else if partly {
            Verdict::Partly
        } else {
            Verdict::DoesNot
        }
    }

    /// Whether its records keep ROC-AUC and the trapezoid beside AP.
    fn has_metrics(&self) -> bool {
        matches!(self.measure, Measure::Bars(_) | Measure::Overcooked)
    }

    /// Its name in tables and in the summary figure (`fig2 crafting`, `fig5`).
    pub fn title(&self) -> String {
        match self.measure {
            Measure::Bars(w) | Measure::Interactive(w) => format!("{} {w}", self.figure),
            _ => self.figure.to_string(),
        }
    }

    /// The table's columns: keys of [`values`], pooled over the groups.
    fn columns(&self, rules: &Rules) -> Vec<Column> {
        use ModelKind::*;
        match self.measure {
            Measure::Bars(_) => of_models(&[Rerl, LstmLm, LstmCls, Rpni, Edsm]),
            Measure::Overcooked => of_models(&[Rerl, LstmLm, LstmCls]),
            Measure::DataEfficiency => data_efficiency(rules).to_vec(),
            Measure::Interactive(_) => vec![Column::FirstRound, Column::LastRound],
            Measure::Bandit => {
                of_models(&[Rerl, LogisticRegression, DecisionTree, RandomForest, Mlp, Random])
            }
        }
    }

    /// Groups that count for RERL, of the groups measured.
    fn wins(&self, rules: &Rules, values: &Aps) -> (usize, usize) {
        match self.measure {
            Measure::Bars(_) | Measure::Overcooked => {
                wins(values, RERL, &of_models(&ModelKind::LSTMS), |r, o| r > o)
            }
            Measure::DataEfficiency => {
                let [rerl, lstms @ ..] = data_efficiency(rules);
                wins(values, rerl, &lstms, |r, o| r >= o)
            }
            Measure::Interactive(_) => {
                let groups: BTreeSet<&String> = values.keys().map(|(g, _)| g).collect();
                let (mut won, mut of) = (0, 0);
                for g in groups {
                    let get = |c: Column| values.get(&(g.clone(), c)).map(|v| summarise(v));
                    let (Some(first), Some(last)) = (get(Column::FirstRound), get(Column::LastRound)) else {
                        continue;
                    };
                    if !(first.mean.is_finite() && last.mean.is_finite()) {
                        continue;
                    }
                    of += 1;
                    let margin = if first.half_width.is_finite() {
                        first.half_width
                    } else {
                        0.0
                    };
                    won += usize::from(last.mean - first.mean > margin);
                }
                (won, of)
            }
            Measure::Bandit => {
                let rivals: BTreeSet<Column> =
                    values.keys().map(|(_, c)| *c).filter(|c| *c != RERL).collect();
                let rivals: Vec<Column> = rivals.into_iter().collect();
                wins(values, RERL, &rivals, |r, o| r < o)
            }
        }
    }
}

/// Figure 3's claim: RERL with `rerl_data` x data against both LSTMs with `lstm_data` x.
fn data_efficiency(rules: &Rules) -> [Column; 3] {
    [
        Column::Data(ModelKind::Rerl, rules.rerl_data),
        Column::Data(ModelKind::LstmLm, rules.lstm_data),
        Column::Data(ModelKind::LstmCls, rules.lstm_data),
    ]
}

/// APs by (group, column): group = (task, 2N) for the grid figures, (count) for figure 5.
type Aps = BTreeMap<(String, Column), Vec<f64>>;

/// The values a claim compares, from `records` (already the current cells of their spec), by
/// (group, column).
fn values(records: &[crate::store::Record], measure: Measure, metric: Metric) -> Result<Aps> {
    let mut out = Aps::new();
    let column = |m: &crate::ModelSpec| Column::Model(m.kind());
    for r in records {
        match (&r.params, measure) {
            (CellSpec::Bars(c), Measure::Bars(w)) if c.world == w => {
                let m: BarsMetrics = r.metrics_as()?;
                let area = match metric {
                    Metric::Ap => &m.aucs.ap,
                    Metric::RocAuc => &m.aucs.roc_auc,
                    Metric::Trapezoid => &m.aucs.trapezoid,
                };
                out.entry((format!("{} 2N={}", c.task, 2 * c.n), column(&c.model)))
                    .or_default()
                    .extend(area);
            }
            (CellSpec::OvercookedRollouts(c), Measure::Overcooked) => {
                let m: OvercookedMetrics = r.metrics_as()?;
                let area = match metric {
                    Metric::Ap => m.auc.ap,
                    Metric::RocAuc => m.auc.roc_auc.unwrap_or(f64::NAN),
                    Metric::Trapezoid => m.auc.trapezoid,
                };
                out.entry((format!("{:>4} demonstrations", c.count), column(&c.model)))
                    .or_default()
                    .push(area);
            }
            (CellSpec::DataEfficiency(c), Measure::DataEfficiency) => {
                let m: BarsMetrics = r.metrics_as()?;
                let k = c.k.unwrap_or(1);
                out.entry((c.task.clone(), Column::Data(c.model.kind(), k)))
                    .or_default()
                    .extend(&m.aucs.ap);
            }
            (CellSpec::Interactive(c), Measure::Interactive(w))
                if c.cell.world == w && c.cell.model.kind() == ModelKind::Rerl =>
            {
                let m: crate::protocol::grid::InteractiveMetrics = r.metrics_as()?;
                if let (Some(&first), Some(&last)) = (m.aucs.ap.first(), m.aucs.ap.last()) {
                    let task = c.cell.task.clone();
                    out.entry((task.clone(), Column::FirstRound))
                        .or_default()
                        .push(first);
                    out.entry((task, Column::LastRound)).or_default().push(last);
                }
            }
            (CellSpec::Bandit(c), Measure::Bandit) => {
                let m: crate::protocol::bandit::BanditMetrics = r.metrics_as()?;
                let tail = &m.regret[m.regret.len().saturating_sub(m.window.max(1))..];
                if !tail.is_empty() {
                    out.entry((format!("k = {}", c.k), column(&c.model)))
                        .or_default()
                        .push(tail.iter().sum::<f64>() / tail.len() as f64);
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

/// The variant's APs, with the models it does not run taken from the paper's for the groups
/// it has.
fn merged(paper: &Aps, variant: &Aps) -> Aps {
    let groups: BTreeSet<&String> = variant.keys().map(|(g, _)| g).collect();
    let models: BTreeSet<&Column> = variant.keys().map(|(_, m)| m).collect();
    let mut out = variant.clone();
    for ((g, m), v) in paper {
        if groups.contains(g) && !models.contains(m) {
            out.insert((g.clone(), *m), v.clone());
        }
    }
    out
}

/// A reading's values under each metric, in the order of [`Metric::ALL`].
type ByMetric = [Aps; 3];

fn measured(records: &[crate::store::Record], measure: Measure) -> Result<ByMetric> {
    Ok([
        values(records, measure, Metric::Ap)?,
        values(records, measure, Metric::RocAuc)?,
        values(records, measure, Metric::Trapezoid)?,
    ])
}

/// One row of a claim's table.
struct Row {
    reading: String,
    /// The verdict by AP, ROC-AUC and the trapezoid (the last two only where the claim's
    /// records have them).
    verdicts: [Verdict; 3],
    cells: Vec<String>,
}

fn mean(aps: &Aps, group: &str, column: Column) -> Option<f64> {
    let ci = summarise(aps.get(&(group.to_string(), column))?);
    ci.mean.is_finite().then_some(ci.mean)
}

/// Groups where `us` beats (`better`) every column of `rivals`, and how many groups have them
/// all.
fn wins(aps: &Aps, us: Column, rivals: &[Column], better: impl Fn(f64, f64) -> bool) -> (usize, usize) {
    let groups: BTreeSet<&String> = aps.keys().map(|(g, _)| g).collect();
    let (mut won, mut of) = (0, 0);
    for g in groups {
        let Some(ours) = mean(aps, g, us) else {
            continue;
        };
        let others: Vec<f64> = rivals.iter().filter_map(|&m| mean(aps, g, m)).collect();
        if rivals.is_empty() || others.len() < rivals.len() {
            continue;
        }
        of += 1;
        won += usize::from(others.iter().all(|&o| better(ours, o)));
    }
    (won, of)
}

/// `mean ± half-width (n N)`, with the values that are not defined (a test environment without
/// a positive has no AP) counted: `(n N; U undefined)`.
fn pooled(aps: &Aps, column: Column) -> String {
    let all: Vec<f64> = aps
        .iter()
        .filter(|((_, m), _)| *m == column)
        .flat_map(|(_, v)| v.iter().copied())
        .collect();
    let ci = summarise(&all);
    let undefined = all.len() - ci.n;
    match (ci.n, undefined) {
        (0, 0) => "–".to_string(),
        (0, u) => format!("– (n 0; {u} undefined)"),
        (n, 0) => format!("{} (n {n})", format_ci(&ci)),
        (n, u) => format!("{} (n {n}; {u} undefined)", format_ci(&ci)),
    }
}

fn row(claim: &Claim, rules: &Rules, reading: &str, by: Option<&ByMetric>) -> Row {
    let Some(by) = by else {
        return Row {
            reading: reading.to_string(),
            verdicts: [Verdict::NotRun; 3],
            cells: vec!["–".into(); claim.columns(rules).len() + 3],
        };
    };
    let aps = &by[0];
    let verdict_of = |values: &Aps| {
        let (won, of) = claim.wins(rules, values);
        claim.verdict(rules, won, of)
    };
    let (won, of) = claim.wins(rules, aps);
    let verdicts = if claim.has_metrics() {
        [
            claim.verdict(rules, won, of),
            verdict_of(&by[1]),
            verdict_of(&by[2]),
        ]
    } else {
        [claim.verdict(rules, won, of), Verdict::NotRun, Verdict::NotRun]
    };
    let mut cells: Vec<String> = claim.columns(rules).iter().map(|&m| pooled(aps, m)).collect();
    cells.push(format!("{won}/{of}"));
    cells.push(match claim.measure {
        Measure::Bars(_) | Measure::Overcooked => {
            let (auto_won, auto_of) = wins(aps, RERL, &of_models(&ModelKind::AUTOMATA), |r, o| r > o);
            if auto_of == 0 {
                "–".into()
            } else {
                format!("{auto_won}/{auto_of}")
            }
        }
        _ => "–".into(),
    });
    cells.push(if claim.has_metrics() {
        format!("{} / {}", verdicts[1].word(), verdicts[2].word())
    } else {
        "–".into()
    });
    Row {
        reading: reading.to_string(),
        verdicts,
        cells,
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::variants::VariantList;

    #[test]
    fn verdict_rules() {
        let rules = Rules::default();
        let (grid, fig5) = (&CLAIMS[0], &CLAIMS[3]);
        for (claim, won, of, verdict) in [
            (grid, 8, 15, Verdict::Holds),
            (grid, 7, 15, Verdict::Partly),
            (grid, 5, 15, Verdict::Partly),
            (grid, 4, 15, Verdict::DoesNot),
            (grid, 0, 0, Verdict::NotRun),
            (&CLAIMS[6], 3, 3, Verdict::Holds),
            (&CLAIMS[4], 6, 10, Verdict::Holds),
            (fig5, 4, 4, Verdict::Holds),
            (fig5, 3, 4, Verdict::Partly),
            (fig5, 2, 4, Verdict::DoesNot),
        ] {
            assert_eq!(
                claim.verdict(&rules, won, of),
                verdict,
                "{} {won}/{of}",
                claim.title()
            );
        }
        // Other thresholds move the verdicts and say so in the rule.
        let strict = Rules {
            most_holds: 0.75,
            most_partly: 0.5,
            ..Rules::default()
        };
        assert_eq!(grid.verdict(&strict, 8, 15), Verdict::Partly);
        assert_eq!(grid.verdict(&strict, 7, 15), Verdict::DoesNot);
        assert!(grid
            .rule(&strict)
            .contains("more than three quarters of the pairs; partly: in at least half"));
        assert!(grid
            .rule(&Rules::default())
            .contains("more than half of the pairs; partly: in at least a third"));
    }

    #[test]
    fn undefined_values_are_counted_and_left_out() {
        let mut aps = Aps::new();
        aps.insert(("c1 2N=6".into(), RERL), vec![0.5, f64::NAN, 0.7]);
        aps.insert(("c2 2N=6".into(), RERL), vec![f64::NAN]);
        assert_eq!(pooled(&aps, RERL), "0.600 ± 1.271 (n 2; 2 undefined)");
        assert_eq!(pooled(&aps, Column::Model(ModelKind::LstmLm)), "–");
    }

    #[test]
    fn a_conclusion_about_no_claim_is_an_error_naming_it() {
        let text = "[[variants]]\nspec = \"fig2/rerl-k3.toml\"\nchoice = \"RERL\"\nreading = \"K = 3\"\n\n\
                    [[conclusions]]\nclaim = \"fig9 crafting\"\ntext = \"...\"\n";
        let list = VariantList::parse(text, Path::new("experiments/sensitivity.toml")).unwrap();
        let dir = std::env::temp_dir();
        let e = report(&list, &dir, &dir.join("SENSITIVITY.md"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("fig9 crafting") && e.contains("sensitivity.toml"),
            "{e}"
        );
    }

    #[test]
    fn wins_and_borrowed_models() {
        let mut paper = Aps::new();
        let put = |aps: &mut Aps, g: &str, m: ModelKind, v: f64| {
            aps.insert((g.to_string(), Column::Model(m)), vec![v, v]);
        };
        for (g, r, lm, cls) in [
            ("c1", 0.9, 0.1, 0.2),
            ("c2", 0.1, 0.5, 0.2),
            ("c3", 0.5, 0.4, 0.6),
        ] {
            put(&mut paper, g, ModelKind::Rerl, r);
            put(&mut paper, g, ModelKind::LstmLm, lm);
            put(&mut paper, g, ModelKind::LstmCls, cls);
        }
        let rules = Rules::default();
        assert_eq!(CLAIMS[0].wins(&rules, &paper), (1, 3));
        // A RERL-only variant on c2 and c3 borrows the LSTMs there.
        let mut variant = Aps::new();
        put(&mut variant, "c2", ModelKind::Rerl, 0.9);
        put(&mut variant, "c3", ModelKind::Rerl, 0.9);
        let both = merged(&paper, &variant);
        assert_eq!(CLAIMS[0].wins(&rules, &both), (2, 2));
        assert!(!both.contains_key(&("c1".to_string(), Column::Model(ModelKind::LstmLm))));
        assert_eq!(Column::Data(ModelKind::Rerl, 1).to_string(), "RERL 1x");
        assert_eq!(Column::LastRound.to_string(), "RERL last round");
    }
}
