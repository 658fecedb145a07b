//! `cargo xtask bench lstm`: milliseconds per training iteration of the LSTM baselines.
//!
//! Each model trains on the fixed shape of issue 6 (14 seeded random sequences over 4 symbols,
//! lengths 1..=12, full batch) and every iteration is timed alone; the table reports the median.
//! The fused models are `rerl-baselines`' `LstmLm` and `LstmCls`; the references are the same
//! networks built from candle-nn's `LSTM` and trained by candle's autograd with the same momentum
//! SGD (the bidirectional one as two candle-nn LSTMs).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use rerl_baselines::reference::{benchmark_batch, ReferenceHead, ReferenceTrainer};
use rerl_baselines::{Cls, Lm, Lstm, LstmConfig};
use rerl_lang::Alphabet;
use rerl_reward::Labelled;

/// Options.
#[derive(clap::Args)]
pub struct Args {
    /// Write the rows (`model`, `ms_per_iter`) as a JSON array to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Timed iterations per model.
    #[arg(long, default_value_t = 2000)]
    iters: usize,
    /// Seed of the data and the weights.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// One row of the table.
#[derive(serde::Serialize)]
struct Row {
    model: String,
    ms_per_iter: f64,
}

fn row(model: &str, ms_per_iter: f64) -> Row {
    Row {
        model: model.to_string(),
        ms_per_iter,
    }
}

fn median_ms(mut nanos: Vec<u128>) -> f64 {
    nanos.sort_unstable();
    if nanos.is_empty() {
        return f64::NAN;
    }
    nanos[nanos.len() / 2] as f64 / 1e6
}

fn time(iters: usize, mut step: impl FnMut() -> anyhow::Result<f32>) -> anyhow::Result<f64> {
    let mut nanos = Vec::with_capacity(iters);
    for _ in 0..iters {
        let start = Instant::now();
        std::hint::black_box(step()?);
        nanos.push(start.elapsed().as_nanos());
    }
    Ok(median_ms(nanos))
}

/// The rows of head `H`: the fused trainer, then its reference (`reference`: what it is built of).
fn bench<H: ReferenceHead>(
    args: &Args,
    alphabet: &Alphabet,
    data: &[Labelled],
    reference: &str,
) -> anyhow::Result<[Row; 2]> {
    let config = LstmConfig::<H> {
        seed: args.seed,
        ..LstmConfig::default()
    };
    let mut model = Lstm::with_alphabet(config, alphabet.clone());
    let mut trainer = model.trainer(data)?;
    let mut reference_trainer = ReferenceTrainer::new(&trainer, &config, alphabet, data)?;
    Ok([
        row(
            &format!("{} (fused)", H::NAME),
            time(args.iters, || Ok(trainer.step()))?,
        ),
        row(
            &format!("{} ({reference} + autograd)", H::NAME),
            time(args.iters, || Ok(reference_trainer.step()?))?,
        ),
    ])
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let threads = std::env::var("RAYON_NUM_THREADS").unwrap_or_default();
    let (alphabet, data) = benchmark_batch(args.seed);
    let mut rows = Vec::new();

    rows.extend(bench::<Lm>(&args, &alphabet, &data, "candle-nn LSTM")?);
    rows.extend(bench::<Cls>(&args, &alphabet, &data, "candle-nn LSTM x2")?);

    let lengths: Vec<usize> = data.iter().map(|l| l.trajectory.len()).collect();
    println!(
        "{} sequences, lengths {lengths:?}, hidden 8, full batch; median of {} timed iterations; RAYON_NUM_THREADS={threads}",
        data.len(),
        args.iters
    );
    println!("{:<42} {:>12}", "model", "ms_per_iter");
    for r in &rows {
        println!("{:<42} {:>12.4}", r.model, r.ms_per_iter);
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&rows)?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}
