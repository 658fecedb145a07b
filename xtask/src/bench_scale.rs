//! `cargo xtask bench scale`: how the exact synthesizer scales with the length of the
//! demonstrations.
//!
//! For each length `L` (25, 50, 100, 200, 400 by default) two problems over `OPDS`, seeded:
//! *intent*, five positives drawn from `(O|P)*D(O|P)*S` and five random negatives that it
//! rejects, and *random*, ten random strings split into five positives and five negatives. Each
//! problem is solved under Table 4 costs by a `rerl` binary (`rerl infer --json`, one child
//! process per problem, peak memory from `/usr/bin/time -f %M` where it exists), so the same
//! table can be made for an older binary (`--baseline`) in the same run. `--yardstick` runs the
//! AlphaRegex problem no9 (Table 4) first and last, to show the machine's speed beside the rows.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Options.
#[derive(clap::Args)]
pub struct Args {
    /// The `rerl` binary to measure (a release build).
    #[arg(long, default_value = "target/release/rerl")]
    rerl: PathBuf,
    /// An older `rerl` binary to measure beside it, problem by problem.
    #[arg(long)]
    baseline: Option<PathBuf>,
    /// Demonstration lengths.
    #[arg(long, value_delimiter = ',', default_value = "25,50,100,200,400")]
    lengths: Vec<usize>,
    /// Wall-clock limit per problem, seconds.
    #[arg(long, default_value_t = 60.0)]
    timeout: f64,
    /// Worker threads of the search (`rerl infer --threads`; default: the binary's default).
    #[arg(long)]
    threads: Option<u32>,
    /// Only the intent problems, or only the random ones.
    #[arg(long)]
    only: Option<String>,
    /// The AlphaRegex no9 problem file, run first and last as the machine's yardstick.
    #[arg(long)]
    yardstick: Option<PathBuf>,
    /// Folder for the generated problem files.
    #[arg(long, default_value = "target/bench-scale")]
    dir: PathBuf,
    /// Seed of the generator.
    #[arg(long, default_value_t = 14)]
    seed: u64,
    /// Also write the rows as a JSON array to this file.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// One measured run.
#[derive(serde::Serialize, serde::Deserialize, Clone)]
pub struct Row {
    /// Problem name (`intent-L200`, `random-L50`, `yardstick-no9`).
    pub name: String,
    /// Which binary: `rerl` or `baseline`.
    pub binary: String,
    /// Threads asked for (None: the binary's default).
    pub threads: Option<u32>,
    /// Demonstration length (0 for the yardstick).
    pub length: usize,
    /// Universe size.
    pub infixes: Option<usize>,
    /// Estimated bytes of the split tables (binaries that report it).
    pub table_bytes: Option<u64>,
    /// Peak resident memory of the child, MiB.
    pub peak_mib: Option<f64>,
    /// Wall-clock milliseconds of the child process.
    pub wall_ms: u64,
    /// Milliseconds the search reported.
    pub millis: Option<u64>,
    /// Stored languages.
    pub languages: Option<usize>,
    /// Cost of the solution found.
    pub cost: Option<u32>,
    /// The solution found.
    pub regex: Option<String>,
    /// Why the search stopped.
    pub stop_reason: Option<String>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !args.rerl.exists() {
        bail!(
            "no rerl binary at {} (build it: cargo build --release -p rerl-cli)",
            args.rerl.display()
        );
    }
    std::fs::create_dir_all(&args.dir).with_context(|| format!("creating {}", args.dir.display()))?;
    let mut problems = Vec::new();
    for &len in &args.lengths {
        for kind in ["intent", "random"] {
            if args.only.as_deref().is_some_and(|o| o != kind) {
                continue;
            }
            let name = format!("{kind}-L{len}");
            let path = args.dir.join(format!("{name}.txt"));
            let mut rng =
                ChaCha8Rng::seed_from_u64(args.seed ^ ((len as u64) << 8) ^ (kind == "random") as u64);
            std::fs::write(&path, problem(kind, len, &mut rng))
                .with_context(|| format!("writing {}", path.display()))?;
            problems.push((name, len, path));
        }
    }
    let mut binaries = vec![("rerl", args.rerl.clone())];
    if let Some(b) = &args.baseline {
        binaries.push(("baseline", b.clone()));
    }
    println!(
        "{:<14} {:<8} {:>5} {:>8} {:>10} {:>9} {:>9} {:>10}  {:<10} result",
        "problem", "binary", "L", "infixes", "table MiB", "peak MiB", "wall ms", "languages", "stop"
    );
    let mut rows = Vec::new();
    let mut yardstick = |rows: &mut Vec<Row>| -> anyhow::Result<()> {
        if let Some(y) = &args.yardstick {
            for (label, bin) in &binaries {
                let row = measure("yardstick-no9", label, bin, y, 0, &args)?;
                print_row(&row);
                rows.push(row);
            }
        }
        Ok(())
    };
    yardstick(&mut rows)?;
    for (name, len, path) in &problems {
        for (label, bin) in &binaries {
            let row = measure(name, label, bin, path, *len, &args)?;
            print_row(&row);
            rows.push(row);
        }
    }
    yardstick(&mut rows)?;
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// The text of one problem (`+ s` / `- s` lines).
fn problem(kind: &str, len: usize, rng: &mut ChaCha8Rng) -> String {
    let random = |rng: &mut ChaCha8Rng| -> String {
        (0..len)
            .map(|_| b"OPDS"[rng.random_range(0..4)] as char)
            .collect()
    };
    let intent = |s: &str| {
        s.ends_with('S') && s.matches('D').count() == 1 && s[..s.len() - 1].chars().all(|c| c != 'S')
    };
    let mut pos: Vec<String> = Vec::new();
    let mut neg: Vec<String> = Vec::new();
    while pos.len() < 5 {
        let s = if kind == "intent" {
            let d = rng.random_range(0..len - 1);
            (0..len)
                .map(|i| match i {
                    _ if i == len - 1 => 'S',
                    _ if i == d => 'D',
                    _ => b"OP"[rng.random_range(0..2)] as char,
                })
                .collect()
        } else {
            random(rng)
        };
        if !pos.contains(&s) {
            pos.push(s);
        }
    }
    while neg.len() < 5 {
        let s = random(rng);
        if !pos.contains(&s) && !neg.contains(&s) && !(kind == "intent" && intent(&s)) {
            neg.push(s);
        }
    }
    let mut text = format!("# {kind} demonstrations of length {len} over OPDS (cargo xtask bench scale)\n");
    for s in &pos {
        text.push_str(&format!("+ {s}\n"));
    }
    for s in &neg {
        text.push_str(&format!("- {s}\n"));
    }
    text
}

/// Runs `bin infer` on one problem file.
fn measure(name: &str, label: &str, bin: &Path, file: &Path, len: usize, args: &Args) -> anyhow::Result<Row> {
    let time = Path::new("/usr/bin/time");
    let mut cmd = if time.exists() {
        let mut c = Command::new(time);
        c.args(["-f", "%M"]).arg(bin);
        c
    } else {
        Command::new(bin)
    };
    cmd.args(["infer", "--cost", "table4", "--json"])
        .args(["--timeout", &args.timeout.to_string()]);
    if let Some(t) = args.threads {
        cmd.args(["--threads", &t.to_string()]);
    }
    cmd.arg(file);
    let started = std::time::Instant::now();
    let out = cmd
        .output()
        .with_context(|| format!("running {}", bin.display()))?;
    let wall_ms = started.elapsed().as_millis() as u64;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let peak_mib = time
        .exists()
        .then(|| stderr.lines().last().and_then(|l| l.trim().parse::<f64>().ok()))
        .flatten()
        .map(|kib| kib / 1024.0);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    let stats = &report["stats"];
    Ok(Row {
        name: name.to_string(),
        binary: label.to_string(),
        threads: args.threads,
        length: len,
        infixes: stats["infixes"].as_u64().map(|x| x as usize),
        table_bytes: stats["table_bytes"].as_u64(),
        peak_mib,
        wall_ms,
        millis: stats["millis"].as_u64(),
        languages: stats["languages"].as_u64().map(|x| x as usize),
        cost: report["cost"].as_u64().map(|c| c as u32),
        regex: report["regex"].as_str().map(str::to_string),
        stop_reason: report["stop_reason"].as_str().map(str::to_string).or_else(|| {
            (!out.status.success() && report.is_null())
                .then(|| format!("error: {}", stderr.lines().next().unwrap_or("")))
        }),
    })
}

fn print_row(r: &Row) {
    let opt = |x: Option<String>| x.unwrap_or_else(|| "-".into());
    println!(
        "{:<14} {:<8} {:>5} {:>8} {:>10} {:>9} {:>9} {:>10}  {:<10} {}",
        r.name,
        r.binary,
        r.length,
        opt(r.infixes.map(|x| x.to_string())),
        opt(r.table_bytes.map(|b| format!("{:.1}", b as f64 / 1048576.0))),
        opt(r.peak_mib.map(|m| format!("{m:.0}"))),
        r.wall_ms,
        opt(r.languages.map(|x| x.to_string())),
        opt(r.stop_reason.clone()),
        match (&r.regex, r.cost) {
            (Some(re), Some(c)) => format!("{re} (cost {c})"),
            _ => "-".into(),
        }
    );
}
