//! A slow reference matcher that follows the tree directly.

use crate::Regex;

impl Regex {
    /// Whether the whole of `s` is in the language, by walking the tree (no automaton).
    ///
    /// This is the reference the DFA is tested against: it computes, for each node and start
    /// position, the set of positions where a match of that node can end, so it is simple and
    /// obviously right but slow (polynomial in `s.len()` with a large factor). Use
    /// [`Regex::compile`] for real matching. Any character may appear in `s`; one that no symbol
    /// matches makes the match fail.
    ///
    /// ```
    /// use rerl_lang::Regex;
    /// let r = Regex::parse_any("(W|I)G*(W|S)")?;
    /// assert!(r.matches_naive("WGGS"));
    /// assert!(!r.matches_naive("WG"));
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn matches_naive(&self, s: &str) -> bool {
        let chars: Vec<char> = s.chars().collect();
        let mut start = vec![false; chars.len() + 1];
        start[0] = true;
        ends(self, &chars, &start)[chars.len()]
    }
}

/// Given the set of start positions (`starts[i]`: a match may start at `i`), the set of positions
/// where a match of `regex` can end.
fn ends(regex: &Regex, chars: &[char], starts: &[bool]) -> Vec<bool> {
    let n = chars.len();
    match regex {
        Regex::Empty => vec![false; n + 1],
        Regex::Epsilon => starts.to_vec(),
        Regex::Symbol(c) => {
            let mut out = vec![false; n + 1];
            for i in 0..n {
                if starts[i] && chars[i] == *c {
                    out[i + 1] = true;
                }
            }
            out
        }
        Regex::Concat(parts) => parts
            .iter()
            .fold(starts.to_vec(), |acc, part| ends(part, chars, &acc)),
        Regex::Union(parts) => {
            let mut out = vec![false; n + 1];
            for part in parts {
                for (o, e) in out.iter_mut().zip(ends(part, chars, starts)) {
                    *o |= e;
                }
            }
            out
        }
        Regex::Option(e) => {
            let mut out = ends(e, chars, starts);
            for (o, s) in out.iter_mut().zip(starts) {
                *o |= *s;
            }
            out
        }
        Regex::Star(e) => {
            let mut reached = starts.to_vec();
            let mut frontier = starts.to_vec();
            while frontier.iter().any(|&b| b) {
                let next = ends(e, chars, &frontier);
                frontier = vec![false; n + 1];
                for i in 0..=n {
                    if next[i] && !reached[i] {
                        reached[i] = true;
                        frontier[i] = true;
                    }
                }
            }
            reached
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::Regex;

    #[test]
    fn small_cases() {
        let r = Regex::parse_any("(1|01*0)*").unwrap();
        for (s, want) in [
            ("", true),
            ("1", true),
            ("00", true),
            ("0", false),
            ("0110", true),
            ("010", true),
            ("0100", false),
        ] {
            assert_eq!(r.matches_naive(s), want, "{s}");
        }
        assert!(!Regex::Empty.matches_naive(""));
        assert!(Regex::Epsilon.matches_naive(""));
        assert!(!Regex::Epsilon.matches_naive("a"));
        assert!(Regex::star(Regex::Epsilon).matches_naive(""));
        assert!(!Regex::sym('a').matches_naive("é"));
    }
}
