//! Judging a claim under one reading: per group, RERL against its best rival by the plain means
//! (a win, a tie, a loss) and by the paired difference's bootstrap interval (significant or
//! not), counted in each of the claim's units.

use std::collections::{BTreeMap, BTreeSet};

use super::bootstrap::{interval, BootstrapSpec, Cluster, Interval};
use super::values::{distinct_slots, groups, mean, plain, Aps, Group, Unit};
use super::{of_models, Claim, Column, Measure, Verdict, RERL};
use crate::aggregate::{format_ci, summarise};
use crate::registry::ModelKind;
use crate::variants::Rules;

/// Group means closer than this are a tie: the same values summed in another order differ in
/// their last bits (LSTM-CLS ranks a test set perfectly at an AP of 0.9999999999999994).
pub(super) const TIE: f64 = 1e-9;

/// How RERL fares in one group against the best of its rivals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Outcome {
    Win,
    Tie,
    Loss,
}

impl Outcome {
    /// The outcome of `gap`, RERL's value minus the best rival's, signed so that a positive gap
    /// favours RERL.
    pub fn of_gap(gap: f64) -> Outcome {
        if gap > TIE {
            Outcome::Win
        } else if gap < -TIE {
            Outcome::Loss
        } else {
            Outcome::Tie
        }
    }

    /// The outcome an interval says is significant, or `None` (unclear) where it holds 0.
    pub fn of_interval(i: &Interval) -> Option<Outcome> {
        if i.lo > TIE {
            Some(Outcome::Win)
        } else if i.hi < -TIE {
            Some(Outcome::Loss)
        } else {
            None
        }
    }
}

/// Wins, ties and losses over a claim's groups.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct Tally {
    pub wins: usize,
    pub ties: usize,
    pub losses: usize,
}

impl Tally {
    fn add(&mut self, outcome: Outcome) {
        match outcome {
            Outcome::Win => self.wins += 1,
            Outcome::Tie => self.ties += 1,
            Outcome::Loss => self.losses += 1,
        }
    }

    /// The groups measured.
    pub fn of(&self) -> usize {
        self.wins + self.ties + self.losses
    }
}

impl std::fmt::Display for Tally {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} / {} / {}", self.wins, self.ties, self.losses)
    }
}

/// Significant wins, significant losses and unclear groups.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct Significant {
    pub wins: usize,
    pub losses: usize,
    pub unclear: usize,
}

impl Significant {
    pub fn of(&self) -> usize {
        self.wins + self.losses + self.unclear
    }
}

impl std::fmt::Display for Significant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} / {} / {}", self.wins, self.losses, self.unclear)
    }
}

/// One group judged.
#[derive(Debug, Clone)]
pub(super) struct Judged {
    pub group: Group,
    /// The rival with the best mean over the whole group.
    pub best: Column,
    pub outcome: Outcome,
    /// RERL minus the best rival (for regret: the rival minus RERL), with its interval: `None`
    /// where no test environment has both values.
    pub difference: Option<Interval>,
    /// Test environments in the difference, counted once each.
    pub distinct: usize,
}

impl Judged {
    pub fn significance(&self) -> Option<Outcome> {
        self.difference.as_ref().and_then(Outcome::of_interval)
    }
}

/// A claim in one unit under one reading.
#[derive(Debug, Clone)]
pub(super) struct Counted {
    pub unit: Unit,
    pub judged: Vec<Judged>,
    pub tally: Tally,
    pub significant: Significant,
}

impl Counted {
    /// The verdict of each of the claim's quantifiers: (plain, significant).
    pub fn verdicts(&self, claim: &Claim, rules: &Rules) -> Vec<(Verdict, Verdict)> {
        let won = self.tally.wins + if claim.ties_count() { self.tally.ties } else { 0 };
        claim
            .quantifiers
            .iter()
            .map(|q| {
                (
                    q.plain(rules, won, self.tally.of()),
                    q.significant(
                        rules,
                        self.significant.wins,
                        self.significant.losses,
                        self.significant.of(),
                    ),
                )
            })
            .collect()
    }
}

/// Per cluster, the sum and count of `f` over the slots kept.
fn clusters(
    kept: &BTreeSet<(usize, (usize, usize))>,
    f: impl Fn(usize, (usize, usize)) -> Option<f64>,
) -> Vec<Cluster> {
    let mut by: BTreeMap<usize, Cluster> = BTreeMap::new();
    for &(cluster, slot) in kept {
        if let Some(v) = f(cluster, slot).filter(|v| v.is_finite()) {
            let e = by.entry(cluster).or_insert((0.0, 0));
            e.0 += v;
            e.1 += 1;
        }
    }
    by.into_values().collect()
}

/// A column's values of a group by (cluster, slot).
fn by_slot(aps: &Aps, g: &Group, c: Column) -> BTreeMap<(usize, (usize, usize)), f64> {
    aps.get(&(g.clone(), c))
        .map(|obs| obs.iter().map(|o| ((o.cluster, o.slot), o.value)).collect())
        .unwrap_or_default()
}

/// `us` against the best of `rivals` in every group of `aps` that has them all.
pub(super) fn judge(
    claim: &Claim,
    aps: &Aps,
    us: Column,
    rivals: &[Column],
    bootstrap: Option<(&BootstrapSpec, &str)>,
) -> Vec<Judged> {
    let sign = if claim.higher_is_better() { 1.0 } else { -1.0 };
    let mut out = Vec::new();
    for g in groups(aps) {
        let Some(ours) = mean(aps, g, us) else {
            continue;
        };
        let others: Vec<(Column, f64)> = rivals
            .iter()
            .filter_map(|&m| Some((m, mean(aps, g, m)?)))
            .collect();
        if rivals.is_empty() || others.len() < rivals.len() {
            continue;
        }
        let (best, theirs) = others
            .into_iter()
            .reduce(|a, b| if sign * (b.1 - a.1) > 0.0 { b } else { a })
            .unwrap_or((us, ours));
        let (difference, distinct) = match bootstrap {
            None => (None, 0),
            Some((spec, key)) => {
                let key = format!("{key}/{}", claim.group_name(g));
                let (a, b) = (by_slot(aps, g, us), by_slot(aps, g, best));
                if claim.paired() {
                    let columns: Vec<Column> = aps.keys().filter(|(h, _)| h == g).map(|(_, c)| *c).collect();
                    let kept = distinct_slots(aps, g, &columns);
                    let gaps = clusters(&kept, |c, s| Some(sign * (a.get(&(c, s))? - b.get(&(c, s))?)));
                    let n: usize = gaps.iter().map(|c| c.1).sum();
                    (interval(&gaps, None, spec, &key), n)
                } else {
                    let ka = distinct_slots(aps, g, &[us]);
                    let kb = distinct_slots(aps, g, &[best]);
                    let (ca, cb) = (
                        clusters(&ka, |c, s| a.get(&(c, s)).copied()),
                        clusters(&kb, |c, s| b.get(&(c, s)).copied()),
                    );
                    let n: usize = ca.iter().chain(&cb).map(|c| c.1).sum();
                    let i = interval(&ca, Some(cb.as_slice()), spec, &key).map(|i| Interval {
                        mean: sign * i.mean,
                        lo: if sign > 0.0 { i.lo } else { -i.hi },
                        hi: if sign > 0.0 { i.hi } else { -i.lo },
                    });
                    (i, n)
                }
            }
        };
        out.push(Judged {
            group: g.clone(),
            best,
            outcome: Outcome::of_gap(sign * (ours - theirs)),
            difference,
            distinct,
        });
    }
    out
}

/// A claim counted in `unit` under one reading's values.
pub(super) fn count(
    claim: &Claim,
    rules: &Rules,
    aps: &Aps,
    unit: Unit,
    bootstrap: (&BootstrapSpec, &str),
) -> Counted {
    let aps = unit.regroup(aps);
    let key = format!("{}/{}", bootstrap.1, unit.label(claim.measure));
    let judged = judge_against_present(claim, rules, &aps, Some((bootstrap.0, &key)));
    let mut tally = Tally::default();
    let mut significant = Significant::default();
    for j in &judged {
        tally.add(j.outcome);
        match j.significance() {
            Some(Outcome::Win) => significant.wins += 1,
            Some(_) => significant.losses += 1,
            None => significant.unclear += 1,
        }
    }
    Counted {
        unit,
        judged,
        tally,
        significant,
    }
}

/// [`judge`] of the claim's column against its rivals among the columns present in `aps`.
fn judge_against_present(
    claim: &Claim,
    rules: &Rules,
    aps: &Aps,
    bootstrap: Option<(&BootstrapSpec, &str)>,
) -> Vec<Judged> {
    let present: Vec<Column> = aps
        .keys()
        .map(|(_, c)| *c)
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    judge(
        claim,
        aps,
        claim.ours(rules),
        &claim.rivals(rules, &present),
        bootstrap,
    )
}

/// The plain tally of a claim in its headline unit (the ROC-AUC and trapezoid readings).
pub(super) fn plain_tally(claim: &Claim, rules: &Rules, aps: &Aps) -> Tally {
    let aps = claim.units[0].regroup(aps);
    let mut tally = Tally::default();
    for j in judge_against_present(claim, rules, &aps, None) {
        tally.add(j.outcome);
    }
    tally
}

/// RERL against the DFA learners, where they ran (figures 2 and 7).
pub(super) fn automata(claim: &Claim, aps: &Aps) -> Option<Tally> {
    if !matches!(claim.measure, Measure::Bars(_)) {
        return None;
    }
    let mut tally = Tally::default();
    for j in judge(claim, aps, RERL, &of_models(&ModelKind::AUTOMATA), None) {
        tally.add(j.outcome);
    }
    (tally.of() > 0).then_some(tally)
}

/// `mean ± half-width (n N)`, with the values that are not defined (a test environment without
/// a positive has no AP) counted: `(n N; U undefined)`.
pub(super) fn pooled(aps: &Aps, column: Column) -> String {
    let all: Vec<f64> = aps
        .iter()
        .filter(|((_, m), _)| *m == column)
        .flat_map(|(_, v)| plain(v))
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

/// Test environments of a grid claim's headline groups, and how many are distinct (copies in
/// a training environment counted once): `480 (390 distinct)`.
pub(super) fn environments(claim: &Claim, rules: &Rules, aps: &Aps) -> String {
    if !matches!(claim.measure, Measure::Bars(_) | Measure::DataEfficiency) {
        return "–".into();
    }
    let (mut n, mut distinct) = (0, 0);
    for g in groups(aps) {
        n += aps.get(&(g.clone(), claim.ours(rules))).map_or(0, Vec::len);
        let columns: Vec<Column> = aps.keys().filter(|(h, _)| h == g).map(|(_, c)| *c).collect();
        distinct += distinct_slots(aps, g, &columns)
            .iter()
            .filter(|(c, s)| {
                aps.get(&(g.clone(), claim.ours(rules)))
                    .is_some_and(|obs| obs.iter().any(|o| o.cluster == *c && o.slot == *s))
            })
            .count();
    }
    format!("{n} ({distinct} distinct)")
}

#[cfg(test)]
mod tests {
    use super::super::values::Obs;
    use super::super::CLAIMS;
    use super::*;

    fn put(aps: &mut Aps, g: &str, m: ModelKind, values: &[f64]) {
        let obs = values
            .iter()
            .enumerate()
            .map(|(i, &value)| Obs {
                cluster: i,
                slot: (6, 0),
                mark: value.to_bits(),
                value,
            })
            .collect();
        aps.insert((Group::new(g, 6), Column::Model(m)), obs);
    }

    fn tally(wins: usize, ties: usize, losses: usize) -> Tally {
        Tally { wins, ties, losses }
    }

    #[test]
    fn ties_wins_and_significance() {
        use ModelKind::{LstmCls, LstmLm, Rerl};
        let spec = BootstrapSpec::default();
        let mut aps = Aps::new();
        // c1: a clear win over 8 clusters; c2: RERL level with LSTM-CLS up to rounding; c3:
        // RERL above on average but inside the noise.
        for (g, m, values) in [
            ("c1", Rerl, [0.9, 0.8, 0.95, 0.85, 0.9, 0.8, 0.9, 0.88]),
            ("c1", LstmLm, [0.1; 8]),
            ("c1", LstmCls, [0.3, 0.2, 0.4, 0.3, 0.2, 0.3, 0.25, 0.3]),
            ("c2", Rerl, [1.0; 8]),
            ("c2", LstmLm, [0.5; 8]),
            ("c2", LstmCls, [0.9999999999999994; 8]),
            ("c3", Rerl, [0.9, 0.1, 0.8, 0.2, 0.9, 0.1, 0.7, 0.3]),
            ("c3", LstmLm, [0.2, 0.8, 0.3, 0.7, 0.1, 0.9, 0.2, 0.7]),
            ("c3", LstmCls, [0.1; 8]),
        ] {
            put(&mut aps, g, m, &values);
        }
        let claim = &CLAIMS[0];
        let counted = count(claim, &Rules::default(), &aps, Unit::Groups, (&spec, "test"));
        assert_eq!(counted.tally, tally(2, 1, 0));
        assert_eq!(
            counted.significant,
            Significant {
                wins: 1,
                losses: 0,
                unclear: 2
            }
        );
        let c3 = &counted.judged[2];
        assert_eq!(c3.best, Column::Model(ModelKind::LstmLm));
        let d = c3.difference.unwrap();
        assert!(
            (d.mean - 0.0125).abs() < 1e-12 && d.lo < 0.0 && d.hi > 0.0,
            "{d:?}"
        );
        // Pooled over tasks: one group of 24 paired values.
        let tasks = count(claim, &Rules::default(), &aps, Unit::Tasks, (&spec, "test"));
        assert_eq!(tasks.tally.of(), 3);
        assert_eq!(counted.verdicts(claim, &Rules::default())[0].0, Verdict::Holds);
        assert_eq!(counted.verdicts(claim, &Rules::default())[0].1, Verdict::Partly);
        assert_eq!(plain_tally(claim, &Rules::default(), &aps), counted.tally);
    }

    #[test]
    fn both_units() {
        let spec = BootstrapSpec::default();
        let mut aps = Aps::new();
        // RERL wins c1 at 2N = 6 by a little and loses at 2N = 10 by a lot: per pair 1 of 2,
        // per task (pooled) a loss.
        for (at, r, o) in [(6, 0.6, 0.5), (10, 0.2, 0.9)] {
            for (m, v) in [
                (ModelKind::Rerl, r),
                (ModelKind::LstmLm, o),
                (ModelKind::LstmCls, 0.0),
            ] {
                let obs = (0..4)
                    .map(|i| Obs {
                        cluster: i,
                        slot: (at, 0),
                        mark: i as u64,
                        value: v + 0.01 * i as f64,
                    })
                    .collect();
                aps.insert((Group::new("c1", at), Column::Model(m)), obs);
            }
        }
        let claim = &CLAIMS[0];
        let pairs = count(claim, &Rules::default(), &aps, Unit::Groups, (&spec, "u"));
        assert_eq!(pairs.tally, tally(1, 0, 1));
        let tasks = count(claim, &Rules::default(), &aps, Unit::Tasks, (&spec, "u"));
        assert_eq!(tasks.tally, tally(0, 0, 1));
        assert_eq!(tasks.judged[0].distinct, 8);
        assert_eq!(tasks.judged[0].group, Group::new("c1", 0));
    }

    #[test]
    fn undefined_values_are_counted_and_left_out() {
        let mut aps = Aps::new();
        put(&mut aps, "c1", ModelKind::Rerl, &[0.5, f64::NAN, 0.7]);
        put(&mut aps, "c2", ModelKind::Rerl, &[f64::NAN]);
        assert_eq!(pooled(&aps, RERL), "0.600 ± 1.271 (n 2; 2 undefined)");
        assert_eq!(pooled(&aps, Column::Model(ModelKind::LstmLm)), "–");
    }
}
