//! Appendix B.4 sampling, as properties.

use std::collections::HashSet;

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_envs::{sample_demos, select_demos, GridWorld, Task, World, TASKS};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// With p positives and q negatives in the pool: the demonstrations are distinct members of
    /// the pool, correctly labelled, 2n in all unless the pool is smaller (then all of it), and
    /// n of each label when both labels have n.
    #[test]
    fn selection_follows_b4(p in 0..20usize, q in 0..20usize, n in 0..12usize, seed in any::<u64>()) {
        let pool: Vec<String> = (0..p).map(|i| format!("p{i}")).chain((0..q).map(|i| format!("q{i}"))).collect();
        let label = |t: &str| t.starts_with('p');
        let demos = select_demos(&pool, label, n, &mut ChaCha8Rng::seed_from_u64(seed));
        let distinct: HashSet<&String> = demos.iter().map(|d| &d.trajectory).collect();
        prop_assert_eq!(distinct.len(), demos.len());
        prop_assert!(demos.iter().all(|d| pool.contains(&d.trajectory) && d.positive == label(&d.trajectory)));
        let pos = demos.iter().filter(|d| d.positive).count();
        let neg = demos.len() - pos;
        if p + q <= 2 * n {
            prop_assert_eq!((pos, neg), (p, q));
        } else {
            prop_assert_eq!(demos.len(), 2 * n);
            if p < n {
                prop_assert_eq!(pos, p);
            } else if q < n {
                prop_assert_eq!(neg, q);
            } else {
                prop_assert_eq!((pos, neg), (n, n));
            }
        }
        // Positives come first.
        prop_assert!(demos.windows(2).all(|w| w[0].positive >= w[1].positive));
    }

    /// Whole pipeline on the real tasks: the environment is the one its seed rebuilds, it has a
    /// positive, every demonstration is one of its trajectories with the task's label.
    #[test]
    fn sampled_demos_come_from_their_environment(task in 0..TASKS.len(), n in 1..8usize, seed in any::<u64>()) {
        let task = &TASKS[task];
        let demos = sample_demos(task, n, seed).unwrap();
        let world = World::sample(task.world, demos.env_seed).unwrap();
        prop_assert_eq!(&world, &demos.world);
        let all: HashSet<String> = world.trajectories().into_iter().collect();
        prop_assert!(all.iter().any(|t| task.label(t)));
        prop_assert!(demos.positives().count() >= 1);
        prop_assert_eq!(demos.demos.len(), (2 * n).min(all.len()));
        for d in &demos.demos {
            prop_assert!(all.contains(&d.trajectory));
            prop_assert_eq!(task.label(&d.trajectory), d.positive);
        }
        prop_assert_eq!(demos, sample_demos(task, n, seed).unwrap());
    }
}

#[test]
fn five_copies_of_one_object_use_all_five_when_2n_is_larger() {
    // f2 (large blue objects) in an environment of five 01C: all five trajectories are positive,
    // so with n = 4 B.4 takes all five (2n = 8 > 5).
    let env = rerl_envs::Collection::with_objects(&["01C"; 5], 0).unwrap();
    let task = Task::get("f2").unwrap();
    let demos = select_demos(
        &env.trajectories(),
        |t| task.label(t),
        4,
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    assert_eq!(demos.len(), 5);
    assert!(demos.iter().all(|d| d.positive));
}
