//! The universe: the infix closure of the examples (and any caller-given strings), with the split
//! tables that turn concatenation and star into table walks over bit vectors.

use rustc_hash::FxHashMap;

/// A `(other, target)` pair of universe indices: one way to extend a fixed string to `target`.
pub(crate) type Ext = (u32, u32);

/// The infix-closed universe `U` and its tables. Strings are sorted by length, then bytes, so
/// `ε` has index 0 and every proper infix of a string comes before it.
pub(crate) struct Universe {
    /// The strings of `U`, in index order.
    pub strings: Vec<Vec<u8>>,
    /// Words per bit vector over `U`.
    pub words: usize,
    /// For string `w`, its splits `w = x y` (x of length 0..=|w|) are
    /// `split[split_off[w]..split_off[w + 1]]` as `(x, y)` pairs.
    pub split_off: Vec<u32>,
    /// See `split_off`.
    pub split: Vec<(u32, u32)>,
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
}

/// A table of variable-length rows of [`Ext`] pairs, stored flat.
pub(crate) struct Table {
    off: Vec<u32>,
    data: Vec<Ext>,
}

impl Table {
    fn build(rows: usize, mut entries: Vec<(u32, Ext)>) -> Table {
        entries.sort_unstable();
        let mut off = vec![0u32; rows + 1];
        for &(r, _) in &entries {
            off[r as usize + 1] += 1;
        }
        for i in 0..rows {
            off[i + 1] += off[i];
        }
        Table {
            off,
            data: entries.into_iter().map(|(_, e)| e).collect(),
        }
    }

    /// Row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[Ext] {
        &self.data[self.off[i] as usize..self.off[i + 1] as usize]
    }
}

impl Universe {
    /// The universe of `positive`, `negative` and `extra` strings (all already checked against
    /// the alphabet).
    pub fn new(positive: &[String], negative: &[String], extra: &[String]) -> Universe {
        let mut set: FxHashMap<&[u8], ()> = FxHashMap::default();
        for s in positive.iter().chain(negative).chain(extra) {
            let b = s.as_bytes();
            for i in 0..=b.len() {
                for j in i..=b.len() {
                    set.insert(&b[i..j], ());
                }
            }
        }
        set.insert(&[], ());
        let mut strings: Vec<Vec<u8>> = set.keys().map(|s| s.to_vec()).collect();
        strings.sort_unstable_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
        let index: FxHashMap<&[u8], u32> = strings
            .iter()
            .enumerate()
            .map(|(i, s)| (s.as_slice(), i as u32))
            .collect();
        let n = strings.len();
        let mut split_off = Vec::with_capacity(n + 1);
        let mut split = Vec::new();
        let mut left = Vec::new();
        let mut right = Vec::new();
        split_off.push(0);
        for (w, s) in strings.iter().enumerate() {
            for k in 0..=s.len() {
                let x = index[&s[..k]];
                let y = index[&s[k..]];
                split.push((x, y));
                left.push((x, (y, w as u32)));
                right.push((y, (x, w as u32)));
            }
            split_off.push(split.len() as u32);
        }
        let example: Vec<u32> = positive
            .iter()
            .chain(negative)
            .map(|s| index[s.as_bytes()])
            .collect();
        let mut left_ex = Vec::new();
        let mut right_ex = Vec::new();
        for (e, &w) in example.iter().enumerate() {
            let w = w as usize;
            for &(x, y) in &split[split_off[w] as usize..split_off[w + 1] as usize] {
                left_ex.push((x, (y, e as u32)));
                right_ex.push((y, (x, e as u32)));
            }
        }
        let words = n.div_ceil(64);
        let mut neg_mask = vec![0u64; words];
        for &w in &example[positive.len()..] {
            crate::bits::set(&mut neg_mask, w as usize);
        }
        let pos_prefixes = positive
            .iter()
            .map(|s| (0..=s.len()).map(|k| index[&s.as_bytes()[..k]]).collect())
            .collect();
        let pos_suffixes = positive
            .iter()
            .map(|s| (0..=s.len()).map(|k| index[&s.as_bytes()[k..]]).collect())
            .collect();
        Universe {
            words,
            split_off,
            split,
            ext_left: Table::build(n, left),
            ext_right: Table::build(n, right),
            example,
            positives: positive.len(),
            ext_left_ex: Table::build(n, left_ex),
            ext_right_ex: Table::build(n, right_ex),
            neg_mask,
            pos_prefixes,
            pos_suffixes,
            strings,
        }
    }

    /// Number of strings in `U`.
    pub fn len(&self) -> usize {
        self.strings.len()
    }

    /// Splits `(x, y)` of string `w`.
    #[inline]
    pub fn splits(&self, w: usize) -> &[(u32, u32)] {
        &self.split[self.split_off[w] as usize..self.split_off[w + 1] as usize]
    }

    /// Index of a string, if it is in `U`.
    pub fn index_of(&self, s: &[u8]) -> Option<usize> {
        // Only used for leaves (one symbol): a linear scan of the short strings is enough.
        self.strings
            .iter()
            .take_while(|t| t.len() <= s.len())
            .position(|t| t.as_slice() == s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closure_and_splits() {
        let u = Universe::new(&["ab".into()], &["ba".into()], &[]);
        let names: Vec<&[u8]> = u.strings.iter().map(|s| s.as_slice()).collect();
        assert_eq!(names, vec![&b""[..], b"a", b"b", b"ab", b"ba"]);
        // "ab" = ε·ab, a·b, ab·ε
        assert_eq!(u.splits(3), &[(0, 3), (1, 2), (3, 0)]);
        assert_eq!(u.example, vec![3, 4]);
        assert_eq!(u.ext_left.row(1), &[(0, 1), (2, 3)]);
    }
}
