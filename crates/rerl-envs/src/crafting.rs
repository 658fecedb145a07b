//! The crafting world (section 3.1, appendix B.2): wood `W`, iron `I`, gems `G` and one station `S`.
//!
//! An environment has one station and one or two of each material, with equal probability, at
//! distinct random cells of the 17 x 17 grid. A trajectory is the sequence of objects the agent
//! interacts with (NOTES.md section 3). Wood, iron and gems disappear when picked up, so each
//! appears in a trajectory at most as often as the environment holds it; the station stays and is
//! used again and again, up to [`Crafting::station_visits`] times (2 by default: tasks c1 and c4
//! need two visits).
//!
//! Two consecutive station visits (`SS`) count: the agent toggles the station, and toggles it
//! again (or turns away and comes back); nothing in the dynamics merges them, and a demonstrator
//! can do it. By default gems need no tool: the paper's crafting story (a tool before gems) is
//! read as the *intent* of some tasks (c3, c5), not a rule of the world, and tasks such as c2
//! (`(W|I)G*(W|S)`) accept gems before the station. [`GemRule`] makes the other readings of
//! section 3.1 available: a gem only after a tool was crafted.

use std::collections::HashMap;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_lang::Alphabet;
use serde::{Deserialize, Serialize};

use crate::bounded::{count_bounded, enumerate_bounded};
use crate::error::EnvError;
use crate::grid::{Grid, ObjectKind};
use crate::gridworld::GridWorld;

/// Station visits allowed in a trajectory unless configured otherwise.
pub const DEFAULT_STATION_VISITS: usize = 2;

/// When a gem may be collected. Section 3.1: "To collect any gem (G), the agent needs to craft
/// either a hammer or a pickaxe as the tool. [...] If there are wood (W) and iron (I), the agent
/// can make a pickaxe. If there are only irons, the agent makes a hammer. The agent collects the
/// raw materials (wood or iron), goes to the crafting station (S) to make the tool, and then
/// collects the gems." Figure 1's intent `(WI|II)SGG*` spells the two recipes out.
///
/// A tool is crafted at a station visit when the materials collected before it make one;
/// materials are not used up by crafting (once a tool exists, every later gem may be taken).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GemRule {
    /// Gems may be collected at any time: the tool story is the intent of tasks c3 and c5, not
    /// a rule of the world. The default, and what the committed experiment records used.
    #[default]
    Anytime,
    /// A gem only after a tool: a station visit after collecting wood and iron (a pickaxe) or
    /// two irons (a hammer), the recipes of Figure 1.
    AfterTool,
    /// A gem only after a station visit after collecting at least one iron ("if there are only
    /// irons, the agent makes a hammer", read as: iron alone makes a hammer).
    AfterIron,
}

impl GemRule {
    /// True when a station visit with `wood` and `iron` collected before it crafts a tool.
    pub fn crafts(self, wood: usize, iron: usize) -> bool {
        match self {
            GemRule::Anytime => true,
            GemRule::AfterTool => (wood >= 1 && iron >= 1) || iron >= 2,
            GemRule::AfterIron => iron >= 1,
        }
    }

    /// Why a gem before a tool is refused, for error messages.
    fn requirement(self) -> &'static str {
        match self {
            GemRule::Anytime => "",
            GemRule::AfterTool => "a gem needs a tool first: wood and iron, or two irons, then the station",
            GemRule::AfterIron => "a gem needs a tool first: an iron, then the station",
        }
    }
}

/// The choices a reader of section 3.1 can make about the crafting world; `Default` is what
/// this crate always did (and the committed experiment records used).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CraftingOptions {
    /// Most station visits in one trajectory ([`DEFAULT_STATION_VISITS`]).
    pub station_visits: usize,
    /// When gems may be collected ([`GemRule::Anytime`]).
    pub gems: GemRule,
}

impl Default for CraftingOptions {
    fn default() -> Self {
        CraftingOptions {
            station_visits: DEFAULT_STATION_VISITS,
            gems: GemRule::Anytime,
        }
    }
}

/// The crafting symbols, in alphabet order.
const SYMBOLS: [(char, ObjectKind); 4] = [
    ('W', ObjectKind::Wood),
    ('I', ObjectKind::Iron),
    ('S', ObjectKind::Station),
    ('G', ObjectKind::Gem),
];

/// Object counts of a crafting environment (the station is always one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Counts {
    /// Pieces of wood.
    pub wood: usize,
    /// Pieces of iron.
    pub iron: usize,
    /// Gems.
    pub gem: usize,
}

impl Counts {
    /// Reads `W=2,I=1,G=2` (each of `W`, `I`, `G` exactly once, any order, counts 0 to 9).
    ///
    /// ```
    /// let c = rerl_envs::Counts::parse("G=2,W=1,I=2")?;
    /// assert_eq!((c.wood, c.iron, c.gem), (1, 2, 2));
    /// assert!(rerl_envs::Counts::parse("W=2,I=x,G=1").is_err());
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn parse(text: &str) -> Result<Counts, EnvError> {
        let mut slots: [Option<usize>; 3] = [None; 3];
        for token in text.split(',').map(str::trim) {
            let bad = |reason: &str| EnvError::BadCount {
                token: token.to_string(),
                reason: reason.to_string(),
            };
            let (name, value) = token
                .split_once('=')
                .ok_or_else(|| bad("expected NAME=COUNT, as in W=2"))?;
            let slot = match name.trim() {
                "W" => 0,
                "I" => 1,
                "G" => 2,
                _ => return Err(bad("the name is one of W, I, G")),
            };
            let n: usize = value
                .trim()
                .parse()
                .map_err(|_| bad("the count is a whole number"))?;
            if n > 9 {
                return Err(bad("the count is at most 9"));
            }
            if slots[slot].replace(n).is_some() {
                return Err(bad("this name is given twice"));
            }
        }
        let missing = ["W", "I", "G"];
        match slots {
            [Some(wood), Some(iron), Some(gem)] => Ok(Counts { wood, iron, gem }),
            _ => {
                let i = slots.iter().position(Option::is_none).unwrap_or(0);
                Err(EnvError::BadCount {
                    token: missing[i].to_string(),
                    reason: format!("no count given for {} in {text:?}", missing[i]),
                })
            }
        }
    }
}

impl std::fmt::Display for Counts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "W={},I={},G={}", self.wood, self.iron, self.gem)
    }
}

/// A crafting environment: the counts, the world's options and the layout.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Crafting {
    counts: Counts,
    options: CraftingOptions,
    grid: Grid,
}

impl Crafting {
    /// The environment of `seed`, as appendix B.2 samples it: wood, iron and gem counts each 1 or
    /// 2 with equal probability, then a random layout.
    ///
    /// ```
    /// use rerl_envs::{Crafting, GridWorld};
    /// let env = Crafting::sample(3)?;
    /// assert_eq!(env, Crafting::sample(3)?);
    /// let t = env.trajectories();
    /// assert!(t.iter().all(|s| env.is_feasible(s)));
    /// assert!(env.route(&t[t.len() - 1]).is_ok());
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn sample(seed: u64) -> Result<Crafting, EnvError> {
        Crafting::sample_with(seed, &CraftingOptions::default())
    }

    /// The environment of `seed` (the same counts and layout as [`Crafting::sample`]) with the
    /// given options.
    ///
    /// ```
    /// use rerl_envs::{Crafting, CraftingOptions, GemRule, GridWorld};
    /// let options = CraftingOptions { gems: GemRule::AfterTool, ..CraftingOptions::default() };
    /// let env = Crafting::sample_with(3, &options)?;
    /// assert_eq!(env.grid(), Crafting::sample(3)?.grid());
    /// assert!(!env.is_feasible("G") && env.trajectories().iter().all(|t| !t.starts_with('G')));
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn sample_with(seed: u64, options: &CraftingOptions) -> Result<Crafting, EnvError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let counts = Counts {
            wood: rng.random_range(1..=2),
            iron: rng.random_range(1..=2),
            gem: rng.random_range(1..=2),
        };
        Ok(Crafting::layout(counts, &mut rng)?.with_options(*options))
    }

    /// An environment with fixed counts and the random layout of `seed`.
    pub fn with_counts(wood: usize, iron: usize, gem: usize, seed: u64) -> Result<Crafting, EnvError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        Crafting::layout(Counts { wood, iron, gem }, &mut rng)
    }

    /// An environment on a given grid (one station, any wood, iron and gems; no featured objects).
    ///
    /// Every object must be reachable ([`Grid::check_reachable`]), so that every enumerated
    /// trajectory has a route.
    pub fn from_grid(grid: Grid) -> Result<Crafting, EnvError> {
        grid.check_reachable()?;
        let mut counts = Counts {
            wood: 0,
            iron: 0,
            gem: 0,
        };
        let mut stations = 0;
        for o in grid.objects() {
            match o.kind {
                ObjectKind::Wood => counts.wood += 1,
                ObjectKind::Iron => counts.iron += 1,
                ObjectKind::Gem => counts.gem += 1,
                ObjectKind::Station => stations += 1,
                ObjectKind::Item(f) => {
                    return Err(EnvError::BadObjectCode {
                        code: f.code(),
                        reason: "a crafting grid holds only W, I, S, G",
                    })
                }
            }
        }
        if stations != 1 {
            return Err(EnvError::BadCount {
                token: format!("S={stations}"),
                reason: "a crafting grid has exactly one station".into(),
            });
        }
        Ok(Crafting {
            counts,
            options: CraftingOptions::default(),
            grid,
        })
    }

    fn layout(counts: Counts, rng: &mut ChaCha8Rng) -> Result<Crafting, EnvError> {
        let mut kinds = vec![ObjectKind::Station];
        kinds.extend(std::iter::repeat_n(ObjectKind::Wood, counts.wood));
        kinds.extend(std::iter::repeat_n(ObjectKind::Iron, counts.iron));
        kinds.extend(std::iter::repeat_n(ObjectKind::Gem, counts.gem));
        Ok(Crafting {
            counts,
            options: CraftingOptions::default(),
            grid: Grid::random(&kinds, rng)?,
        })
    }

    /// The same environment with at most `visits` station visits per trajectory.
    pub fn with_station_visits(mut self, visits: usize) -> Crafting {
        self.options.station_visits = visits;
        self
    }

    /// The same environment under other options (same counts, same layout).
    pub fn with_options(mut self, options: CraftingOptions) -> Crafting {
        self.options = options;
        self
    }

    /// The world's options.
    pub fn options(&self) -> CraftingOptions {
        self.options
    }

    /// The object counts.
    pub fn counts(&self) -> Counts {
        self.counts
    }

    /// Most station visits in one trajectory.
    pub fn station_visits(&self) -> usize {
        self.options.station_visits
    }

    /// How often each symbol of `W I S G` may appear.
    fn caps(&self) -> [usize; 4] {
        [
            self.counts.wood,
            self.counts.iron,
            self.options.station_visits,
            self.counts.gem,
        ]
    }

    /// The number of trajectories under a gem rule other than [`GemRule::Anytime`]: sequences
    /// counted from each state `(W, I, S, G used; tool made)` by memoised recursion. Saturates.
    fn count_with_tools(&self) -> u128 {
        fn extensions(
            caps: &[usize; 4],
            rule: GemRule,
            state: ([usize; 4], bool),
            memo: &mut HashMap<([usize; 4], bool), u128>,
        ) -> u128 {
            if let Some(&n) = memo.get(&state) {
                return n;
            }
            let (used, tool) = state;
            let mut total: u128 = 0;
            for slot in 0..4 {
                if used[slot] == caps[slot] || (slot == GEM && !tool) {
                    continue;
                }
                let mut next = used;
                next[slot] += 1;
                let tool = tool || (slot == STATION && rule.crafts(used[WOOD], used[IRON]));
                let more = extensions(caps, rule, (next, tool), memo);
                total = total.saturating_add(1).saturating_add(more);
            }
            memo.insert(state, total);
            total
        }
        extensions(
            &self.caps(),
            self.options.gems,
            ([0; 4], false),
            &mut HashMap::new(),
        )
    }
}

/// Slots of [`SYMBOLS`].
const WOOD: usize = 0;
const IRON: usize = 1;
const STATION: usize = 2;
const GEM: usize = 3;

impl GridWorld for Crafting {
    fn alphabet(&self) -> Alphabet {
        crafting_alphabet()
    }

    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn tokens(&self, trajectory: &str) -> Result<Vec<ObjectKind>, EnvError> {
        let fail = |position, reason| EnvError::not_a_trajectory(trajectory, position, reason);
        if trajectory.is_empty() {
            return Err(fail(0, "a trajectory is not empty".into()));
        }
        let caps = self.caps();
        let rule = self.options.gems;
        let mut used = [0usize; 4];
        let mut tool = false;
        let mut out = Vec::with_capacity(trajectory.len());
        for (position, c) in trajectory.chars().enumerate() {
            let Some(slot) = SYMBOLS.iter().position(|&(s, _)| s == c) else {
                return Err(fail(position, format!("{c:?} is not one of W I S G")));
            };
            if slot == GEM && rule != GemRule::Anytime && !tool {
                return Err(fail(position, rule.requirement().to_string()));
            }
            if slot == STATION && rule.crafts(used[WOOD], used[IRON]) {
                tool = true;
            }
            used[slot] += 1;
            if used[slot] > caps[slot] {
                let what = if slot == STATION {
                    format!("more than {} station visits", caps[slot])
                } else {
                    format!("the environment holds {} {c}", caps[slot])
                };
                return Err(fail(position, what));
            }
            out.push(SYMBOLS[slot].1);
        }
        Ok(out)
    }

    /// Every distinct non-empty string over `W I S G` whose counts stay within the environment's
    /// (station: the visit cap) and whose gems follow the [`GemRule`], shortest first, then in
    /// alphabet order `W < I < S < G`.
    fn trajectories(&self) -> Vec<String> {
        let symbols: Vec<String> = SYMBOLS.iter().map(|(c, _)| c.to_string()).collect();
        let all = enumerate_bounded(&symbols, &self.caps());
        match self.options.gems {
            GemRule::Anytime => all,
            _ => all.into_iter().filter(|t| self.tokens(t).is_ok()).collect(),
        }
    }

    fn trajectory_count(&self) -> u128 {
        match self.options.gems {
            GemRule::Anytime => count_bounded(&self.caps()),
            _ => self.count_with_tools(),
        }
    }
}

/// The crafting alphabet `WISG`.
pub fn crafting_alphabet() -> Alphabet {
    Alphabet::new("WISG").expect("W, I, S, G are valid distinct task symbols")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Number of distinct strings with at most `caps[i]` copies of symbol `i`, non-empty:
    /// the sum over count vectors of the multinomial coefficient.
    fn count_formula(caps: &[usize]) -> usize {
        fn rec(caps: &[usize], counts: &mut Vec<usize>) -> usize {
            if counts.len() == caps.len() {
                let n: usize = counts.iter().sum();
                let fact = |k: usize| (1..=k).product::<usize>();
                return fact(n) / counts.iter().map(|&c| fact(c)).product::<usize>();
            }
            let cap = caps[counts.len()];
            (0..=cap)
                .map(|c| {
                    counts.push(c);
                    let r = rec(caps, counts);
                    counts.pop();
                    r
                })
                .sum()
        }
        rec(caps, &mut Vec::new()) - 1
    }

    #[test]
    fn sample_draws_counts_in_one_or_two() {
        let mut seen = std::collections::HashSet::new();
        for seed in 0..64 {
            let c = Crafting::sample(seed).unwrap().counts();
            for n in [c.wood, c.iron, c.gem] {
                assert!((1..=2).contains(&n));
            }
            seen.insert((c.wood, c.iron, c.gem));
        }
        assert_eq!(seen.len(), 8, "all of {{1,2}}^3 appear in 64 seeds");
    }

    #[test]
    fn trajectories_are_distinct_feasible_and_counted() {
        for (w, i, g) in [(1, 1, 1), (2, 1, 2), (2, 2, 2)] {
            let env = Crafting::with_counts(w, i, g, 11).unwrap();
            let t = env.trajectories();
            let mut sorted = t.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), t.len());
            assert_eq!(t.len(), count_formula(&[w, i, 2, g]));
            assert_eq!(env.trajectory_count(), t.len() as u128);
            assert!(t.iter().all(|s| env.is_feasible(s)));
        }
        // Golden counts, from Python (independent of the formula above):
        //   from itertools import product; from math import factorial as f
        //   def cnt(caps): return sum(f(sum(c)) // prod(f(x) for x in c)
        //       for c in product(*[range(k + 1) for k in caps])) - 1
        //   cnt([1, 1, 2, 1]) == 170; cnt([2, 2, 2, 2]) == 7364
        assert_eq!(
            Crafting::with_counts(2, 2, 2, 0).unwrap().trajectories().len(),
            7364
        );
        let env = Crafting::with_counts(1, 1, 1, 0).unwrap();
        let t = env.trajectories();
        assert_eq!(t.len(), 170);
        assert_eq!(&t[..4], ["W", "I", "S", "G"]);
        assert!(t.contains(&"SS".to_string()));
        assert!(t.contains(&"ISWS".to_string()));
        assert!(!t.contains(&"WW".to_string()));
        assert!(!t.contains(&"SSS".to_string()));
    }

    #[test]
    fn counting_saturates_instead_of_overflowing() {
        let env = Crafting::with_counts(9, 9, 9, 0).unwrap().with_station_visits(30);
        // The longest strings alone: 57! / (9!^3 30!) = 3.2e27 (Python `math.factorial`).
        assert!(env.trajectory_count() > 3_197_381_000_000_000_000_000_000_000);
        let tools = env.with_options(CraftingOptions {
            station_visits: 30,
            gems: GemRule::AfterTool,
        });
        assert!(tools.trajectory_count() > 1_000_000_000_000_000_000_000_000);
    }

    #[test]
    fn gem_rules_follow_the_recipes() {
        let base = Crafting::with_counts(2, 2, 2, 0).unwrap();
        let with = |gems| {
            base.clone().with_options(CraftingOptions {
                station_visits: 2,
                gems,
            })
        };
        let tool = with(GemRule::AfterTool);
        for ok in ["WISG", "IWSG", "IISGG", "WIWSG", "SWISG", "WISGWS"] {
            assert!(tool.is_feasible(ok), "{ok}");
        }
        for bad in ["G", "WSG", "ISG", "GWIS", "WGIS"] {
            assert!(!tool.is_feasible(bad), "{bad}");
        }
        match tool.tokens("WSG") {
            Err(EnvError::NotATrajectory { position, reason, .. }) => {
                assert_eq!(position, 2);
                assert!(reason.contains("tool"), "{reason}");
            }
            other => panic!("{other:?}"),
        }
        let iron = with(GemRule::AfterIron);
        assert!(iron.is_feasible("ISG") && !iron.is_feasible("WSG") && !iron.is_feasible("SIG"));
        assert!(with(GemRule::Anytime).is_feasible("G"));
        // Each rule keeps a subset of the free world's trajectories, in the same order, and
        // counts what it lists.
        let all = base.trajectories();
        for rule in [GemRule::AfterTool, GemRule::AfterIron] {
            let env = with(rule);
            let t = env.trajectories();
            assert_eq!(env.trajectory_count(), t.len() as u128, "{rule:?}");
            let kept: Vec<&String> = all.iter().filter(|s| env.is_feasible(s)).collect();
            assert_eq!(t.iter().collect::<Vec<_>>(), kept, "{rule:?}");
            assert!(t.len() < all.len() && t.iter().any(|s| s.contains('G')));
        }
        assert_eq!(with(GemRule::Anytime), base);
    }

    #[test]
    fn options_read_from_json_with_defaults() {
        let o: CraftingOptions = serde_json::from_str(r#"{"gems": "after_tool"}"#).unwrap();
        assert_eq!(o.gems, GemRule::AfterTool);
        assert_eq!(o.station_visits, DEFAULT_STATION_VISITS);
        assert_eq!(
            serde_json::from_str::<CraftingOptions>("{}").unwrap(),
            CraftingOptions::default()
        );
        let err = serde_json::from_str::<CraftingOptions>(r#"{"visits": 1}"#).unwrap_err();
        assert!(err.to_string().contains("visits"), "{err}");
    }

    #[test]
    fn station_cap_is_configurable() {
        let env = Crafting::with_counts(1, 1, 1, 0).unwrap();
        assert!(!env.is_feasible("SSS"));
        let env = env.with_station_visits(3);
        assert!(env.is_feasible("SSS"));
        assert_eq!(env.trajectories().len(), count_formula(&[1, 1, 3, 1]));
        assert_eq!(env.trajectory_count(), count_formula(&[1, 1, 3, 1]) as u128);
        let none = Crafting::with_counts(1, 1, 1, 0).unwrap().with_station_visits(0);
        assert!(none.trajectories().iter().all(|s| !s.contains('S')));
    }

    #[test]
    fn tokens_name_the_failure() {
        let env = Crafting::with_counts(1, 2, 1, 0).unwrap();
        match env.tokens("IIWI") {
            Err(EnvError::NotATrajectory { position, .. }) => assert_eq!(position, 3),
            other => panic!("{other:?}"),
        }
        match env.tokens("WX") {
            Err(EnvError::NotATrajectory { position, reason, .. }) => {
                assert_eq!(position, 1);
                assert!(reason.contains("'X'"));
            }
            other => panic!("{other:?}"),
        }
        assert!(env.tokens("").is_err());
    }

    #[test]
    fn counts_parse_names_bad_tokens() {
        let err = |s: &str| match Counts::parse(s) {
            Err(EnvError::BadCount { token, .. }) => token,
            other => panic!("{s:?}: {other:?}"),
        };
        assert_eq!(err("W=2,I=1,G=x"), "G=x");
        assert_eq!(err("W=2,Q=1,G=1"), "Q=1");
        assert_eq!(err("W=2,I=1"), "G");
        assert_eq!(err("W=2,W=1,I=1,G=1"), "W=1");
        assert_eq!(err("W2,I=1,G=1"), "W2");
        assert_eq!(err("W=10,I=1,G=1"), "W=10");
        assert_eq!(Counts::parse("W=2,I=1,G=2").unwrap().to_string(), "W=2,I=1,G=2");
    }

    #[test]
    fn from_grid_checks_the_station() {
        let env = Crafting::with_counts(1, 1, 1, 5).unwrap();
        let same = Crafting::from_grid(env.grid().clone()).unwrap();
        assert_eq!(same, env);
    }
}
