//! Fits RERL with K = 3 on the B.4 demonstrations of a task and prints the posterior:
//! `cargo run -p rerl-reward --example explain -- [TASK] [N] [SEED]` (default `c5 5 0`).
//! The three regexes differ on the trajectories of a test environment (the universe).

use rerl_envs::{sample_demos, GridWorld, Task, World};
use rerl_reward::{Labelled, Rerl, RerlConfig, RewardModel};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let task = Task::get(args.first().map_or("c5", String::as_str))?;
    let n: usize = args.get(1).map_or(Ok(5), |s| s.parse())?;
    let seed: u64 = args.get(2).map_or(Ok(0), |s| s.parse())?;
    let demos = sample_demos(task, n, seed)?;
    let data: Vec<Labelled> = demos.demos.iter().map(Labelled::from).collect();
    let test = World::sample(task.world, seed.wrapping_add(1_000_003))?;
    let universe = test.trajectories();
    let mut rerl = Rerl::new(RerlConfig {
        k: 3,
        universe: universe.clone(),
        ..RerlConfig::default()
    });
    rerl.fit(&data)?;
    println!("task {} `{}`: {}", task.id, task.regex, task.description);
    let (pos, neg): (Vec<_>, Vec<_>) = data.iter().partition(|d| d.label);
    let show = |v: &[&Labelled]| {
        v.iter()
            .map(|d| d.trajectory.as_str())
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!("positives: {}\nnegatives: {}", show(&pos), show(&neg));
    println!("{:>4} {:>12}  regex", "cost", "weight");
    for e in rerl.explain() {
        println!("{:>4} {:>12.6e}  {}", e.cost, e.weight, e.regex);
    }
    let scores = rerl.score_all(&universe.iter().map(String::as_str).collect::<Vec<_>>())?;
    let labels: Vec<bool> = universe.iter().map(|t| task.label(t)).collect();
    println!(
        "test environment: {} trajectories, {} rewarding; average precision {:.3}",
        universe.len(),
        labels.iter().filter(|&&l| l).count(),
        rerl_eval::average_precision(&scores, &labels)
    );
    Ok(())
}
