//! The public entry, [`synthesize`]: with noise tolerance it nets the strings that carry both
//! labels and, for one solution, runs the search for a consistent regex first, whose answer and
//! proven floor the noise-tolerant search then starts from (see the crate doc); every search
//! itself is one route of `search.rs`.

use std::time::Instant;

use rerl_lang::Cost;

use crate::engine::Known;
use crate::options::{Incremental, SynthOptions};
use crate::search::{synthesize_route, units_of, ConsistentFirst, Outcome, Solution};
use crate::stop::StopReason;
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

/// The noise-tolerant search with one solution, after a search for a consistent regex (see
/// the crate doc): that regex's cost bounds the least objective from above, and once proven
/// least it is a floor under every regex with no error, so the noise-tolerant enumeration can
/// stop at the level where every regex left would pay an error's `λ` or that floor. The
/// consistent search gets at most three quarters of the time limit (the noise-tolerant one
/// then needs little: it stops at once, or at its memory limit, which on figure 5's
/// demonstrations it reaches in under 10 s); memory is held by one at a time.
fn consistent_first(
    examples: &Examples,
    options: &SynthOptions,
    lambda: Cost,
) -> Result<Outcome, SynthError> {
    let started = Instant::now();
    // Netted (or never doubly labelled) strings: the set of them is contradiction-free.
    let distinct = Examples::new(
        examples.alphabet().clone(),
        examples.positive().to_vec(),
        examples.negative().to_vec(),
    );
    let rung = match distinct {
        Ok(distinct) => {
            let mut first = options.clone();
            first.noise_lambda = None;
            first.limits.timeout = options.limits.timeout.map(|t| t * 3 / 4);
            // On a growing subset of the examples unless the caller said never (see the crate
            // doc): a fig5-like problem's least consistent regex is right on a few of them.
            if first.incremental == Incremental::Auto {
                first.incremental = Incremental::Always;
            }
            Some(synthesize_route(&distinct, &first, Known::default())?)
        }
        // A string with both labels (a caller's set that was not netted): none is consistent.
        Err(SynthError::Contradiction { .. }) => None,
        Err(e) => return Err(e),
    };
    let consistent = rung.as_ref().and_then(|r| r.solutions.first().cloned());
    let known = known_from(rung.as_ref(), units_of(&options.cost)?.gcd);
    let mut rest = options.clone();
    rest.limits.timeout = options
        .limits
        .timeout
        .map(|t| t.saturating_sub(started.elapsed()));
    let mut out = synthesize_route(examples, &rest, known)?;
    let objective = |s: &Solution| u64::from(s.cost) + u64::from(lambda) * s.errors as u64;
    let mut answer = false;
    if let Some(c) = &consistent {
        if out
            .solutions
            .first()
            .is_none_or(|s| objective(s) >= u64::from(c.cost))
        {
            out.solutions = vec![c.clone()];
            answer = true;
        }
    }
    // A bound proven up to the answer's objective proves the answer, whichever limit ended
    // the enumeration after that.
    let best = out.solutions.first().map(objective);
    if let (Some(b), Some(lower)) = (best, out.stats.lower_bound) {
        let lower = lower.min(b);
        out.stats.lower_bound = Some(lower);
        if lower == b {
            out.stop_reason = StopReason::Found;
        }
    }
    out.stats.millis = started.elapsed().as_millis() as u64;
    out.stats.consistent_first = rung.map(|r| ConsistentFirst {
        stop_reason: r.stop_reason,
        cost: consistent.as_ref().map(|c| c.cost),
        millis: r.stats.millis,
        rounds: r.stats.rounds,
        answer,
    });
    Ok(out)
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
