//! Acts from each Table 3 regex and draws the route: `cargo run -p rerl-reward --features render
//! --example act_png -- [OUT_DIR]` (default `docs/img/act`). For each task it takes the first seeded environment
//! (seeds 0, 1, ...) that has a rewarding trajectory.

use std::path::PathBuf;

use rerl_envs::{render, GridWorld, Task, TaskSet, World, WorldKind};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "docs/img/act".into()));
    std::fs::create_dir_all(&out)?;
    for kind in [WorldKind::Crafting, WorldKind::Collection] {
        for task in Task::of(kind, TaskSet::Structured) {
            let (seed, world) = (0u64..)
                .map(|s| (s, World::sample(kind, s)))
                .find_map(|(s, w)| {
                    let w = w.ok()?;
                    w.trajectories().iter().any(|t| task.label(t)).then_some((s, w))
                })
                .expect("some environment has a positive");
            let plan = rerl_reward::act(&world, &task.regex()?)?.expect("a positive exists");
            let title = format!(
                "{} {}: {} (seed {seed}) -> {} in {} steps",
                task.id,
                task.regex,
                kind,
                plan.trajectory,
                plan.steps()
            );
            let path = out.join(format!("{}.png", task.id));
            render::png(world.grid(), Some(&plan.route), &title, &path)?;
            println!("{title}  [{}]", path.display());
        }
    }
    Ok(())
}
