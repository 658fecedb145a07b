//! Counting and listing the sequences that use each symbol a bounded number of times: the
//! trajectories of both gridworlds, where an object kind appears at most as often as the
//! environment holds it (the station: as often as it may be visited).

/// The number of non-empty sequences that use symbol `i` at most `caps[i]` times: the sum over
/// count vectors of multinomial coefficients, built up one symbol at a time (adding `c` copies
/// of a new symbol to a sequence of length `n` can be done in `C(n + c, c)` ways). Saturates.
pub(crate) fn count_bounded(caps: &[usize]) -> u128 {
    // ways[n]: sequences of length n over the symbols seen so far.
    let mut ways: Vec<u128> = vec![1];
    for &cap in caps {
        let mut next = vec![0u128; ways.len() + cap];
        for (n, &w) in ways.iter().enumerate() {
            let mut binomial: u128 = 1; // C(n + c, c)
            for c in 0..=cap {
                if c > 0 {
                    binomial = binomial.saturating_mul((n + c) as u128) / c as u128;
                }
                next[n + c] = next[n + c].saturating_add(w.saturating_mul(binomial));
            }
        }
        ways = next;
    }
    ways.iter().fold(0u128, |a, &w| a.saturating_add(w)) - 1
}

/// Every distinct non-empty concatenation of `symbols` that uses symbol `i` at most `caps[i]`
/// times, ordered by number of symbols, then lexicographically by symbol index. Distinct symbol
/// sequences give distinct strings when the symbols have one common length (a prefix code).
pub(crate) fn enumerate_bounded(symbols: &[String], caps: &[usize]) -> Vec<String> {
    let mut out = Vec::new();
    for_each_bounded(caps, |sequence, _| {
        out.push(sequence.iter().map(|&i| symbols[i].as_str()).collect());
    });
    out
}

/// Calls `visit(sequence, used)` on every non-empty sequence of symbol indices that uses index
/// `i` at most `caps[i]` times (`used[i]` times in `sequence`), in the order of
/// [`enumerate_bounded`]: by length, then lexicographically.
pub(crate) fn for_each_bounded(caps: &[usize], mut visit: impl FnMut(&[usize], &[usize])) {
    let max_len: usize = caps.iter().sum();
    let mut used = vec![0usize; caps.len()];
    let mut current: Vec<usize> = Vec::new();
    for len in 1..=max_len {
        fill(caps, len, &mut used, &mut current, &mut visit);
    }
}

fn fill(
    caps: &[usize],
    len: usize,
    used: &mut [usize],
    current: &mut Vec<usize>,
    visit: &mut impl FnMut(&[usize], &[usize]),
) {
    if current.len() == len {
        visit(current, used);
        return;
    }
    for i in 0..caps.len() {
        if used[i] < caps[i] {
            used[i] += 1;
            current.push(i);
            fill(caps, len, used, current, visit);
            current.pop();
            used[i] -= 1;
        }
    }
}

/// In how many orders of distinct object instances a sequence of kinds can be carried out,
/// when kind `i` has `caps[i]` instances and the sequence uses it `used[i]` times: the product
/// of the falling factorials `caps[i]! / (caps[i] - used[i])!`. Saturates.
pub(crate) fn instance_orders(caps: &[usize], used: &[usize]) -> u128 {
    caps.iter()
        .zip(used)
        .flat_map(|(&n, &u)| (n + 1 - u..=n).map(|f| f as u128))
        .fold(1u128, u128::saturating_mul)
}

/// The number of non-empty sequences of distinct instances of `caps.iter().sum()` objects:
/// `sum over k >= 1 of N! / (N - k)!`, which is the sum of [`instance_orders`] over the
/// sequences of kinds. Saturates.
pub(crate) fn count_instance_orders(caps: &[usize]) -> u128 {
    let n: usize = caps.iter().sum();
    let mut total: u128 = 0;
    let mut falling: u128 = 1;
    for k in 0..n {
        falling = falling.saturating_mul((n - k) as u128);
        total = total.saturating_add(falling);
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counting_saturates_instead_of_overflowing() {
        assert_eq!(count_bounded(&[200, 200, 200]), u128::MAX - 1);
        assert_eq!(count_bounded(&[]), 0);
        assert_eq!(count_bounded(&[3]), 3);
        assert_eq!(count_instance_orders(&[100]), u128::MAX);
    }

    #[test]
    fn instance_orders_sum_to_their_count() {
        for caps in [vec![5], vec![1, 1, 1, 1, 1], vec![2, 2, 1], vec![3, 1], vec![]] {
            let mut sum = 0u128;
            let mut sequences = 0u128;
            for_each_bounded(&caps, |_, used| {
                sum += instance_orders(&caps, used);
                sequences += 1;
            });
            assert_eq!(sum, count_instance_orders(&caps), "{caps:?}");
            assert_eq!(sequences, count_bounded(&caps), "{caps:?}");
        }
        // Five objects: 5 + 20 + 60 + 120 + 120.
        assert_eq!(count_instance_orders(&[2, 2, 1]), 325);
    }
}
