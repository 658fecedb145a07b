//! The sensitivity report: the paper's claims under every reading of `experiments/sensitivity.toml`.
//!
//! Each claim is measured from the records of the paper spec and of every variant of its
//! figure. A variant that runs only some models (say RERL with K = 3) borrows the other models'
//! numbers from the paper records of the same cells (same keys, same seeds); a variant that runs
//! only some tasks is judged on those. A verdict follows a rule stated once per claim from the
//! claim's own words (see [`Claim::rule`]), twice: by the plain count of groups where RERL's
//! mean is the best (ties within 1e-9 are no win), and by the groups where a seeded cluster
//! bootstrap puts the 95% interval of RERL's paired difference from the best rival above 0.
//! The claims are about RERL against the LSTM baselines; a line per claim adds RERL against the
//! DFA learners where they ran.

use rerl_envs::WorldKind;

use crate::protocol::grid::PAPER_DEMOS_PER_K;
use crate::registry::ModelKind;
use crate::variants::Rules;

mod bootstrap;
mod judge;
pub mod prose;
mod report;
mod tables;
mod values;

pub use bootstrap::BootstrapSpec;
pub use report::report;
pub use values::Unit;

/// A column of a claim's table: a model's values, or what the claim derives from them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Column {
    /// The model's values.
    Model(ModelKind),
    /// The model trained on K times the data (figure 3's `Kx`).
    Data(ModelKind, usize),
    /// RERL after rounds of interactive queries (figure 4).
    Interactive,
    /// RERL on as many randomly sampled labelled demonstrations (figure 2's records).
    Passive,
}

impl std::fmt::Display for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Column::Model(m) => write!(f, "{m}"),
            Column::Data(m, k) => write!(f, "{m} {k}x"),
            Column::Interactive => write!(f, "{} interactive", ModelKind::Rerl),
            Column::Passive => write!(f, "{} random (figure 2)", ModelKind::Rerl),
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

    /// The verdict on the opposite claim (an advantage where the paper claims none).
    fn negated(self) -> Verdict {
        match self {
            Verdict::Holds => Verdict::DoesNot,
            Verdict::DoesNot => Verdict::Holds,
            v => v,
        }
    }
}

/// How many groups a claim wants RERL to win.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantifier {
    /// "In most tasks": holds above half of the groups, partly from a third.
    Most,
    /// "At all numbers", "all the baselines": holds in every group, partly above half.
    All,
    /// "We do not observe an advantage": the negation of [`Quantifier::Most`].
    NoAdvantage,
}

impl Quantifier {
    /// Its name in tables.
    pub fn label(self) -> &'static str {
        match self {
            Quantifier::Most => "most",
            Quantifier::All => "all",
            Quantifier::NoAdvantage => "no advantage",
        }
    }

    /// The plain verdict, `won` groups of `of` against the thresholds of `rules`: "most" holds
    /// above `most_holds`, partly from `most_partly`; "all" holds in every group, partly above
    /// `every_partly`.
    fn plain(self, rules: &Rules, won: usize, of: usize) -> Verdict {
        self.verdict(rules, won, of, true)
    }

    /// The verdict by significant wins and losses of `of` groups: the same thresholds, and
    /// "most" holds only where RERL loses significantly in no group.
    fn significant(self, rules: &Rules, wins: usize, losses: usize, of: usize) -> Verdict {
        self.verdict(rules, wins, of, losses == 0)
    }

    fn verdict(self, rules: &Rules, won: usize, of: usize, unbeaten: bool) -> Verdict {
        if of == 0 {
            return Verdict::NotRun;
        }
        let share = won as f64 / of as f64;
        match self {
            Quantifier::Most if share > rules.most_holds && unbeaten => Verdict::Holds,
            Quantifier::Most if share >= rules.most_partly => Verdict::Partly,
            Quantifier::All if won == of => Verdict::Holds,
            Quantifier::All if share > rules.every_partly => Verdict::Partly,
            Quantifier::NoAdvantage => Quantifier::Most.verdict(rules, won, of, unbeaten).negated(),
            _ => Verdict::DoesNot,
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
    /// Figures 2 and 7: per (task, 2N) of a world, RERL's mean AP against both LSTMs'.
    Bars(WorldKind),
    /// Figure 5: per demonstration count, RERL's mean AP against both LSTMs'.
    Overcooked,
    /// Figure 3: per task, RERL with 1x data against both LSTMs with 2x.
    DataEfficiency,
    /// Figure 4: per (task, labels) of a world, RERL after interactive queries against RERL on
    /// as many randomly sampled demonstrations (figure 2).
    Interactive(WorldKind),
    /// Figure 6: per (number of arms, window), RERL's mean regret against every baseline's.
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
    /// The units it is counted in, the headline first.
    pub units: &'static [Unit],
    /// The readings of its quantifier, the headline first.
    pub quantifiers: &'static [Quantifier],
}

const PAIRS_AND_TASKS: &[Unit] = &[Unit::Groups, Unit::Tasks];

/// The claims the sweep measures.
pub const CLAIMS: [Claim; 8] = [
    Claim {
        figure: "fig2",
        measure: Measure::Bars(WorldKind::Crafting),
        quote: "RERL outperforms baseline models in most tasks. (Figure 2, crafting world)",
        units: PAIRS_AND_TASKS,
        quantifiers: &[Quantifier::Most],
    },
    Claim {
        figure: "fig2",
        measure: Measure::Bars(WorldKind::Collection),
        quote: "RERL outperforms baseline models in most tasks. (Figure 2, object collection)",
        units: PAIRS_AND_TASKS,
        quantifiers: &[Quantifier::Most],
    },
    Claim {
        figure: "fig7",
        measure: Measure::Bars(WorldKind::Crafting),
        quote: "Figure 7 shows that even though the performance of all the methods drop, RERL \
                outperforms all the baseline models. (Figure 7, non-structured crafting tasks)",
        units: PAIRS_AND_TASKS,
        quantifiers: &[Quantifier::Most, Quantifier::All],
    },
    Claim {
        figure: "fig5",
        measure: Measure::Overcooked,
        quote: "RERL outperforms LSTM models at all numbers of demonstration. (Figure 5, Overcooked)",
        units: &[Unit::Groups],
        quantifiers: &[Quantifier::All],
    },
    Claim {
        figure: "fig3",
        measure: Measure::DataEfficiency,
        quote: "In more than half of the tasks, baseline models do not perform better than RERL, \
                even with a double amount of RERL's training data. (Figure 3)",
        units: &[Unit::Groups],
        quantifiers: &[Quantifier::Most],
    },
    Claim {
        figure: "fig4",
        measure: Measure::Interactive(WorldKind::Crafting),
        quote: "For the crafting tasks, the benefit of using interactive learning is salient. \
                While we see in Figure 2 that the performance only has a modest increase given \
                more randomly sampled labeled trajectories, Figure 4 shows that the performance \
                of RERL improves significantly when the trajectories are proposed and labeled. \
                (Figure 4)",
        units: PAIRS_AND_TASKS,
        quantifiers: &[Quantifier::Most],
    },
    Claim {
        figure: "fig4",
        measure: Measure::Interactive(WorldKind::Collection),
        quote: "For the object collection environment where features of the objects matter, we \
                do not observe an advantage of proposing and querying trajectories over randomly \
                sampling trajectories. (Figure 4)",
        units: PAIRS_AND_TASKS,
        quantifiers: &[Quantifier::NoAdvantage],
    },
    Claim {
        figure: "fig6",
        measure: Measure::Bandit,
        quote: "RERL learns the fastest and achieves the lowest regret compared to all the \
                baselines. (Figure 6)",
        units: &[Unit::Groups, Unit::Last],
        quantifiers: &[Quantifier::All],
    },
];

impl Claim {
    /// The rule, stated once, with the thresholds of `rules`.
    pub fn rule(&self, rules: &Rules) -> String {
        let group = match self.measure {
            Measure::Bars(_) => "A (task, 2N) pair (or a task, its three Ns pooled) is a win for \
                                 RERL when its mean AP is above both LSTMs' by more than 1e-9, a \
                                 tie within 1e-9 of the better one, else a loss."
                .to_string(),
            Measure::Overcooked => "A demonstration count is a win for RERL when its mean AP is \
                                    above both LSTMs' by more than 1e-9, a tie within 1e-9 of the \
                                    better one, else a loss."
                .to_string(),
            Measure::DataEfficiency => format!(
                "A task counts for RERL when its mean AP with {}x data ({} demonstrations) is at \
                 least both LSTMs' with {}x ({}): a win, or a tie within 1e-9 (the claim is \"not \
                 better than RERL\"); the significant reading counts significant wins only.",
                rules.rerl_data,
                2 * PAPER_DEMOS_PER_K * rules.rerl_data,
                rules.lstm_data,
                2 * PAPER_DEMOS_PER_K * rules.lstm_data
            ),
            Measure::Interactive(_) => "A (task, labels) pair (10 or 14 labelled trajectories, \
                                        after one or two rounds of w = 4 queries; or a task, both \
                                        pooled) is a win for interactive learning when RERL's \
                                        mean AP after the queries is above RERL's with as many \
                                        randomly sampled demonstrations (figure 2's paper \
                                        records at 2N = labels, the baseline the paper compares \
                                        with) by more than 1e-9. The two come from different \
                                        training environments, so the interval is unpaired: \
                                        each replicate resamples both sides' environments \
                                        independently."
                .to_string(),
            Measure::Bandit => "A (number of arms, window of m = 50 rounds) pair is a win for \
                                RERL when its mean regret there is below every baseline's by \
                                more than 1e-9, a tie within 1e-9 of the lowest, else a loss; \
                                \"per k, last window\" reads the last window only."
                .to_string(),
        };
        let (most, partly, every) = (
            share_words(rules.most_holds),
            share_words(rules.most_partly),
            share_words(rules.every_partly),
        );
        let counts: Vec<String> = self
            .quantifiers
            .iter()
            .map(|q| match q {
                Quantifier::Most => format!(
                    "*most*: holds when RERL wins in more than {most} of the groups, partly in at \
                     least {partly}, else does not; significant: holds when it wins \
                     significantly in more than {most} and loses significantly in none, partly \
                     when it wins significantly in at least {partly}"
                ),
                Quantifier::All => format!(
                    "*all*: holds when RERL wins in every group, partly in more than {every}, \
                     else does not; significant: the same with significant wins"
                ),
                Quantifier::NoAdvantage => "*no advantage*: the paper claims none, so the verdict \
                                            is that of *most* for interactive learning, negated \
                                            (holds where *most* does not)"
                    .to_string(),
            })
            .collect();
        format!(
            "{group} Significant: the 95% interval of the paired difference (RERL minus the \
             rival with the best mean over the whole group) is above 1e-9 (a significant win) or \
             below -1e-9 (a significant loss). {}.",
            counts.join("; ")
        )
    }

    /// Whether a tie counts for RERL (figure 3's claim is "not better than RERL").
    fn ties_count(&self) -> bool {
        self.measure == Measure::DataEfficiency
    }

    /// Whether its records keep ROC-AUC and the trapezoid beside AP.
    fn has_metrics(&self) -> bool {
        matches!(self.measure, Measure::Bars(_) | Measure::Overcooked)
    }

    /// Whether RERL's values and its rivals' are paired (the same training environment or run,
    /// the same test environments): all but figure 4's, whose baseline is figure 2's.
    fn paired(&self) -> bool {
        !matches!(self.measure, Measure::Interactive(_))
    }

    /// Whether a higher value is better (AP), or a lower (regret).
    fn higher_is_better(&self) -> bool {
        self.measure != Measure::Bandit
    }

    /// Its name in tables and in the summary figure (`fig2 crafting`, `fig5`).
    pub fn title(&self) -> String {
        match self.measure {
            Measure::Bars(w) | Measure::Interactive(w) => format!("{} {w}", self.figure),
            _ => self.figure.to_string(),
        }
    }

    /// The table's columns: keys of the values, pooled over the groups.
    fn columns(&self, rules: &Rules) -> Vec<Column> {
        use ModelKind::*;
        match self.measure {
            Measure::Bars(_) => of_models(&[Rerl, LstmLm, LstmCls, Rpni, Edsm]),
            Measure::Overcooked => of_models(&[Rerl, LstmLm, LstmCls]),
            Measure::DataEfficiency => data_efficiency(rules).to_vec(),
            Measure::Interactive(_) => vec![Column::Interactive, Column::Passive],
            Measure::Bandit => {
                of_models(&[Rerl, LogisticRegression, DecisionTree, RandomForest, Mlp, Random])
            }
        }
    }

    /// Whose values are RERL's in the claim.
    fn ours(&self, rules: &Rules) -> Column {
        match self.measure {
            Measure::DataEfficiency => data_efficiency(rules)[0],
            Measure::Interactive(_) => Column::Interactive,
            _ => RERL,
        }
    }

    /// The rivals RERL is judged against (all of them must have a value in a group), given the
    /// columns a reading has.
    fn rivals(&self, rules: &Rules, present: &[Column]) -> Vec<Column> {
        match self.measure {
            Measure::Bars(_) | Measure::Overcooked => of_models(&ModelKind::LSTMS),
            Measure::DataEfficiency => data_efficiency(rules)[1..].to_vec(),
            Measure::Interactive(_) => vec![Column::Passive],
            Measure::Bandit => present.iter().copied().filter(|c| *c != RERL).collect(),
        }
    }

    /// A group's name in tables (and in the key its interval's generator is seeded from).
    fn group_name(&self, g: &values::Group) -> String {
        match self.measure {
            _ if g.at == 0 => g.task.clone(),
            Measure::Bars(_) => format!("{} 2N={}", g.task, g.at),
            Measure::Overcooked => format!("{} demonstrations", g.at),
            Measure::DataEfficiency => g.task.clone(),
            Measure::Interactive(_) => format!("{} {} labels", g.task, g.at),
            Measure::Bandit => format!("{} window {}", g.task, g.at),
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

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::variants::VariantList;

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
    fn the_bootstrap_is_read_with_defaults_and_checked() {
        let head = "[[variants]]\nspec = \"fig2/rerl-k3.toml\"\nchoice = \"RERL\"\nreading = \"K = 3\"\n";
        let path = Path::new("experiments/sensitivity.toml");
        assert_eq!(
            VariantList::parse(head, path).unwrap().bootstrap,
            BootstrapSpec::default()
        );
        let set = format!("{head}\n[bootstrap]\nreplicates = 500\n");
        let list = VariantList::parse(&set, path).unwrap();
        assert_eq!(
            (list.bootstrap.replicates, list.bootstrap.seed),
            (500, 20_210_000)
        );
        let zero = format!("{head}\n[bootstrap]\nreplicates = 0\n");
        let e = VariantList::parse(&zero, path).unwrap_err().to_string();
        assert!(e.contains("bootstrap.replicates"), "{e}");
    }

    #[test]
    fn verdict_rules() {
        let r = Rules::default();
        let most = Quantifier::Most;
        assert_eq!(most.plain(&r, 8, 15), Verdict::Holds);
        assert_eq!(most.plain(&r, 7, 15), Verdict::Partly);
        assert_eq!(most.plain(&r, 5, 15), Verdict::Partly);
        assert_eq!(most.plain(&r, 4, 15), Verdict::DoesNot);
        assert_eq!(most.plain(&r, 0, 0), Verdict::NotRun);
        let all = Quantifier::All;
        assert_eq!(all.plain(&r, 4, 4), Verdict::Holds);
        assert_eq!(all.plain(&r, 3, 4), Verdict::Partly);
        // A tie is not a win: 2 wins (and 2 ties) of 4 is no more than half.
        assert_eq!(all.plain(&r, 2, 4), Verdict::DoesNot);
        // Significant: one significant loss keeps "most" from holding.
        assert_eq!(most.significant(&r, 9, 0, 15), Verdict::Holds);
        assert_eq!(most.significant(&r, 9, 1, 15), Verdict::Partly);
        assert_eq!(most.significant(&r, 4, 0, 15), Verdict::DoesNot);
        assert_eq!(all.significant(&r, 3, 0, 3), Verdict::Holds);
        assert_eq!(all.significant(&r, 2, 0, 3), Verdict::Partly);
        let none = Quantifier::NoAdvantage;
        assert_eq!(none.plain(&r, 2, 10), Verdict::Holds);
        assert_eq!(none.significant(&r, 8, 0, 10), Verdict::DoesNot);
        assert_eq!(none.significant(&r, 4, 0, 10), Verdict::Partly);
        // Other thresholds move the verdicts and say so in the rule.
        let strict = Rules {
            most_holds: 0.75,
            most_partly: 0.5,
            ..Rules::default()
        };
        assert_eq!(most.plain(&strict, 8, 15), Verdict::Partly);
        assert_eq!(most.plain(&strict, 7, 15), Verdict::DoesNot);
        assert!(CLAIMS[0]
            .rule(&strict)
            .contains("more than three quarters of the groups, partly in at least half"));
        assert!(CLAIMS[0]
            .rule(&r)
            .contains("more than half of the groups, partly in at least a third"));
    }

    #[test]
    fn names_and_rules() {
        assert_eq!(Column::Data(ModelKind::Rerl, 1).to_string(), "RERL 1x");
        assert_eq!(Column::Interactive.to_string(), "RERL interactive");
        let titles: Vec<String> = CLAIMS.iter().map(Claim::title).collect();
        assert!(titles.contains(&"fig4 collection".to_string()), "{titles:?}");
        let g = values::Group::new("c1", 6);
        assert_eq!(CLAIMS[0].group_name(&g), "c1 2N=6");
        assert_eq!(CLAIMS[0].group_name(&values::Group::new("c1", 0)), "c1");
        assert!(CLAIMS[2].rule(&Rules::default()).contains("*all*"));
    }
}
