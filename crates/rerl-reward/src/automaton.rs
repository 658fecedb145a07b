//! Rewards that are languages: the [`Automaton`] a model may expose, so that acting from it is
//! an exact search instead of a scan of every trajectory.

use std::collections::{HashMap, VecDeque};

use rerl_lang::{Alphabet, Dfa};

/// A deterministic automaton over task symbols, possibly partial. A model whose reward is the
/// indicator of a language exposes one through [`RewardModel::automaton`](crate::RewardModel::automaton)
/// (RERL with one regex, [`Unanimous`](crate::Unanimous); a learned DFA of RPNI can too), and
/// [`act_automaton`](crate::act_automaton) then finds the cheapest accepted trajectory exactly.
///
/// States are `usize`s; `next` returning `None` rejects the string and every continuation (a
/// missing transition of a partial DFA, a symbol outside the alphabet).
pub trait Automaton {
    /// The start state.
    fn start(&self) -> usize;

    /// The state after `symbol` in `state`; `None` when no continuation is accepted.
    fn next(&self, state: usize, symbol: char) -> Option<usize>;

    /// True when the strings leading to `state` are accepted.
    fn is_accepting(&self, state: usize) -> bool;

    /// True when no continuation from `state` is accepted (a pruning hint: `false` is always
    /// correct, only slower).
    fn is_dead(&self, _state: usize) -> bool {
        false
    }

    /// Whether the whole of `s` is accepted.
    fn accepts(&self, s: &str) -> bool {
        let mut state = self.start();
        for c in s.chars() {
            match self.next(state, c) {
                Some(q) => state = q,
                None => return false,
            }
        }
        self.is_accepting(state)
    }
}

impl Automaton for Dfa {
    fn start(&self) -> usize {
        Dfa::start(self)
    }

    fn next(&self, state: usize, symbol: char) -> Option<usize> {
        Dfa::next(self, state, symbol)
    }

    fn is_accepting(&self, state: usize) -> bool {
        Dfa::is_accepting(self, state)
    }

    fn is_dead(&self, state: usize) -> bool {
        Dfa::is_dead(self, state)
    }
}

/// The intersection of DFAs over one alphabet: the reachable part of their product, with the
/// states from which no accepting state is reachable marked dead.
///
/// ```
/// use rerl_lang::{Alphabet, Regex};
/// use rerl_reward::{Automaton, Intersection};
/// let a = Alphabet::new("ab")?;
/// let ends_b = Regex::parse("(a|b)*b", &a)?.compile(&a)?;
/// let starts_a = Regex::parse("a(a|b)*", &a)?.compile(&a)?;
/// let both = Intersection::of(&[&ends_b, &starts_a]).expect("one alphabet");
/// assert!(both.accepts("ab") && !both.accepts("b") && !both.accepts("aba"));
/// # Ok::<(), rerl_lang::LangError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Intersection {
    alphabet: Alphabet,
    /// `table[state * alphabet.len() + symbol]`.
    table: Vec<usize>,
    accepting: Vec<bool>,
    dead: Vec<bool>,
}

impl Intersection {
    /// The intersection of `dfas`; `None` when they are none or read different alphabets.
    pub fn of(dfas: &[&Dfa]) -> Option<Intersection> {
        let alphabet = dfas.first()?.alphabet().clone();
        if dfas.iter().any(|d| d.alphabet() != &alphabet) {
            return None;
        }
        let n = alphabet.len();
        let start: Vec<usize> = dfas.iter().map(|d| d.start()).collect();
        let mut ids: HashMap<Vec<usize>, usize> = HashMap::from([(start.clone(), 0)]);
        let mut states = vec![start];
        let mut table = Vec::new();
        let mut queue = VecDeque::from([0usize]);
        while let Some(id) = queue.pop_front() {
            // States are numbered in the order they are first seen, and popped in that order, so
            // row `id` of the table is written exactly when `id` is popped.
            debug_assert_eq!(table.len(), id * n);
            for symbol in 0..n {
                let next: Vec<usize> = dfas
                    .iter()
                    .zip(&states[id])
                    .map(|(d, &q)| d.next_index(q, symbol))
                    .collect();
                let fresh = ids.len();
                let target = *ids.entry(next.clone()).or_insert(fresh);
                if target == fresh {
                    states.push(next);
                    queue.push_back(target);
                }
                table.push(target);
            }
        }
        let accepting: Vec<bool> = states
            .iter()
            .map(|s| dfas.iter().zip(s).all(|(d, &q)| d.is_accepting(q)))
            .collect();
        let edges = table
            .chunks(n.max(1))
            .enumerate()
            .flat_map(|(i, row)| row.iter().map(move |&t| (i, t)));
        let dead = dead_states(&accepting, edges);
        Some(Intersection {
            alphabet,
            table,
            accepting,
            dead,
        })
    }

    /// Number of reachable product states.
    pub fn num_states(&self) -> usize {
        self.accepting.len()
    }
}

impl Automaton for Intersection {
    fn start(&self) -> usize {
        0
    }

    fn next(&self, state: usize, symbol: char) -> Option<usize> {
        let i = self.alphabet.index_of(symbol)?;
        Some(self.table[state * self.alphabet.len() + i])
    }

    fn is_accepting(&self, state: usize) -> bool {
        self.accepting[state]
    }

    fn is_dead(&self, state: usize) -> bool {
        self.dead[state]
    }
}

/// The dead states of an automaton with `accepting.len()` states and the transitions `edges`
/// (from, to): those from which no accepting state can be reached, found backwards from the
/// accepting ones. An agent never needs to enter one.
pub fn dead_states(accepting: &[bool], edges: impl IntoIterator<Item = (usize, usize)>) -> Vec<bool> {
    let mut predecessors = vec![Vec::new(); accepting.len()];
    for (from, to) in edges {
        predecessors[to].push(from);
    }
    let mut live = accepting.to_vec();
    let mut queue: VecDeque<usize> = (0..accepting.len()).filter(|&i| accepting[i]).collect();
    while let Some(i) = queue.pop_front() {
        for &p in &predecessors[i] {
            if !live[p] {
                live[p] = true;
                queue.push_back(p);
            }
        }
    }
    live.into_iter().map(|l| !l).collect()
}
