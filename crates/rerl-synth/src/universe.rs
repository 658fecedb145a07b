//! The universe: the infix closure of the examples (and any caller-given strings), with the split
//! tables that turn concatenation and star into table walks over bit vectors.
//!
//! Its size is known before it is built ([`Size::of`], a suffix automaton, linear in the input),
//! so a search can refuse a universe whose tables would not fit in memory; the build itself
//! polls the deadline and the cancel flag ([`Universe::new`]).

use rustc_hash::FxHashMap;

use crate::stop::{Deadline, StopReason};

/// A `(other, target)` pair of universe indices: one way to extend a fixed string to `target`.
pub(crate) type Ext = (u32, u32);

/// The size of a universe, computed without building it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Size {
    /// Distinct infixes, `ε` included.
    pub infixes: usize,
    /// Splits `w = x y` summed over the infixes (`|w| + 1` each).
    pub splits: usize,
}

/// Bytes per split held by [`Universe`]: the split list and the two extension tables.
const BYTES_PER_SPLIT: usize = 3 * std::mem::size_of::<Ext>();
/// Bytes per infix: offsets of the three tables, the occurrence, and the build's trie (its child
/// map, parent, suffix link and depth, freed after the build).
const BYTES_PER_INFIX: usize = 3 * 4 + 8 + 40;

impl Size {
    /// The size of the infix closure of `strings`, from a generalised suffix automaton: each of
    /// its states stands for the distinct infixes of lengths `len(link) + 1 ..= len`. Time and
    /// memory are linear in the total length.
    pub fn of<'a>(strings: impl IntoIterator<Item = &'a [u8]>) -> Size {
        let mut sam = Automaton::new();
        for s in strings {
            let mut last = 0;
            for &b in s {
                last = sam.extend(last, b);
            }
        }
        let tri = |n: usize| n * (n + 1) / 2 + n; // sum of l + 1 for l = 1..=n
        let (mut infixes, mut splits) = (1usize, 1usize); // ε, with its one split
        for v in 1..sam.len.len() {
            let (hi, lo) = (sam.len[v] as usize, sam.len[sam.link[v] as usize] as usize);
            infixes += hi - lo;
            splits += tri(hi) - tri(lo);
        }
        Size { infixes, splits }
    }

    /// Bytes the universe's tables will take (within a few percent; the bit vectors of the
    /// search come on top).
    pub fn table_bytes(&self) -> usize {
        self.splits
            .saturating_mul(BYTES_PER_SPLIT)
            .saturating_add(self.infixes.saturating_mul(BYTES_PER_INFIX))
    }
}

/// A generalised suffix automaton over bytes (transitions as short sorted lists: alphabets are
/// small).
struct Automaton {
    len: Vec<u32>,
    link: Vec<u32>,
    next: Vec<Vec<(u8, u32)>>,
}

impl Automaton {
    fn new() -> Automaton {
        Automaton {
            len: vec![0],
            link: vec![u32::MAX],
            next: vec![Vec::new()],
        }
    }

    fn go(&self, v: u32, b: u8) -> Option<u32> {
        self.next[v as usize].iter().find(|e| e.0 == b).map(|e| e.1)
    }

    fn set(&mut self, v: u32, b: u8, to: u32) {
        let row = &mut self.next[v as usize];
        match row.iter_mut().find(|e| e.0 == b) {
            Some(e) => e.1 = to,
            None => row.push((b, to)),
        }
    }

    fn state(&mut self, len: u32, link: u32, next: Vec<(u8, u32)>) -> u32 {
        self.len.push(len);
        self.link.push(link);
        self.next.push(next);
        (self.len.len() - 1) as u32
    }

    /// Splits `q` (reached from `p` by `b`) so that a state of length `len(p) + 1` exists; returns it.
    fn clone_for(&mut self, p: u32, b: u8, q: u32) -> u32 {
        let l = self.len[p as usize] + 1;
        if self.len[q as usize] == l {
            return q;
        }
        let c = self.state(l, self.link[q as usize], self.next[q as usize].clone());
        self.link[q as usize] = c;
        let mut p = p;
        while p != u32::MAX && self.go(p, b) == Some(q) {
            self.set(p, b, c);
            p = self.link[p as usize];
        }
        c
    }

    /// Appends `b` to a string whose whole is state `last`; returns the state of the longer one.
    fn extend(&mut self, last: u32, b: u8) -> u32 {
        if let Some(q) = self.go(last, b) {
            return self.clone_for(last, b, q);
        }
        let cur = self.state(self.len[last as usize] + 1, 0, Vec::new());
        let mut p = last;
        while p != u32::MAX && self.go(p, b).is_none() {
            self.set(p, b, cur);
            p = self.link[p as usize];
        }
        if p != u32::MAX {
            let q = self.go(p, b).expect("stopped at a transition");
            self.link[cur as usize] = self.clone_for(p, b, q);
        }
        cur
    }
}

/// The infix-closed universe `U` and its tables. Strings are sorted by length, then bytes, so
/// `ε` has index 0 and every proper infix of a string comes before it.
pub(crate) struct Universe {
    /// The strings the universe was built from, concatenated (`occ` points into it).
    text: Vec<u8>,
    /// Per string of `U`: an occurrence (start in `text`) and its length.
    occ: Vec<(u32, u32)>,
    /// Words per bit vector over `U`.
    pub words: usize,
    /// For string `w`, its splits `w = x y` (x of length 0..=|w|) are
    /// `split[split_off[w]..split_off[w + 1]]` as `(x, y)` pairs.
    split_off: Vec<u32>,
    split: Vec<(u32, u32)>,
    /// `ext_left[x]`: the `(y, w)` with `w = x y` in `U`.
    pub ext_left: Table,
    /// `ext_right[y]`: the `(x, w)` with `w = x y` in `U`.
    pub ext_right: Table,
    /// Universe index of each example, positives first.
    pub example: Vec<u32>,
    /// Number of positives among `example`.
    pub positives: usize,
    /// `ext_left_ex[x]`: the `(y, e)` with example `e` (index into `example`) equal to `x y`.
    pub ext_left_ex: Table,
    /// `ext_right_ex[y]`: the `(x, e)` with example `e` equal to `x y`.
    pub ext_right_ex: Table,
    /// Bit vector of the negatives.
    pub neg_mask: Vec<u64>,
    /// For each positive, the universe indices of its prefixes (ε included).
    pub pos_prefixes: Vec<Vec<u32>>,
    /// For each positive, the universe indices of its suffixes (ε included).
    pub pos_suffixes: Vec<Vec<u32>>,
    /// Index of each one-byte string in `U`.
    single: [u32; 256],
}

/// A table of variable-length rows of [`Ext`] pairs, stored flat.
pub(crate) struct Table {
    off: Vec<u32>,
    data: Vec<Ext>,
}

impl Table {
    /// Rows `0..rows` from the `(row, entry)` pairs that `each(i, push)` pushes for each item
    /// `i < items`, called twice (once to count, once to fill); within a row, entries keep the
    /// order they came in.
    fn build(
        rows: usize,
        items: usize,
        each: impl Fn(usize, &mut dyn FnMut(u32, Ext)),
        poll: &mut Poller,
    ) -> Result<Table, StopReason> {
        let mut off = vec![0u32; rows + 1];
        for i in 0..items {
            each(i, &mut |r, _| off[r as usize + 1] += 1);
            poll.step(64)?;
        }
        for i in 0..rows {
            off[i + 1] += off[i];
        }
        let mut fill = off.clone();
        let mut data = vec![(0, 0); off[rows] as usize];
        for i in 0..items {
            each(i, &mut |r, e| {
                data[fill[r as usize] as usize] = e;
                fill[r as usize] += 1;
            });
            poll.step(64)?;
        }
        Ok(Table { off, data })
    }

    /// Row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[Ext] {
        &self.data[self.off[i] as usize..self.off[i + 1] as usize]
    }

    fn bytes(&self) -> usize {
        self.off.len() * 4 + self.data.len() * std::mem::size_of::<Ext>()
    }

    /// Entries in all rows together.
    pub fn entries(&self) -> usize {
        self.data.len()
    }
}

/// Work between two polls of the deadline (trie steps or splits).
const POLL: usize = 1 << 16;

impl Universe {
    /// The universe of `positive`, `negative` and `extra` strings (all already checked against
    /// the alphabet), or the stop reason if the deadline or the cancel flag came first.
    ///
    /// The infixes are the nodes of a trie of all suffixes (node = infix, parent = the infix
    /// less its last byte, suffix link = less its first byte), ranked depth by depth; the splits
    /// of `w` pair its ancestors with its suffix-link chain, so no string is hashed or copied.
    pub fn new(
        positive: &[String],
        negative: &[String],
        extra: &[String],
        deadline: &Deadline,
    ) -> Result<Universe, StopReason> {
        let mut text = Vec::new();
        let mut starts = Vec::new();
        for s in positive.iter().chain(negative).chain(extra) {
            starts.push(text.len());
            text.extend_from_slice(s.as_bytes());
        }
        starts.push(text.len());
        let mut poll = Poller::new(deadline);
        let trie = Trie::of(&text, &starts, &mut poll)?;
        let (rank, order) = trie.ranks(&text);
        let (split_off, split) = trie.splits(&rank, &order, &mut poll)?;
        // The trie's links are not needed past this point: freed before the tables are built.
        let (node_occ, whole) = trie.into_occurrences();
        let occ: Vec<(u32, u32)> = order.iter().map(|&v| node_occ[v as usize]).collect();
        let n = order.len();
        let of_string = |w: usize| &split[split_off[w] as usize..split_off[w + 1] as usize];
        let ext_left = Table::build(
            n,
            n,
            |w, push| of_string(w).iter().for_each(|&(x, y)| push(x, (y, w as u32))),
            &mut poll,
        )?;
        let ext_right = Table::build(
            n,
            n,
            |w, push| of_string(w).iter().for_each(|&(x, y)| push(y, (x, w as u32))),
            &mut poll,
        )?;
        let example: Vec<u32> = whole[..positive.len() + negative.len()]
            .iter()
            .map(|&v| rank[v as usize])
            .collect();
        let ex_pairs = |left: bool| {
            let example = &example;
            move |e: usize, push: &mut dyn FnMut(u32, Ext)| {
                for &(x, y) in of_string(example[e] as usize) {
                    if left {
                        push(x, (y, e as u32));
                    } else {
                        push(y, (x, e as u32));
                    }
                }
            }
        };
        let ext_left_ex = Table::build(n, example.len(), ex_pairs(true), &mut poll)?;
        let ext_right_ex = Table::build(n, example.len(), ex_pairs(false), &mut poll)?;
        let words = n.div_ceil(64);
        let mut neg_mask = vec![0u64; words];
        for &w in &example[positive.len()..] {
            crate::bits::set(&mut neg_mask, w as usize);
        }
        let pos_prefixes = example[..positive.len()]
            .iter()
            .map(|&w| of_string(w as usize).iter().map(|&(x, _)| x).collect())
            .collect();
        let pos_suffixes = example[..positive.len()]
            .iter()
            .map(|&w| of_string(w as usize).iter().map(|&(_, y)| y).collect())
            .collect();
        let mut single = [u32::MAX; 256];
        for (w, &(start, len)) in occ.iter().enumerate() {
            if len == 1 {
                single[text[start as usize] as usize] = w as u32;
            }
        }
        Ok(Universe {
            text,
            occ,
            words,
            split_off,
            split,
            ext_left,
            ext_right,
            example,
            positives: positive.len(),
            ext_left_ex,
            ext_right_ex,
            neg_mask,
            pos_prefixes,
            pos_suffixes,
            single,
        })
    }

    /// Number of strings in `U`.
    pub fn len(&self) -> usize {
        self.occ.len()
    }

    /// Bytes held by the tables (what [`Size::table_bytes`] estimates, less the trie freed after
    /// the build).
    pub fn bytes(&self) -> usize {
        self.text.len()
            + self.occ.len() * 8
            + self.split_off.len() * 4
            + self.split.len() * std::mem::size_of::<Ext>()
            + [
                &self.ext_left,
                &self.ext_right,
                &self.ext_left_ex,
                &self.ext_right_ex,
            ]
            .iter()
            .map(|t| t.bytes())
            .sum::<usize>()
    }

    /// Splits summed over every string.
    pub fn splits_total(&self) -> usize {
        self.split.len()
    }

    /// Splits `(x, y)` of string `w`.
    #[inline]
    pub fn splits(&self, w: usize) -> &[(u32, u32)] {
        &self.split[self.split_off[w] as usize..self.split_off[w + 1] as usize]
    }

    /// String `w` of `U`.
    #[cfg(test)]
    pub fn string(&self, w: usize) -> &[u8] {
        let (start, len) = self.occ[w];
        &self.text[start as usize..(start + len) as usize]
    }

    /// Index of the one-byte string `b`, if it is in `U`. (Alphabet symbols are printable
    /// ASCII, `rerl-lang` refuses others, so a symbol is one byte.)
    pub fn index_of(&self, b: u8) -> Option<usize> {
        Some(self.single[b as usize])
            .filter(|&w| w != u32::MAX)
            .map(|w| w as usize)
    }
}

/// The trie of all suffixes of the source strings, built once and freed after the build: node
/// = infix (node 0 is `ε`), parent = the infix less its last byte, suffix link = less its first.
struct Trie {
    parent: Vec<u32>,
    link: Vec<u32>,
    depth: Vec<u32>,
    /// Per node: an occurrence (start in the text) and its length.
    occ: Vec<(u32, u32)>,
    /// Per source string, the node of the whole string.
    whole: Vec<u32>,
}

impl Trie {
    /// The trie of the strings `text[starts[s]..starts[s + 1]]`.
    fn of(text: &[u8], starts: &[usize], poll: &mut Poller) -> Result<Trie, StopReason> {
        let mut child: FxHashMap<(u32, u8), u32> = FxHashMap::default();
        let (mut parent, mut link, mut depth) = (vec![0u32], vec![0u32], vec![0u32]);
        let mut occ = vec![(0u32, 0u32)];
        let mut whole = Vec::with_capacity(starts.len() - 1);
        for s in 0..starts.len() - 1 {
            let (a, b) = (starts[s], starts[s + 1]);
            let n = b - a;
            // prev[j]: node of text[i + 1 .. a + j]; cur[j]: of text[i .. a + j].
            let mut prev = vec![0u32; n + 1];
            let mut cur = vec![0u32; n + 1];
            for i in (0..n).rev() {
                cur[i] = 0;
                let mut node = 0u32;
                for j in i + 1..=n {
                    let byte = text[a + j - 1];
                    let next = depth.len() as u32;
                    node = *child.entry((node, byte)).or_insert_with(|| {
                        parent.push(node);
                        link.push(prev[j]);
                        depth.push((j - i) as u32);
                        occ.push(((a + i) as u32, (j - i) as u32));
                        next
                    });
                    cur[j] = node;
                }
                poll.step(n - i)?;
                std::mem::swap(&mut prev, &mut cur);
            }
            whole.push(if n == 0 { 0 } else { prev[n] });
        }
        Ok(Trie {
            parent,
            link,
            depth,
            occ,
            whole,
        })
    }

    /// The occurrence of each node and the node of each whole source string; the rest is
    /// freed.
    fn into_occurrences(self) -> (Vec<(u32, u32)>, Vec<u32>) {
        (self.occ, self.whole)
    }

    /// The rank of each node by (length, bytes), and the nodes in rank order: depth by depth,
    /// by (rank of the parent, last byte).
    fn ranks(&self, text: &[u8]) -> (Vec<u32>, Vec<u32>) {
        let (depth, occ) = (&self.depth, &self.occ);
        let nodes = depth.len();
        let max_depth = depth.iter().copied().max().unwrap_or(0) as usize;
        let mut by_depth: Vec<Vec<u32>> = vec![Vec::new(); max_depth + 1];
        for v in 0..nodes {
            by_depth[depth[v] as usize].push(v as u32);
        }
        let mut rank = vec![0u32; nodes];
        let mut order = Vec::with_capacity(nodes);
        let last_byte = |v: u32| text[(occ[v as usize].0 + occ[v as usize].1 - 1) as usize];
        for layer in &mut by_depth {
            layer.sort_unstable_by_key(|&v| {
                if v == 0 {
                    (0, 0)
                } else {
                    (rank[self.parent[v as usize] as usize], last_byte(v))
                }
            });
            for &v in layer.iter() {
                rank[v as usize] = order.len() as u32;
                order.push(v);
            }
        }
        (rank, order)
    }

    /// The splits of every string in rank order, as `(offsets, pairs)`: the ancestors
    /// (prefixes) against the suffix-link chain (suffixes), `ε · w` first.
    #[allow(clippy::type_complexity)]
    fn splits(
        &self,
        rank: &[u32],
        order: &[u32],
        poll: &mut Poller,
    ) -> Result<(Vec<u32>, Vec<(u32, u32)>), StopReason> {
        let mut split_off = Vec::with_capacity(order.len() + 1);
        let mut split = Vec::new();
        split_off.push(0u32);
        let mut prefixes: Vec<u32> = Vec::new();
        for &v in order {
            let l = self.depth[v as usize] as usize;
            prefixes.clear();
            let mut p = v;
            prefixes.push(rank[p as usize]);
            for _ in 0..l {
                p = self.parent[p as usize];
                prefixes.push(rank[p as usize]);
            }
            let mut y = v;
            for k in 0..=l {
                split.push((prefixes[l - k], rank[y as usize]));
                y = self.link[y as usize];
            }
            split_off.push(split.len() as u32);
            poll.step(l + 1)?;
        }
        Ok((split_off, split))
    }
}

/// Polls the deadline every [`POLL`] units of work.
struct Poller<'a> {
    deadline: &'a Deadline,
    work: usize,
}

impl<'a> Poller<'a> {
    fn new(deadline: &'a Deadline) -> Poller<'a> {
        Poller { deadline, work: 0 }
    }

    #[inline]
    fn step(&mut self, work: usize) -> Result<(), StopReason> {
        self.work += work;
        if self.work >= POLL {
            self.work = 0;
            return self.now();
        }
        Ok(())
    }

    fn now(&self) -> Result<(), StopReason> {
        match self.deadline.reached() {
            Some(stop) => Err(stop),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn universe(pos: &[&str], neg: &[&str]) -> Universe {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        Universe::new(&s(pos), &s(neg), &[], &Deadline::default()).unwrap()
    }

    #[test]
    fn closure_and_splits() {
        let u = universe(&["ab"], &["ba"]);
        let names: Vec<&[u8]> = (0..u.len()).map(|w| u.string(w)).collect();
        assert_eq!(names, vec![&b""[..], b"a", b"b", b"ab", b"ba"]);
        // "ab" = ε·ab, a·b, ab·ε
        assert_eq!(u.splits(3), &[(0, 3), (1, 2), (3, 0)]);
        assert_eq!(u.example, vec![3, 4]);
        assert_eq!(u.ext_left.row(1), &[(0, 1), (2, 3)]);
        assert_eq!(u.index_of(b'b'), Some(2));
        assert_eq!(u.index_of(b'c'), None);
    }

    /// The trie construction against the definition: every infix once, sorted by (length,
    /// bytes), each split naming the right two strings; and the automaton's count agrees.
    #[test]
    fn matches_the_definition() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for round in 0..40 {
            let mut strings = Vec::new();
            for _ in 0..1 + round % 4 {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let len = (state % 12) as usize;
                let s: String = (0..len)
                    .map(|i| (b'a' + ((state >> (i * 2)) % 3) as u8) as char)
                    .collect();
                strings.push(s);
            }
            let (pos, neg) = strings.split_at(strings.len() / 2);
            let u = Universe::new(pos, neg, &[], &Deadline::default()).unwrap();
            let mut all = std::collections::BTreeSet::new();
            for s in &strings {
                let b = s.as_bytes();
                for i in 0..=b.len() {
                    for j in i..=b.len() {
                        all.insert((j - i, b[i..j].to_vec()));
                    }
                }
            }
            let want: Vec<Vec<u8>> = all.into_iter().map(|(_, s)| s).collect();
            let got: Vec<Vec<u8>> = (0..u.len()).map(|w| u.string(w).to_vec()).collect();
            assert_eq!(got, want, "{strings:?}");
            let mut splits = 0;
            for w in 0..u.len() {
                let s = u.string(w);
                let sp = u.splits(w);
                assert_eq!(sp.len(), s.len() + 1);
                for (k, &(x, y)) in sp.iter().enumerate() {
                    assert_eq!(u.string(x as usize), &s[..k]);
                    assert_eq!(u.string(y as usize), &s[k..]);
                }
                splits += sp.len();
            }
            let size = Size::of(strings.iter().map(|s| s.as_bytes()));
            assert_eq!(
                size,
                Size {
                    infixes: u.len(),
                    splits
                },
                "{strings:?}"
            );
            for (e, &w) in u.example.iter().enumerate() {
                assert_eq!(u.string(w as usize), strings[e].as_bytes());
            }
        }
    }

    #[test]
    fn the_build_stops_at_the_deadline() {
        let long = "01".repeat(3000);
        let past = Deadline {
            at: Some(std::time::Instant::now()),
            cancel: None,
        };
        let r = Universe::new(&[long], &[], &[], &past);
        assert_eq!(r.err(), Some(StopReason::Timeout));
    }
}
