//! `cargo xtask bench synth DIR`: the exact synthesizer on every `*.txt` problem file of a folder.
//!
//! Each problem runs in its own child process (this binary with the hidden `--one` flag), so the
//! peak memory reported is that problem's own: `VmHWM` of the child from `/proc/self/status`
//! (blank where `/proc` is missing). `--in-process` runs everything here instead; peak memory is
//! then the running maximum of this process.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context};
use rerl_lang::CostModel;
use rerl_synth::{parse_examples, synthesize, OnProgress, Progress, StopReason, SynthOptions};

/// Options.
#[derive(clap::Args)]
pub struct Args {
    /// Folder of problem files (`*.txt`, run in sorted order).
    dir: PathBuf,
    /// Cost model: `table2`, `table4`, `uniform`, or the textual form
    /// `symbol=20,concat=5,union=30,star=20,option=20,epsilon=20`.
    #[arg(long, default_value = "table2")]
    cost: String,
    /// Wall-clock limit per problem, seconds.
    #[arg(long, default_value_t = 60.0)]
    timeout: f64,
    /// Also write the rows as a JSON array to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Run every problem in this process (no per-problem peak memory).
    #[arg(long)]
    in_process: bool,
    /// Print a line per finished cost level to stderr (cost, stored languages, seconds).
    #[arg(long)]
    verbose: bool,
    /// Synthesizer threads per problem (the issue-14 targets are single-threaded; 0: all cores).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Internal: `DIR` is one problem file; print its row as JSON.
    #[arg(long, hide = true)]
    one: bool,
}

/// One row of the table.
#[derive(serde::Serialize, serde::Deserialize)]
struct Row {
    name: String,
    infixes: usize,
    /// Cost of the solution (absent when a limit stopped the search first).
    cost: Option<u32>,
    millis: u64,
    regex: Option<String>,
    stop_reason: StopReason,
    languages: usize,
    /// Constructions evaluated.
    #[serde(default)]
    candidates: u64,
    /// Peak resident memory of the process, MiB.
    peak_mib: Option<f64>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cost = CostModel::parse(&args.cost).context("--cost")?;
    if args.one {
        let row = solve(&args.dir, cost, args.timeout, args.threads, args.verbose)?;
        println!("{}", serde_json::to_string(&row)?);
        return Ok(());
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(&args.dir)
        .with_context(|| format!("reading {}", args.dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "txt"))
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("no *.txt problem files in {}", args.dir.display());
    }
    println!(
        "cost model: {cost}; limit {} s per problem; {} synthesizer thread(s)",
        args.timeout,
        if args.threads == 0 {
            "all".to_string()
        } else {
            args.threads.to_string()
        }
    );
    println!(
        "{:<44} {:>7} {:>6} {:>9} {:>9} {:>10} {:>12}  regex",
        "name", "infixes", "cost", "millis", "peak MiB", "languages", "candidates"
    );
    let exe = std::env::current_exe()?;
    let mut rows = Vec::new();
    for file in &files {
        let row = if args.in_process {
            solve(file, cost, args.timeout, args.threads, args.verbose)?
        } else {
            let out = Command::new(&exe)
                .args(["bench", "synth", "--one", "--cost", &args.cost])
                .args(["--timeout", &args.timeout.to_string()])
                .args(["--threads", &args.threads.to_string()])
                .args(args.verbose.then_some("--verbose"))
                .arg(file)
                .stderr(std::process::Stdio::inherit())
                .output()
                .with_context(|| format!("running the child for {}", file.display()))?;
            if !out.status.success() {
                bail!(
                    "child for {} failed: {}",
                    file.display(),
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            serde_json::from_slice(&out.stdout).context("child row")?
        };
        println!(
            "{:<44} {:>7} {:>6} {:>9} {:>9} {:>10} {:>12}  {}",
            row.name,
            row.infixes,
            row.cost.map_or("-".into(), |c| c.to_string()),
            row.millis,
            row.peak_mib.map_or("-".into(), |m| format!("{m:.1}")),
            row.languages,
            row.candidates,
            row.regex
                .clone()
                .unwrap_or_else(|| format!("({:?})", row.stop_reason)),
        );
        rows.push(row);
    }
    let solved = rows.iter().filter(|r| r.cost.is_some()).count();
    let total: u64 = rows.iter().map(|r| r.millis).sum();
    let peak = rows.iter().filter_map(|r| r.peak_mib).fold(0.0, f64::max);
    println!(
        "solved {solved}/{}; total {:.2} s; max peak {peak:.1} MiB",
        rows.len(),
        total as f64 / 1000.0
    );
    let mut slow: Vec<&Row> = rows.iter().collect();
    slow.sort_by_key(|r| std::cmp::Reverse(r.millis));
    let list = |rows: &mut dyn Iterator<Item = &&Row>| -> String {
        rows.take(10)
            .map(|r| format!("{} {} ms", r.name, r.millis))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("slowest: {}", list(&mut slow.iter()));
    if solved < rows.len() {
        println!(
            "slowest solved: {}",
            list(&mut slow.iter().filter(|r| r.cost.is_some()))
        );
    }
    if let Some(path) = args.json {
        std::fs::write(&path, serde_json::to_string_pretty(&rows)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

fn solve(file: &Path, cost: CostModel, timeout: f64, threads: usize, verbose: bool) -> anyhow::Result<Row> {
    let text = std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let examples = parse_examples(&text, None, None).with_context(|| file.display().to_string())?;
    let mut options = SynthOptions::new(cost);
    options.limits.timeout = Some(std::time::Duration::from_secs_f64(timeout));
    options.threads = (threads > 0).then_some(threads);
    if verbose {
        let start = std::time::Instant::now();
        options.on_progress = Some(OnProgress::new(move |p| {
            if let Progress::Level { cost, languages } = p {
                let secs = start.elapsed().as_secs_f64();
                eprintln!("  level {cost}: {languages} languages stored, {secs:.2} s");
            }
        }));
    }
    let out = synthesize(&examples, &options)?;
    let best = out.solutions.first();
    Ok(Row {
        name: file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        infixes: out.stats.infixes,
        cost: best.map(|s| s.cost),
        millis: out.stats.millis,
        regex: best.map(|s| s.regex.to_string()),
        stop_reason: out.stop_reason,
        languages: out.stats.languages,
        candidates: out.stats.candidates,
        peak_mib: peak_mib(),
    })
}

/// `VmHWM` of this process in MiB, where `/proc` has it.
fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}
