//! Trains LSTM-LM on the benchmark shape of issue 6 for 6000 iterations (the paper's count) and
//! plots its loss curve, with the candle-nn autograd reference over the first iterations.
//!
//! ```text
//! RAYON_NUM_THREADS=1 cargo run -p rerl-baselines --release --example lstm_loss -- docs/img/lstm_loss.png
//! ```

use plotters::prelude::*;
use rerl_baselines::reference::{benchmark_batch, ReferenceTrainer};
use rerl_baselines::{LstmLm, LstmLmConfig};
use rerl_envs::render::FONT;

const REFERENCE_ITERATIONS: usize = 300;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/img/lstm_loss.png".to_string());
    if !rerl_envs::render::register_fonts() {
        return Err("cannot register the DejaVu font".into());
    }

    let (alphabet, data) = benchmark_batch(0);
    let config = LstmLmConfig::default();
    let mut lm = LstmLm::with_alphabet(config, alphabet.clone());
    let mut trainer = lm.trainer(&data)?;
    let mut reference = ReferenceTrainer::new(&trainer, &config, &alphabet, &data)?;
    let reference_curve: Vec<f32> = (0..REFERENCE_ITERATIONS)
        .map(|_| reference.step())
        .collect::<Result<_, _>>()?;
    let curve = trainer.run(config.iterations);
    let gap = curve
        .iter()
        .zip(&reference_curve)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    println!(
        "loss {:.4} -> {:.4} after {} iterations; max |fused - candle| over the first {REFERENCE_ITERATIONS}: {gap:e}",
        curve[0],
        curve[curve.len() - 1],
        curve.len()
    );

    let top = curve.iter().copied().fold(0.0f32, f32::max) * 1.05;
    let root = BitMapBackend::new(&out, (900, 540)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "LSTM-LM training loss (14 sequences over 4 symbols, full batch)",
            (FONT, 22),
        )
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(0usize..curve.len(), 0f32..top)?;
    chart
        .configure_mesh()
        .x_desc("iteration (SGD, lr 0.01, momentum 0.9)")
        .y_desc("mean NLL per token (nats)")
        .label_style((FONT, 15))
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            curve.iter().enumerate().map(|(i, &l)| (i, l)),
            BLUE.stroke_width(2),
        ))?
        .label("fused kernel")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart
        .draw_series(
            reference_curve
                .iter()
                .enumerate()
                .step_by(10)
                .map(|(i, &l)| Circle::new((i, l), 3, RED.filled())),
        )?
        .label(format!(
            "candle-nn LSTM + autograd (first {REFERENCE_ITERATIONS})"
        ))
        .legend(|(x, y)| Circle::new((x + 10, y), 3, RED.filled()));
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .label_font((FONT, 15))
        .draw()?;
    root.present()?;
    println!("wrote {out}");
    Ok(())
}
