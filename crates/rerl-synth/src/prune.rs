//! Budgeted pruning: with a cost budget `B`, a language first built at level `h` is stored only
//! if some *context* (a regex with one hole) of cost at most `B - h` turns it into a consistent
//! regex. Every subterm of a consistent regex of cost `<= B` passes that test (the rest of the
//! regex is such a context), so every consistent regex of cost `<= B` is still found, with its
//! least cost (see the crate doc). Contexts are enumerated once, exactly, up to a cost `k`; only
//! levels `h >= B - k` are pruned.
//!
//! A context without a star above the hole is *affine*: on the examples it maps a language `L`
//! to `K ∪ ⋃_{w ∈ L} W[w]` (concatenation with a fixed language, union with one and `?` all
//! distribute over union). It is kept as that effect `(K, W)`, deduplicated (two contexts with
//! the same effect accept the same holes, and extend to the same effects), and tested on 64
//! candidates at once: a candidate fits iff it holds no string whose `W` row has a negative and,
//! for every positive outside `K`, some string whose row has it. A context with a star is an
//! affine *outer* part over `(I)*`, `I` a chain of steps evaluated exactly on the universe.
//!
//! The enumeration leaves out only contexts equal to cheaper enumerated ones: `A(B□) = (AB)□`,
//! `(□B)C = □(BC)` and `A|(B|□) = (A|B)|□` (the merged sibling is stored no dearer: those low
//! levels are complete), `(A□)B` is enumerated as `A(□B)`, and `□**`, `□?*`, `□*?`, `□??`
//! reduce. A dead context (a negative accepted whatever the hole, or a positive no hole can
//! reach) is dropped with its extensions, which stay dead. While a level is built, the fixed
//! operand of a product or union rules out the contexts whose lists it cannot meet
//! ([`Pruner::alive`]); that is a necessary condition only, the exact test follows.

use rustc_hash::FxHashSet;

use crate::universe::{Ext, Universe};

/// One step of an inner chain, applied hole-first to 64 bit-sliced languages over `U`.
#[derive(Clone)]
enum Step {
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

/// A context's test, cheapest first in [`Pruner::ctxs`].
struct Ctx {
    cost: usize,
    /// Index of the inner chain in [`Pruner::inners`] (None: affine).
    inner: Option<usize>,
    /// Star contexts: strings that put a negative in even with each star read as `?`, whose
    /// language is smaller (a cheap necessary test before the exact one).
    pre_bad: Vec<u32>,
    /// Star contexts: lists the hole must hit (see [`star_tests`]).
    pre_need: Vec<Vec<u32>>,
    /// Strings that must stay out of the (inner) language.
    bad: Vec<u32>,
    /// For each positive not yet accepted: strings, one of which must be in.
    need: Vec<Vec<u32>>,
    /// Per list the hole must hit (`need` for affine contexts, `pre_need` for star ones): the
    /// bit vectors of all prefixes, and of all suffixes, of its strings. A product `A B` can
    /// only hit the list if `A` meets the prefixes (and `B` the suffixes).
    prefixes: Vec<Vec<u64>>,
    suffixes: Vec<Vec<u64>>,
}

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

impl Ctx {
    /// The lists the hole itself must avoid and hit: `bad`, `need` for an affine context,
    /// `pre_bad`, `pre_need` for a star one.
    fn hole_lists(&self) -> (&[u32], &[Vec<u32>]) {
        if self.inner.is_some() {
            (&self.pre_bad, &self.pre_need)
        } else {
            (&self.bad, &self.need)
        }
    }

    /// Bytes held by this context's lists.
    fn bytes(&self) -> usize {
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
    fn new(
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
type Lists = (Vec<u32>, Vec<Vec<u32>>);

fn lists_bytes((bad, need): &Lists) -> usize {
    24 + bad.capacity() * 4 + need.iter().map(|x| 24 + x.capacity() * 4).sum::<usize>()
}

impl Step {
    fn bytes(&self) -> usize {
        std::mem::size_of::<Step>()
            + match self {
                Step::Map(pairs) => pairs.capacity() * std::mem::size_of::<Ext>(),
                Step::Union(list) => list.capacity() * 4,
                Step::Star | Step::Option => 0,
            }
    }
}

/// An affine context's effect on the examples: `K` (words `0..ew`) then `W[w]` for each `w`.
type Effect = Vec<u64>;

/// One way to extend a context at its hole, root first.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) enum Op {
    /// `A · □` with `A` the stored language of this id.
    Left(u32),
    /// `□ · B`.
    Right(u32),
    /// `A | □`.
    Union(u32),
    /// `□*`.
    Star,
    /// `□?`.
    Option,
}

/// What the enumeration needs from the search: prices and the stored languages.
pub(crate) struct Sources<'a> {
    pub u: &'a Universe,
    /// `(level, first id, end id)` of each built level, in level order.
    pub levels: Vec<(usize, u32, u32)>,
    pub row: &'a dyn Fn(u32) -> &'a [u64],
    pub concat: usize,
    pub union: usize,
    pub star: usize,
    pub option: usize,
    /// The search's deadline and cancel flag: the enumeration stops (at a complete cost) once
    /// either is reached.
    pub deadline: &'a crate::stop::Deadline,
    /// Bytes the enumeration may hold (effects and preimages); like the cap, running out ends
    /// it at the last complete cost.
    pub max_bytes: Option<usize>,
    /// Threads that will each keep the rows of every inner chain ([`PruneScratch`]).
    pub threads: usize,
}

/// Most contexts one enumeration keeps (4096 measured fastest on no9: 2048 equal, 8192 and
/// 16384 slower).
pub(crate) const CONTEXT_CAP: usize = 4096;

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
    /// The most bytes the enumeration held at once, its preimages left out (0 before it ran).
    pub enumeration_peak: usize,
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
            enumeration_peak: 0,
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
    /// keeps their number within `cap`; records `j` in [`Pruner::complete`].
    pub fn enumerate(&mut self, src: &Sources, k: usize, cap: usize) {
        self.capped = true;
        let (ctxs, inners, complete, peak) = enumerate(src, k, cap);
        self.enumeration_peak = peak;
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

/// Applies one step to `cur` (rows `0..|U|`), using `next` as scratch.
fn apply(u: &Universe, step: &Step, cur: &mut Vec<u64>, next: &mut Vec<u64>) {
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

fn ex_words(u: &Universe) -> usize {
    u.example.len().div_ceil(64).max(1)
}

fn identity(u: &Universe) -> Effect {
    let ew = ex_words(u);
    let mut eff = vec![0u64; (1 + u.len()) * ew];
    for (e, &w) in u.example.iter().enumerate() {
        eff[(1 + w as usize) * ew + e / 64] |= 1 << (e % 64);
    }
    eff
}

/// The effect of `C[op(□)]` from the effect of `C` (affine ops only).
fn extend(src: &Sources, eff: &Effect, op: Op) -> Effect {
    let u = src.u;
    let ew = ex_words(u);
    let n = u.len();
    let mut out = eff.clone();
    match op {
        Op::Left(a) | Op::Right(a) => {
            let row = (src.row)(a);
            let table = if matches!(op, Op::Left(_)) {
                &u.ext_right
            } else {
                &u.ext_left
            };
            for w in 0..n {
                let r = (1 + w) * ew..(2 + w) * ew;
                out[r.clone()].fill(0);
                for &(x, z) in table.row(w) {
                    if crate::bits::get(row, x as usize) {
                        for i in 0..ew {
                            out[r.start + i] |= eff[(1 + z as usize) * ew + i];
                        }
                    }
                }
            }
        }
        Op::Union(a) => {
            let row = (src.row)(a);
            crate::bits::for_each_bit(row, |z| {
                if z < n {
                    for i in 0..ew {
                        out[i] |= eff[(1 + z) * ew + i];
                    }
                }
            });
        }
        Op::Option => {
            for i in 0..ew {
                out[i] |= eff[ew + i];
            }
        }
        Op::Star => unreachable!("a star is not affine"),
    }
    out
}

/// The test lists of an outer effect; None if no hole fits (a negative accepted regardless, or
/// a positive that no string brings in).
fn lists(u: &Universe, eff: &Effect) -> Option<Lists> {
    let ew = ex_words(u);
    let n = u.len();
    let nex = u.example.len();
    // Word masks of the negatives and of the positives among the example bits.
    let mut negs = vec![0u64; ew];
    for e in u.positives..nex {
        negs[e / 64] |= 1 << (e % 64);
    }
    let k = &eff[..ew];
    if k.iter().zip(&negs).any(|(a, b)| a & b != 0) {
        return None;
    }
    let row = |w: usize| &eff[(1 + w) * ew..(2 + w) * ew];
    let mut bad = Vec::new();
    // Needs of positives outside K, indexed by positive; bad strings never help a need.
    let mut need: Vec<Vec<u32>> = vec![Vec::new(); u.positives];
    for w in 0..n {
        let r = row(w);
        if r.iter().zip(&negs).any(|(a, b)| a & b != 0) {
            bad.push(w as u32);
            continue;
        }
        for (i, (&x, &kk)) in r.iter().zip(k).enumerate() {
            let mut m = x & !kk & !negs[i];
            while m != 0 {
                let p = i * 64 + m.trailing_zeros() as usize;
                need[p].push(w as u32);
                m &= m - 1;
            }
        }
    }
    let mut out = Vec::new();
    for (p, list) in need.into_iter().enumerate() {
        if (k[p / 64] >> (p % 64)) & 1 == 1 {
            continue;
        }
        if list.is_empty() {
            return None;
        }
        out.push(list);
    }
    // Fewest alternatives first: those needs fail soonest.
    out.sort_by_key(|l| l.len());
    Some((bad, out))
}

/// The price of an op whose sibling is at `level`.
fn price(src: &Sources, op: Op, level: usize) -> usize {
    match op {
        Op::Left(_) | Op::Right(_) => src.concat + level,
        Op::Union(_) => src.union + level,
        Op::Star => src.star,
        Op::Option => src.option,
    }
}

/// Ops whose price is `<= budget`, each with its price. `under` is the op just above (root
/// side), for skips that keep the enumeration complete: `A(B□) = (AB)□`, `(□B)C = □(BC)`,
/// `A|(B|□) = (A|B)|□` (the merged sibling is stored no dearer), `(A□)B` is enumerated as
/// `A(□B)`, and `□**`, `□?*`, `□*?`, `□??` equal cheaper contexts.
fn ops(src: &Sources, under: Option<Op>, budget: usize, mut f: impl FnMut(Op, usize)) {
    let cheapest = src.concat.min(src.union);
    for &(level, start, end) in &src.levels {
        if level + cheapest > budget {
            break;
        }
        for id in start..end {
            let row = (src.row)(id);
            // ∅ makes a product constant and a union no context at all; {ε} makes a product no
            // context, but `ε|□` is a context (`□?`, perhaps cheaper than the option).
            if row.iter().all(|&x| x == 0) {
                continue;
            }
            let epsilon = row[0] == 1 && row[1..].iter().all(|&x| x == 0);
            for op in [Op::Left(id), Op::Right(id), Op::Union(id)] {
                let p = price(src, op, level);
                if p > budget || (epsilon && op != Op::Union(id)) {
                    continue;
                }
                let skip = matches!(
                    (under, op),
                    (Some(Op::Left(_)), Op::Left(_))
                        | (Some(Op::Right(_)), Op::Right(_))
                        | (Some(Op::Right(_)), Op::Left(_))
                        | (Some(Op::Union(_)), Op::Union(_))
                );
                if !skip {
                    f(op, p);
                }
            }
        }
    }
    let unary_skip = matches!(under, Some(Op::Star) | Some(Op::Option));
    for op in [Op::Star, Op::Option] {
        let p = price(src, op, 0);
        if p <= budget && !unary_skip {
            f(op, p);
        }
    }
}

/// The inner step of an op (hole first).
fn step(src: &Sources, op: Op) -> Step {
    let u = src.u;
    match op {
        Op::Left(a) | Op::Right(a) => {
            // `A □` extends each hole string on the left by a string of `A`, `□ A` on the right.
            let table = if matches!(op, Op::Left(_)) {
                &u.ext_left
            } else {
                &u.ext_right
            };
            let mut pairs = Vec::new();
            crate::bits::for_each_bit((src.row)(a), |x| {
                if x < u.len() {
                    pairs.extend(table.row(x).iter().copied());
                }
            });
            Step::Map(pairs)
        }
        Op::Union(a) => {
            let mut list = Vec::new();
            crate::bits::for_each_bit((src.row)(a), |z| {
                if z < u.len() {
                    list.push(z as u32);
                }
            });
            Step::Union(list)
        }
        Op::Star => Step::Star,
        Op::Option => Step::Option,
    }
}

/// Bytes of a `seen` entry beside its effect's words: the key's vector header, the value and
/// the table's control byte, rounded up.
const DEAD_ENTRY_BYTES: usize = 64;

/// Contexts by cost, breadth first: affine ones deduplicated by effect, star ones as an outer
/// affine effect over a star and an inner chain (root first). Returns those of cost `<= j`,
/// cheapest first, with `j` the largest cost `<= k` whose contexts number at most `cap`
/// (None when even cost 0 does not fit).
/// The last value is the most bytes the enumeration held at once besides its preimage pool.
fn enumerate(src: &Sources, k: usize, cap: usize) -> (Vec<Ctx>, Vec<Vec<Step>>, Option<usize>, usize) {
    let u = src.u;
    let mut inners: Vec<Vec<Step>> = Vec::new();
    // Per inner chain: its id, the preimages of its relaxed form and of its body.
    let mut inner_ids: rustc_hash::FxHashMap<Vec<Op>, (usize, Preimage, Option<Preimage>)> =
        Default::default();
    let mut effects: Vec<Effect> = Vec::new();
    // Per cost: affine (effect index, last op) and star (outer effect index, chain root first).
    let mut affine: Vec<Vec<(usize, Option<Op>)>> = vec![Vec::new(); k + 1];
    let mut star: Vec<Vec<(usize, Vec<Op>)>> = vec![Vec::new(); k + 1];
    // Each effect seen: its index in `effects` (None: dead) and the least cost it was reached at.
    // A cheaper path to a known effect can turn up after a dearer one (the dearer was pushed
    // to a higher level from a lower one); it is pushed again at its cost, and the dearer entry
    // is skipped when its level comes.
    let mut seen: rustc_hash::FxHashMap<Effect, (Option<usize>, usize)> = Default::default();
    let mut best: Vec<usize> = vec![0];
    let id = identity(u);
    seen.insert(id.clone(), (Some(0), 0));
    effects.push(id);
    affine[0].push((0, None));
    let mut count = 0usize;
    let mut complete = None;
    let mut ctxs = Vec::new();
    let mut tests: Vec<Option<Lists>> = vec![lists(u, &effects[0])];
    // Bytes held: each effect twice (in `effects` and as a key of `seen`) with its test lists,
    // the preimages, the contexts, the inner chains and each thread's rows of them.
    let effect_bytes = effects[0].len() * 8 * 2;
    let preimage_bytes = (u.words.max(1) + 1) * u.len() * 8;
    let mut held = effect_bytes;
    // The most bytes held at once besides the pool (those stay with the allocator).
    let mut peak = 0;
    let mut pool = Pool::new();
    // Queued star contexts (their chains) and affine ones, with the allocator's overhead.
    let queued = |chain: &Vec<Op>| {
        16 + std::mem::size_of::<(usize, Vec<Op>)>() + chain.capacity() * std::mem::size_of::<Op>()
    };
    let queued_affine = std::mem::size_of::<(usize, Option<Op>)>();
    let over = |held: usize| src.max_bytes.is_some_and(|m| held > m) || src.deadline.reached().is_some();
    'levels: for c in 0..=k {
        count += affine[c].len() + star[c].len();
        if count > cap || over(held) {
            break;
        }
        let before = complete;
        complete = Some(c);
        let here = std::mem::take(&mut affine[c]);
        for &(e, last) in &here {
            if over(held) {
                complete = before;
                break 'levels;
            }
            if best[e] < c {
                continue;
            }
            // Dead contexts stay dead when extended at the hole.
            let Some((bad, need)) = tests[e].clone() else {
                continue;
            };
            let ctx = Ctx::new(u, c, None, (Vec::new(), Vec::new()), (bad, need));
            held += ctx.bytes();
            ctxs.push(ctx);
            let mut new = Vec::new();
            ops(src, last, k - c, |op, p| new.push((op, p)));
            for (op, p) in new {
                // Each extension may add an effect: check before every one.
                if over(held) {
                    complete = before;
                    break 'levels;
                }
                if op == Op::Star {
                    if !matches!(last, Some(Op::Option)) {
                        let chain = vec![Op::Star];
                        held += queued(&chain);
                        star[c + p].push((e, chain));
                    }
                    continue;
                }
                let eff = extend(src, &effects[e], op);
                let at = c + p;
                if let Some(entry) = seen.get_mut(&eff) {
                    if entry.1 <= at {
                        continue;
                    }
                    entry.1 = at;
                    if let Some(i) = entry.0 {
                        best[i] = at;
                        held += queued_affine;
                        affine[at].push((i, Some(op)));
                    }
                    continue;
                }
                let test = lists(u, &eff);
                if test.is_none() {
                    // A dead effect is kept as a key of `seen` only (once), so that it is not
                    // extended again.
                    held += effect_bytes / 2 + DEAD_ENTRY_BYTES;
                    seen.insert(eff, (None, at));
                    continue;
                }
                seen.insert(eff.clone(), (Some(effects.len()), at));
                effects.push(eff);
                held += effect_bytes + test.as_ref().map_or(0, lists_bytes) + queued_affine;
                tests.push(test);
                best.push(at);
                affine[at].push((effects.len() - 1, Some(op)));
            }
        }
        let here = std::mem::take(&mut star[c]);
        // Freed once this level's star contexts are taken.
        let here_bytes: usize = here.iter().map(|(_, chain)| queued(chain)).sum();
        for (e, chain) in here {
            if over(held) {
                complete = before;
                break 'levels;
            }
            let (bad, need) = tests[e].clone().expect("live outer");
            if !inner_ids.contains_key(&chain) {
                let steps: Vec<Step> = chain.iter().rev().map(|&op| step(src, op)).collect();
                let relaxed: Vec<Step> = steps
                    .iter()
                    .map(|s| match s {
                        Step::Star => Step::Option,
                        other => other.clone(),
                    })
                    .collect();
                let below = &steps[..steps.len() - 1];
                let with_body = !below.iter().any(|s| matches!(s, Step::Star));
                held += preimage_bytes * (1 + with_body as usize)
                    + steps.iter().chain(&relaxed).map(Step::bytes).sum::<usize>()
                    + src.threads * u.len() * 8;
                if over(held) {
                    complete = before;
                    break 'levels;
                }
                let body = match with_body {
                    true => match Preimage::new(u, below, &mut pool, src.deadline) {
                        Some(p) => Some(p),
                        None => {
                            complete = before;
                            break 'levels;
                        }
                    },
                    false => None,
                };
                let Some(relaxed) = Preimage::new(u, &relaxed, &mut pool, src.deadline) else {
                    complete = before;
                    break 'levels;
                };
                inners.push(steps);
                inner_ids.insert(chain.clone(), (inners.len() - 1, relaxed, body));
            }
            let (i, relaxed, body) = &inner_ids[&chain];
            let i = *i;
            let Some((pre_bad, pre_need)) = star_tests(u, &pool, relaxed, body.as_ref(), &bad, &need) else {
                count -= 1;
                continue;
            };
            let ctx = Ctx::new(u, c, Some(i), (pre_bad, pre_need), (bad, need));
            held += ctx.bytes();
            ctxs.push(ctx);
            ops(src, chain.last().copied(), k - c, |op, p| {
                let mut longer = chain.clone();
                longer.push(op);
                held += queued(&longer);
                star[c + p].push((e, longer));
            });
        }
        peak = peak.max(held - pool.len() * 8);
        held -= here_bytes;
    }
    drop(seen);
    let Some(j) = complete else {
        return (Vec::new(), Vec::new(), None, peak.max(held - pool.len() * 8));
    };
    ctxs.retain(|c| c.cost <= j);
    ctxs.sort_by_key(|c| (c.cost, c.inner.is_some()));
    (ctxs, inners, Some(j), peak.max(held - pool.len() * 8))
}

/// A chain of steps evaluated once on `∅` and on every singleton `{w}`, to turn tests on its
/// output into tests on its input. Its rows live in the enumeration's [`Pool`].
struct Preimage {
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
type Pool = Vec<u64>;

impl Preimage {
    /// None if the deadline or the cancel flag came first.
    fn new(
        u: &Universe,
        steps: &[Step],
        pool: &mut Pool,
        deadline: &crate::stop::Deadline,
    ) -> Option<Preimage> {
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
fn star_tests(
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
