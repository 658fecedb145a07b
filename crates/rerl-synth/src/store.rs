//! Storage of the distinct languages found so far: one contiguous arena of bit vectors (a fixed
//! number of words each, in fixed-size chunks so growth never copies), the cheapest construction
//! of each (a back-pointer [`Node`]), and an open-addressing hash set keyed by the vector.

use crate::bits::hash_words;

/// How a stored language was first (most cheaply) built; children are language ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Node {
    /// `∅`.
    Empty,
    /// `ε`.
    Epsilon,
    /// The alphabet symbol with this index.
    Symbol(u32),
    /// `a*`.
    Star(u32),
    /// `a?`.
    Option(u32),
    /// `a b`.
    Concat(u32, u32),
    /// `a | b`.
    Union(u32, u32),
}

/// Per-language facts used to skip work (see [`Store::flags`]).
pub(crate) mod flag {
    /// The language contains ε.
    pub const EPS: u8 = 1;
    /// The language contains no negative example.
    pub const NEG_FREE: u8 = 2;
    /// Every positive example has a prefix (ε included) in the language.
    pub const PREFIX_COVER: u8 = 4;
    /// Every positive example has a suffix (ε included) in the language.
    pub const SUFFIX_COVER: u8 = 8;
    /// Built as a star or an option, so its star is never the cheapest construction.
    pub const NO_STAR: u8 = 16;
    /// Built as a concatenation: as the left factor of another one it is skipped (the product
    /// re-associates to the right at the same cost).
    pub const CONCAT: u8 = 32;
    /// Built as a union: a union of two such is skipped (it re-associates at the same cost).
    pub const UNION: u8 = 64;
}

/// log2 of the number of languages per arena chunk.
const CHUNK_BITS: u32 = 14;

/// The distinct languages, in insertion order (which is cost order).
pub(crate) struct Store {
    words: usize,
    chunks: Vec<Vec<u64>>,
    nodes: Vec<Node>,
    flags: Vec<u8>,
    /// Slots: 0 = empty, else `(hash >> 32) << 32 | (id + 1)`.
    table: Vec<u64>,
}

impl Store {
    /// An empty store of vectors of `words` words.
    pub fn new(words: usize) -> Store {
        Store {
            words: words.max(1),
            chunks: Vec::new(),
            nodes: Vec::new(),
            flags: Vec::new(),
            table: vec![0; 1 << 10],
        }
    }

    /// Number of stored languages.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes held (arena chunks, back-pointers, flags, hash table).
    pub fn bytes(&self) -> usize {
        self.chunks.len() * (self.words << CHUNK_BITS) * 8
            + self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.flags.capacity()
            + self.table.len() * 8
    }

    /// The bit vector of language `id`.
    #[inline]
    pub fn row(&self, id: u32) -> &[u64] {
        let id = id as usize;
        let chunk = &self.chunks[id >> CHUNK_BITS];
        let start = (id & ((1 << CHUNK_BITS) - 1)) * self.words;
        &chunk[start..start + self.words]
    }

    /// How language `id` was built.
    #[inline]
    pub fn node(&self, id: u32) -> Node {
        self.nodes[id as usize]
    }

    /// The [`flag`]s of language `id`.
    #[inline]
    pub fn flags(&self, id: u32) -> u8 {
        self.flags[id as usize]
    }

    /// The id of `row` if stored.
    #[cfg(test)]
    pub fn find(&self, row: &[u64]) -> Option<u32> {
        self.probe(row, hash_words(row)).ok()
    }

    /// Linear probing for `row` of hash `h`: `Ok(id)` when it is stored, else `Err(slot)`, the
    /// empty slot where it would go. A slot holds the hash's high half as a tag and id + 1 (0:
    /// empty), so most mismatches are told apart without reading a row.
    #[inline]
    fn probe(&self, row: &[u64], h: u64) -> Result<u32, usize> {
        let mask = self.table.len() - 1;
        let mut slot = (h as usize) & mask;
        let tag = h >> 32;
        loop {
            let s = self.table[slot];
            if s == 0 {
                return Err(slot);
            }
            if s >> 32 == tag && self.row((s as u32) - 1) == row {
                return Ok((s as u32) - 1);
            }
            slot = (slot + 1) & mask;
        }
    }

    /// Stores `row` built by `node` unless an equal vector is already stored; true when new.
    ///
    /// `flags` is called only for a new vector.
    #[cfg(test)]
    pub fn insert(&mut self, row: &[u64], node: Node, flags: impl FnOnce(&[u64]) -> u8) -> bool {
        self.insert_hashed(row, hash_words(row), node, flags)
    }

    /// Hashes the rows of a batch (row `j` of `rows` for each bit `j` of `lanes`) into `hashes`
    /// and touches their table slots and the rows those slots point to, so that the inserts
    /// that follow find them in cache: the loads of the 64 lanes are independent and overlap,
    /// where one insert after another would wait for each miss in turn.
    pub fn prefetch(&self, rows: &[u64], lanes: u64, hashes: &mut [u64; 64]) {
        let mask = self.table.len() - 1;
        let mut acc = 0u64;
        crate::bits::for_each_bit(&[lanes], |j| {
            let h = hash_words(&rows[j * self.words..(j + 1) * self.words]);
            hashes[j] = h;
            acc ^= self.table[(h as usize) & mask];
        });
        crate::bits::for_each_bit(&[lanes], |j| {
            let s = self.table[(hashes[j] as usize) & mask];
            if s != 0 {
                acc ^= self.row((s as u32) - 1)[0];
            }
        });
        std::hint::black_box(acc);
    }

    /// Whether `row` (of hash `h`) is stored.
    pub fn contains_hashed(&self, row: &[u64], h: u64) -> bool {
        self.probe(row, h).is_ok()
    }

    /// [`Store::insert`] with the row's hash already computed.
    pub fn insert_hashed(
        &mut self,
        row: &[u64],
        h: u64,
        node: Node,
        flags: impl FnOnce(&[u64]) -> u8,
    ) -> bool {
        debug_assert_eq!(row.len(), self.words);
        let Err(slot) = self.probe(row, h) else {
            return false;
        };
        let tag = h >> 32;
        let id = self.nodes.len();
        if id & ((1 << CHUNK_BITS) - 1) == 0 {
            self.chunks.push(Vec::with_capacity(self.words << CHUNK_BITS));
        }
        self.chunks.last_mut().expect("chunk").extend_from_slice(row);
        self.nodes.push(node);
        self.flags.push(flags(row));
        self.table[slot] = (tag << 32) | (id as u64 + 1);
        if (id + 1) * 2 > self.table.len() {
            self.grow();
        }
        true
    }

    fn grow(&mut self) {
        let mut table = vec![0u64; self.table.len() * 2];
        let mask = table.len() - 1;
        for id in 0..self.nodes.len() as u32 {
            let h = hash_words(self.row(id));
            let mut slot = (h as usize) & mask;
            while table[slot] != 0 {
                slot = (slot + 1) & mask;
            }
            table[slot] = ((h >> 32) << 32) | (id as u64 + 1);
        }
        self.table = table;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dedups_across_growth_and_chunks() {
        let mut s = Store::new(2);
        let n = (1u64 << CHUNK_BITS) + 100;
        for i in 0..n {
            assert!(s.insert(&[i, i * 7], Node::Epsilon, |_| 0));
        }
        for i in 0..n {
            assert!(!s.insert(&[i, i * 7], Node::Empty, |_| 0));
            assert_eq!(s.find(&[i, i * 7]), Some(i as u32));
        }
        assert_eq!(s.len() as u64, n);
        assert_eq!(s.row(n as u32 - 1), &[n - 1, (n - 1) * 7]);
        assert_eq!(s.find(&[1, 2]), None);
    }
}
