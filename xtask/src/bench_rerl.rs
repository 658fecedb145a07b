//! `cargo xtask bench rerl`: the synthesizer on RERL-shaped inputs (issue 3).
//!
//! For each of the 10 tasks of Table 3, each N of `--n` and each of `--seeds` seeds, the
//! demonstrations of appendix B.4 (N positive and N negative trajectories of a sampled training
//! environment, from `rerl_envs::sample_demos`) are solved exactly under Table 4 costs, as
//! figure 2 does. Prints one row per instance, then the distribution of solve times and of
//! infix-closure sizes. `--write DIR` also saves every instance as a `+`/`-` problem file, so
//! `cargo xtask bench synth DIR --cost table4` can replay them.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use rerl_envs::{sample_demos, GridWorld, Task, TaskSet, WorldKind};
use rerl_lang::CostModel;
use rerl_synth::{synthesize, Examples, StopReason, SynthOptions};

/// Options.
#[derive(clap::Args)]
pub struct Args {
    /// Demonstrations per label (2N in all), comma-separated.
    #[arg(long, default_value = "3,5,7", value_delimiter = ',')]
    n: Vec<usize>,
    /// Seeds per (task, N).
    #[arg(long, default_value_t = 8)]
    seeds: u64,
    /// Wall-clock limit per instance, seconds.
    #[arg(long, default_value_t = 60.0)]
    timeout: f64,
    /// Synthesizer threads per instance (0: all cores).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Save each instance as a problem file in this folder.
    #[arg(long)]
    write: Option<PathBuf>,
    /// Also write the rows as a JSON array to this file.
    #[arg(long)]
    json: Option<PathBuf>,
}

#[derive(serde::Serialize)]
struct Row {
    name: String,
    task: String,
    n: usize,
    seed: u64,
    infixes: usize,
    cost: Option<u32>,
    millis: f64,
    regex: Option<String>,
    stop_reason: StopReason,
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(dir) = &args.write {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut rows = Vec::new();
    println!(
        "{:<14} {:>7} {:>5} {:>9}  regex",
        "instance", "infixes", "cost", "millis"
    );
    for kind in [WorldKind::Crafting, WorldKind::Collection] {
        for task in Task::of(kind, TaskSet::Structured) {
            for &n in &args.n {
                for seed in 0..args.seeds {
                    let demos = sample_demos(task, n, 1000 * n as u64 + seed)?;
                    let (pos, neg): (Vec<_>, Vec<_>) = demos.demos.iter().partition(|d| d.positive);
                    let positive: Vec<String> = pos.iter().map(|d| d.trajectory.clone()).collect();
                    let negative: Vec<String> = neg.iter().map(|d| d.trajectory.clone()).collect();
                    let name = format!("{}_n{n}_s{seed}", task.id);
                    if let Some(dir) = &args.write {
                        let mut text = format!(
                            "# {name} | task {} `{}` | B.4 demonstrations, N = {n}, env seed {}\n",
                            task.id, task.regex, demos.env_seed
                        );
                        for p in &positive {
                            text.push_str(&format!("+ {p}\n"));
                        }
                        for q in &negative {
                            text.push_str(&format!("- {q}\n"));
                        }
                        std::fs::write(dir.join(format!("{name}.txt")), text)?;
                    }
                    let examples = Examples::new(demos.world.alphabet(), positive, negative)?;
                    let mut options = SynthOptions::new(CostModel::table4());
                    options.limits.timeout = Some(std::time::Duration::from_secs_f64(args.timeout));
                    options.threads = (args.threads > 0).then_some(args.threads);
                    let started = Instant::now();
                    let outcome = synthesize(&examples, &options)?;
                    let millis = started.elapsed().as_secs_f64() * 1e3;
                    let best = outcome.solutions.first();
                    let row = Row {
                        name,
                        task: task.id.to_string(),
                        n,
                        seed,
                        infixes: outcome.stats.infixes,
                        cost: best.map(|s| s.cost),
                        millis,
                        regex: best.map(|s| s.regex.to_string()),
                        stop_reason: outcome.stop_reason,
                    };
                    println!(
                        "{:<14} {:>7} {:>5} {:>9.2}  {}",
                        row.name,
                        row.infixes,
                        row.cost.map_or("-".into(), |c| c.to_string()),
                        row.millis,
                        row.regex.as_deref().unwrap_or("(limit reached)")
                    );
                    rows.push(row);
                }
            }
        }
    }
    summarize(&rows);
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn summarize(rows: &[Row]) {
    if rows.is_empty() {
        return;
    }
    let solved = rows.iter().filter(|r| r.cost.is_some()).count();
    let mut ms: Vec<f64> = rows.iter().map(|r| r.millis).collect();
    ms.sort_by(f64::total_cmp);
    let mut ic: Vec<f64> = rows.iter().map(|r| r.infixes as f64).collect();
    ic.sort_by(f64::total_cmp);
    println!();
    println!("solved exactly: {solved}/{}", rows.len());
    println!(
        "millis: median {:.2}, p90 {:.2}, worst {:.2}, total {:.1}",
        quantile(&ms, 0.5),
        quantile(&ms, 0.9),
        ms[ms.len() - 1],
        ms.iter().sum::<f64>()
    );
    println!(
        "infix closure: min {}, median {}, p90 {}, max {}; over 500: {}, over 1000: {}",
        ic[0],
        quantile(&ic, 0.5),
        quantile(&ic, 0.9),
        ic[ic.len() - 1],
        ic.iter().filter(|&&x| x > 500.0).count(),
        ic.iter().filter(|&&x| x > 1000.0).count()
    );
    if let Some(worst) = rows.iter().max_by(|a, b| a.millis.total_cmp(&b.millis)) {
        println!(
            "slowest: {} ({} infixes, {:.1} ms)",
            worst.name, worst.infixes, worst.millis
        );
    }
}
