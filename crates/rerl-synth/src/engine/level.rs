//! Cost levels: the prices in units of their gcd, one built level's bit-sliced copy with the
//! lane masks (flags) the kernels skip work by, and the built levels of a search.

use rerl_lang::Cost;

use crate::bits::{self, transpose64};
use crate::store::{flag, Node, Store};
use crate::universe::Universe;

/// Node prices divided by their gcd.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Units {
    pub gcd: Cost,
    pub symbol: usize,
    pub epsilon: usize,
    pub empty: usize,
    pub concat: usize,
    pub union: usize,
    pub star: usize,
    pub option: usize,
}

impl Units {
    pub fn min_leaf(&self) -> usize {
        self.symbol.min(self.epsilon).min(self.empty)
    }

    pub fn max_leaf(&self) -> usize {
        self.symbol.max(self.epsilon).max(self.empty)
    }

    /// The least a parent costs more than any one of its children.
    pub fn min_overhead(&self) -> usize {
        let leaf = self.min_leaf();
        self.star
            .min(self.option)
            .min(self.concat + leaf)
            .min(self.union + leaf)
    }
}

/// One built cost level: the ids `start..end` and their bit-sliced copy in groups of 64.
pub(crate) struct Level {
    /// The level (its cost in units).
    pub m: usize,
    pub start: u32,
    pub end: u32,
    pub groups: Vec<Group>,
    /// Group `g`'s rows are `trans[g * rows .. (g + 1) * rows]`; row `w`, bit `j`: language
    /// `first + j` contains string `w`.
    trans: Vec<u64>,
    rows: usize,
}

/// Lane masks of one group of up to 64 languages: bit `j` is language `first + j`, and each
/// mask but `valid` (the lanes in use) is one of the [`flag`]s.
pub(crate) struct Group {
    pub first: u32,
    pub valid: u64,
    /// Valid and not [`flag::NO_STAR`].
    pub star_ok: u64,
    pub concat: u64,
    pub union: u64,
    pub eps: u64,
    pub neg_free: u64,
    pub prefix_cover: u64,
    pub suffix_cover: u64,
}

impl Level {
    pub fn len(&self) -> usize {
        (self.end - self.start) as usize
    }

    /// The rows of group `g`.
    pub fn rows(&self, g: usize) -> &[u64] {
        &self.trans[g * self.rows..(g + 1) * self.rows]
    }

    /// Bytes of the transposed copy.
    pub fn bytes(&self) -> usize {
        self.trans.len() * 8
    }

    /// Level `m`: the stored languages `start..end`, transposed.
    pub fn new(u: &Universe, store: &Store, m: usize, start: u32, end: u32) -> Level {
        let words = u.words.max(1);
        let rows = words * 64;
        let n = (end - start) as usize;
        let n_groups = n.div_ceil(64);
        let mut trans = vec![0u64; n_groups * rows];
        let mut groups = Vec::with_capacity(n_groups);
        let mut block = [0u64; 64];
        for g in 0..n_groups {
            let first = start + (g * 64) as u32;
            let lanes = (end - first).min(64) as usize;
            for b in 0..words {
                for (j, x) in block.iter_mut().enumerate() {
                    *x = if j < lanes {
                        store.row(first + j as u32)[b]
                    } else {
                        0
                    };
                }
                transpose64(&mut block);
                trans[g * rows + b * 64..g * rows + b * 64 + 64].copy_from_slice(&block);
            }
            let mask = |f: u8| -> u64 {
                (0..lanes)
                    .filter(|&j| store.flags(first + j as u32) & f != 0)
                    .fold(0, |m, j| m | 1 << j)
            };
            let valid = if lanes == 64 { !0 } else { (1u64 << lanes) - 1 };
            groups.push(Group {
                first,
                valid,
                star_ok: valid & !mask(flag::NO_STAR),
                concat: mask(flag::CONCAT),
                union: mask(flag::UNION),
                eps: mask(flag::EPS),
                neg_free: mask(flag::NEG_FREE),
                prefix_cover: mask(flag::PREFIX_COVER),
                suffix_cover: mask(flag::SUFFIX_COVER),
            });
        }
        Level {
            m,
            start,
            end,
            groups,
            trans,
            rows,
        }
    }
}

/// The flags of a new language.
pub(crate) fn flags_of(u: &Universe, row: &[u64], node: Node) -> u8 {
    let mut f = 0;
    if bits::get(row, 0) {
        f |= flag::EPS;
    }
    if row.iter().zip(&u.neg_mask).all(|(a, b)| a & b == 0) {
        f |= flag::NEG_FREE;
    }
    if u.pos_prefixes
        .iter()
        .all(|p| p.iter().any(|&x| bits::get(row, x as usize)))
    {
        f |= flag::PREFIX_COVER;
    }
    if u.pos_suffixes
        .iter()
        .all(|p| p.iter().any(|&x| bits::get(row, x as usize)))
    {
        f |= flag::SUFFIX_COVER;
    }
    if matches!(node, Node::Star(_) | Node::Option(_)) {
        f |= flag::NO_STAR;
    }
    match node {
        Node::Concat(..) => f |= flag::CONCAT,
        Node::Union(..) => f |= flag::UNION,
        _ => {}
    }
    f
}

/// The built levels of a search: levels `0..built` are built, and only the non-empty ones are
/// kept. With prices far apart (a gcd of 1 and prices near `u32::MAX`) billions of levels are
/// empty: they take no memory, and the walks over the pairs of child levels of a cost level
/// ([`Levels::pairs`]) step over the non-empty ones only, so that each cost level takes time in
/// proportion to what it constructs, not to its cost.
#[derive(Default)]
pub(crate) struct Levels {
    built: usize,
    full: Vec<Level>,
}

impl Levels {
    /// Levels `0..built()` are built.
    pub fn built(&self) -> usize {
        self.built
    }

    /// Adds the next level (`level.m == built()`).
    pub fn push(&mut self, level: Level) {
        debug_assert_eq!(level.m, self.built);
        self.built += 1;
        if level.len() > 0 {
            self.full.push(level);
        }
    }

    /// Built, non-empty level `m`.
    pub fn get(&self, m: usize) -> Option<&Level> {
        self.full
            .binary_search_by_key(&m, |l| l.m)
            .ok()
            .map(|i| &self.full[i])
    }

    /// The built, non-empty levels in increasing cost.
    pub fn iter(&self) -> impl Iterator<Item = &Level> {
        self.full.iter()
    }

    /// The pairs of built, non-empty levels `(c1, c2)` with `c1 + c2 = sum` and `1 <= c1 <=
    /// max_first`, in increasing `c1`.
    pub fn pairs(&self, sum: usize, max_first: usize) -> impl Iterator<Item = (&Level, &Level)> {
        self.full
            .iter()
            .skip_while(|l| l.m < 1)
            .take_while(move |l| l.m <= max_first)
            .filter_map(move |l1| self.get(sum.checked_sub(l1.m)?).map(|l2| (l1, l2)))
    }
}
