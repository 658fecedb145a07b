//! Acting from a regex on every Table 3 task: the plan is accepted, feasible, and cheapest.

use rerl_envs::{GridWorld, Task, TaskSet, World, WorldKind};
use rerl_reward::act;

/// The first of a few seeded environments in which the task has a rewarding trajectory.
fn world_with_positive(task: &Task) -> World {
    (0..50u64)
        .map(|seed| World::sample(task.world, seed).expect("sampling works"))
        .find(|w| w.trajectories().iter().any(|t| task.label(t)))
        .expect("some environment has a positive")
}

#[test]
fn acts_optimally_on_every_table3_task() {
    for kind in [WorldKind::Crafting, WorldKind::Collection] {
        for task in Task::of(kind, TaskSet::Structured) {
            let world = world_with_positive(task);
            let regex = task.regex().unwrap();
            let plan = act(&world, &regex).unwrap().expect("a positive exists");
            assert!(
                task.label(&plan.trajectory),
                "{}: {:?} not accepted",
                task.id,
                plan.trajectory
            );
            assert!(
                world.is_feasible(&plan.trajectory),
                "{}: {:?} infeasible",
                task.id,
                plan.trajectory
            );
            // Brute force: the shortest route over every accepted trajectory.
            let best = world
                .trajectories()
                .iter()
                .filter(|t| task.label(t))
                .map(|t| world.route(t).unwrap().steps())
                .min()
                .unwrap();
            assert_eq!(
                plan.steps(),
                best,
                "{}: {:?} is not the cheapest",
                task.id,
                plan.trajectory
            );
        }
    }
}

#[test]
fn no_plan_when_nothing_feasible_matches() {
    let world = World::sample(WorldKind::Crafting, 1).unwrap();
    // Three gems in a row: every crafting environment has at most two.
    let regex = rerl_lang::Regex::parse("GGG", &world.alphabet()).unwrap();
    assert_eq!(act(&world, &regex).unwrap(), None);
}
