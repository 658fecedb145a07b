//! Trimming, the first stage of a noise-tolerant search with one solution (see the crate doc,
//! "Trimming first"): consistent searches on a growing subset of the examples, as on the subset
//! route, that set aside each example whose fix would cost at least what its errors cost. It
//! finds an answer (an upper bound of the least objective, which the later stages must beat)
//! and a floor under the cost of every consistent regex; when it sets nothing aside, its last
//! regex is the least consistent one.

use std::time::{Duration, Instant};

use rerl_lang::{Cost, Regex};

use crate::engine::{Known, Units};
use crate::options::{Incremental, SynthOptions};
use crate::search::{acceptor, search, Solution, Trimmed};
use crate::stop::StopReason;
use crate::{Examples, SynthError};

/// What trimming found.
pub(crate) struct Trim {
    /// The answer of least objective among the rounds' regexes, its errors counted on every
    /// demonstration; None when the first round found nothing within a limit.
    pub best: Option<Solution>,
    /// The least consistent regex, proven, when nothing was set aside.
    pub consistent: Option<Solution>,
    /// Every regex that misclassifies no example costs at least this.
    pub floor: u64,
    /// Its statistics.
    pub stats: Trimmed,
}

/// Where an example stands.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Place {
    Out,
    Taken,
    Aside,
}

/// One distinct string: its label and how many demonstrations carry it.
struct Item<'a> {
    string: &'a str,
    positive: bool,
    demonstrations: usize,
}

/// Trims `examples` (netted: no string with both labels; None if one has) within `share` of
/// time, under the caller's memory limits.
pub(crate) fn trim(
    examples: &Examples,
    options: &SynthOptions,
    lambda: Cost,
    units: Units,
    share: Option<Duration>,
) -> Result<Option<Trim>, SynthError> {
    let started = Instant::now();
    let counts = examples.counts();
    if counts.iter().any(|c| c.positive > 0 && c.negative > 0) {
        return Ok(None);
    }
    let items: Vec<Item<'_>> = counts
        .iter()
        .map(|c| Item {
            string: c.string,
            positive: c.positive > 0,
            demonstrations: c.positive + c.negative,
        })
        .collect();
    // The shortest string with label `positive` among the `Out` ones (the first of equal length).
    let shortest = |place: &[Place], positive: bool| {
        (0..items.len())
            .filter(|&i| place[i] == Place::Out && items[i].positive == positive)
            .min_by_key(|&i| (items[i].string.len(), i))
    };
    let mut place = vec![Place::Out; items.len()];
    // Start as the subset route does: the shortest positive (the shortest negative if none).
    let Some(first) = shortest(&place, true).or_else(|| shortest(&place, false)) else {
        return Ok(None);
    };
    place[first] = Place::Taken;

    let mut round_options = options.clone();
    round_options.noise_lambda = None;
    round_options.top_k = 1;
    round_options.universe = Vec::new();
    round_options.incremental = Incremental::Never;
    round_options.on_progress = None;
    round_options.limits.timeout = share;
    let user_max = options.limits.max_cost;
    // The least consistent regex on the taken strings, below `cap` (inclusive) if given.
    // `floor`: a least cost proven on fewer of them (the budgeted attempts start there).
    let consistent_on = |place: &[Place], cap: Option<Cost>, floor: u64| {
        let taken = |positive: bool| -> Vec<String> {
            (0..items.len())
                .filter(|&i| place[i] == Place::Taken && items[i].positive == positive)
                .map(|i| items[i].string.to_string())
                .collect()
        };
        let subset = Examples::new(examples.alphabet().clone(), taken(true), taken(false))?;
        let mut o = round_options.clone();
        o.limits.max_cost = match (cap, user_max) {
            (Some(c), Some(m)) => Some(c.min(m)),
            (c, m) => c.or(m),
        };
        let known = Known {
            floor,
            ..Known::default()
        };
        search(&subset, &o, started, units, known)
    };
    let next_level = |max_level: Cost| u64::from(max_level) + u64::from(units.gcd);

    let mut stats = Trimmed {
        stop_reason: StopReason::Found,
        rounds: 0,
        set_aside: 0,
        objective: None,
        consistent_cost: None,
        millis: 0,
        answer: false,
    };
    let mut floor = 0u64;
    let mut best: Option<(Solution, u64)> = None;
    let out = consistent_on(&place, None, 0)?;
    let proven = out.stop_reason == StopReason::Found;
    let Some(mut current) = out.solutions.first().cloned().filter(|_| proven) else {
        stats.stop_reason = out.stop_reason;
        stats.millis = started.elapsed().as_millis() as u64;
        return Ok(Some(Trim {
            best: None,
            consistent: None,
            floor: next_level(out.stats.max_level),
            stats,
        }));
    };
    'rounds: loop {
        stats.rounds += 1;
        // Least consistent on a subset: no regex consistent with every example costs less.
        floor = floor.max(u64::from(current.cost));
        let wrong = misclassified(&current.regex, examples, &items);
        let errors: usize = wrong.iter().map(|&i| items[i].demonstrations).sum();
        let objective = u64::from(current.cost) + u64::from(lambda) * errors as u64;
        if best.as_ref().is_none_or(|(_, o)| objective < *o) {
            best = Some((
                Solution {
                    errors,
                    ..current.clone()
                },
                objective,
            ));
        }
        // The strings it gets wrong that are neither taken nor set aside, shortest first.
        let mut open: Vec<usize> = wrong.into_iter().filter(|&i| place[i] == Place::Out).collect();
        open.sort_by_key(|&i| (items[i].string.len(), !items[i].positive, i));
        // First the shortest positive and the shortest negative together, as the subset route
        // takes them (one round for two strings where both are worth fixing), then each alone.
        let mut tries: Vec<Vec<usize>> = Vec::new();
        let first_pos = open.iter().copied().find(|&i| items[i].positive);
        let first_neg = open.iter().copied().find(|&i| !items[i].positive);
        if let (Some(p), Some(n)) = (first_pos, first_neg) {
            tries.push(vec![p, n]);
        }
        tries.extend(open.iter().map(|&w| vec![w]));
        let mut next = None;
        for ws in tries {
            if ws.iter().any(|&w| place[w] != Place::Out) {
                continue;
            }
            // Fixing them is worth it only below their errors' cost over the current regex.
            let m: usize = ws.iter().map(|&w| items[w].demonstrations).sum();
            let worth = u64::from(current.cost) + u64::from(lambda) * m as u64;
            let cap = Cost::try_from(worth.saturating_sub(1)).unwrap_or(Cost::MAX);
            for &w in &ws {
                place[w] = Place::Taken;
            }
            // The taken strings include those `current` is least on.
            let out = consistent_on(&place, Some(cap), u64::from(current.cost))?;
            // Every regex consistent with the subset and `ws`, hence with every example,
            // costs more than the last level the search completed (whatever ended it).
            let completed = next_level(out.stats.max_level);
            match (out.stop_reason, out.solutions.into_iter().next()) {
                // Proven least on the subset (what the floor above needs).
                (StopReason::Found, Some(s)) => {
                    next = Some(s);
                    break;
                }
                (StopReason::MaxCost | StopReason::Exhausted, None) => {
                    floor = floor.max(completed);
                    for &w in &ws {
                        place[w] = Place::Out;
                    }
                    if let [w] = ws[..] {
                        place[w] = Place::Aside;
                        stats.set_aside += 1;
                    }
                }
                (stop, _) => {
                    floor = floor.max(completed);
                    for &w in &ws {
                        place[w] = Place::Out;
                    }
                    stats.stop_reason = stop;
                    break 'rounds;
                }
            }
        }
        match next {
            Some(s) => current = s,
            // Nothing left to fix, or nothing worth fixing.
            None => break,
        }
    }
    stats.millis = started.elapsed().as_millis() as u64;
    // Ended with nothing wrong outside the subset and nothing set aside: the last regex is
    // consistent, and the least consistent on a subset of the examples.
    let consistent = (stats.stop_reason == StopReason::Found && stats.set_aside == 0).then_some(current);
    stats.consistent_cost = consistent.as_ref().map(|c| c.cost);
    stats.objective = best.as_ref().map(|(_, o)| *o);
    Ok(Some(Trim {
        best: best.map(|(b, _)| b),
        consistent,
        floor,
        stats,
    }))
}

/// The items `regex` gets wrong.
fn misclassified(regex: &Regex, examples: &Examples, items: &[Item<'_>]) -> Vec<usize> {
    let accepts = acceptor(regex, examples.alphabet());
    (0..items.len())
        .filter(|&i| accepts(items[i].string) != items[i].positive)
        .collect()
}
