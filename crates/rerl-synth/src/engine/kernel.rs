//! The bit-sliced kernels: one [`Task`]'s constructions computed 64 at a time (one word
//! operation is one step of 64 languages, see [`crate::bits`]), tested on the examples (check)
//! or deduplicated against the store and logged (build), with the skips the crate doc lists.

use std::ops::Range;

use rerl_lang::Cost;
use rustc_hash::FxHashSet;

use crate::bits::{self, for_each_bit, transpose64};
use crate::engine::task::{Event, Halt, Log, Pass, Task};
use crate::prune::{Fixed, PruneScratch, Pruner};
use crate::store::{flag, Node, Store};
use crate::universe::{Ext, Universe};

/// How the lanes of a batch were built.
#[derive(Clone, Copy)]
enum Prov {
    Star(u32),
    Option(u32),
    /// `scalar · (first + j)`.
    ConcatLeft(u32, u32),
    /// `(first + j) · scalar`.
    ConcatRight(u32, u32),
    /// `scalar | (first + j)`.
    Union(u32, u32),
}

impl Prov {
    fn node(self, j: usize) -> Node {
        let j = j as u32;
        match self {
            Prov::Star(f) => Node::Star(f + j),
            Prov::Option(f) => Node::Option(f + j),
            Prov::ConcatLeft(s, f) => Node::Concat(s, f + j),
            Prov::ConcatRight(s, f) => Node::Concat(f + j, s),
            Prov::Union(s, f) => Node::Union(s, f + j),
        }
    }
}

/// Reusable buffers.
pub(crate) struct Buffers {
    /// Bit-sliced rows over the whole universe (padded to whole 64-row blocks, the padding zero).
    out: Vec<u64>,
    /// Bit-sliced rows of the examples only.
    out_ex: Vec<u64>,
    scalar: Vec<u64>,
    lanes: Vec<u64>,
    vector: Vec<u64>,
    active: Vec<Ext>,
    missing: Vec<u32>,
}

impl Buffers {
    /// Most bytes a thread's buffers reach: `active` may hold a whole table of extensions.
    pub fn max_bytes(u: &Universe) -> usize {
        let words = u.words.max(1);
        let ext = u.ext_left.entries().max(u.ext_right.entries());
        (2 * words * 64 + u.example.len() + 2 * words) * 8 + ext * std::mem::size_of::<Ext>()
    }

    fn new(u: &Universe) -> Buffers {
        let words = u.words.max(1);
        Buffers {
            out: vec![0; words * 64],
            out_ex: vec![0; u.example.len()],
            scalar: vec![0; words],
            lanes: vec![0; words * 64],
            vector: vec![0; words],
            active: Vec::new(),
            missing: Vec::new(),
        }
    }
}

/// Per-thread buffers, reused from task to task.
pub(crate) struct Scratch {
    buf: Buffers,
    prune: PruneScratch,
}

impl Scratch {
    pub fn new(u: &Universe) -> Scratch {
        Scratch {
            buf: Buffers::new(u),
            prune: PruneScratch::default(),
        }
    }
}

/// One task's pass: reads the shared state, writes only its log.
struct Gen<'e, 'p> {
    p: &'p Pass<'e>,
    buf: &'p mut Buffers,
    prune: Option<(&'e Pruner, usize, &'p mut PruneScratch)>,
    /// With pruning, the contexts the current scalar operand leaves possible (None: all).
    alive: Option<Vec<u32>>,
    cost: Cost,
    log: Log,
    /// Objectives of the candidates this task took, best first (at most K).
    taken: Vec<u64>,
    /// Vectors of the candidates this task took (top-K and noise only).
    seen: FxHashSet<Vec<u64>>,
    /// Work since the last poll of the deadline.
    work: usize,
}

/// Work between two polls of the deadline.
const POLL_WORK: usize = 1 << 16;

/// Runs one task of `pass` into its log.
pub(crate) fn run_task(pass: &Pass<'_>, task: &Task, scratch: &mut Scratch) -> Log {
    let mut g = Gen {
        p: pass,
        buf: &mut scratch.buf,
        prune: pass.prune.map(|(p, k)| (p, k, &mut scratch.prune)),
        alive: None,
        cost: pass.c as Cost * pass.units.gcd,
        log: Log::default(),
        taken: Vec::new(),
        seen: FxHashSet::default(),
        work: 0,
    };
    if let Some((p, _, s)) = &mut g.prune {
        s.pruned = 0;
        s.fit(p);
    }
    let r = match task {
        Task::Leaves => g.leaves(),
        Task::Option(m, groups) => g.option(*m, groups.clone()),
        Task::Star(m, groups) => g.star(*m, groups.clone()),
        Task::Union(c1, c2, ids, groups) => g.union(*c1, *c2, ids.clone(), groups.clone()),
        Task::Concat(c1, c2, ids, groups) => g.concat(*c1, *c2, ids.clone(), groups.clone()),
    };
    if let Err(Halt::Limit(stop)) = r {
        g.log.halt = Some(stop);
    }
    g.log.pruned = g.prune.as_ref().map_or(0, |(_, _, s)| s.pruned);
    g.log
}

impl Gen<'_, '_> {
    fn pruned(&self) -> u64 {
        self.prune.as_ref().map_or(0, |(_, _, s)| s.pruned)
    }

    /// Counts `work` steps (table entries walked) and polls the deadline every [`POLL_WORK`]
    /// of them, so that a poll comes at least every few milliseconds however large the
    /// universe.
    #[inline]
    fn spend(&mut self, work: usize) -> Result<(), Halt> {
        self.work += work;
        if self.work >= POLL_WORK {
            self.work = 0;
            if let Some(stop) = self.p.deadline.reached() {
                return Err(Halt::Limit(stop));
            }
        }
        Ok(())
    }

    /// One step of cheap work (a batch over the examples, a scalar skipped).
    #[inline]
    fn tick(&mut self) -> Result<(), Halt> {
        self.spend(64)
    }

    fn leaves(&mut self) -> Result<(), Halt> {
        let (u, units, c) = (self.p.u, self.p.units, self.p.c);
        let words = u.words.max(1);
        if units.symbol == c {
            for (i, &s) in self.p.symbols.iter().enumerate() {
                let mut r = vec![0u64; words];
                if let Some(w) = u8::try_from(s).ok().and_then(|b| u.index_of(b)) {
                    bits::set(&mut r, w);
                }
                self.single(&r, Node::Symbol(i as u32))?;
            }
        }
        if units.epsilon == c {
            let mut r = vec![0u64; words];
            bits::set(&mut r, 0);
            self.single(&r, Node::Epsilon)?;
        }
        if units.empty == c {
            self.single(&vec![0u64; words], Node::Empty)?;
        }
        Ok(())
    }

    /// Checks or stores one whole vector.
    fn single(&mut self, row: &[u64], node: Node) -> Result<(), Halt> {
        if self.p.build {
            return self.insert(row, crate::bits::hash_words(row), node);
        }
        let u = self.p.u;
        let mut errors = 0;
        for (e, &w) in u.example.iter().enumerate() {
            if bits::get(row, w as usize) != (e < u.positives) {
                errors += 1;
            }
        }
        if errors <= self.p.max_err {
            self.consider(node, errors, Some(row))?;
        }
        Ok(())
    }

    /// Logs a vector for the store unless it was stored before the level began (the merge
    /// drops the other duplicates, in task order).
    fn insert(&mut self, row: &[u64], hash: u64, node: Node) -> Result<(), Halt> {
        if self.p.store.contains_hashed(row, hash) {
            return Ok(());
        }
        let at = self.log.rows.len();
        self.log.rows.extend_from_slice(row);
        let event = Event::Insert {
            at,
            hash,
            node,
            candidates: self.log.candidates,
            pruned: self.pruned(),
        };
        self.log.events.push(event);
        Ok(())
    }

    /// A candidate that passed the example test with `errors` misclassified examples: logged
    /// unless it can be seen already that the merge would not take it.
    fn consider(&mut self, node: Node, errors: usize, row: Option<&[u64]>) -> Result<(), Halt> {
        let p = self.p;
        let objective = self.cost as u64 + p.lambda.map_or(0, |l| l as u64 * errors as u64);
        let kth = if self.taken.len() >= p.top_k {
            self.taken[p.top_k - 1]
        } else {
            u64::MAX
        };
        if objective >= p.bound.min(kth) {
            return Ok(());
        }
        let mut at = None;
        if p.top_k > 1 || p.lambda.is_some() {
            let vector = match row {
                Some(r) => r.to_vec(),
                None => {
                    let mut v = std::mem::take(&mut self.buf.vector);
                    vector_of(p.u, p.store, node, &mut v);
                    let out = v.clone();
                    self.buf.vector = v;
                    out
                }
            };
            at = Some(self.log.rows.len());
            self.log.rows.extend_from_slice(&vector);
            if !self.seen.insert(vector) {
                self.log.rows.truncate(at.expect("set above"));
                return Ok(());
            }
        }
        let i = self.taken.partition_point(|&o| o <= objective);
        self.taken.insert(i, objective);
        self.taken.truncate(p.top_k);
        let event = Event::Found {
            node,
            errors,
            at,
            candidates: self.log.candidates,
            pruned: self.pruned(),
        };
        self.log.events.push(event);
        // With one solution asked for and no noise the merge ends the search at the first
        // solution it takes: this task's first, unless an earlier task (in task order) of the
        // same wave logged one, which the merge takes instead. Either way nothing this task
        // could find after its first is taken.
        if p.top_k == 1 && p.lambda.is_none() {
            return Err(Halt::Done);
        }
        Ok(())
    }

    /// Hands a computed batch (`buf.out` when building, `buf.out_ex` when checking) on.
    fn batch(&mut self, lanes: u64, prov: Prov) -> Result<(), Halt> {
        self.tick()?;
        if lanes == 0 {
            return Ok(());
        }
        self.log.candidates += lanes.count_ones() as u64;
        let u = self.p.u;
        if self.p.build {
            let (lanes, work) = match &mut self.prune {
                Some((p, k, s)) => {
                    let useful = p.useful(s, u, &self.buf.out, lanes, *k, self.alive.as_deref());
                    (useful, u.len() + std::mem::take(&mut s.work))
                }
                None => (lanes, 0),
            };
            // A batch's contexts may walk the universe many times over (star inner chains).
            self.spend(work)?;
            if lanes == 0 {
                return Ok(());
            }
            let words = u.words.max(1);
            let mut block = [0u64; 64];
            for b in 0..words {
                block.copy_from_slice(&self.buf.out[b * 64..b * 64 + 64]);
                transpose64(&mut block);
                for (j, &x) in block.iter().enumerate() {
                    self.buf.lanes[j * words + b] = x;
                }
            }
            let rows = std::mem::take(&mut self.buf.lanes);
            let mut hashes = [0u64; 64];
            self.p.store.prefetch(&rows, lanes, &mut hashes);
            let mut result = Ok(());
            for_each_bit(&[lanes], |j| {
                if result.is_ok() {
                    let row = &rows[j * words..(j + 1) * words];
                    result = self.insert(row, hashes[j], prov.node(j));
                }
            });
            self.buf.lanes = rows;
            return result;
        }
        let ex = &self.buf.out_ex;
        if self.p.max_err == 0 {
            let mut m = lanes;
            for &r in &ex[..u.positives] {
                m &= r;
            }
            for &r in &ex[u.positives..] {
                m &= !r;
            }
            let mut result = Ok(());
            for_each_bit(&[m], |j| {
                if result.is_ok() {
                    result = self.consider(prov.node(j), 0, None);
                }
            });
            return result;
        }
        // Bit-sliced counters of misclassified examples per lane: `counter[b]` holds bit `b` of
        // each lane's count, and each example adds its `carry` lanes with a ripple carry. Counts
        // stay below 2^32 (examples are `u32` indices), so 33 words never overflow.
        let mut counter = [0u64; 33];
        let mut width = 0;
        for (e, &r) in ex.iter().enumerate() {
            let mut carry = if e < u.positives { !r } else { r };
            let mut b = 0;
            while carry != 0 {
                let t = counter[b] & carry;
                counter[b] ^= carry;
                carry = t;
                b += 1;
            }
            width = width.max(b);
        }
        let mut result = Ok(());
        for_each_bit(&[lanes], |j| {
            let errors: usize = (0..width).map(|b| (((counter[b] >> j) & 1) as usize) << b).sum();
            if result.is_ok() && errors <= self.p.max_err {
                result = self.consider(prov.node(j), errors, None);
            }
        });
        result
    }

    /// With pruning, restricts the contexts to those the scalar operand in `buf.scalar` leaves
    /// possible; false when none is left (the scalar's constructions are all useless). Polls the
    /// deadline by the work it did.
    fn narrow(&mut self, side: Fixed) -> Result<bool, Halt> {
        let Some((p, k, _)) = &self.prune else {
            return Ok(true);
        };
        let mut alive = self.alive.take().unwrap_or_default();
        let work = p.alive(&self.buf.scalar, side, *k, &mut alive);
        let any = !alive.is_empty();
        self.alive = Some(alive);
        self.spend(work)?;
        Ok(any)
    }

    fn option(&mut self, m: usize, groups: Range<usize>) -> Result<(), Halt> {
        self.alive = None;
        let Some(level) = self.p.levels.get(m) else {
            return Ok(());
        };
        let u = self.p.u;
        for g in groups {
            let group = &level.groups[g];
            let lanes = group.valid & !group.eps;
            if lanes == 0 {
                continue;
            }
            let t = level.rows(g);
            if self.p.build {
                self.buf.out[..u.len()].copy_from_slice(&t[..u.len()]);
                self.buf.out[0] = !0;
            } else {
                for (o, &w) in self.buf.out_ex.iter_mut().zip(&u.example) {
                    *o = if w == 0 { !0 } else { t[w as usize] };
                }
            }
            self.batch(lanes, Prov::Option(group.first))?;
        }
        Ok(())
    }

    fn star(&mut self, m: usize, groups: Range<usize>) -> Result<(), Halt> {
        self.alive = None;
        let Some(level) = self.p.levels.get(m) else {
            return Ok(());
        };
        let u = self.p.u;
        for g in groups {
            let group = &level.groups[g];
            let lanes = group.star_ok;
            if lanes == 0 {
                continue;
            }
            self.spend(u.splits_total())?;
            let t = level.rows(g);
            let out = &mut self.buf.out;
            out[0] = !0;
            // `w ∈ L*` iff `w = x y` with `x ∈ L` non-empty and `y ∈ L*`. The splits of `w`
            // start with `ε · w` (hence `[1..]`), and every other `y` is a proper suffix of `w`:
            // shorter, so ranked before `w` and already final in `out` (strings are ranked by
            // length, then bytes).
            for w in 1..u.len() {
                let mut acc = 0;
                for &(x, y) in &u.splits(w)[1..] {
                    acc |= t[x as usize] & out[y as usize];
                }
                out[w] = acc;
            }
            if !self.p.build {
                for (o, &w) in self.buf.out_ex.iter_mut().zip(&u.example) {
                    *o = self.buf.out[w as usize];
                }
            }
            self.batch(lanes, Prov::Star(group.first))?;
        }
        Ok(())
    }

    /// Unions of levels `c1 <= c2`: scalars `ids` against groups `range`.
    fn union(&mut self, c1: usize, c2: usize, ids: Range<u32>, range: Range<usize>) -> Result<(), Halt> {
        let p = self.p;
        let (Some(l1), Some(l2)) = (p.levels.get(c1), p.levels.get(c2)) else {
            return Ok(());
        };
        let groups = if l1.len() <= l2.len() { l2 } else { l1 };
        let same = c1 == c2;
        let u = p.u;
        let fast_check = !p.build && p.max_err == 0;
        for id in ids {
            self.tick()?;
            let fl = p.store.flags(id);
            if fast_check && fl & flag::NEG_FREE == 0 {
                continue;
            }
            self.buf.scalar.copy_from_slice(p.store.row(id));
            if self.buf.scalar.iter().all(|&x| x == 0) {
                continue;
            }
            if !self.narrow(Fixed::Union)? {
                continue;
            }
            let scalar = &self.buf.scalar;
            if fast_check {
                self.buf.missing.clear();
                for &w in &u.example[..u.positives] {
                    if !bits::get(scalar, w as usize) {
                        self.buf.missing.push(w);
                    }
                }
            }
            // A union of two unions is never built: (A|B)|(C|D) = A|(B|(C|D)) at the same cost,
            // and that union is enumerated (by induction, with an operand that is no union).
            let not_union = if fl & flag::UNION != 0 { !0u64 } else { 0 };
            for g in range.clone() {
                let group = &groups.groups[g];
                let mut lanes = group.valid & !(group.union & not_union);
                if same {
                    if id >= group.first + 63 {
                        continue;
                    }
                    if id >= group.first {
                        lanes &= !0u64 << (id - group.first + 1);
                    }
                }
                let t = groups.rows(g);
                if fast_check {
                    lanes &= group.neg_free;
                    self.log.candidates += lanes.count_ones() as u64;
                    for &w in &self.buf.missing {
                        if lanes == 0 {
                            break;
                        }
                        lanes &= t[w as usize];
                    }
                    let mut result = Ok(());
                    for_each_bit(&[lanes], |j| {
                        if result.is_ok() {
                            result = self.consider(Node::Union(id, group.first + j as u32), 0, None);
                        }
                    });
                    result?;
                    self.tick()?;
                    continue;
                }
                if p.build {
                    self.spend(u.len())?;
                }
                let scalar = &self.buf.scalar;
                if p.build {
                    let (mut sup, mut sub) = (!0u64, !0u64);
                    let out = &mut self.buf.out;
                    for w in 0..u.len() {
                        if bits::get(scalar, w) {
                            out[w] = !0;
                            sup &= t[w];
                        } else {
                            out[w] = t[w];
                            sub &= !t[w];
                        }
                    }
                    // Lanes containing the scalar, or contained in it, give a stored language.
                    lanes &= !sup & !sub;
                } else {
                    for (o, &w) in self.buf.out_ex.iter_mut().zip(&u.example) {
                        *o = if bits::get(scalar, w as usize) {
                            !0
                        } else {
                            t[w as usize]
                        };
                    }
                }
                self.batch(lanes, Prov::Union(id, group.first))?;
            }
        }
        Ok(())
    }

    /// Concatenations `L1 · L2` with `L1` from level `c1`, `L2` from level `c2`: scalars `ids`
    /// (of the smaller level) against groups `range` of the other.
    fn concat(&mut self, c1: usize, c2: usize, ids: Range<u32>, range: Range<usize>) -> Result<(), Halt> {
        let p = self.p;
        let (Some(l1), Some(l2)) = (p.levels.get(c1), p.levels.get(c2)) else {
            return Ok(());
        };
        // The smaller level supplies the scalar (one language), the larger the 64-lane groups.
        let scalar_left = l1.len() <= l2.len();
        let groups = if scalar_left { l2 } else { l1 };
        let u = p.u;
        let prune = !p.build && p.max_err == 0;
        let table = match (p.build, scalar_left) {
            (true, true) => &u.ext_left,
            (true, false) => &u.ext_right,
            (false, true) => &u.ext_left_ex,
            (false, false) => &u.ext_right_ex,
        };
        let (cover, need) = if scalar_left {
            (flag::PREFIX_COVER, flag::SUFFIX_COVER)
        } else {
            (flag::SUFFIX_COVER, flag::PREFIX_COVER)
        };
        for id in ids {
            self.tick()?;
            let fl = p.store.flags(id);
            if prune && fl & cover == 0 {
                continue;
            }
            // (A B) C = A (B C): a left factor is never itself a product.
            if scalar_left && fl & flag::CONCAT != 0 {
                continue;
            }
            let row = p.store.row(id);
            // ∅ and {ε} give a stored language.
            if row[0] & !1 == 0 && row[1..].iter().all(|&x| x == 0) {
                continue;
            }
            let mut active = std::mem::take(&mut self.buf.active);
            active.clear();
            for_each_bit(row, |x| active.extend_from_slice(table.row(x)));
            let scalar_eps = fl & flag::EPS != 0;
            if p.build {
                self.buf.scalar.copy_from_slice(row);
                match self.narrow(if scalar_left { Fixed::Left } else { Fixed::Right }) {
                    Ok(true) => {}
                    Ok(false) => {
                        self.buf.active = active;
                        continue;
                    }
                    Err(h) => {
                        self.buf.active = active;
                        return Err(h);
                    }
                }
            }
            for g in range.clone() {
                let group = &groups.groups[g];
                let mut lanes = group.valid;
                if !scalar_left {
                    lanes &= !group.concat;
                }
                if prune {
                    lanes &= if need == flag::SUFFIX_COVER {
                        group.suffix_cover
                    } else {
                        group.prefix_cover
                    };
                    // ε in one factor puts the other factor's strings in the product.
                    if fl & flag::EPS != 0 {
                        lanes &= group.neg_free;
                    }
                    if fl & flag::NEG_FREE == 0 {
                        lanes &= !group.eps;
                    }
                    if lanes == 0 {
                        continue;
                    }
                }
                if let Err(h) = self.spend(active.len()) {
                    self.buf.active = active;
                    return Err(h);
                }
                let t = groups.rows(g);
                let out: &mut [u64] = if p.build {
                    &mut self.buf.out[..u.len()]
                } else {
                    &mut self.buf.out_ex
                };
                out.fill(0);
                for &(o, w) in &active {
                    out[w as usize] |= t[o as usize];
                }
                if p.build && (scalar_eps || group.eps != 0) {
                    // With ε in a factor the product contains the other factor; where it is no
                    // more than that, it is a stored language.
                    let (mut same_group, mut same_scalar) = (!0u64, !0u64);
                    let scalar = &self.buf.scalar;
                    for (w, (&o, &tw)) in out.iter().zip(t).enumerate() {
                        same_group &= !(o ^ tw);
                        // `0 - bit` broadcasts the scalar's bit `w` to all 64 lanes (all ones
                        // or all zeros), so each lane compares its product with the scalar.
                        same_scalar &= !(o ^ 0u64.wrapping_sub(bits::get(scalar, w) as u64));
                    }
                    lanes &= !same_group & !same_scalar;
                }
                let prov = if scalar_left {
                    Prov::ConcatLeft(id, group.first)
                } else {
                    Prov::ConcatRight(id, group.first)
                };
                if let Err(h) = self.batch(lanes, prov) {
                    self.buf.active = active;
                    return Err(h);
                }
            }
            self.buf.active = active;
        }
        Ok(())
    }
}

/// The full vector of `node` (children stored) into `out`.
fn vector_of(u: &Universe, store: &Store, node: Node, out: &mut [u64]) {
    out.fill(0);
    match node {
        Node::Empty => {}
        Node::Epsilon => bits::set(out, 0),
        Node::Symbol(_) => unreachable!("leaves are checked with their row"),
        Node::Option(a) => {
            out.copy_from_slice(store.row(a));
            bits::set(out, 0);
        }
        Node::Union(a, b) => {
            for ((o, x), y) in out.iter_mut().zip(store.row(a)).zip(store.row(b)) {
                *o = x | y;
            }
        }
        Node::Concat(a, b) => {
            let (ra, rb) = (store.row(a), store.row(b));
            for w in 0..u.len() {
                if u.splits(w)
                    .iter()
                    .any(|&(x, y)| bits::get(ra, x as usize) && bits::get(rb, y as usize))
                {
                    bits::set(out, w);
                }
            }
        }
        Node::Star(a) => {
            let ra = store.row(a);
            bits::set(out, 0);
            // As in `Gen::star`: `[1..]` leaves out `ε · w`, every other suffix is already final.
            for w in 1..u.len() {
                if u.splits(w)[1..]
                    .iter()
                    .any(|&(x, y)| bits::get(ra, x as usize) && bits::get(out, y as usize))
                {
                    bits::set(out, w);
                }
            }
        }
    }
}
