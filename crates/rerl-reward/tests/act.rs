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
            // Brute force: the shortest route over every accepted trajectory, ties by the string.
            let best = world
                .trajectories()
                .iter()
                .filter(|t| task.label(t))
                .map(|t| (world.route(t).unwrap().steps(), t.clone()))
                .min()
                .unwrap();
            assert_eq!(
                (plan.steps(), plan.trajectory.clone()),
                best,
                "{}: {:?} is not the cheapest, least trajectory",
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

/// Regexes whose cheapest trajectories tie often (a symbol of either of two objects), against the
/// brute-force agent, in several small environments of each world.
#[test]
fn equal_steps_are_broken_by_the_trajectory_string() {
    use rerl_envs::{Collection, Crafting};
    use rerl_reward::act_automaton;
    let crafting: Vec<World> = (0..6u64)
        .map(|seed| World::Crafting(Crafting::with_counts(2, 1, 1, seed).unwrap()))
        .collect();
    let collection: Vec<World> = (0..6u64)
        .map(|seed| World::Collection(Collection::sample(seed).unwrap()))
        .collect();
    let cases = [
        (
            &crafting,
            vec!["W|I", "(W|I)(W|I)", "(W|I|S|G)*S", "I(W|S)*", "(W|I)*SG*"],
        ),
        (
            &collection,
            vec!["(0|1)(0|1)(B|C)", "(0|1)(0|1)(B|C)(0|1)(0|1)(B|C)", "(0|1|B|C)*C"],
        ),
    ];
    let mut ties = 0;
    for (worlds, regexes) in cases {
        for world in worlds {
            for text in &regexes {
                let regex = rerl_lang::Regex::parse(text, &world.alphabet()).unwrap();
                let dfa = regex.compile(&world.alphabet()).unwrap();
                let mut accepted: Vec<(usize, String)> = world
                    .trajectories()
                    .into_iter()
                    .filter(|t| dfa.is_match(t))
                    .map(|t| (world.route(&t).unwrap().steps(), t))
                    .collect();
                accepted.sort();
                accepted.dedup();
                let plan = act(world, &regex).unwrap();
                assert_eq!(
                    plan.as_ref().map(|p| (p.steps(), p.trajectory.clone())),
                    accepted.first().cloned(),
                    "{text}"
                );
                assert_eq!(plan, act_automaton(world, &dfa).unwrap());
                ties += usize::from(accepted.len() > 1 && accepted[1].0 == accepted[0].0);
            }
        }
    }
    // The case the tie-break exists for is exercised, not only the unique optima.
    assert!(ties >= 4, "only {ties} tied optima");
}
