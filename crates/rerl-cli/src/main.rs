//! The `rerl` command-line tool: a thin binary over the rerl library crates.
//!
//! One module per subcommand, each with an `Args` struct (clap derive) and a `run` function that
//! returns the process exit status. Every error reaching [`main`] is bad input or usage and exits
//! with status 2; a search stopped by a limit is an outcome, reported by `infer` with status 1.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod act;
mod cost;
mod env;
mod infer;
mod input;
mod match_cmd;
mod refine;

/// Exit status for bad input or usage (clap uses the same for its usage errors).
const EXIT_BAD_INPUT: u8 = 2;

#[derive(Debug, Parser)]
#[command(
    name = "rerl",
    version,
    about = "Infer minimal-cost regular expressions from positive and negative examples",
    long_about = "Infer minimal-cost regular expressions from positive and negative examples.\n\n\
        rerl finds a regex of minimal total cost (a sum of node prices) that accepts every positive \
        example and rejects every negative one, with proof of minimality.",
    after_help = "Examples:\n  \
        rerl infer examples.txt                 # lines `+ 01`, `- 10`, ...\n  \
        rerl infer --json --top-k 3 examples.txt\n  \
        rerl match '(0|1)*1' 01 10 ''           # accept/reject per string\n  \
        rerl cost --cost table4 --explain '(W|I)G*'\n  \
        rerl refine demos.txt --world crafting --seed 3   # label the agent's behaviour\n\n\
        Exit status: 0 success, 1 a search limit stopped `infer` first, 2 bad input or usage."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Each subcommand lives in its own module; a new one (for example `env`) adds a variant here,
// a `mod` line above and an arm in `main`.
#[derive(Debug, Subcommand)]
enum Command {
    /// Infer a minimal-cost regex from an example file.
    Infer(infer::Args),
    /// Test strings against a regex.
    Match(match_cmd::Args),
    /// Print the cost of a regex under a cost model.
    Cost(cost::Args),
    /// Draw a gridworld environment, list its trajectories, list the tasks.
    Env(env::Args),
    /// Act from a regex: the cheapest feasible trajectory it accepts, and its route.
    Act(act::Args),
    /// Show the agent's trajectory under the regex inferred from a file, ask whether it does the
    /// task, add the answer to the file, refit, ask again.
    Refine(refine::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Infer(args) => infer::run(&args),
        Command::Match(args) => match_cmd::run(&args),
        Command::Cost(args) => cost::run(&args),
        Command::Env(args) => env::run(&args),
        Command::Act(args) => act::run(&args),
        Command::Refine(args) => refine::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}
