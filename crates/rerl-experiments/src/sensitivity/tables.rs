//! A claim's rows and tables: one row per reading, judged in each of the claim's units.

use super::bootstrap::BootstrapSpec;
use super::judge::{automata, count, environments, plain_tally, pooled, Counted, Outcome, Tally};
use super::values::{merged, values, Aps};
use super::{Claim, Measure, Metric, Verdict};
use crate::aggregate::Table;
use crate::store::Record;
use crate::variants::Rules;
use crate::Result;

/// A reading's values under each metric, in the order of [`Metric::ALL`].
pub(super) type ByMetric = [Aps; 3];

pub(super) fn measured(records: &[Record], measure: Measure) -> Result<ByMetric> {
    Ok([
        values(records, measure, Metric::Ap)?,
        values(records, measure, Metric::RocAuc)?,
        values(records, measure, Metric::Trapezoid)?,
    ])
}

/// A variant's values with the paper's borrowed for the columns it does not run.
pub(super) fn borrowed(paper: Option<&ByMetric>, variant: ByMetric) -> ByMetric {
    match paper {
        Some(p) => [
            merged(&p[0], &variant[0]),
            merged(&p[1], &variant[1]),
            merged(&p[2], &variant[2]),
        ],
        None => variant,
    }
}

/// One row of a claim's tables: a reading.
pub(super) struct Row {
    pub reading: String,
    /// The claim in each of its units (empty: not run).
    pub counted: Vec<Counted>,
    /// The headline unit's plain verdicts by ROC-AUC and by the trapezoid (where the records
    /// have them).
    pub by_metric: [Verdict; 2],
    /// The means of the claim's columns.
    pub means: Vec<String>,
    pub environments: String,
    pub automata: Option<Tally>,
}

impl Row {
    /// The headline verdict: (plain, significant), in the first unit by the first quantifier.
    pub fn headline(&self, claim: &Claim, rules: &Rules) -> (Verdict, Verdict) {
        self.counted
            .first()
            .map_or((Verdict::NotRun, Verdict::NotRun), |c| {
                c.verdicts(claim, rules)[0]
            })
    }
}

pub(super) fn row(
    claim: &Claim,
    rules: &Rules,
    reading: &str,
    by: Option<&ByMetric>,
    bootstrap: &BootstrapSpec,
) -> Row {
    let Some(by) = by else {
        return Row {
            reading: reading.to_string(),
            counted: Vec::new(),
            by_metric: [Verdict::NotRun; 2],
            means: vec!["–".into(); claim.columns(rules).len()],
            environments: "–".into(),
            automata: None,
        };
    };
    let key = format!("{}/{reading}", claim.title());
    let counted: Vec<Counted> = claim
        .units
        .iter()
        .map(|&u| count(claim, rules, &by[0], u, (bootstrap, key.as_str())))
        .collect();
    let metric_verdict = |aps: &Aps| {
        let t = plain_tally(claim, rules, aps);
        let won = t.wins + if claim.ties_count() { t.ties } else { 0 };
        claim.quantifiers[0].plain(rules, won, t.of())
    };
    let by_metric = if claim.has_metrics() {
        [metric_verdict(&by[1]), metric_verdict(&by[2])]
    } else {
        [Verdict::NotRun; 2]
    };
    Row {
        reading: reading.to_string(),
        counted,
        by_metric,
        means: claim.columns(rules).iter().map(|&c| pooled(&by[0], c)).collect(),
        environments: environments(claim, rules, &by[0]),
        automata: automata(claim, &by[0]),
    }
}

/// The means: a row per reading.
pub(super) fn means_table(claim: &Claim, rules: &Rules, rows: &[Row]) -> Table {
    let mut table = Table::new(
        ["reading".to_string()]
            .into_iter()
            .chain(claim.columns(rules).iter().map(ToString::to_string))
            .chain([
                "test environments (distinct)".into(),
                "RERL vs DFA learners (wins / ties / losses)".into(),
                "by ROC-AUC / trapezoid".into(),
            ]),
    );
    for r in rows {
        let metrics = if claim.has_metrics() {
            format!("{} / {}", r.by_metric[0].word(), r.by_metric[1].word())
        } else {
            "–".into()
        };
        table.row(
            [r.reading.clone()]
                .into_iter()
                .chain(r.means.iter().cloned())
                .chain([
                    r.environments.clone(),
                    r.automata.map_or("–".into(), |t| t.to_string()),
                    metrics,
                ]),
        );
    }
    table
}

/// The verdicts: a row per reading and unit.
pub(super) fn verdict_table(claim: &Claim, rules: &Rules, rows: &[Row]) -> Table {
    let mut header = vec![
        "reading".to_string(),
        "unit".into(),
        "wins / ties / losses".into(),
        "significant wins / losses / unclear".into(),
    ];
    for q in claim.quantifiers {
        header.push(format!("{}: plain", q.label()));
        header.push(format!("{}: significant", q.label()));
    }
    let mut table = Table::new(header);
    for r in rows {
        if r.counted.is_empty() {
            let mut cells = vec![r.reading.clone(), "–".into(), "–".into(), "–".into()];
            cells.extend(
                claim
                    .quantifiers
                    .iter()
                    .flat_map(|_| ["not run".to_string(), "not run".into()]),
            );
            table.row(cells);
            continue;
        }
        for c in &r.counted {
            let mut cells = vec![
                r.reading.clone(),
                c.unit.label(claim.measure).to_string(),
                c.tally.to_string(),
                c.significant.to_string(),
            ];
            for (plain, significant) in c.verdicts(claim, rules) {
                cells.push(plain.word().to_string());
                cells.push(significant.word().to_string());
            }
            table.row(cells);
        }
    }
    table
}

/// Per unit, the paired differences of every group under every reading, in a folded block.
pub(super) fn differences(claim: &Claim, rows: &[Row]) -> String {
    let mut out = String::new();
    for (u, unit) in claim.units.iter().enumerate() {
        let mut groups: Vec<super::values::Group> = Vec::new();
        for r in rows {
            for j in r.counted.get(u).map(|c| c.judged.as_slice()).unwrap_or_default() {
                if !groups.contains(&j.group) {
                    groups.push(j.group.clone());
                }
            }
        }
        groups.sort();
        let mut table = Table::new(
            ["group".to_string()].into_iter().chain(
                rows.iter()
                    .filter(|r| !r.counted.is_empty())
                    .map(|r| r.reading.clone()),
            ),
        );
        for g in &groups {
            let mut cells = vec![claim.group_name(g)];
            for r in rows.iter().filter(|r| !r.counted.is_empty()) {
                let j = r.counted[u].judged.iter().find(|j| j.group == *g);
                cells.push(match j {
                    None => "–".into(),
                    Some(j) => match j.difference {
                        None => format!("– vs {}", j.best),
                        Some(d) => format!(
                            "{:+.3} [{:+.3}, {:+.3}] vs {} (n {}){}",
                            d.mean,
                            d.lo,
                            d.hi,
                            j.best,
                            j.distinct,
                            match j.significance() {
                                Some(Outcome::Win) => " W",
                                Some(_) => " L",
                                None => "",
                            }
                        ),
                    },
                });
            }
            table.row(cells);
        }
        out.push_str(&format!(
            "\n<details><summary>Paired differences {} ({}, 95% interval; n: test environments, \
             copies counted once; W / L: a significant win / loss)</summary>\n\n{}\n</details>\n",
            unit.label(claim.measure),
            if claim.higher_is_better() {
                "RERL minus the best rival"
            } else {
                "the best rival minus RERL: positive favours RERL"
            },
            table.to_markdown()
        ));
    }
    out
}

/// The sentence a reading's counts say, generated from them (so that the prose holds no
/// number the tables do not).
pub(super) fn counts_sentence(claim: &Claim, row: &Row) -> String {
    let parts: Vec<String> = row
        .counted
        .iter()
        .map(|c| {
            format!(
                "{}, wins / ties / losses {} of {} (significant wins / losses / unclear {})",
                c.unit.label(claim.measure),
                c.tally,
                c.tally.of(),
                c.significant
            )
        })
        .collect();
    if parts.is_empty() {
        return String::new();
    }
    format!("RERL in {}: {}.", row.reading, parts.join("; "))
}

/// What a claim's headline verdicts over the readings say, plain and significant.
pub(super) fn conclusion(claim: &Claim, rules: &Rules, rows: &[Row]) -> String {
    let say = |pick: fn((Verdict, Verdict)) -> Verdict, how: &str| {
        let run: Vec<Verdict> = rows
            .iter()
            .map(|r| pick(r.headline(claim, rules)))
            .filter(|v| *v != Verdict::NotRun)
            .collect();
        if rows.len() == 1 && run.len() == 1 {
            format!(
                "**Not varied** ({how}): measured under our reading of the paper only ({}); the \
                 sweep has no variant of this figure.",
                run[0].word()
            )
        } else if run.len() < rows.len() {
            format!(
                "**Pending** ({how}): {} of {} readings have no records yet; no conclusion is \
                 drawn.",
                rows.len() - run.len(),
                rows.len()
            )
        } else if run.iter().all(|v| *v == Verdict::Holds) {
            format!("**Robust** ({how}): the claim holds under every reading measured.")
        } else if run.contains(&Verdict::Holds) {
            let holds: Vec<&str> = rows
                .iter()
                .filter(|r| pick(r.headline(claim, rules)) == Verdict::Holds)
                .map(|r| r.reading.as_str())
                .collect();
            format!(
                "**Fragile** ({how}): the claim holds only under {}.",
                holds.join(", ")
            )
        } else {
            format!("**Not reproduced** ({how}): the claim holds under none of the readings measured.")
        }
    };
    format!(
        "{}\n\n{}",
        say(|v| v.0, "plain count"),
        say(|v| v.1, "significant wins")
    )
}
