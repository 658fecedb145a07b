//! The tie census (issue 23): the regexes that share RERL's least cost on a cell's
//! demonstrations, and how far the choice among them moves the cell's AP.
//!
//! With K = 1 the answer is the first least-cost regex the search meets; others of the same
//! cost may rank the test trajectories differently. A cell whose RERL spec reads `ties =
//! "worst"` or `"best"` asks the synthesizer for every least-cost regex, pairwise distinct on
//! the demonstrations' infixes (as K > 1 inductive solutions are), up to [`TIE_CAP`], scores
//! each on the cell's test environments, and is scored with the one of lowest (highest) mean
//! AP. Its record keeps the census: how many tie, whether the cap was reached, and the mean AP
//! of the first, the worst and the best.

use rerl_eval::{average_precision, pr_auc_trapezoid, roc_auc};
use rerl_lang::{Alphabet, Regex};
use rerl_reward::Labelled;
use rerl_synth::{synthesize, Examples, StopReason, SynthOptions};
use serde::{Deserialize, Serialize};

use super::aucs::Aucs;
use crate::registry::{RerlSpec, Ties};
use crate::{ExperimentError, Result};

/// Most least-cost regexes counted per cell (the cap).
pub const TIE_CAP: usize = 50;

/// What a tie-reading cell records of its least-cost regexes.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TieCensus {
    /// The least cost.
    pub cost: u32,
    /// Regexes of that cost, distinct on the demonstrations' infixes, at most [`TIE_CAP`].
    pub count: usize,
    /// More than [`TIE_CAP`] exist (`count` is the cap), or the search for them ended on a
    /// limit first (`count` is what it found).
    pub capped: bool,
    /// Mean AP over the test environments of the first found (the K = 1 answer).
    pub ap_first: f64,
    /// The lowest mean AP among them.
    pub ap_min: f64,
    /// The highest mean AP among them.
    pub ap_max: f64,
}

/// The tied regexes of `demos` at RERL's least cost, the one `spec.ties` picks, its areas on
/// `tests`, and the census.
pub(super) fn pick(
    spec: &RerlSpec,
    alphabet: &Alphabet,
    demos: &[Labelled],
    tests: &[(Vec<String>, Vec<bool>)],
) -> Result<(Regex, Aucs, TieCensus)> {
    let strings = |label: bool| -> Vec<String> {
        demos
            .iter()
            .filter(|d| d.label == label)
            .map(|d| d.trajectory.clone())
            .collect()
    };
    let examples = Examples::new(alphabet.clone(), strings(true), strings(false))
        .map_err(|e| ExperimentError::Ties(e.to_string()))?;
    let mut options = SynthOptions::new(*spec.cost.model());
    options.threads = Some(1);
    options.limits.timeout = Some(std::time::Duration::from_secs(spec.time_limit_s));
    options.limits.max_bytes = usize::try_from(spec.memory_mib)
        .ok()
        .and_then(|mib| mib.checked_mul(1 << 20));
    // The least cost first, then every regex of that cost (one more than the cap, to know).
    let first = synthesize(&examples, &options).map_err(|e| ExperimentError::Ties(e.to_string()))?;
    let Some(least) = first
        .solutions
        .first()
        .filter(|_| first.stop_reason == StopReason::Found)
    else {
        return Err(ExperimentError::Ties(format!(
            "no proven least-cost regex (search stopped: {:?})",
            first.stop_reason
        )));
    };
    options.top_k = TIE_CAP + 1;
    options.limits.max_cost = Some(least.cost);
    let all = synthesize(&examples, &options).map_err(|e| ExperimentError::Ties(e.to_string()))?;
    let mut tied: Vec<Regex> = all
        .solutions
        .iter()
        .filter(|s| s.cost == least.cost)
        .map(|s| s.regex.clone())
        .collect();
    let complete = matches!(all.stop_reason, StopReason::MaxCost | StopReason::Exhausted);
    let capped = tied.len() > TIE_CAP || !complete;
    tied.truncate(TIE_CAP);
    // The K = 1 answer has the least cost, so its language on the infixes is one of theirs:
    // put it first, in its own spelling.
    let k1 = first.solutions[0].regex.clone();
    let infixes = infixes(demos);
    let on = |r: &Regex| -> Result<Vec<bool>> {
        let dfa = r
            .compile(alphabet)
            .map_err(|e| ExperimentError::Ties(format!("{r}: {e}")))?;
        Ok(infixes.iter().map(|w| dfa.is_match(w)).collect())
    };
    let k1_on = on(&k1)?;
    let mut same = None;
    for (i, r) in tied.iter().enumerate() {
        if on(r)? == k1_on {
            same = Some(i);
            break;
        }
    }
    match same {
        Some(i) => {
            tied.remove(i);
        }
        None => tied.truncate(TIE_CAP - 1),
    }
    tied.insert(0, k1);
    let mut scored: Vec<(Regex, Aucs, f64)> = Vec::with_capacity(tied.len());
    for regex in tied {
        let aucs = areas(&regex, alphabet, tests)?;
        let mean = aucs.ap.iter().sum::<f64>() / aucs.ap.len().max(1) as f64;
        scored.push((regex, aucs, mean));
    }
    let ap_first = scored[0].2;
    let by_mean = |a: &&(Regex, Aucs, f64), b: &&(Regex, Aucs, f64)| a.2.total_cmp(&b.2);
    let worst = scored.iter().min_by(by_mean).expect("one at least");
    let best = scored.iter().max_by(by_mean).expect("one at least");
    let census = TieCensus {
        cost: least.cost,
        count: scored.len(),
        capped,
        ap_first,
        ap_min: worst.2,
        ap_max: best.2,
    };
    let (regex, aucs, _) = match spec.ties {
        Ties::Worst => worst.clone(),
        Ties::Best => best.clone(),
        Ties::First => scored[0].clone(),
    };
    Ok((regex, aucs, census))
}

/// Every infix of the demonstrations, once each.
fn infixes(demos: &[Labelled]) -> Vec<String> {
    let mut out = std::collections::BTreeSet::new();
    for d in demos {
        let chars: Vec<char> = d.trajectory.chars().collect();
        for i in 0..=chars.len() {
            for j in i..=chars.len() {
                out.insert(chars[i..j].iter().collect::<String>());
            }
        }
    }
    out.into_iter().collect()
}

/// The areas of `regex`'s 0/1 scores on each test environment.
fn areas(regex: &Regex, alphabet: &Alphabet, tests: &[(Vec<String>, Vec<bool>)]) -> Result<Aucs> {
    let dfa = regex
        .compile(alphabet)
        .map_err(|e| ExperimentError::Ties(format!("{regex}: {e}")))?;
    let mut out = Aucs::default();
    for (trajectories, labels) in tests {
        let scores: Vec<f64> = trajectories
            .iter()
            .map(|t| if dfa.is_match(t) { 1.0 } else { 0.0 })
            .collect();
        out.ap.push(average_precision(&scores, labels));
        out.trapezoid.push(pr_auc_trapezoid(&scores, labels));
        out.roc_auc.push(roc_auc(&scores, labels));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labelled(pos: &[&str], neg: &[&str]) -> Vec<Labelled> {
        pos.iter()
            .map(|s| Labelled::new(s.to_string(), true))
            .chain(neg.iter().map(|s| Labelled::new(s.to_string(), false)))
            .collect()
    }

    /// `a` alone, with `b` and `bb` rejected: `a`, `a*`-like and `(a|...)` regexes compete at
    /// the least cost; whatever ties, the worst and best readings are scored with a tie whose
    /// mean AP is the census' minimum and maximum, the first is the K = 1 answer, and every
    /// count stays within the cap.
    #[test]
    fn worst_and_best_bracket_the_first() {
        let alphabet = Alphabet::new("ab").unwrap();
        let demos = labelled(&["ab", "abab"], &["a", "b", "ba"]);
        let tests = vec![
            (
                vec!["ab".into(), "abb".into(), "aab".into(), "b".into(), "abab".into()],
                vec![true, false, true, false, true],
            ),
            (
                vec!["abab".into(), "bab".into(), "ab".into()],
                vec![true, false, false],
            ),
        ];
        let mean = |a: &Aucs| a.ap.iter().sum::<f64>() / a.ap.len() as f64;
        let mut spec = RerlSpec::default();
        let mut seen = Vec::new();
        for ties in [Ties::First, Ties::Worst, Ties::Best] {
            spec.ties = ties;
            let (regex, aucs, census) = pick(&spec, &alphabet, &demos, &tests).unwrap();
            assert!(census.count >= 1 && census.count <= TIE_CAP, "{census:?}");
            assert!(
                census.ap_min <= census.ap_first && census.ap_first <= census.ap_max,
                "{census:?}"
            );
            assert_eq!(*spec.cost.model(), rerl_lang::CostModel::table4());
            assert_eq!(spec.cost.model().cost(&regex), census.cost, "{regex}");
            let expected = match ties {
                Ties::First => census.ap_first,
                Ties::Worst => census.ap_min,
                Ties::Best => census.ap_max,
            };
            assert!(
                (mean(&aucs) - expected).abs() < 1e-12,
                "{ties:?}: {regex} {census:?}"
            );
            seen.push(census);
        }
        // The census does not depend on the reading.
        assert!(seen.windows(2).all(|w| w[0] == w[1]), "{seen:?}");
    }
}
