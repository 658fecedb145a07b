//! Enumerating the contexts of one budget, by cost, exactly (see the module doc of
//! [`crate::prune`] for what is left out and why that keeps it exact).

use rustc_hash::FxHashMap;

use crate::prune::context::{lists_bytes, Ctx, Lists, Step};
use crate::prune::preimage::{star_tests, Pool, Preimage};
use crate::stop::Deadline;
use crate::universe::Universe;

/// An affine context's effect on the examples: `K` (words `0..ew`) then `W[w]` for each `w`.
type Effect = Vec<u64>;

/// Most contexts one enumeration keeps (4096 measured fastest on no9: 2048 equal, 8192 and
/// 16384 slower).
pub(crate) const CONTEXT_CAP: usize = 4096;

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
    pub deadline: &'a Deadline,
    /// Bytes the enumeration may hold (effects and preimages); like the cap, running out ends
    /// it at the last complete cost.
    pub max_bytes: Option<usize>,
    /// Threads that will each keep the rows of every inner chain ([`PruneScratch`]).
    pub threads: usize,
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
pub(crate) fn enumerate(
    src: &Sources,
    k: usize,
    cap: usize,
) -> (Vec<Ctx>, Vec<Vec<Step>>, Option<usize>, usize) {
    let mut e = Enumeration::new(src, k);
    let mut complete = None;
    // The most bytes held at once besides the pool (those stay with the allocator).
    let mut peak = 0;
    for c in 0..=k {
        e.count += e.affine[c].len() + e.star[c].len();
        if e.count > cap || e.over() {
            break;
        }
        // A cost cut short by the memory left or the deadline is not complete.
        if e.affine_level(c).is_err() {
            break;
        }
        let Ok(here_bytes) = e.star_level(c) else {
            break;
        };
        complete = Some(c);
        peak = peak.max(e.held - e.pool.len() * 8);
        e.held -= here_bytes;
    }
    let Enumeration {
        mut ctxs,
        inners,
        held,
        pool,
        ..
    } = e;
    let peak = peak.max(held - pool.len() * 8);
    let Some(j) = complete else {
        return (Vec::new(), Vec::new(), None, peak);
    };
    ctxs.retain(|c| c.cost <= j);
    ctxs.sort_by_key(|c| (c.cost, c.inner.is_some()));
    (ctxs, inners, Some(j), peak)
}

/// The enumeration reached the memory it may hold or the deadline within a cost.
struct Incomplete;

/// The state of one enumeration.
struct Enumeration<'s, 'a> {
    src: &'s Sources<'a>,
    k: usize,
    inners: Vec<Vec<Step>>,
    /// Per inner chain: its id, the preimages of its relaxed form and of its body.
    inner_ids: FxHashMap<Vec<Op>, (usize, Preimage, Option<Preimage>)>,
    effects: Vec<Effect>,
    /// Per cost: affine (effect index, last op) and star (outer effect index, chain root first).
    affine: Vec<Vec<(usize, Option<Op>)>>,
    star: Vec<Vec<(usize, Vec<Op>)>>,
    /// Each effect seen: its index in `effects` (None: dead) and the least cost it was reached
    /// at. A cheaper path to a known effect can turn up after a dearer one (the dearer was
    /// pushed to a higher level from a lower one); it is pushed again at its cost, and the
    /// dearer entry is skipped when its level comes.
    seen: FxHashMap<Effect, (Option<usize>, usize)>,
    /// Per effect, the least cost it was reached at.
    best: Vec<usize>,
    /// Per effect, its test lists (None: dead).
    tests: Vec<Option<Lists>>,
    ctxs: Vec<Ctx>,
    /// Contexts queued up to the current cost, against the cap.
    count: usize,
    /// Bytes of one effect, twice (in `effects` and as a key of `seen`).
    effect_bytes: usize,
    /// Bytes of one preimage.
    preimage_bytes: usize,
    /// Bytes held: each effect twice with its test lists, the preimages, the contexts, the
    /// queued ones, the inner chains and each thread's rows of them.
    held: usize,
    pool: Pool,
}

impl<'s, 'a> Enumeration<'s, 'a> {
    fn new(src: &'s Sources<'a>, k: usize) -> Self {
        let u = src.u;
        let id = identity(u);
        let effect_bytes = id.len() * 8 * 2;
        let mut seen: FxHashMap<Effect, (Option<usize>, usize)> = Default::default();
        seen.insert(id.clone(), (Some(0), 0));
        let mut affine = vec![Vec::new(); k + 1];
        affine[0].push((0, None));
        Enumeration {
            src,
            k,
            inners: Vec::new(),
            inner_ids: Default::default(),
            tests: vec![lists(u, &id)],
            effects: vec![id],
            affine,
            star: vec![Vec::new(); k + 1],
            seen,
            best: vec![0],
            ctxs: Vec::new(),
            count: 0,
            effect_bytes,
            preimage_bytes: (u.words.max(1) + 1) * u.len() * 8,
            held: effect_bytes,
            pool: Pool::new(),
        }
    }

    fn over(&self) -> bool {
        self.src.max_bytes.is_some_and(|m| self.held > m) || self.src.deadline.reached().is_some()
    }

    fn check(&self) -> Result<(), Incomplete> {
        match self.over() {
            true => Err(Incomplete),
            false => Ok(()),
        }
    }

    /// Bytes of a queued star context whose chain has room for `capacity` ops, with the
    /// allocator's overhead.
    fn queued(capacity: usize) -> usize {
        16 + std::mem::size_of::<(usize, Vec<Op>)>() + capacity * std::mem::size_of::<Op>()
    }

    /// The affine contexts of cost `c`: each becomes a context, and its extensions are queued.
    fn affine_level(&mut self, c: usize) -> Result<(), Incomplete> {
        let u = self.src.u;
        let here = std::mem::take(&mut self.affine[c]);
        for &(e, last) in &here {
            self.check()?;
            if self.best[e] < c {
                continue;
            }
            // Dead contexts stay dead when extended at the hole.
            let Some((bad, need)) = self.tests[e].clone() else {
                continue;
            };
            let ctx = Ctx::new(u, c, None, (Vec::new(), Vec::new()), (bad, need));
            self.held += ctx.bytes();
            self.ctxs.push(ctx);
            let mut new = Vec::new();
            ops(self.src, last, self.k - c, |op, p| new.push((op, p)));
            for (op, p) in new {
                // Each extension may add an effect: check before every one.
                self.check()?;
                self.extend_affine(e, last, op, c + p);
            }
        }
        Ok(())
    }

    /// Queues `op` applied at the hole of affine effect `e` (reached by `last`), of cost `at`.
    fn extend_affine(&mut self, e: usize, last: Option<Op>, op: Op, at: usize) {
        let queued_affine = std::mem::size_of::<(usize, Option<Op>)>();
        if op == Op::Star {
            if !matches!(last, Some(Op::Option)) {
                let chain = vec![Op::Star];
                self.held += Self::queued(chain.capacity());
                self.star[at].push((e, chain));
            }
            return;
        }
        let eff = extend(self.src, &self.effects[e], op);
        if let Some(entry) = self.seen.get_mut(&eff) {
            if entry.1 <= at {
                return;
            }
            entry.1 = at;
            if let Some(i) = entry.0 {
                self.best[i] = at;
                self.held += queued_affine;
                self.affine[at].push((i, Some(op)));
            }
            return;
        }
        let test = lists(self.src.u, &eff);
        if test.is_none() {
            // A dead effect is kept as a key of `seen` only (once), so that it is not
            // extended again.
            self.held += self.effect_bytes / 2 + DEAD_ENTRY_BYTES;
            self.seen.insert(eff, (None, at));
            return;
        }
        self.seen.insert(eff.clone(), (Some(self.effects.len()), at));
        self.effects.push(eff);
        self.held += self.effect_bytes + test.as_ref().map_or(0, lists_bytes) + queued_affine;
        self.tests.push(test);
        self.best.push(at);
        self.affine[at].push((self.effects.len() - 1, Some(op)));
    }

    /// The star contexts of cost `c`: each becomes a context (unless its cheap tests show that
    /// no hole fits), and its extensions are queued. Returns the bytes of the queue entries it
    /// took, freed once the cost is done.
    fn star_level(&mut self, c: usize) -> Result<usize, Incomplete> {
        let u = self.src.u;
        let here = std::mem::take(&mut self.star[c]);
        let here_bytes: usize = here.iter().map(|(_, chain)| Self::queued(chain.capacity())).sum();
        for (e, chain) in here {
            self.check()?;
            let (bad, need) = self.tests[e].clone().expect("live outer");
            if !self.inner_ids.contains_key(&chain) {
                self.add_inner(&chain)?;
            }
            let (i, relaxed, body) = &self.inner_ids[&chain];
            let i = *i;
            let Some((pre_bad, pre_need)) = star_tests(u, &self.pool, relaxed, body.as_ref(), &bad, &need)
            else {
                self.count -= 1;
                continue;
            };
            let ctx = Ctx::new(u, c, Some(i), (pre_bad, pre_need), (bad, need));
            self.held += ctx.bytes();
            self.ctxs.push(ctx);
            ops(self.src, chain.last().copied(), self.k - c, |op, p| {
                let mut longer = chain.clone();
                longer.push(op);
                self.held += Self::queued(longer.capacity());
                self.star[c + p].push((e, longer));
            });
        }
        Ok(here_bytes)
    }

    /// Makes the inner chain of `chain` (root first) and its preimages.
    fn add_inner(&mut self, chain: &[Op]) -> Result<(), Incomplete> {
        let (u, src) = (self.src.u, self.src);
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
        self.held += self.preimage_bytes * (1 + with_body as usize)
            + steps.iter().chain(&relaxed).map(Step::bytes).sum::<usize>()
            + src.threads * u.len() * 8;
        self.check()?;
        let body = match with_body {
            true => Some(Preimage::new(u, below, &mut self.pool, src.deadline).ok_or(Incomplete)?),
            false => None,
        };
        let relaxed = Preimage::new(u, &relaxed, &mut self.pool, src.deadline).ok_or(Incomplete)?;
        self.inners.push(steps);
        self.inner_ids
            .insert(chain.to_vec(), (self.inners.len() - 1, relaxed, body));
        Ok(())
    }
}
