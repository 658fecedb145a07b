//! A model's automaton copied into a table, with the states from which nothing is accepted
//! marked dead.

use std::collections::{HashMap, VecDeque};

use crate::automaton::{dead_states, Automaton};
use rerl_lang::Alphabet;

/// The reachable part of an [`Automaton`] over an alphabet, as a table. Acting
/// ([`act_automaton`](crate::act_automaton)) prunes the dead states ([`Automaton::is_dead`]),
/// which some automata do not report (a DFA learned by state merging keeps rejecting states with
/// transitions): without the hint, where such an automaton accepts nothing feasible the search
/// walks every feasible trajectory of the environment. The hint changes what is explored, never
/// what is found.
///
/// ```
/// use rerl_lang::{Alphabet, Regex};
/// use rerl_reward::{Automaton, Table};
/// let alphabet = Alphabet::new("ab")?;
/// let dfa = Regex::parse("a(a|b)*b", &alphabet)?.compile(&alphabet)?;
/// let table = Table::of(&dfa, &alphabet);
/// let after_b = table.next(table.start(), 'b').unwrap();
/// assert!(table.is_dead(after_b)); // nothing is accepted after a leading b
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Table {
    symbols: Vec<char>,
    /// `next[state * symbols.len() + symbol]`.
    next: Vec<Option<usize>>,
    accepting: Vec<bool>,
    dead: Vec<bool>,
}

impl Table {
    /// The states of `automaton` reachable over `alphabet`, numbered in breadth-first order.
    pub fn of(automaton: &dyn Automaton, alphabet: &Alphabet) -> Table {
        let symbols = alphabet.symbols().to_vec();
        let start = automaton.start();
        let mut ids = HashMap::from([(start, 0usize)]);
        let mut states = vec![start];
        let mut next = Vec::new();
        let mut queue = VecDeque::from([0usize]);
        while let Some(id) = queue.pop_front() {
            // Ids are given and popped in the same order, so row `id` is written now.
            debug_assert_eq!(next.len(), id * symbols.len());
            for &c in &symbols {
                let target = automaton.next(states[id], c).map(|q| {
                    let fresh = ids.len();
                    let id = *ids.entry(q).or_insert(fresh);
                    if id == fresh {
                        states.push(q);
                        queue.push_back(id);
                    }
                    id
                });
                next.push(target);
            }
        }
        let accepting: Vec<bool> = states.iter().map(|&q| automaton.is_accepting(q)).collect();
        let edges = next
            .chunks(symbols.len().max(1))
            .enumerate()
            .flat_map(|(i, row)| row.iter().flatten().map(move |&t| (i, t)));
        let dead = dead_states(&accepting, edges);
        Table {
            symbols,
            next,
            accepting,
            dead,
        }
    }
}

impl Automaton for Table {
    fn start(&self) -> usize {
        0
    }

    fn next(&self, state: usize, symbol: char) -> Option<usize> {
        let i = self.symbols.iter().position(|&c| c == symbol)?;
        self.next[state * self.symbols.len() + i]
    }

    fn is_accepting(&self, state: usize) -> bool {
        self.accepting[state]
    }

    fn is_dead(&self, state: usize) -> bool {
        self.dead[state]
    }
}

#[cfg(test)]
mod tests {
    use rerl_lang::Regex;

    use super::*;

    #[test]
    fn the_table_accepts_what_the_automaton_does_and_marks_the_dead_states() {
        let alphabet = Alphabet::new("ab").unwrap();
        let dfa = Regex::parse("a(a|b)*b", &alphabet)
            .unwrap()
            .compile(&alphabet)
            .unwrap();
        let table = Table::of(&dfa, &alphabet);
        for s in rerl_lang::strings_up_to(alphabet.symbols(), 5) {
            assert_eq!(table.accepts(&s), dfa.accepts(&s), "{s:?}");
        }
        // After a leading b nothing is accepted.
        let after_b = table.next(table.start(), 'b').unwrap();
        assert!(table.is_dead(after_b) && !table.is_dead(table.start()));
        assert_eq!(table.next(table.start(), 'c'), None);
    }
}
