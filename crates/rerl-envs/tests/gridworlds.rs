//! Every enumerated trajectory is feasible: a route exists and, replayed through `Grid::step`,
//! produces exactly that interaction string.

use proptest::prelude::*;
use rerl_envs::{Collection, Crafting, Features, Grid, GridWorld, Route, World, WorldKind};

/// The string that replaying `route` on `grid` produces.
fn replayed(grid: &Grid, route: &Route) -> String {
    let mut g = grid.clone();
    let mut out = String::new();
    for &a in &route.actions {
        if let Some(o) = g.step(a).event {
            out.push_str(&grid.objects()[o].kind.code());
        }
    }
    out
}

fn check_all(world: &dyn GridWorld) {
    for t in world.trajectories() {
        let route = world.route(&t).unwrap_or_else(|e| panic!("{t}: {e}"));
        assert_eq!(replayed(world.grid(), &route), t);
    }
}

#[test]
fn every_trajectory_of_small_environments_has_a_route() {
    check_all(&Crafting::with_counts(1, 1, 1, 21).unwrap());
    check_all(&Collection::with_objects(&["00B", "01B", "10C", "11B", "11C"], 22).unwrap());
    check_all(&Collection::with_objects(&["01C"; 5], 23).unwrap());
}

#[test]
fn world_enum_delegates() {
    for kind in [WorldKind::Crafting, WorldKind::Collection] {
        let w = World::sample(kind, 5).unwrap();
        assert_eq!(w.kind(), kind);
        assert_eq!(w.alphabet(), kind.alphabet());
        let t = w.trajectories();
        assert!(t.iter().all(|s| w.is_feasible(s)));
        assert!(t.iter().all(|s| kind.alphabet().check(s).is_ok()));
        assert_eq!(kind.name().parse::<WorldKind>().unwrap(), kind);
    }
    assert!("kitchen".parse::<WorldKind>().is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Sampled environments of both worlds: a random sample of their trajectories (all of them
    /// would be 7364 routes for the largest crafting environments) each has a route whose replay
    /// is the trajectory, and strings just outside the set are rejected.
    #[test]
    fn sampled_trajectories_are_feasible(
        seed in any::<u64>(),
        picks in proptest::collection::vec(any::<proptest::sample::Index>(), 8),
    ) {
        for kind in [WorldKind::Crafting, WorldKind::Collection] {
            let w = World::sample(kind, seed).unwrap();
            let t = w.trajectories();
            prop_assert!(!t.is_empty());
            for i in &picks {
                let s = i.get(&t);
                let route = w.route(s).map_err(|e| TestCaseError::fail(e.to_string()))?;
                prop_assert_eq!(&replayed(w.grid(), &route), s);
            }
            // The longest trajectories use everything: one more symbol is infeasible.
            let longest = t.last().unwrap();
            let extra = match kind {
                WorldKind::Crafting => "W".to_string(),
                WorldKind::Collection => Features::ALL[0].code(),
            };
            let longer = format!("{longest}{extra}");
            prop_assert!(!w.is_feasible(&longer));
        }
    }

    /// Trajectory sets are exactly the strings whose symbol counts fit the environment: compare
    /// with a brute-force filter over all strings up to length 4 (crafting).
    #[test]
    fn crafting_set_is_the_count_bounded_set(
        w in 0..=2usize, i in 0..=2usize, g in 0..=2usize, seed in any::<u64>()
    ) {
        let env = Crafting::with_counts(w, i, g, seed).unwrap();
        let set: std::collections::HashSet<String> = env.trajectories().into_iter().collect();
        let mut all = vec![String::new()];
        for _ in 0..4 {
            let mut next = Vec::new();
            for s in &all {
                for c in ['W', 'I', 'S', 'G'] {
                    next.push(format!("{s}{c}"));
                }
            }
            for s in &next {
                let n = |c| s.chars().filter(|&x| x == c).count();
                let fits = n('W') <= w && n('I') <= i && n('G') <= g && n('S') <= 2;
                prop_assert_eq!(set.contains(s), fits, "{}", s);
            }
            all = next;
        }
    }
}
