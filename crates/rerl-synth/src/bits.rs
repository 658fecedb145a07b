//! Bit-matrix helpers for the bit-sliced search.
//!
//! A language over the universe is a row of bits; 64 languages side by side, transposed, are 64-lane
//! words indexed by universe string ("bit-sliced"), so one word operation acts on 64 languages.

/// Transposes a 64x64 bit matrix in place: afterwards bit `i` of `a[j]` is what bit `j` of `a[i]`
/// was (bit `k` of a word is `(word >> k) & 1`).
///
/// Recursive block swap: exchange the top-right and bottom-left `j`x`j` blocks for
/// `j = 32, 16, ..., 1`.
pub(crate) fn transpose64(a: &mut [u64; 64]) {
    let mut j = 32usize;
    let mut m: u64 = 0x0000_0000_FFFF_FFFF;
    while j != 0 {
        let mut k = 0usize;
        while k < 64 {
            let t = ((a[k] >> j) ^ a[k + j]) & m;
            a[k] ^= t << j;
            a[k + j] ^= t;
            k = (k + j + 1) & !j;
        }
        j >>= 1;
        m ^= m << j;
    }
}

/// Calls `f` with the index of every set bit of `words`, in increasing order.
#[inline]
pub(crate) fn for_each_bit(words: &[u64], mut f: impl FnMut(usize)) {
    for (i, &w) in words.iter().enumerate() {
        let mut w = w;
        while w != 0 {
            let b = w.trailing_zeros() as usize;
            f(i * 64 + b);
            w &= w - 1;
        }
    }
}

/// Bit `i` of a row of words.
#[inline]
pub(crate) fn get(words: &[u64], i: usize) -> bool {
    (words[i >> 6] >> (i & 63)) & 1 == 1
}

/// Sets bit `i` of a row of words.
#[inline]
pub(crate) fn set(words: &mut [u64], i: usize) {
    words[i >> 6] |= 1 << (i & 63);
}

/// A 64-bit hash of a row of words (multiply-xorshift; rows differ in few bits, so mix well).
#[inline]
pub(crate) fn hash_words(words: &[u64]) -> u64 {
    let mut h: u64 = 0x243F_6A88_85A3_08D3 ^ (words.len() as u64);
    for &w in words {
        h = (h ^ w).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        h ^= h >> 29;
    }
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^ (h >> 32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transpose_matches_naive() {
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut a = [0u64; 64];
        for x in a.iter_mut() {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            *x = state;
        }
        let orig = a;
        transpose64(&mut a);
        for (i, row) in orig.iter().enumerate() {
            for (j, col) in a.iter().enumerate() {
                assert_eq!((col >> i) & 1, (row >> j) & 1, "({i},{j})");
            }
        }
        transpose64(&mut a);
        assert_eq!(a, orig);
    }

    #[test]
    fn bits_iterate_in_order() {
        let mut row = vec![0u64; 3];
        for i in [0, 5, 63, 64, 130] {
            set(&mut row, i);
        }
        let mut seen = Vec::new();
        for_each_bit(&row, |i| seen.push(i));
        assert_eq!(seen, vec![0, 5, 63, 64, 130]);
        assert!(get(&row, 130) && !get(&row, 129));
    }
}
