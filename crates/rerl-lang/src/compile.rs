//! Compilation to automata, and language relations.
//!
//! A [`Regex`] is translated node by node into a `regex-syntax` [`Hir`] (never printed and
//! re-parsed), compiled by `regex-automata` into an anchored dense DFA over bytes, and that DFA is
//! then explored over the alphabet's symbols only. The result, [`Dfa`], is small and explicit:
//! a dense `num_states × alphabet.len()` table, complete (a dead state absorbs failures), minimal
//! (Moore's partition refinement) and canonically numbered (breadth-first from the start, symbols
//! in alphabet order). So two regexes denote the same language over an alphabet exactly when
//! their `Dfa`s are equal (`==`).

use std::collections::{HashMap, VecDeque};

use regex_automata::dfa::{dense, Automaton, StartKind};
use regex_automata::nfa::thompson;
use regex_automata::util::start;
use regex_automata::{Anchored, MatchKind};
use regex_syntax::hir::{Hir, Repetition};

use crate::{Alphabet, LangError, Regex};

/// Marks a byte that is not a symbol in [`Dfa::symbol_index`].
const NO_SYMBOL: u8 = u8::MAX;
/// Marks a state from which no accepting state is reachable.
const UNREACHABLE: u32 = u32::MAX;

/// A minimal complete DFA over an [`Alphabet`], built by [`Regex::compile`].
///
/// States are `0..num_states()`, the start is `0`, and from every state each symbol leads to a
/// state (a failed match ends in a dead state that loops on itself). Methods taking a state
/// panic when it is out of range, like slice indexing.
///
/// ```
/// use rerl_lang::{Alphabet, Regex};
/// let alphabet = Alphabet::new("01")?;
/// let dfa = Regex::parse("(1|01*0)*", &alphabet)?.compile(&alphabet)?; // even number of 0s
/// assert!(dfa.is_match("0110") && !dfa.is_match("0100") && !dfa.is_match("0x0"));
/// let after_0 = dfa.next(dfa.start(), '0').unwrap();
/// assert_eq!(dfa.distance_to_accept(after_0), Some(1));
/// assert_eq!(dfa.num_states(), 2);
/// # Ok::<(), rerl_lang::LangError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dfa {
    alphabet: Alphabet,
    /// Symbol index of each ASCII byte, or [`NO_SYMBOL`].
    symbol_index: [u8; 128],
    /// `table[state * alphabet.len() + symbol] = next state`.
    table: Vec<u32>,
    accepting: Vec<bool>,
    /// Fewest symbols from each state to acceptance, or [`UNREACHABLE`].
    distance: Vec<u32>,
}

impl Regex {
    /// Compiles to a minimal [`Dfa`] over `alphabet` that matches whole strings.
    ///
    /// Fails with [`LangError::SymbolNotInAlphabet`] when the regex uses a symbol the alphabet
    /// lacks, and with [`LangError::Compile`] if `regex-automata` gives up (size limits).
    pub fn compile(&self, alphabet: &Alphabet) -> Result<Dfa, LangError> {
        if let Some(&symbol) = self.symbols().iter().find(|c| !alphabet.contains(**c)) {
            return Err(LangError::SymbolNotInAlphabet {
                symbol,
                regex: self.to_string(),
                alphabet: alphabet.to_string(),
            });
        }
        let compile_error = |e: &dyn std::fmt::Display| LangError::Compile {
            regex: self.to_string(),
            reason: e.to_string(),
        };
        let nfa = thompson::Compiler::new()
            .build_from_hir(&to_hir(self))
            .map_err(|e| compile_error(&e))?;
        // `All` keeps every thread alive after a match, which whole-string matching needs:
        // leftmost-first semantics would drop `ab` in `a|ab` once `a` matched.
        let dfa = dense::Builder::new()
            .configure(
                dense::Config::new()
                    .start_kind(StartKind::Anchored)
                    .match_kind(MatchKind::All),
            )
            .build_from_nfa(&nfa)
            .map_err(|e| compile_error(&e))?;
        let start = dfa
            .start_state(&start::Config::new().anchored(Anchored::Yes))
            .map_err(|e| compile_error(&e))?;
        Ok(explore(&dfa, start, alphabet))
    }

    /// True when `self` and `other` denote the same set of strings over `alphabet`.
    ///
    /// ```
    /// use rerl_lang::{Alphabet, Regex};
    /// let a = Alphabet::new("01")?;
    /// let r = Regex::parse("(0|1)*", &a)?;
    /// assert!(r.equivalent(&Regex::parse("(0*1*)*", &a)?, &a)?);
    /// assert!(!r.equivalent(&Regex::parse("(01)*", &a)?, &a)?);
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn equivalent(&self, other: &Regex, alphabet: &Alphabet) -> Result<bool, LangError> {
        self.compile(alphabet)?.equivalent(&other.compile(alphabet)?)
    }

    /// True when every string of `self` is in `other` (over `alphabet`).
    ///
    /// ```
    /// use rerl_lang::{Alphabet, Regex};
    /// let a = Alphabet::new("01")?;
    /// let (small, big) = (Regex::parse("(01)*", &a)?, Regex::parse("(0|1)*", &a)?);
    /// assert!(small.included_in(&big, &a)?);
    /// assert!(!big.included_in(&small, &a)?);
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn included_in(&self, other: &Regex, alphabet: &Alphabet) -> Result<bool, LangError> {
        self.compile(alphabet)?.included_in(&other.compile(alphabet)?)
    }

    /// The shortest string (ties: first in alphabet order) in exactly one of the two languages,
    /// or `None` when they are equal.
    ///
    /// ```
    /// use rerl_lang::{Alphabet, Regex};
    /// let a = Alphabet::new("01")?;
    /// let w = Regex::parse("(0|1)*", &a)?.shortest_counterexample(&Regex::parse("(01)*", &a)?, &a)?;
    /// assert_eq!(w.as_deref(), Some("0"));
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn shortest_counterexample(
        &self,
        other: &Regex,
        alphabet: &Alphabet,
    ) -> Result<Option<String>, LangError> {
        self.compile(alphabet)?
            .shortest_difference(&other.compile(alphabet)?)
    }
}

/// The `Hir` of a regex, node by node.
fn to_hir(regex: &Regex) -> Hir {
    match regex {
        Regex::Empty => Hir::fail(),
        Regex::Epsilon => Hir::empty(),
        // `compile` checked that every symbol is in the alphabet, hence one ASCII byte.
        Regex::Symbol(c) => Hir::literal(c.to_string().into_bytes()),
        Regex::Concat(parts) => Hir::concat(parts.iter().map(to_hir).collect()),
        Regex::Union(parts) => Hir::alternation(parts.iter().map(to_hir).collect()),
        Regex::Star(e) => repetition(e, None),
        Regex::Option(e) => repetition(e, Some(1)),
    }
}

fn repetition(e: &Regex, max: Option<u32>) -> Hir {
    Hir::repetition(Repetition {
        min: 0,
        max,
        greedy: true,
        sub: Box::new(to_hir(e)),
    })
}

/// Explores the byte DFA from `start` over the alphabet's symbols, then minimises.
fn explore(
    dfa: &dense::DFA<Vec<u32>>,
    start: regex_automata::util::primitives::StateID,
    alphabet: &Alphabet,
) -> Dfa {
    let k = alphabet.len();
    let bytes: Vec<u8> = alphabet.symbols().iter().map(|&c| c as u8).collect();
    let mut ids = HashMap::new();
    let mut order = vec![start];
    ids.insert(start, 0u32);
    let mut table = Vec::new();
    let mut accepting = Vec::new();
    let mut i = 0;
    while i < order.len() {
        let sid = order[i];
        accepting.push(dfa.is_match_state(dfa.next_eoi_state(sid)));
        for &b in &bytes {
            let next = dfa.next_state(sid, b);
            let id = *ids.entry(next).or_insert_with(|| {
                order.push(next);
                (order.len() - 1) as u32
            });
            table.push(id);
        }
        i += 1;
    }
    let (table, accepting) = minimise(k, &table, &accepting);
    Dfa::new(alphabet.clone(), table, accepting)
}

/// Moore's partition refinement, then breadth-first renumbering from state 0.
fn minimise(k: usize, table: &[u32], accepting: &[bool]) -> (Vec<u32>, Vec<bool>) {
    let n = accepting.len();
    let mut class: Vec<u32> = accepting.iter().map(|&a| u32::from(a)).collect();
    let mut count = class.iter().collect::<std::collections::HashSet<_>>().len();
    loop {
        let mut signatures: HashMap<Vec<u32>, u32> = HashMap::new();
        let mut next_class = Vec::with_capacity(n);
        for s in 0..n {
            let mut sig = Vec::with_capacity(k + 1);
            sig.push(class[s]);
            sig.extend(table[s * k..(s + 1) * k].iter().map(|&t| class[t as usize]));
            let len = signatures.len() as u32;
            next_class.push(*signatures.entry(sig).or_insert(len));
        }
        class = next_class;
        if signatures.len() == count {
            break;
        }
        count = signatures.len();
    }
    // Renumber classes breadth-first from the class of state 0; every state is reachable, so
    // every class gets a number.
    let representative = {
        let mut rep = vec![usize::MAX; count];
        for s in (0..n).rev() {
            rep[class[s] as usize] = s;
        }
        rep
    };
    let mut number = vec![u32::MAX; count];
    let mut order = vec![class[0]];
    number[class[0] as usize] = 0;
    let mut new_table = Vec::with_capacity(count * k);
    let mut new_accepting = Vec::with_capacity(count);
    let mut i = 0;
    while i < order.len() {
        let s = representative[order[i] as usize];
        new_accepting.push(accepting[s]);
        for &t in &table[s * k..(s + 1) * k] {
            let c = class[t as usize] as usize;
            if number[c] == u32::MAX {
                number[c] = order.len() as u32;
                order.push(c as u32);
            }
            new_table.push(number[c]);
        }
        i += 1;
    }
    (new_table, new_accepting)
}

impl Dfa {
    fn new(alphabet: Alphabet, table: Vec<u32>, accepting: Vec<bool>) -> Dfa {
        let mut symbol_index = [NO_SYMBOL; 128];
        for (i, &c) in alphabet.symbols().iter().enumerate() {
            symbol_index[c as usize] = i as u8;
        }
        let k = alphabet.len();
        let n = accepting.len();
        // Breadth-first search backwards from the accepting states.
        let mut reverse: Vec<Vec<u32>> = vec![Vec::new(); n];
        for s in 0..n {
            for &t in &table[s * k..(s + 1) * k] {
                reverse[t as usize].push(s as u32);
            }
        }
        let mut distance = vec![UNREACHABLE; n];
        let mut queue = VecDeque::new();
        for s in 0..n {
            if accepting[s] {
                distance[s] = 0;
                queue.push_back(s);
            }
        }
        while let Some(t) = queue.pop_front() {
            for &s in &reverse[t] {
                if distance[s as usize] == UNREACHABLE {
                    distance[s as usize] = distance[t] + 1;
                    queue.push_back(s as usize);
                }
            }
        }
        Dfa {
            alphabet,
            symbol_index,
            table,
            accepting,
            distance,
        }
    }

    /// The alphabet the automaton reads.
    pub fn alphabet(&self) -> &Alphabet {
        &self.alphabet
    }

    /// Number of states, the dead state included when there is one.
    pub fn num_states(&self) -> usize {
        self.accepting.len()
    }

    /// The start state (always `0`).
    pub fn start(&self) -> usize {
        0
    }

    /// The position of `symbol` in the alphabet, if it is a symbol.
    fn index(&self, symbol: char) -> Option<usize> {
        let i = *self.symbol_index.get(symbol as usize)?;
        (i != NO_SYMBOL).then_some(i as usize)
    }

    /// The state after reading `symbol` in `state`; `None` when `symbol` is not in the alphabet.
    pub fn next(&self, state: usize, symbol: char) -> Option<usize> {
        self.index(symbol).map(|i| self.next_index(state, i))
    }

    /// The state after reading the symbol at position `symbol_index` of the alphabet (the fast
    /// path for callers that already work with indices). Panics when out of range.
    pub fn next_index(&self, state: usize, symbol_index: usize) -> usize {
        assert!(symbol_index < self.alphabet.len(), "symbol index out of range");
        self.table[state * self.alphabet.len() + symbol_index] as usize
    }

    /// True when the strings that lead to `state` are in the language.
    pub fn is_accepting(&self, state: usize) -> bool {
        self.accepting[state]
    }

    /// True when no continuation from `state` is accepted.
    pub fn is_dead(&self, state: usize) -> bool {
        self.distance[state] == UNREACHABLE
    }

    /// The fewest symbols that lead from `state` to acceptance; `None` when `state` is dead.
    pub fn distance_to_accept(&self, state: usize) -> Option<usize> {
        let d = self.distance[state];
        (d != UNREACHABLE).then_some(d as usize)
    }

    /// The state reached by reading `s` from the start; `None` when `s` has a character that
    /// is not a symbol.
    pub fn state_after(&self, s: &str) -> Option<usize> {
        // Symbols are ASCII, so the bytes of a non-ASCII character (all >= 128) are no symbol.
        let k = self.alphabet.len();
        let mut state = self.start();
        for b in s.bytes() {
            let i = *self.symbol_index.get(b as usize)?;
            if i == NO_SYMBOL {
                return None;
            }
            state = self.table[state * k + i as usize] as usize;
        }
        Some(state)
    }

    /// True when the whole of `s` is in the language; false when `s` has a non-symbol.
    pub fn is_match(&self, s: &str) -> bool {
        self.state_after(s).is_some_and(|state| self.accepting[state])
    }

    /// The shortest accepted string (ties: first in alphabet order), `None` for `∅`.
    pub fn shortest_accepted(&self) -> Option<String> {
        let k = self.alphabet.len();
        let symbols = self.alphabet.symbols();
        let mut state = self.start();
        self.distance_to_accept(state)?;
        let mut out = String::new();
        // Greedy descent along the distance gradient; the first symbol that lowers the distance
        // is the first in alphabet order.
        while !self.accepting[state] {
            let d = self.distance[state];
            let i = (0..k)
                .find(|&i| self.distance[self.next_index(state, i)] == d - 1)
                .expect("a live non-accepting state has a successor one step closer");
            out.push(symbols[i]);
            state = self.next_index(state, i);
        }
        Some(out)
    }

    /// True when both automata accept the same strings. Errors on different alphabets.
    pub fn equivalent(&self, other: &Dfa) -> Result<bool, LangError> {
        Ok(self.shortest_difference(other)?.is_none())
    }

    /// True when every string `self` accepts, `other` accepts. Errors on different alphabets.
    pub fn included_in(&self, other: &Dfa) -> Result<bool, LangError> {
        Ok(self.product_witness(other, |a, b| a && !b)?.is_none())
    }

    /// The shortest string (ties: first in alphabet order) accepted by exactly one of the two.
    pub fn shortest_difference(&self, other: &Dfa) -> Result<Option<String>, LangError> {
        self.product_witness(other, |a, b| a != b)
    }

    /// Breadth-first search of the product for a pair of states whose acceptance satisfies
    /// `bad`; returns the shortlex-least string reaching one.
    fn product_witness(
        &self,
        other: &Dfa,
        bad: impl Fn(bool, bool) -> bool,
    ) -> Result<Option<String>, LangError> {
        if self.alphabet != other.alphabet {
            return Err(LangError::AlphabetMismatch {
                left: self.alphabet.to_string(),
                right: other.alphabet.to_string(),
            });
        }
        let k = self.alphabet.len();
        let m = other.num_states();
        let pair = |a: usize, b: usize| a * m + b;
        // parent[p] = (previous pair, symbol index) on the first path found to p.
        let mut parent: Vec<Option<(usize, usize)>> = vec![None; self.num_states() * m];
        let mut seen = vec![false; self.num_states() * m];
        let mut queue = VecDeque::new();
        seen[pair(0, 0)] = true;
        queue.push_back((0, 0));
        while let Some((a, b)) = queue.pop_front() {
            if bad(self.accepting[a], other.accepting[b]) {
                let mut symbols = Vec::new();
                let mut p = pair(a, b);
                while let Some((prev, i)) = parent[p] {
                    symbols.push(self.alphabet.symbols()[i]);
                    p = prev;
                }
                return Ok(Some(symbols.into_iter().rev().collect()));
            }
            for i in 0..k {
                let (na, nb) = (self.next_index(a, i), other.next_index(b, i));
                let p = pair(na, nb);
                if !seen[p] {
                    seen[p] = true;
                    parent[p] = Some((pair(a, b), i));
                    queue.push_back((na, nb));
                }
            }
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn alpha(s: &str) -> Alphabet {
        Alphabet::new(s).unwrap()
    }

    #[test]
    fn whole_string_matching() {
        let a = alpha("ab");
        let dfa = Regex::parse("a|ab", &a).unwrap().compile(&a).unwrap();
        assert!(dfa.is_match("a") && dfa.is_match("ab"));
        assert!(!dfa.is_match("") && !dfa.is_match("abb") && !dfa.is_match("ba"));
        assert!(
            !dfa.is_match("ac"),
            "a character outside the alphabet never matches"
        );
    }

    #[test]
    fn empty_and_epsilon() {
        let a = alpha("ab");
        let empty = Regex::Empty.compile(&a).unwrap();
        assert_eq!(empty.num_states(), 1);
        assert!(empty.is_dead(0) && !empty.is_match(""));
        assert_eq!(empty.shortest_accepted(), None);
        let eps = Regex::Epsilon.compile(&a).unwrap();
        assert!(eps.is_match("") && !eps.is_match("a"));
        assert_eq!(eps.num_states(), 2);
        assert_eq!(eps.distance_to_accept(0), Some(0));
        let dead = eps.next(0, 'a').unwrap();
        assert!(eps.is_dead(dead) && eps.distance_to_accept(dead).is_none());
        assert_eq!(eps.next(0, 'z'), None);
    }

    #[test]
    fn empty_alphabet() {
        let a = alpha("");
        let dfa = Regex::star(Regex::Epsilon).compile(&a).unwrap();
        assert!(dfa.is_match("") && !dfa.is_match("a"));
        assert_eq!(dfa.num_states(), 1);
    }

    #[test]
    fn minimal_and_canonical() {
        let a = alpha("01");
        // Number of 0s divisible by 3: three live states, no dead one.
        let dfa = Regex::parse("(1|01*01*0)*", &a).unwrap().compile(&a).unwrap();
        assert_eq!(dfa.num_states(), 3);
        let other = Regex::parse("1*(01*01*01*)*", &a).unwrap().compile(&a).unwrap();
        assert_eq!(dfa, other);
    }

    #[test]
    fn distances_and_planning() {
        let a = alpha("WISG");
        let dfa = Regex::parse("(W|I)G*(W|S)", &a).unwrap().compile(&a).unwrap();
        assert_eq!(dfa.distance_to_accept(dfa.start()), Some(2));
        let s = dfa.state_after("WGG").unwrap();
        assert_eq!(dfa.distance_to_accept(s), Some(1));
        assert!(dfa.is_dead(dfa.state_after("S").unwrap()));
        assert_eq!(dfa.shortest_accepted().as_deref(), Some("WW"));
        assert!(dfa.is_match("WGGS"));
    }

    #[test]
    fn symbol_outside_alphabet_is_an_error() {
        let e = Regex::parse_any("WX")
            .unwrap()
            .compile(&alpha("WISG"))
            .unwrap_err();
        assert_eq!(
            e,
            LangError::SymbolNotInAlphabet {
                symbol: 'X',
                regex: "WX".into(),
                alphabet: "WISG".into()
            }
        );
    }

    #[test]
    fn relations() {
        let a = alpha("01");
        let p = |s| Regex::parse(s, &a).unwrap();
        assert!(p("0?(1(10)?)*").included_in(&p("(0|1)*"), &a).unwrap());
        assert!(p("(1|01*0)*").equivalent(&p("1*(01*01*)*"), &a).unwrap());
        assert_eq!(
            p("(1|01*0)*")
                .shortest_counterexample(&p("1*"), &a)
                .unwrap()
                .as_deref(),
            Some("00")
        );
        let other = Regex::Epsilon.compile(&alpha("0")).unwrap();
        assert!(matches!(
            p("0").compile(&a).unwrap().equivalent(&other),
            Err(LangError::AlphabetMismatch { .. })
        ));
    }
}
