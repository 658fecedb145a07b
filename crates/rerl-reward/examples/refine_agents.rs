//! An agent on the inferred reward, in miniature: for each task of Tables 3 and 5, RERL (K = 1)
//! and [`Unanimous`] (K = 5) are fitted on 2N demonstrations of one training environment, refined
//! with the task's regex as the demonstrator (the agent's trajectories asked in the training
//! environment and 4 more), and the optimal agent on the reward is run in unseen test
//! environments. Success is the share of test environments (those with a positive) in which the
//! agent's trajectory does the task; an agent with nothing to do has failed.
//!
//! Run: `cargo run --release -p rerl-reward --example refine_agents -- [N] [TESTS] [BUDGET] [SEEDS]`
//! (defaults 5, 20, 8, 1: 2N = 10 demonstrations, 20 test environments, up to 8 labels, one
//! training environment per task). Prints one row per task and model: success at budgets 0, 1,
//! 2, 4, 8 (a prefix of the run is the smaller budget) and the labels the run used. The
//! defaults took about 12 minutes on one core here; the numbers are quoted in [`Unanimous`]'s
//! docs.

use std::time::Duration;

use rerl_envs::{sample_demos, GridWorld, World, TASKS};
use rerl_reward::{
    act_model, refine, Labelled, RefineOptions, RefineStop, RegexDemonstrator, Rerl, RerlConfig, RewardModel,
    Unanimous,
};

const BUDGETS: [usize; 5] = [0, 1, 2, 4, 8];

/// Builds a fresh, unfitted model.
type Make<'a> = Box<dyn Fn() -> Box<dyn RewardModel> + 'a>;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize, default: u64| -> u64 {
        std::env::args()
            .nth(i)
            .map(|s| s.parse().expect("a number"))
            .unwrap_or(default)
    };
    let (n, tests, budget, seeds) = (arg(1, 5) as usize, arg(2, 20), arg(3, 8) as usize, arg(4, 1));
    println!("task  model           success at labels {BUDGETS:?}   labels  stop");
    let mut totals = [[0.0f64; BUDGETS.len()]; 2];
    let mut cells = 0usize;
    for task in &TASKS {
        let regex = task.regex()?;
        let alphabet = task.world.alphabet();
        for seed in 0..seeds {
            let demos = sample_demos(task, n, seed)?;
            let data: Vec<Labelled> = demos.demos.iter().map(Labelled::from).collect();
            // The demonstrator sees the training environment and the first 4 more that have a
            // positive (in one without, no label can make the agent succeed); tests are unseen.
            let mut seen = vec![demos.world.clone()];
            for i in 0.. {
                if seen.len() == 5 {
                    break;
                }
                let world = World::sample(task.world, 10_000 + 100 * seed + i)?;
                if world.trajectories().iter().any(|t| task.label(t)) {
                    seen.push(world);
                }
            }
            let test: Vec<World> = (0..tests)
                .map(|i| World::sample(task.world, 20_000 + 1_000 * seed + i))
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .filter(|w| w.trajectories().iter().any(|t| task.label(t)))
                .collect();
            cells += 1;
            let config = RerlConfig {
                alphabet: Some(alphabet.clone()),
                threads: Some(1),
                limits: rerl_synth::Limits {
                    timeout: Some(Duration::from_secs(60)),
                    ..rerl_synth::Limits::default()
                },
                ..RerlConfig::default()
            };
            let models: [(&str, Make); 2] = [
                ("RERL", Box::new(|| Box::new(Rerl::new(config.clone())))),
                (
                    "RERL-unanimous5",
                    Box::new(|| Box::new(Unanimous::with_default_k(config.clone()))),
                ),
            ];
            for (m, (name, make)) in models.iter().enumerate() {
                let mut model = make();
                let mut oracle = RegexDemonstrator::new(regex.clone(), &alphabet)?;
                let options = RefineOptions {
                    max_queries: budget,
                    show: None,
                };
                let run = refine(model.as_mut(), &data, &seen, &mut oracle, &options)?;
                let mut row = Vec::new();
                for (b, &at) in BUDGETS.iter().enumerate() {
                    // The model after the first `at` answers: refit on that prefix of the data.
                    let answers = run
                        .rounds
                        .iter()
                        .take(at)
                        .filter(|r| r.query.labelled().is_some())
                        .count();
                    let mut prefix = make();
                    prefix.fit(&run.data[..data.len() + answers])?;
                    let ok = test
                        .iter()
                        .map(
                            |w| Ok(act_model(w, prefix.as_ref())?.is_some_and(|p| task.label(&p.trajectory))),
                        )
                        .collect::<Result<Vec<bool>, rerl_reward::RewardError>>()?;
                    let success = ok.iter().filter(|&&b| b).count() as f64 / ok.len().max(1) as f64;
                    totals[m][b] += success;
                    row.push(format!("{:>4.0}%", 100.0 * success));
                }
                let stop = match run.stop {
                    RefineStop::AllPositive => "all positive",
                    RefineStop::Budget => "budget",
                    RefineStop::NothingToAsk => "nothing to ask",
                    RefineStop::Stopped => "stopped",
                };
                println!(
                    "{:<5} {name:<15} {}   {:>6}  {stop}  [{} test envs; {}]",
                    task.id,
                    row.join(" "),
                    run.queries(),
                    test.len(),
                    run.end.regexes.unwrap_or_default().join(" & ")
                );
            }
        }
    }
    for (m, name) in ["RERL", "RERL-unanimous5"].iter().enumerate() {
        let mean: Vec<String> = totals[m]
            .iter()
            .map(|t| format!("{:>4.0}%", 100.0 * t / cells as f64))
            .collect();
        println!("mean  {name:<15} {}", mean.join(" "));
    }
    Ok(())
}
