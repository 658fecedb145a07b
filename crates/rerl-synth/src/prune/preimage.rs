//! Preimages of an inner chain (the chain evaluated on `∅` and on every singleton, which turns
//! a test on its output into a test on its input), and the cheap necessary tests of star
//! contexts built from them.

use rustc_hash::FxHashSet;

use crate::prune::context::{apply, Lists, Step};
use crate::stop::Deadline;
use crate::universe::Universe;

/// A chain of steps evaluated once on `∅` and on every singleton `{w}`, to turn tests on its
/// output into tests on its input. Its rows live in the enumeration's [`Pool`].
pub(crate) struct Preimage {
    /// `steps(∅)`: rows `0..|U|` from this offset.
    empty: usize,
    /// Per block `b` of 64 strings: rows of `steps({64 b + j})` in lane `j`, `|U|` rows from
    /// `single + b |U|`.
    single: usize,
    blocks: usize,
}

/// The rows of every preimage of one enumeration in one block: it is freed whole when the
/// enumeration ends, so the memory goes back to the system instead of staying, in pieces,
/// with the allocator (measured on long demonstrations: the store's large chunks could not
/// reuse those pieces).
pub(crate) type Pool = Vec<u64>;

impl Preimage {
    /// None if the deadline or the cancel flag came first.
    pub fn new(u: &Universe, steps: &[Step], pool: &mut Pool, deadline: &Deadline) -> Option<Preimage> {
        let n = u.len();
        let rows = u.words.max(1) * 64;
        let (mut cur, mut next) = (vec![0u64; rows], vec![0u64; rows]);
        for step in steps {
            apply(u, step, &mut cur, &mut next);
        }
        let start = pool.len();
        let empty = pool.len();
        pool.extend_from_slice(&cur[..n]);
        let single = pool.len();
        for b in 0..u.words.max(1) {
            if b % 8 == 7 && deadline.reached().is_some() {
                pool.truncate(start);
                return None;
            }
            cur.fill(0);
            for j in 0..64 {
                if 64 * b + j < n {
                    cur[64 * b + j] = 1 << j;
                }
            }
            for step in steps {
                apply(u, step, &mut cur, &mut next);
            }
            pool.extend_from_slice(&cur[..n]);
        }
        Some(Preimage {
            empty,
            single,
            blocks: u.words.max(1),
        })
    }

    /// None if `steps(∅)` meets `targets`; else the `w` whose `steps({w})` meets them.
    fn of(&self, u: &Universe, pool: &Pool, targets: &[u32]) -> Option<Vec<u32>> {
        let n = u.len();
        if targets.iter().any(|&z| pool[self.empty + z as usize] != 0) {
            return None;
        }
        let mut out = Vec::new();
        for b in 0..self.blocks {
            let rows = &pool[self.single + b * n..self.single + (b + 1) * n];
            let mut hit = 0u64;
            for &z in targets {
                hit |= rows[z as usize];
            }
            crate::bits::for_each_bit(&[hit], |j| out.push((64 * b + j) as u32));
        }
        Some(out)
    }
}

/// The cheap necessary tests of a star context `O[(I(□))*]` with `inner` = the steps of `I`
/// then the star, and `bad`, `need` the lists of `O`: the hole must avoid `pre_bad` (strings
/// that put a bad string into `I(□)?`, which is inside `I(□)*`), and hit each `pre_need` list
/// (a non-empty string of `I(□)*` has a non-empty prefix and a non-empty suffix in `I(□)`;
/// only when `I` has no star of its own). None when no hole fits.
pub(crate) fn star_tests(
    u: &Universe,
    pool: &Pool,
    relaxed: &Preimage,
    body: Option<&Preimage>,
    bad: &[u32],
    need: &[Vec<u32>],
) -> Option<Lists> {
    let pre_bad = relaxed.of(u, pool, bad)?;
    let mut pre_need = Vec::new();
    if let Some(body) = body {
        for list in need {
            if list.contains(&0) {
                continue;
            }
            let mut pre = FxHashSet::default();
            let mut suf = FxHashSet::default();
            for &z in list {
                for &(x, y) in u.splits(z as usize) {
                    if x != 0 {
                        pre.insert(x);
                    }
                    if y != 0 {
                        suf.insert(y);
                    }
                }
            }
            for set in [pre, suf] {
                let targets: Vec<u32> = set.into_iter().collect();
                if let Some(q) = body.of(u, pool, &targets) {
                    if q.is_empty() {
                        return None;
                    }
                    pre_need.push(q);
                }
            }
        }
    }
    pre_need.sort_by_key(|l| l.len());
    Some((pre_bad, pre_need))
}
