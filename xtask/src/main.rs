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

/// Exit status of an error: 2 for a bad spec file (the input), 1 for anything else.
fn exit_code(error: &anyhow::Error) -> u8 {
    if error.chain().any(|cause| cause.is::<reproduce::BadSpec>()) {
        2
    } else {
        1
    }
}

fn main() -> std::process::ExitCode {
    let command = Cli::parse().command;
    if matches!(command, Command::Reproduce(_) | Command::Bench(Bench::Lstm(_)))
        && std::env::var_os("RAYON_NUM_THREADS").is_none()
    {
        // Cells and benchmarks run on our own threads; candle's pool would only compete with
        // them, and unset it re-reads /proc/cpuinfo on every matrix product (NOTES.md section 4).
        // Set here, before any thread starts, and nowhere below main.
        std::env::set_var("RAYON_NUM_THREADS", "1");
    }
    match dispatch(command) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            std::process::ExitCode::from(exit_code(&error))
        }
    }
}

fn dispatch(command: Command) -> anyhow::Result<()> {
    match command {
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
