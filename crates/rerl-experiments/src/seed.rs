//! Cell seeds: a pure function of the figure seed and a key, never of run order.

/// FNV-1a over the key's bytes: stable across Rust versions and platforms (unlike
/// `std::hash`), so a record written today is recognised by a build of next year.
fn fnv1a64(text: &str) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    for byte in text.bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// SplitMix64's finaliser: spreads nearby inputs over the whole range.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of whatever `key` names (a cell, a training environment, a test environment) in a
/// sweep run with `figure_seed`.
pub fn derive_seed(figure_seed: u64, key: &str) -> u64 {
    mix(figure_seed.wrapping_add(0x9e37_79b9_7f4a_7c15) ^ fnv1a64(key))
}

/// FNV-1a of a value's JSON form, as 16 hex digits (the hashes of specs and cells).
pub fn hash_of<T: serde::Serialize>(value: &T) -> String {
    let json = serde_json::to_string(value).unwrap_or_default();
    format!("{:016x}", fnv1a64(&json))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_stable_and_distinct() {
        // Golden value: pins the derivation so that a change (which would silently change every
        // recorded cell) fails here first.
        assert_eq!(fnv1a64(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64("a"), 0xaf63_dc4c_8601_ec8c);
        // The derived seeds themselves, from this Python transcription of the three functions
        // above (so that a change to `mix` or to how the figure seed enters fails too):
        //   M = (1 << 64) - 1
        //   def fnv(s):
        //       h = 0xcbf29ce484222325
        //       for b in s.encode(): h = ((h ^ b) * 0x100000001b3) & M
        //       return h
        //   def mix(z):
        //       z = ((z ^ (z >> 30)) * 0xbf58476d1ce4e5b9) & M
        //       z = ((z ^ (z >> 27)) * 0x94d049bb133111eb) & M
        //       return z ^ (z >> 31)
        //   def derive(seed, key): return mix(((seed + 0x9e3779b97f4a7c15) & M) ^ fnv(key))
        assert_eq!(derive_seed(7, "x"), 0xde0f_3dfe_707e_c6bf);
        assert_eq!(derive_seed(0, ""), 0xe9d3_2759_6b86_9820);
        assert_eq!(derive_seed(20_210_000, "fig2/c1/train0"), 0xf772_b326_c723_d80c);
        // The seed recorded for this key in experiments/records/fig6/paper/records.jsonl.
        assert_eq!(
            derive_seed(20_210_000, "fig6/k2/run0/Random"),
            8_866_776_330_061_662_599
        );
        assert_ne!(derive_seed(7, "x"), derive_seed(8, "x"));
        assert_ne!(derive_seed(7, "x"), derive_seed(7, "y"));
    }
}
