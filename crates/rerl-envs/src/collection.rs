//! Featured object collection (section 3.1, appendix B.2): objects known only by three features.
//!
//! Each object is a size (`0` large, `1` small), a colour (`0` red, `1` blue) and a shape (`B`
//! ball, `C` cube), written as a 3-character code such as `01C` (a large blue cube). An
//! environment holds 5 objects drawn uniformly from the 8 kinds, with replacement. A trajectory is
//! a non-empty sequence of distinct objects (each picked up at most once), written as the
//! concatenation of their codes; two objects of one kind give the same code, so trajectories are
//! distinct *strings* (appendix B.4: five copies of one object give exactly five trajectories).
//! [`CollectionOptions`] offers the other reading (every visiting order of the object instances,
//! a string counted once per order) and other numbers of objects.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_lang::Alphabet;
use serde::{Deserialize, Serialize};

use crate::bounded::{
    count_bounded, count_instance_orders, enumerate_bounded, for_each_bounded, instance_orders,
};
use crate::error::EnvError;
use crate::grid::{Features, Grid, ObjectKind};
use crate::gridworld::GridWorld;

/// Objects in a sampled environment (appendix B.2).
pub const OBJECTS: usize = 5;

/// What the trajectories of a collection environment are.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryRule {
    /// Each distinct string of distinct objects once (NOTES.md section 3, and appendix B.4's
    /// check: five copies of one object give exactly five trajectories). The default, and what
    /// the committed experiment records used.
    #[default]
    DistinctStrings,
    /// Every visiting order of the object instances: a string is listed once per order of
    /// instances that writes it (two `01C`s picked in either order give `01C01C` twice), so
    /// rankings and demonstration sampling weigh strings by their multiplicity.
    Orderings,
}

/// The choices a reader of section 3.1 can make about the collection world; `Default` is what
/// this crate always did (and the committed experiment records used).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CollectionOptions {
    /// Objects drawn per sampled environment ([`OBJECTS`], appendix B.2); at least 1.
    pub objects: usize,
    /// What a trajectory is ([`TrajectoryRule::DistinctStrings`]).
    pub trajectories: TrajectoryRule,
}

impl Default for CollectionOptions {
    fn default() -> Self {
        CollectionOptions {
            objects: OBJECTS,
            trajectories: TrajectoryRule::DistinctStrings,
        }
    }
}

/// A featured object collection environment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Collection {
    items: Vec<Features>,
    rule: TrajectoryRule,
    grid: Grid,
}

impl Collection {
    /// The environment of `seed`: [`OBJECTS`] kinds drawn uniformly with replacement from the
    /// eight, then a random layout.
    ///
    /// ```
    /// use rerl_envs::{Collection, GridWorld};
    /// let env = Collection::sample(1)?;
    /// assert_eq!(env.items().len(), 5);
    /// assert!(env.trajectories().iter().all(|t| t.len() % 3 == 0));
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn sample(seed: u64) -> Result<Collection, EnvError> {
        Collection::sample_with(seed, &CollectionOptions::default())
    }

    /// The environment of `seed` under `options`: `options.objects` kinds drawn uniformly with
    /// replacement, then a random layout (with the default options, [`Collection::sample`]).
    ///
    /// ```
    /// use rerl_envs::{Collection, CollectionOptions, GridWorld, TrajectoryRule};
    /// let orders = CollectionOptions { objects: 3, trajectories: TrajectoryRule::Orderings };
    /// let env = Collection::sample_with(1, &orders)?;
    /// assert_eq!(env.items().len(), 3);
    /// assert_eq!(env.trajectories().len(), 3 + 6 + 6); // every order of distinct instances
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn sample_with(seed: u64, options: &CollectionOptions) -> Result<Collection, EnvError> {
        if options.objects == 0 {
            return Err(EnvError::BadOption {
                option: "collection.objects".into(),
                reason: "an environment holds at least one object".into(),
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let items: Vec<Features> = (0..options.objects)
            .map(|_| Features::ALL[rng.random_range(0..Features::ALL.len())])
            .collect();
        Ok(Collection::layout(items, &mut rng)?.with_rule(options.trajectories))
    }

    /// An environment holding the objects `codes` (any number, each a code like `01C`) at the
    /// random layout of `seed`.
    ///
    /// ```
    /// use rerl_envs::{Collection, GridWorld};
    /// let env = Collection::with_objects(&["01C"; 5], 0)?;
    /// assert_eq!(env.trajectories().len(), 5);
    /// assert!(Collection::with_objects(&["01C", "2XB"], 0).is_err());
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn with_objects<S: AsRef<str>>(codes: &[S], seed: u64) -> Result<Collection, EnvError> {
        let items = codes
            .iter()
            .map(|c| Features::parse(c.as_ref()))
            .collect::<Result<Vec<_>, _>>()?;
        Collection::layout(items, &mut ChaCha8Rng::seed_from_u64(seed))
    }

    /// Reads a comma-separated list of codes, `01C,01C,10B`.
    pub fn parse_objects(text: &str) -> Result<Vec<Features>, EnvError> {
        text.split(',').map(|t| Features::parse(t.trim())).collect()
    }

    /// An environment on a given grid of featured objects.
    ///
    /// Every object must be reachable ([`Grid::check_reachable`]), so that every enumerated
    /// trajectory has a route.
    pub fn from_grid(grid: Grid) -> Result<Collection, EnvError> {
        grid.check_reachable()?;
        let items = grid
            .objects()
            .iter()
            .map(|o| match o.kind {
                ObjectKind::Item(f) => Ok(f),
                other => Err(EnvError::BadObjectCode {
                    code: other.code(),
                    reason: "a collection grid holds only featured objects",
                }),
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Collection {
            items,
            rule: TrajectoryRule::default(),
            grid,
        })
    }

    fn layout(items: Vec<Features>, rng: &mut ChaCha8Rng) -> Result<Collection, EnvError> {
        let kinds: Vec<ObjectKind> = items.iter().map(|&f| ObjectKind::Item(f)).collect();
        Ok(Collection {
            grid: Grid::random(&kinds, rng)?,
            rule: TrajectoryRule::default(),
            items,
        })
    }

    /// The same environment with trajectories defined by `rule` (same objects, same layout).
    pub fn with_rule(mut self, rule: TrajectoryRule) -> Collection {
        self.rule = rule;
        self
    }

    /// What a trajectory is in this environment.
    pub fn rule(&self) -> TrajectoryRule {
        self.rule
    }

    /// The objects' features, in object-index order.
    pub fn items(&self) -> &[Features] {
        &self.items
    }

    /// The distinct kinds present, in code order, with their multiplicities.
    pub fn multiset(&self) -> Vec<(Features, usize)> {
        let mut out: Vec<(Features, usize)> = Vec::new();
        for &f in Features::ALL.iter() {
            let n = self.items.iter().filter(|&&i| i == f).count();
            if n > 0 {
                out.push((f, n));
            }
        }
        out
    }
}

impl GridWorld for Collection {
    fn alphabet(&self) -> Alphabet {
        collection_alphabet()
    }

    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn tokens(&self, trajectory: &str) -> Result<Vec<ObjectKind>, EnvError> {
        let fail = |position, reason| EnvError::not_a_trajectory(trajectory, position, reason);
        let chars: Vec<char> = trajectory.chars().collect();
        if chars.is_empty() {
            return Err(fail(0, "a trajectory is not empty".into()));
        }
        if chars.len() % 3 != 0 {
            return Err(fail(
                chars.len() - chars.len() % 3,
                "a trajectory is a concatenation of 3-character object codes".into(),
            ));
        }
        let multiset = self.multiset();
        let mut used = vec![0usize; multiset.len()];
        let mut out = Vec::with_capacity(chars.len() / 3);
        for (n, chunk) in chars.chunks(3).enumerate() {
            let code: String = chunk.iter().collect();
            let f = Features::parse(&code).map_err(|e| fail(3 * n, e.to_string()))?;
            let Some(slot) = multiset.iter().position(|&(g, _)| g == f) else {
                return Err(fail(3 * n, format!("no {code} in this environment")));
            };
            used[slot] += 1;
            if used[slot] > multiset[slot].1 {
                let reason = format!("the environment holds {} {code}", multiset[slot].1);
                return Err(fail(3 * n, reason));
            }
            out.push(ObjectKind::Item(f));
        }
        Ok(out)
    }

    /// Every distinct string of distinct objects, fewest objects first, then in code order;
    /// under [`TrajectoryRule::Orderings`] each string is repeated (consecutively) once per
    /// order of object instances that writes it.
    fn trajectories(&self) -> Vec<String> {
        let multiset = self.multiset();
        let codes: Vec<String> = multiset.iter().map(|(f, _)| f.code()).collect();
        let caps: Vec<usize> = multiset.iter().map(|&(_, n)| n).collect();
        match self.rule {
            TrajectoryRule::DistinctStrings => enumerate_bounded(&codes, &caps),
            TrajectoryRule::Orderings => {
                let mut out = Vec::new();
                for_each_bounded(&caps, |sequence, used| {
                    let s: String = sequence.iter().map(|&i| codes[i].as_str()).collect();
                    let copies = instance_orders(&caps, used);
                    out.extend(std::iter::repeat_n(s, copies as usize));
                });
                out
            }
        }
    }

    fn trajectory_count(&self) -> u128 {
        let caps: Vec<usize> = self.multiset().iter().map(|&(_, n)| n).collect();
        match self.rule {
            TrajectoryRule::DistinctStrings => count_bounded(&caps),
            TrajectoryRule::Orderings => count_instance_orders(&caps),
        }
    }
}

/// The collection alphabet `01BC`.
pub fn collection_alphabet() -> Alphabet {
    Alphabet::new("01BC").expect("0, 1, B, C are valid distinct task symbols")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_copies_give_five_trajectories() {
        let env = Collection::with_objects(&["01C"; 5], 4).unwrap();
        let expected: Vec<String> = (1..=5).map(|n| "01C".repeat(n)).collect();
        assert_eq!(env.trajectories(), expected);
    }

    #[test]
    fn five_distinct_give_all_orderings() {
        // Sum over k of 5!/(5-k)! = 5 + 20 + 60 + 120 + 120.
        let env = Collection::with_objects(&["00B", "01B", "10C", "11B", "11C"], 2).unwrap();
        assert_eq!(env.trajectories().len(), 325);
        // Two pairs and one single: sequences over {a:2, b:2, c:1}, counted by the multinomial
        // formula: 3 + 8 + 18 + 30 + 30 = 89 (checked with the crafting test's Python `cnt`).
        let env = Collection::with_objects(&["00B", "00B", "10C", "10C", "11C"], 2).unwrap();
        assert_eq!(env.trajectories().len(), 89);
        assert_eq!(env.trajectory_count(), 89);
    }

    #[test]
    fn orderings_count_instances() {
        let env = Collection::with_objects(&["01C", "01C", "10B"], 0).unwrap();
        let distinct = env.trajectories();
        let orders = env.clone().with_rule(TrajectoryRule::Orderings);
        let t = orders.trajectories();
        // 3 objects: 3 + 6 + 6 orders of distinct instances.
        assert_eq!(t.len(), 15);
        assert_eq!(orders.trajectory_count(), 15);
        assert_eq!(t.iter().filter(|s| *s == "01C01C").count(), 2);
        assert_eq!(t.iter().filter(|s| *s == "01C10B01C").count(), 2);
        assert_eq!(t.iter().filter(|s| *s == "10B").count(), 1);
        let mut once = t.clone();
        once.dedup();
        assert_eq!(once, distinct, "the distinct strings, in the same order");
        let five = Collection::with_objects(&["01C"; 5], 4)
            .unwrap()
            .with_rule(TrajectoryRule::Orderings);
        assert_eq!(five.trajectories().len(), 325);
    }

    #[test]
    fn options_set_the_number_of_objects() {
        let o = |objects| CollectionOptions {
            objects,
            ..CollectionOptions::default()
        };
        assert_eq!(
            Collection::sample_with(3, &o(OBJECTS)).unwrap(),
            Collection::sample(3).unwrap()
        );
        assert_eq!(Collection::sample_with(3, &o(8)).unwrap().items().len(), 8);
        assert!(matches!(
            Collection::sample_with(3, &o(0)),
            Err(EnvError::BadOption { ref option, .. }) if option == "collection.objects"
        ));
        let json: CollectionOptions = serde_json::from_str(r#"{"trajectories": "orderings"}"#).unwrap();
        assert_eq!(
            json,
            CollectionOptions {
                trajectories: TrajectoryRule::Orderings,
                ..o(OBJECTS)
            }
        );
        assert!(serde_json::from_str::<CollectionOptions>(r#"{"object": 3}"#).is_err());
    }

    #[test]
    fn feasibility_respects_multiplicity() {
        let env = Collection::with_objects(&["01C", "01C", "10B"], 0).unwrap();
        assert!(env.is_feasible("01C10B01C"));
        assert!(!env.is_feasible("10B10B"));
        assert!(!env.is_feasible("11C"));
        assert!(!env.is_feasible("01"));
        assert!(!env.is_feasible(""));
        match env.tokens("01C2XB") {
            Err(EnvError::NotATrajectory { position, .. }) => assert_eq!(position, 3),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn sample_is_seeded() {
        assert_eq!(Collection::sample(9).unwrap(), Collection::sample(9).unwrap());
        let distinct: std::collections::HashSet<Vec<Features>> = (0..20)
            .map(|s| Collection::sample(s).unwrap().items().to_vec())
            .collect();
        assert!(distinct.len() > 15);
    }

    #[test]
    fn from_grid_rejects_walled_in_objects() {
        use crate::grid::{AgentState, Direction, Object, Position};
        let item = |code, x, y| Object {
            kind: ObjectKind::Item(Features::parse(code).unwrap()),
            pos: Position::new(x, y),
        };
        let objects = vec![item("01C", 1, 1), item("10B", 2, 1), item("10B", 1, 2)];
        let agent = AgentState {
            pos: Position::new(8, 8),
            dir: Direction::Up,
        };
        let grid = Grid::new(objects, agent).unwrap();
        assert!(matches!(
            Collection::from_grid(grid),
            Err(EnvError::WalledIn { x: 1, y: 1, .. })
        ));
        let env = Collection::sample(4).unwrap();
        assert_eq!(Collection::from_grid(env.grid().clone()).unwrap(), env);
    }

    #[test]
    fn parse_objects_names_the_bad_token() {
        match Collection::parse_objects("01C, 0C1 ,10B") {
            Err(EnvError::BadObjectCode { code, .. }) => assert_eq!(code, "0C1"),
            other => panic!("{other:?}"),
        }
        assert_eq!(Collection::parse_objects("01C,10B").unwrap().len(), 2);
    }
}
