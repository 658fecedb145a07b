//! The public entry, [`synthesize`]: with noise tolerance it nets the strings that carry both
//! labels and, for one solution, runs the search for a consistent regex first, whose answer and
//! proven floor the noise-tolerant search then starts from (see the crate doc); every search
//! itself is one route of `search.rs`.

use std::time::Instant;

use rerl_lang::Cost;

use crate::engine::Known;
use crate::options::{Incremental, SynthOptions};
use crate::polish::polish;
use crate::search::{synthesize_route, units_of, ConsistentFirst, Outcome, Solution, Trimmed};
use crate::stop::StopReason;
use crate::trim::trim;
use crate::{Examples, SynthError};

/// Finds the cheapest regexes consistent with `examples` (see the crate doc for the algorithm
/// and why the result is minimal).
///
/// Errors only on bad input: a universe string outside the alphabet, or a node price of zero.
/// Running out of a limit is an [`Outcome`] with its [`StopReason`].
///
/// ```
/// use rerl_lang::CostModel;
/// use rerl_synth::{synthesize, Examples, StopReason, SynthOptions};
/// let ex = Examples::from_strings(
///     vec!["".into(), "ab".into(), "abab".into()],
///     vec!["a".into(), "b".into(), "ba".into(), "aba".into()],
/// )?;
/// let out = synthesize(&ex, &SynthOptions::new(CostModel::table2()))?;
/// assert_eq!(out.stop_reason, StopReason::Found);
/// assert_eq!(out.solutions[0].cost, 65); // (ab)*: 20 + 20 + 5 + 20
/// # Ok::<(), rerl_synth::SynthError>(())
/// ```
pub fn synthesize(examples: &Examples, options: &SynthOptions) -> Result<Outcome, SynthError> {
    match options
        .noise_lambda
        .and_then(|lambda| Netted::of(examples, options, lambda))
    {
        Some(netted) => netted.synthesize(),
        None => synthesize_as_given(examples, options),
    }
}

/// A noise-tolerant problem whose strings carrying both labels are netted (see the crate doc):
/// a string demonstrated `p` times positive and `n` times negative becomes `|p - n|`
/// demonstrations of the majority label (none when `p = n`), and the `min(p, n)` errors every
/// regex makes on it are counted apart. Every regex's objective drops by the same `λ · offset`.
struct Netted {
    examples: Examples,
    options: SynthOptions,
    lambda: Cost,
    offset: usize,
}

impl Netted {
    /// None when no string carries both labels (nothing to net).
    fn of(examples: &Examples, options: &SynthOptions, lambda: Cost) -> Option<Netted> {
        if !examples.keeps_multiplicity() {
            return None;
        }
        let counts = examples.counts();
        let offset: usize = counts.iter().map(|c| c.positive.min(c.negative)).sum();
        if offset == 0 {
            return None;
        }
        // Keep the first `p - n` positives (the first `n - p` negatives) of each string, in the
        // order given.
        let mut left: rustc_hash::FxHashMap<&str, (usize, usize)> = counts
            .iter()
            .map(|c| {
                (
                    c.string,
                    (
                        c.positive.saturating_sub(c.negative),
                        c.negative.saturating_sub(c.positive),
                    ),
                )
            })
            .collect();
        let mut keep = |strings: &[String], positive: bool| -> Vec<String> {
            strings
                .iter()
                .filter(|s| {
                    let (p, n) = left.get_mut(s.as_str()).expect("counted above");
                    let budget = if positive { p } else { n };
                    let kept = *budget > 0;
                    *budget = budget.saturating_sub(1);
                    kept
                })
                .cloned()
                .collect()
        };
        let positive = keep(examples.positive(), true);
        let negative = keep(examples.negative(), false);
        let netted = Examples::with_multiplicity(examples.alphabet().clone(), positive, negative)
            .expect("the same strings, over the same alphabet");
        let mut options = options.clone();
        if options.top_k > 1 {
            // Top-K solutions are distinct on the universe, which the strings netted away
            // would otherwise leave.
            options.universe.extend(
                counts
                    .iter()
                    .filter(|c| c.positive == c.negative)
                    .map(|c| c.string.to_string()),
            );
        }
        Some(Netted {
            examples: netted,
            options,
            lambda,
            offset,
        })
    }

    /// Searches the netted problem and counts the netted-away errors back in.
    fn synthesize(self) -> Result<Outcome, SynthError> {
        let mut out = synthesize_as_given(&self.examples, &self.options)?;
        for solution in &mut out.solutions {
            solution.errors += self.offset;
        }
        let unavoidable = self.lambda as u64 * self.offset as u64;
        out.stats.lower_bound = out.stats.lower_bound.map(|b| b + unavoidable);
        if let Some(t) = &mut out.stats.trimmed {
            t.objective = t.objective.map(|o| o + unavoidable);
        }
        if let Some(p) = &mut out.stats.polished {
            p.from += unavoidable;
            p.objective += unavoidable;
        }
        out.stats.unavoidable_errors = self.offset;
        Ok(out)
    }
}

/// [`synthesize`] on the examples as given (nothing netted): with noise tolerance and one
/// solution, the consistent search first.
fn synthesize_as_given(examples: &Examples, options: &SynthOptions) -> Result<Outcome, SynthError> {
    match options.noise_lambda {
        Some(lambda) if options.top_k == 1 => consistent_first(examples, options, lambda),
        _ => synthesize_route(examples, options, Known::default()),
    }
}

/// The noise-tolerant search with one solution, after trimming and a search for a consistent
/// regex (see the crate doc). Trimming gets at most three quarters of the time limit and finds
/// an answer with errors; the consistent search runs only where trimming set strings aside and
/// its floor is below its answer (else trimming was that search, or nothing is left to find),
/// with what is left of the three quarters, capped at trimming's objective. Their answers bound
/// the least objective from above; their floors bound the cost of every regex with no error
/// from below, so the noise-tolerant enumeration can stop at the level where every regex left
/// would pay an error's `λ` or that floor (it then needs little time: it stops at once, or at
/// its memory limit, which on figure 5's demonstrations it reaches in under 10 s). Memory is
/// held by one search at a time.
fn consistent_first(
    examples: &Examples,
    options: &SynthOptions,
    lambda: Cost,
) -> Result<Outcome, SynthError> {
    let started = Instant::now();
    let units = units_of(&options.cost)?;
    let trimmed = match options.incremental {
        Incremental::Never => None,
        _ => trim(
            examples,
            options,
            lambda,
            units,
            options.limits.timeout.map(|t| t * 3 / 4),
        )?,
    };
    let objective = |s: &Solution| s.objective(lambda);
    let trim_best = trimmed.as_ref().and_then(|t| t.best.clone());
    // Whether the consistent search still has something to find: not when trimming proved the
    // least consistent regex, nor when it set nothing aside (it was then that very search, on
    // the subset route, ended by a limit), nor when its floor is already at its answer's
    // objective (no consistent regex can beat it).
    let needed = trimmed
        .as_ref()
        .is_none_or(|t| t.stats.set_aside > 0 && t.best.as_ref().is_none_or(|b| t.floor < objective(b)));
    let searched = if needed {
        let floor = trimmed.as_ref().map_or(0, |t| t.floor);
        consistent_search(
            examples,
            options,
            started,
            trim_best.as_ref().map(objective),
            floor,
        )?
    } else {
        None
    };
    // The least consistent regex: proven by trimming, or found by the consistent search.
    let trim_consistent = trimmed.as_ref().and_then(|t| t.consistent.clone());
    let from_trim = trim_consistent.is_some();
    let consistent = trim_consistent.or_else(|| searched.as_ref().and_then(|r| r.solutions.first().cloned()));
    let mut known = match (&searched, &trimmed) {
        // Not run: trimming's bounds (below) are what is known.
        (None, Some(_)) => Known::default(),
        _ => known_from(searched.as_ref(), units.gcd),
    };
    if let Some(t) = &trimmed {
        known.floor = known.floor.max(t.floor);
    }
    if let Some(b) = &trim_best {
        known.outside = Some(known.outside.map_or(objective(b), |o| o.min(objective(b))));
    }
    // The enumeration leaves a tenth of the limit to polishing.
    let mut rest = options.clone();
    rest.limits.timeout = options
        .limits
        .timeout
        .map(|t| t.saturating_sub(started.elapsed()).saturating_sub(t / 10));
    let mut out = synthesize_route(examples, &rest, known)?;
    // The enumeration takes only answers that beat both; else the better of the two (ties
    // keep the consistent one).
    let beaten = |o: u64| out.solutions.first().is_none_or(|s| objective(s) >= o);
    let enumerated = out.solutions.first().cloned();
    let (mut consistent_answer, mut trim_answer) = (false, false);
    match (&consistent, &trim_best) {
        (Some(c), t) if beaten(objective(c)) && t.as_ref().is_none_or(|t| objective(c) <= objective(t)) => {
            out.solutions = vec![c.clone()];
            consistent_answer = true;
        }
        (_, Some(t)) if beaten(objective(t)) => {
            out.solutions = vec![t.clone()];
            trim_answer = true;
        }
        _ => {}
    }
    // A bound proven up to the answer's objective proves the answer, whichever limit ended
    // the enumeration after that.
    let prove = |out: &mut Outcome| {
        let best = out.solutions.first().map(objective);
        if let (Some(b), Some(lower)) = (best, out.stats.lower_bound) {
            let lower = lower.min(b);
            out.stats.lower_bound = Some(lower);
            if lower == b {
                out.stop_reason = StopReason::Found;
            }
        }
    };
    prove(&mut out);
    // Still unproven on a time or memory limit: polish the answer, then each other stage's
    // regex, with what is left of the time (see polish.rs).
    if matches!(out.stop_reason, StopReason::Timeout | StopReason::Memory) {
        let starts: Vec<Solution> = (out.solutions.first().into_iter())
            .chain(&trim_best)
            .chain(&consistent)
            .chain(&enumerated)
            .cloned()
            .collect();
        let deadline = options.limits.timeout.map(|t| started + t);
        let polished = polish(
            &starts,
            examples,
            &options.cost,
            lambda,
            options.limits.max_cost,
            deadline,
        );
        if let Some((record, best)) = polished {
            if record.answer {
                out.solutions = vec![best];
                (consistent_answer, trim_answer) = (false, false);
                prove(&mut out);
            }
            out.stats.polished = Some(record);
        }
    }
    out.stats.millis = started.elapsed().as_millis() as u64;
    out.stats.consistent_first = searched.map(|r| ConsistentFirst {
        stop_reason: r.stop_reason,
        cost: consistent.as_ref().map(|c| c.cost),
        millis: r.stats.millis,
        rounds: r.stats.rounds,
        answer: consistent_answer,
    });
    out.stats.trimmed = trimmed.map(|t| Trimmed {
        answer: trim_answer || (consistent_answer && from_trim),
        ..t.stats
    });
    Ok(out)
}

/// The search for the least consistent regex, on the strings of `examples` (netted, or never
/// doubly labelled), within three quarters of the time limit counted from `started`, and below
/// `cap` (an objective already found: a consistent regex costing more cannot be the answer, and
/// the floor it then proves is above `cap`), knowing that none costs less than `floor`
/// (trimming's: its budgeted attempts start there). None when a string carries both labels.
fn consistent_search(
    examples: &Examples,
    options: &SynthOptions,
    started: Instant,
    cap: Option<u64>,
    floor: u64,
) -> Result<Option<Outcome>, SynthError> {
    let distinct = Examples::new(
        examples.alphabet().clone(),
        examples.positive().to_vec(),
        examples.negative().to_vec(),
    );
    match distinct {
        Ok(distinct) => {
            let mut first = options.clone();
            first.noise_lambda = None;
            first.limits.timeout = options
                .limits
                .timeout
                .map(|t| (t * 3 / 4).saturating_sub(started.elapsed()));
            if let Some(cap) = cap {
                let cap = Cost::try_from(cap).unwrap_or(Cost::MAX);
                first.limits.max_cost = Some(first.limits.max_cost.map_or(cap, |m| m.min(cap)));
            }
            // On a growing subset of the examples unless the caller said never (see the crate
            // doc): a fig5-like problem's least consistent regex is right on a few of them.
            if first.incremental == Incremental::Auto {
                first.incremental = Incremental::Always;
            }
            let known = Known {
                floor,
                ..Known::default()
            };
            Ok(Some(synthesize_route(&distinct, &first, known)?))
        }
        // A string with both labels (a caller's set that was not netted): none is consistent.
        Err(SynthError::Contradiction { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

/// What the consistent search `rung` proves for the noise-tolerant one (None: it could not run,
/// since a string carries both labels), `gcd` the gcd of the prices.
fn known_from(rung: Option<&Outcome>, gcd: Cost) -> Known {
    let Some(r) = rung else {
        // No regex is consistent with a string and its contrary.
        return Known {
            outside: None,
            floor: u64::MAX,
        };
    };
    match (r.stop_reason, r.solutions.first()) {
        // The least cost of any consistent regex, and one that has it.
        (StopReason::Found, Some(c)) => Known {
            outside: Some(u64::from(c.cost)),
            floor: u64::from(c.cost),
        },
        // A consistent regex, not proven the cheapest (not a stop the noiseless search with
        // one solution makes, kept for safety).
        (_, Some(c)) => Known {
            outside: Some(u64::from(c.cost)),
            floor: 0,
        },
        // None consistent exists at all.
        (StopReason::Exhausted, None) => Known {
            outside: None,
            floor: u64::MAX,
        },
        // A limit ended it with nothing found: no consistent regex costs up to the last level
        // it completed (exact below its budget when pruned; on a subset of the examples, none
        // consistent with the subset, so none with all of them), so each costs the next
        // level's cost at least.
        (_, None) => Known {
            outside: None,
            floor: u64::from(r.stats.max_level) + u64::from(gcd),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::Stats;
    use rerl_lang::Regex;

    fn outcome(stop: StopReason, cost: Option<Cost>, max_level: Cost) -> Outcome {
        Outcome {
            solutions: cost
                .map(|c| Solution {
                    regex: Regex::sym('a'),
                    cost: c,
                    errors: 0,
                })
                .into_iter()
                .collect(),
            stop_reason: stop,
            stats: Stats {
                max_level,
                ..Stats::default()
            },
        }
    }

    /// The consistent search's outcome read as the noise-tolerant search's knowledge: a proven
    /// regex bounds and floors; a limit before any regex floors at the next level; none
    /// possible floors at infinity.
    #[test]
    fn what_the_consistent_search_proves() {
        let k = known_from(Some(&outcome(StopReason::Found, Some(200), 195)), 5);
        assert_eq!((k.outside, k.floor), (Some(200), 200));
        let k = known_from(Some(&outcome(StopReason::Timeout, None, 150)), 5);
        assert_eq!((k.outside, k.floor), (None, 155));
        let k = known_from(Some(&outcome(StopReason::Memory, None, 0)), 5);
        assert_eq!((k.outside, k.floor), (None, 5));
        let k = known_from(Some(&outcome(StopReason::Exhausted, None, 90)), 5);
        assert_eq!((k.outside, k.floor), (None, u64::MAX));
        let k = known_from(None, 5);
        assert_eq!((k.outside, k.floor), (None, u64::MAX));
    }
}
