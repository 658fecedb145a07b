//! `cargo xtask`: project automation in Rust (benchmarks, data import, the paper's reproduction).
//!
//! One binary, one module per subcommand.

use clap::{Parser, Subcommand};

mod bench_lstm;
mod bench_noisy;
mod bench_rerl;
mod bench_synth;
mod data;
mod plot;
mod process;
mod records;
mod reproduce;
mod test_cmd;

/// Project automation for rerl.
#[derive(Parser)]
#[command(
    name = "cargo xtask",
    about = "rerl project automation: benchmarks, data import, reproduction"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Benchmarks (they report what they measured).
    #[command(subcommand)]
    Bench(Bench),
    /// Import external data sets.
    #[command(subcommand)]
    Data(Data),
    /// Run a protocol spec (a figure of the paper, or any spec file): resumable sweep, records,
    /// table, plots.
    Reproduce(reproduce::Args),
    /// Redraw a spec's table and plots from its saved records.
    Plot(plot::Args),
    /// Run every test, Rust and Python (`cargo test --workspace`, then pytest on the package).
    Test(test_cmd::Args),
    /// Maintain records folders.
    #[command(subcommand)]
    Records(records::Command),
}

#[derive(Subcommand)]
enum Bench {
    /// Run the synthesizer on every problem file of a folder and print a table.
    Synth(bench_synth::Args),
    /// Train the LSTM baselines on a fixed shape and report milliseconds per iteration.
    Lstm(bench_lstm::Args),
    /// Solve the B.4 demonstrations of every Table 3 task exactly and report times and sizes.
    Rerl(bench_rerl::Args),
    /// Noise-tolerant synthesis on seeded generated problems with flipped labels (issue 20).
    Noisy(bench_noisy::Args),
}

#[derive(Subcommand)]
enum Data {
    /// Import the Overcooked-AI human trials (needs Python and PyPI).
    Overcooked(data::OvercookedArgs),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Bench(Bench::Synth(args)) => bench_synth::run(args),
        Command::Bench(Bench::Lstm(args)) => bench_lstm::run(args),
        Command::Bench(Bench::Rerl(args)) => bench_rerl::run(args),
        Command::Bench(Bench::Noisy(args)) => bench_noisy::run(args),
        Command::Data(Data::Overcooked(args)) => data::overcooked(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Test(args) => test_cmd::run_tests(args),
        Command::Records(command) => records::run(command),
    }
}
