//! Testing new vectors against the contexts of a budget: the [`Pruner`] of one budgeted
//! attempt, its contexts, and the test of 64 candidates at once.

use crate::prune::context::{apply, Ctx, Step};
use crate::prune::enumerate::{enumerate, Sources};
use crate::universe::Universe;

/// Which part of a candidate is a fixed language, for [`Pruner::alive`].
#[derive(Clone, Copy)]
pub(crate) enum Fixed {
    /// The candidate is `A · □`.
    Left,
    /// `□ · A`.
    Right,
    /// `A | □`.
    Union,
}

/// The contexts of one budget, and the statistics of their use.
pub(crate) struct Pruner {
    /// The budget `B` in cost units.
    pub budget: usize,
    ctxs: Vec<Ctx>,
    /// Inner chains (steps hole first), shared by the star contexts over them.
    inners: Vec<Vec<Step>>,
    /// Every context of cost `<= complete` is in `ctxs` (None: none, or not enumerated yet).
    pub complete: Option<usize>,
    /// Whether the contexts were enumerated (once, when the first level needs them).
    pub enumerated: bool,
    /// Whether the cap, not the requested cost, ended the enumeration.
    capped: bool,
    /// Rows of a bit-sliced batch over `U`.
    rows: usize,
    /// Bytes of the contexts and the inner chains.
    held: usize,
    /// Candidates rejected (summed over the tasks' [`PruneScratch`]es).
    pub pruned: u64,
}

/// One thread's working memory for [`Pruner::useful`].
#[derive(Default)]
pub(crate) struct PruneScratch {
    /// Per inner chain: its rows for the current batch, and the batch they belong to.
    inner_rows: Vec<Vec<u64>>,
    inner_batch: Vec<u64>,
    batch: u64,
    cur: Vec<u64>,
    next: Vec<u64>,
    /// Candidates rejected since the counter was last reset.
    pub pruned: u64,
    /// Work done (list entries read, table entries walked) since the caller last took it: the
    /// caller polls the deadline by it.
    pub work: usize,
}

impl PruneScratch {
    /// Makes room for the inner chains of `p` (cached rows stay valid: batches only count up).
    pub fn fit(&mut self, p: &Pruner) {
        self.inner_rows.resize_with(p.inners.len(), Vec::new);
        self.inner_batch.resize(p.inners.len(), u64::MAX);
        let rows = p.rows;
        if self.cur.len() != rows {
            self.cur = vec![0; rows];
            self.next = vec![0; rows];
        }
    }
}

impl Pruner {
    pub fn new(budget: usize, u: &Universe) -> Pruner {
        Pruner {
            budget,
            ctxs: Vec::new(),
            inners: Vec::new(),
            complete: None,
            enumerated: false,
            capped: false,
            pruned: 0,
            rows: u.words.max(1) * 64,
            held: 0,
        }
    }

    /// Bytes of the contexts and their inner chains.
    pub fn bytes(&self) -> usize {
        self.held
    }

    /// Most bytes one thread's [`PruneScratch`] takes for this pruner.
    pub fn scratch_bytes(&self, u: &Universe) -> usize {
        (self.inners.len() * u.len() + 2 * self.rows) * 8
    }

    /// A pruner for a larger budget that takes over the contexts of `old` when the cap ended
    /// their enumeration: they are all contexts of cost `<= complete` over the same stored
    /// languages (levels that low are never pruned, and a search is deterministic), and a
    /// larger budget could not enumerate further under the same cap.
    pub fn widened(old: Pruner, budget: usize, u: &Universe) -> Pruner {
        let mut p = Pruner::new(budget, u);
        if old.enumerated && old.capped && old.budget <= budget {
            p.ctxs = old.ctxs;
            p.inners = old.inners;
            p.held = old.held;
            p.complete = old.complete;
            p.enumerated = true;
            p.capped = true;
        }
        p
    }

    /// Enumerates every context of cost `<= k`, or of cost `<= j` for the largest `j < k` that
    /// keeps their number within `cap`; records `j` in [`Pruner::complete`]. Returns the most
    /// bytes the enumeration held at once, its preimages left out.
    pub fn enumerate(&mut self, src: &Sources, k: usize, cap: usize) -> usize {
        self.capped = true;
        let (ctxs, inners, complete, peak) = enumerate(src, k, cap);
        if complete == Some(k) {
            self.capped = false;
        }
        self.held = ctxs.iter().map(Ctx::bytes).sum::<usize>()
            + inners
                .iter()
                .map(|c| 24 + c.iter().map(Step::bytes).sum::<usize>())
                .sum::<usize>();
        self.ctxs = ctxs;
        self.inners = inners;
        self.complete = complete;
        self.enumerated = true;
        peak
    }

    /// The contexts of cost `<= k` (indices, cheapest first) that a candidate built with the
    /// fixed language `fixed` (a bit vector over `U`) on side `side` could fit: the others are
    /// ruled out by the fixed part alone.
    /// Returns the work done (words compared), for the caller's deadline polls.
    pub fn alive(&self, fixed: &[u64], side: Fixed, k: usize, out: &mut Vec<u32>) -> usize {
        out.clear();
        let mut work = 0;
        let meets = |a: &[u64]| a.iter().zip(fixed).any(|(x, y)| x & y != 0);
        for (i, ctx) in self.ctxs.iter().enumerate() {
            if ctx.cost > k {
                break;
            }
            let ok = match side {
                Fixed::Left => {
                    work += ctx.prefixes.len() * fixed.len();
                    ctx.prefixes.iter().all(|p| meets(p))
                }
                Fixed::Right => {
                    work += ctx.suffixes.len() * fixed.len();
                    ctx.suffixes.iter().all(|p| meets(p))
                }
                Fixed::Union => {
                    let bad = ctx.hole_lists().0;
                    work += 1 + bad.len();
                    !bad.iter().any(|&w| crate::bits::get(fixed, w as usize))
                }
            };
            if ok {
                out.push(i as u32);
            }
        }
        work
    }

    /// The lanes of `rows` (64 bit-sliced languages over `U`) that some context of cost `<= k`
    /// makes consistent; only the contexts `only` (from [`Pruner::alive`]) when given.
    /// `s` is the calling thread's scratch ([`PruneScratch::fit`] to this pruner).
    pub fn useful(
        &self,
        s: &mut PruneScratch,
        u: &Universe,
        rows: &[u64],
        lanes: u64,
        k: usize,
        only: Option<&[u32]>,
    ) -> u64 {
        s.batch += 1;
        let mut unknown = lanes;
        let mut useful = 0;
        let mut each = |ctx: &Ctx, s: &mut PruneScratch| {
            let got = self.fits(s, u, ctx, rows, unknown);
            useful |= got;
            unknown &= !got;
            unknown != 0
        };
        match only {
            None => {
                for ctx in self.ctxs.iter().take_while(|c| c.cost <= k) {
                    if !each(ctx, s) {
                        break;
                    }
                }
            }
            Some(list) => {
                for &i in list {
                    if !each(&self.ctxs[i as usize], s) {
                        break;
                    }
                }
            }
        }
        s.pruned += (lanes & !useful).count_ones() as u64;
        useful
    }

    /// The lanes of `cand` that `ctx` makes consistent.
    fn fits(&self, s: &mut PruneScratch, u: &Universe, ctx: &Ctx, rows: &[u64], mut cand: u64) -> u64 {
        let n = u.len();
        // An upper bound on the list entries read below (lists stop early when `cand` empties).
        s.work += 1 + ctx.pre_bad.len() + ctx.bad.len();
        s.work += ctx.pre_need.iter().chain(&ctx.need).map(Vec::len).sum::<usize>();
        let avoid_all = |list: &[u32], t: &[u64], mut cand: u64| {
            for &w in list {
                cand &= !t[w as usize];
                if cand == 0 {
                    break;
                }
            }
            cand
        };
        let hit_each = |lists: &[Vec<u32>], t: &[u64], mut cand: u64| {
            for list in lists {
                if cand == 0 {
                    break;
                }
                let mut hit = 0;
                for &w in list {
                    hit |= t[w as usize];
                }
                cand &= hit;
            }
            cand
        };
        let t: &[u64] = match ctx.inner {
            None => rows,
            Some(i) => {
                cand = avoid_all(&ctx.pre_bad, rows, cand);
                cand = hit_each(&ctx.pre_need, rows, cand);
                if cand == 0 {
                    return 0;
                }
                if s.inner_batch[i] != s.batch {
                    s.cur[..n].copy_from_slice(&rows[..n]);
                    for step in &self.inners[i] {
                        s.work += match step {
                            Step::Map(pairs) => n + pairs.len(),
                            Step::Union(list) => list.len(),
                            Step::Star => u.splits_total(),
                            Step::Option => 1,
                        };
                        apply(u, step, &mut s.cur, &mut s.next);
                    }
                    s.inner_rows[i].clear();
                    s.inner_rows[i].extend_from_slice(&s.cur[..n]);
                    s.inner_batch[i] = s.batch;
                }
                &s.inner_rows[i]
            }
        };
        let cand = avoid_all(&ctx.bad, t, cand);
        hit_each(&ctx.need, t, cand)
    }
}
