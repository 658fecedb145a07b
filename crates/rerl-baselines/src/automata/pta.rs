//! The augmented prefix tree acceptor and the red-blue hypothesis that state merging edits.

use std::collections::VecDeque;

use rerl_reward::{Labelled, RewardError};

/// A node of the prefix tree: the string that reaches it and, when that string is a sample,
/// its label.
#[derive(Debug, Clone)]
struct Node {
    prefix: Vec<char>,
    label: Option<bool>,
}

/// The augmented prefix tree acceptor (APTA) of a labelled sample: one node per prefix of a
/// sample string, labelled accepting or rejecting where the prefix is itself a sample.
///
/// Nodes are numbered in creation order, the root `0`. The strings are inserted in order of
/// length, ties in the order given (a stable sort, as AALpy does), and each node keeps its
/// children in the order they were created: that order is the one [`MergeOrder::FirstSeen`]
/// breaks ties with.
///
/// [`MergeOrder::FirstSeen`]: super::MergeOrder::FirstSeen
#[derive(Debug, Clone)]
pub(crate) struct Tree {
    nodes: Vec<Node>,
    children: Vec<Vec<(char, usize)>>,
}

impl Tree {
    /// The tree of `data`; a string labelled both ways is an error naming it.
    pub(crate) fn build(model: &str, data: &[Labelled]) -> Result<Tree, RewardError> {
        if data.is_empty() {
            return Err(RewardError::fit(model, "no training data"));
        }
        let mut order: Vec<&Labelled> = data.iter().collect();
        order.sort_by_key(|l| l.trajectory.chars().count());
        let mut tree = Tree {
            nodes: vec![Node {
                prefix: Vec::new(),
                label: None,
            }],
            children: vec![Vec::new()],
        };
        for sample in order {
            let mut at = 0;
            for symbol in sample.trajectory.chars() {
                at = match tree.child(at, symbol) {
                    Some(next) => next,
                    None => tree.add_child(at, symbol),
                };
            }
            match tree.nodes[at].label {
                None => tree.nodes[at].label = Some(sample.label),
                Some(label) if label != sample.label => {
                    return Err(RewardError::fit(
                        model,
                        format!(
                            "trajectory {:?} is labelled both positive and negative",
                            sample.trajectory
                        ),
                    ))
                }
                Some(_) => {}
            }
        }
        Ok(tree)
    }

    fn child(&self, node: usize, symbol: char) -> Option<usize> {
        find(&self.children[node], symbol)
    }

    fn add_child(&mut self, node: usize, symbol: char) -> usize {
        let id = self.nodes.len();
        let mut prefix = self.nodes[node].prefix.clone();
        prefix.push(symbol);
        self.nodes.push(Node { prefix, label: None });
        self.children.push(Vec::new());
        self.children[node].push((symbol, id));
        id
    }

    /// The number of nodes.
    pub(crate) fn len(&self) -> usize {
        self.nodes.len()
    }

    /// The string that reaches `node` in the tree.
    pub(crate) fn prefix(&self, node: usize) -> &[char] {
        &self.nodes[node].prefix
    }
}

/// Length-lexicographic order: shorter first, then symbol by symbol.
pub(crate) fn shortlex(a: &[char], b: &[char]) -> std::cmp::Ordering {
    a.len().cmp(&b.len()).then_with(|| a.cmp(b))
}

fn find(children: &[(char, usize)], symbol: char) -> Option<usize> {
    children.iter().find(|(s, _)| *s == symbol).map(|&(_, n)| n)
}

/// A blue state: a tree node that is not red but is the target of a red state's transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Blue {
    /// The tree node.
    pub(crate) node: usize,
    /// The red state whose transition leads to it.
    pub(crate) parent: usize,
    /// The symbol of that transition.
    pub(crate) symbol: char,
}

/// The automaton being learned, in red-blue form.
///
/// States are tree nodes: a red state is final, a blue state is the target of a red state's
/// transition and the root of a tree of states hanging off the red part (each with one incoming
/// transition), and every other node either was merged away or lies in such a tree. A fold can
/// graft tree nodes under a blue tree, so a blue tree need not be a subtree of the prefix tree. A merge redirects the transition into the blue state to the red state and then
/// *folds* the blue subtree into the automaton (de la Higuera's RPNI-MERGE and RPNI-FOLD):
/// pairs (state, tree node) are taken breadth first; the tree node's label, if any, goes to the
/// state (a clash of labels makes the merge incompatible); each child of the tree node is folded
/// into the state's child on the same symbol, or becomes that child when there is none (appended
/// after the state's existing transitions). The result of a merge does not depend on the order
/// of the pairs; the order of the appended transitions does, and it is breadth first here, as in
/// AALpy.
#[derive(Debug, Clone)]
pub(crate) struct Hypothesis<'t> {
    tree: &'t Tree,
    label: Vec<Option<bool>>,
    children: Vec<Vec<(char, usize)>>,
    /// For each state, the tree node whose string is the length-lexicographically least of all
    /// the nodes merged into it.
    least: Vec<usize>,
    red: Vec<usize>,
    is_red: Vec<bool>,
}

/// A compatible merge, worked out but not yet made.
#[derive(Debug, Clone)]
pub(crate) struct Merge {
    /// The number of times a labelled tree node was folded into a state that already carried the
    /// same label: the evidence of EDSM (Lang et al. 1998).
    pub(crate) evidence: usize,
    label: Vec<Option<bool>>,
    children: Vec<Vec<(char, usize)>>,
    least: Vec<usize>,
}

impl<'t> Hypothesis<'t> {
    /// The prefix tree itself, with its root red.
    pub(crate) fn new(tree: &'t Tree) -> Self {
        let mut is_red = vec![false; tree.len()];
        is_red[0] = true;
        Hypothesis {
            tree,
            label: tree.nodes.iter().map(|n| n.label).collect(),
            children: tree.children.clone(),
            least: (0..tree.len()).collect(),
            red: vec![0],
            is_red,
        }
    }

    /// The red states, in the order they were promoted (the root first).
    pub(crate) fn red(&self) -> &[usize] {
        &self.red
    }

    /// The blue states, in the order of the red states and then of their transitions.
    pub(crate) fn blue(&self) -> Vec<Blue> {
        let mut blue = Vec::new();
        for &r in &self.red {
            for &(symbol, node) in &self.children[r] {
                if !self.is_red[node] {
                    blue.push(Blue {
                        node,
                        parent: r,
                        symbol,
                    });
                }
            }
        }
        blue
    }

    /// The string that reaches `node` in the prefix tree.
    pub(crate) fn prefix(&self, node: usize) -> &[char] {
        self.tree.prefix(node)
    }

    /// The length-lexicographically least string of the tree nodes merged into `state`.
    pub(crate) fn least_member(&self, state: usize) -> &[char] {
        self.tree.prefix(self.least[state])
    }

    /// Makes a blue state red.
    pub(crate) fn promote(&mut self, blue: Blue) {
        self.is_red[blue.node] = true;
        self.red.push(blue.node);
    }

    /// The merge of `blue` into `red`, or `None` when it would make a state both accepting and
    /// rejecting.
    pub(crate) fn try_merge(&self, red: usize, blue: Blue) -> Option<Merge> {
        let mut label = self.label.clone();
        let mut children = self.children.clone();
        let mut least = self.least.clone();
        let edge = children[blue.parent]
            .iter_mut()
            .find(|(s, _)| *s == blue.symbol)
            .expect("a blue state is the target of its parent's transition");
        edge.1 = red;
        let mut evidence = 0;
        let mut pairs = VecDeque::from([(red, blue.node)]);
        while let Some((state, node)) = pairs.pop_front() {
            match (label[state], label[node]) {
                (Some(a), Some(b)) if a != b => return None,
                (Some(_), Some(_)) => evidence += 1,
                (None, Some(b)) => label[state] = Some(b),
                (_, None) => {}
            }
            if shortlex(self.tree.prefix(least[node]), self.tree.prefix(least[state])).is_lt() {
                least[state] = least[node];
            }
            // `node` lies in the blue tree, which this fold reads but never edits (it edits the
            // states the tree lands on), so its transitions are those before the merge.
            for &(symbol, child) in &self.children[node] {
                match find(&children[state], symbol) {
                    Some(next) => pairs.push_back((next, child)),
                    None => children[state].push((symbol, child)),
                }
            }
        }
        Some(Merge {
            evidence,
            label,
            children,
            least,
        })
    }

    /// Makes a merge found by [`Hypothesis::try_merge`] on this hypothesis.
    pub(crate) fn commit(&mut self, merge: Merge) {
        self.label = merge.label;
        self.children = merge.children;
        self.least = merge.least;
    }

    /// The label of state `node`, `None` when no sample string ends there.
    pub(crate) fn label(&self, node: usize) -> Option<bool> {
        self.label[node]
    }

    /// The transitions of state `node`, in creation order.
    pub(crate) fn transitions(&self, node: usize) -> &[(char, usize)] {
        &self.children[node]
    }
}
