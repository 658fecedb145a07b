//! `rerl act`: act from a regex in a gridworld environment.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use rerl_envs::{render, GridWorld, Task};
use rerl_lang::Regex;

use crate::env::EnvSpec;

/// Arguments of `rerl act`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  \
    rerl act --world crafting --seed 3 --task c5\n  \
    rerl act --world crafting --counts W=2,I=1,G=1 --regex '(WI|IW)SGG*' --png pickaxe.png\n  \
    rerl act --world collection --seed 1 --regex '((0|1)(0|1)B)*' --json\n\n\
    Exit status: 0 a plan was found, 1 no feasible trajectory matches, 2 bad input.")]
pub struct Args {
    /// The regex to act on, in the paper's notation over the world's alphabet.
    #[arg(long, conflicts_with = "task", required_unless_present = "task")]
    pub regex: Option<String>,
    /// A task id of Table 3 or 5 (c1..c5, f1..f5, n1..n5) whose intent is the regex.
    #[arg(long)]
    pub task: Option<String>,
    /// The environment.
    #[command(flatten)]
    pub env: EnvSpec,
    /// Also draw the environment and the route as a PNG.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Print one JSON object: trajectory, steps, actions.
    #[arg(long)]
    pub json: bool,
}

/// Finds the cheapest feasible trajectory the regex accepts and prints it with its route.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let world = args.env.build()?;
    let text = match (&args.regex, &args.task) {
        (Some(r), _) => r.clone(),
        (None, Some(id)) => {
            let task = Task::get(id)?;
            if task.world != world.kind() {
                bail!(
                    "task {id} is a {} task, but --world is {}",
                    task.world,
                    world.kind()
                );
            }
            task.regex.to_string()
        }
        (None, None) => bail!("give --regex or --task"),
    };
    let regex = Regex::parse(&text, &world.alphabet()).with_context(|| format!("regex {text:?}"))?;
    let Some(plan) = rerl_reward::act(&world, &regex)? else {
        if args.json {
            println!("{}", serde_json::json!({"regex": text, "trajectory": null}));
        } else {
            println!("no feasible trajectory of this environment matches {text}");
        }
        return Ok(ExitCode::from(1));
    };
    let title = format!(
        "{}; {text} -> {} in {} steps",
        args.env.describe(&world),
        plan.trajectory,
        plan.steps()
    );
    if args.json {
        let actions: Vec<&str> = plan.route.actions.iter().map(|a| a.name()).collect();
        let value = serde_json::json!({
            "regex": text,
            "trajectory": plan.trajectory,
            "steps": plan.steps(),
            "actions": actions,
        });
        println!("{value}");
    } else {
        println!("{title}");
        print!("{}", render::ascii(world.grid(), Some(&plan.route)));
    }
    if let Some(path) = &args.png {
        render::png(world.grid(), Some(&plan.route), &title, path)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
