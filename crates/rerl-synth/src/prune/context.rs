//! The shared parts of budgeted pruning: a context's test lists ([`Ctx`]) and the steps of a
//! star context's inner chain ([`Step`], evaluated by [`apply`]).

use crate::universe::{Ext, Universe};

/// One step of an inner chain, applied hole-first to 64 bit-sliced languages over `U`.
#[derive(Clone)]
pub(crate) enum Step {
    /// `out[to] |= in[from]` for each pair, `out` starting empty (concatenation with a fixed
    /// language).
    Map(Vec<Ext>),
    /// `out = in`, then every listed string in (union with a fixed language).
    Union(Vec<u32>),
    /// Kleene star.
    Star,
    /// `?`.
    Option,
}

/// A context's test; a [`Pruner`](super::Pruner) keeps them cheapest first.
pub(crate) struct Ctx {
    pub cost: usize,
    /// Index of the inner chain among the pruner's (None: affine).
    pub inner: Option<usize>,
    /// Star contexts: strings that put a negative in even with each star read as `?`, whose
    /// language is smaller (a cheap necessary test before the exact one).
    pub pre_bad: Vec<u32>,
    /// Star contexts: lists the hole must hit (see [`star_tests`](super::preimage::star_tests)).
    pub pre_need: Vec<Vec<u32>>,
    /// Strings that must stay out of the (inner) language.
    pub bad: Vec<u32>,
    /// For each positive not yet accepted: strings, one of which must be in.
    pub need: Vec<Vec<u32>>,
    /// Per list the hole must hit (`need` for affine contexts, `pre_need` for star ones): the
    /// bit vectors of all prefixes, and of all suffixes, of its strings. A product `A B` can
    /// only hit the list if `A` meets the prefixes (and `B` the suffixes).
    pub prefixes: Vec<Vec<u64>>,
    pub suffixes: Vec<Vec<u64>>,
}

impl Ctx {
    /// The lists the hole itself must avoid and hit: `bad`, `need` for an affine context,
    /// `pre_bad`, `pre_need` for a star one.
    pub fn hole_lists(&self) -> (&[u32], &[Vec<u32>]) {
        if self.inner.is_some() {
            (&self.pre_bad, &self.pre_need)
        } else {
            (&self.bad, &self.need)
        }
    }

    /// Bytes held by this context's lists.
    pub fn bytes(&self) -> usize {
        let lists = |l: &[Vec<u32>]| l.iter().map(|x| 24 + x.capacity() * 4).sum::<usize>();
        let rows = |l: &[Vec<u64>]| l.iter().map(|x| 24 + x.capacity() * 8).sum::<usize>();
        std::mem::size_of::<Ctx>()
            + (self.pre_bad.capacity() + self.bad.capacity()) * 4
            + lists(&self.pre_need)
            + lists(&self.need)
            + rows(&self.prefixes)
            + rows(&self.suffixes)
    }

    /// A context of `cost` with its test lists (`pre`: the star contexts' cheap necessary tests,
    /// empty for affine ones) and the prefix and suffix rows of the lists its hole must hit.
    pub fn new(
        u: &Universe,
        cost: usize,
        inner: Option<usize>,
        (pre_bad, pre_need): (Vec<u32>, Vec<Vec<u32>>),
        (bad, need): (Vec<u32>, Vec<Vec<u32>>),
    ) -> Ctx {
        let mut ctx = Ctx {
            cost,
            inner,
            pre_bad,
            pre_need,
            bad,
            need,
            prefixes: Vec::new(),
            suffixes: Vec::new(),
        };
        let words = u.words.max(1);
        let (mut prefixes, mut suffixes) = (Vec::new(), Vec::new());
        for list in ctx.hole_lists().1 {
            let (mut pre, mut suf) = (vec![0u64; words], vec![0u64; words]);
            for &z in list {
                for &(x, y) in u.splits(z as usize) {
                    crate::bits::set(&mut pre, x as usize);
                    crate::bits::set(&mut suf, y as usize);
                }
            }
            prefixes.push(pre);
            suffixes.push(suf);
        }
        ctx.prefixes = prefixes;
        ctx.suffixes = suffixes;
        ctx
    }
}

/// The test lists of an affine context: strings to avoid, and lists to hit.
pub(crate) type Lists = (Vec<u32>, Vec<Vec<u32>>);

pub(crate) fn lists_bytes((bad, need): &Lists) -> usize {
    24 + bad.capacity() * 4 + need.iter().map(|x| 24 + x.capacity() * 4).sum::<usize>()
}

impl Step {
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<Step>()
            + match self {
                Step::Map(pairs) => pairs.capacity() * std::mem::size_of::<Ext>(),
                Step::Union(list) => list.capacity() * 4,
                Step::Star | Step::Option => 0,
            }
    }
}

/// Applies one step to `cur` (rows `0..|U|`), using `next` as scratch.
pub(crate) fn apply(u: &Universe, step: &Step, cur: &mut Vec<u64>, next: &mut Vec<u64>) {
    let n = u.len();
    match step {
        Step::Map(pairs) => {
            next[..n].fill(0);
            for &(from, to) in pairs {
                next[to as usize] |= cur[from as usize];
            }
            std::mem::swap(cur, next);
        }
        Step::Union(list) => {
            for &z in list {
                cur[z as usize] = !0;
            }
        }
        Step::Option => cur[0] = !0,
        Step::Star => {
            // As the engine's star kernel: `next[y]` is final for every proper suffix `y`.
            next[0] = !0;
            for w in 1..n {
                let mut acc = 0;
                for &(x, y) in &u.splits(w)[1..] {
                    acc |= cur[x as usize] & next[y as usize];
                }
                next[w] = acc;
            }
            std::mem::swap(cur, next);
        }
    }
}
