//! How the exact synthesizer scales with the length of the demonstrations:
//! `cargo run --release -p rerl-synth --example scale -- [--lengths 25,50,100,200,400]
//! [--timeout 60] [--threads N] [--incremental auto|always|never] [--max-mib M] [--prune-after-mib M] [--rerl BIN] [--json FILE]`.
//!
//! For each length `L` three problems over `OPDS`, seeded (xorshift, seed 14): *intent*, five
//! positives drawn from `(O|P)*D(O|P)*S` and five random negatives that it rejects; *near*, the
//! same positives with five near misses (an intent string with a second `D`, without its `D`,
//! or with an `S` before the end); and *random*, five random positives and five random
//! negatives. Each is solved under Table 4
//! costs in a child process (this program with `--one FILE`), so the peak memory (`VmHWM`) is
//! that problem's own. `--rerl BIN` also runs an older `rerl` binary (`BIN infer --json`, peak
//! from `/usr/bin/time -f %M`) on the same files, one after the other, to compare in one run.
//! The problem files are written to `target/scale/`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use rerl_lang::CostModel;
use rerl_synth::{parse_examples, synthesize, Incremental, SynthOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let timeout: f64 = value("--timeout").map_or(Ok(60.0), |v| v.parse())?;
    let threads: Option<usize> = value("--threads").map(|v| v.parse()).transpose()?;
    let incremental = value("--incremental");
    let max_mib: Option<usize> = value("--max-mib").map(|v| v.parse()).transpose()?;
    let prune_mib: Option<usize> = value("--prune-after-mib").map(|v| v.parse()).transpose()?;
    let mode = match incremental.as_deref() {
        None | Some("auto") => Incremental::Auto,
        Some("always") => Incremental::Always,
        Some("never") => Incremental::Never,
        Some(other) => return Err(format!("--incremental {other}: expected auto, always or never").into()),
    };
    if let Some(file) = value("--one") {
        println!(
            "{}",
            solve(Path::new(&file), timeout, threads, mode, (max_mib, prune_mib))?
        );
        return Ok(());
    }
    let lengths: Vec<usize> = value("--lengths")
        .unwrap_or_else(|| "25,50,100,200,400".into())
        .split(',')
        .map(|x| x.parse())
        .collect::<Result<_, _>>()?;
    let dir = PathBuf::from("target/scale");
    std::fs::create_dir_all(&dir)?;
    let exe = std::env::current_exe()?;
    println!(
        "{:<12} {:<8} {:>8} {:>10} {:>9} {:>9} {:>9} {:>6}  {:<8} result",
        "problem", "binary", "infixes", "table MiB", "peak MiB", "ms", "languages", "rounds", "stop"
    );
    let mut rows = Vec::new();
    for &len in &lengths {
        for kind in ["intent", "near", "random"] {
            let name = format!("{kind}-L{len}");
            let path = dir.join(format!("{name}.txt"));
            std::fs::write(&path, problem(kind, len))?;
            let mut child = Command::new(&exe);
            child.args([
                "--one",
                &path.display().to_string(),
                "--timeout",
                &timeout.to_string(),
            ]);
            if let Some(t) = threads {
                child.args(["--threads", &t.to_string()]);
            }
            if let Some(m) = &incremental {
                child.args(["--incremental", m]);
            }
            if let Some(m) = max_mib {
                child.args(["--max-mib", &m.to_string()]);
            }
            if let Some(m) = prune_mib {
                child.args(["--prune-after-mib", &m.to_string()]);
            }
            let out = child.output()?;
            let mut row: serde_json::Value = serde_json::from_slice(&out.stdout)?;
            row["name"] = name.clone().into();
            row["binary"] = "this".into();
            print_row(&row);
            rows.push(row);
            if let Some(bin) = value("--rerl") {
                let row = run_binary(&bin, &path, &name, timeout)?;
                print_row(&row);
                rows.push(row);
            }
        }
    }
    if let Some(json) = value("--json") {
        std::fs::write(json, serde_json::to_string_pretty(&rows)?)?;
    }
    Ok(())
}

/// Seeded xorshift64.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % n as u64) as usize
    }
}

/// The text of one problem (`+ s` / `- s` lines).
fn problem(kind: &str, len: usize) -> String {
    let mut rng = Rng((14 ^ ((len as u64) << 8) ^ (((kind == "random") as u64) << 40)) | 1);
    let random = |rng: &mut Rng| -> String { (0..len).map(|_| b"OPDS"[rng.below(4)] as char).collect() };
    let intent = |s: &str| s.ends_with('S') && s.matches('D').count() == 1 && s.matches('S').count() == 1;
    let (mut pos, mut neg): (Vec<String>, Vec<String>) = (Vec::new(), Vec::new());
    let draw = |rng: &mut Rng| -> String {
        let d = rng.below(len - 1);
        let mut s: Vec<u8> = (0..len).map(|_| b"OP"[rng.below(2)]).collect();
        s[d] = b'D';
        s[len - 1] = b'S';
        String::from_utf8(s).expect("ASCII")
    };
    while pos.len() < 5 {
        let s = if kind != "random" {
            draw(&mut rng)
        } else {
            random(&mut rng)
        };
        if !pos.contains(&s) {
            pos.push(s);
        }
    }
    while neg.len() < 5 {
        let s = if kind == "near" {
            // An intent string broken one way: a second D, no D, or an S before the end.
            let mut s = draw(&mut rng).into_bytes();
            let d = s.iter().position(|&b| b == b'D').expect("one D");
            let other = (d + 1 + rng.below(len - 2)) % (len - 1);
            match rng.below(3) {
                0 => s[other] = b'D',
                1 => s[d] = b"OP"[rng.below(2)],
                _ => s[other] = b'S',
            }
            String::from_utf8(s).expect("ASCII")
        } else {
            random(&mut rng)
        };
        let taken = pos.contains(&s) || neg.contains(&s);
        if !(taken || kind != "random" && intent(&s)) {
            neg.push(s);
        }
    }
    let mut text = format!("# {kind} demonstrations of length {len} over OPDS (rerl-synth example scale)\n");
    for s in &pos {
        text.push_str(&format!("+ {s}\n"));
    }
    for s in &neg {
        text.push_str(&format!("- {s}\n"));
    }
    text
}

/// One problem in this process: its row as JSON.
fn solve(
    file: &Path,
    timeout: f64,
    threads: Option<usize>,
    incremental: Incremental,
    (max_mib, prune_mib): (Option<usize>, Option<usize>),
) -> Result<serde_json::Value, Box<dyn std::error::Error>> {
    let examples = parse_examples(&std::fs::read_to_string(file)?, None, None)?;
    let mut options = SynthOptions::new(CostModel::table4());
    options.limits.timeout = Some(Duration::from_secs_f64(timeout));
    options.threads = threads;
    options.incremental = incremental;
    if let Some(m) = max_mib {
        options.limits.max_bytes = Some(m << 20);
    }
    if let Some(m) = prune_mib {
        options.prune_after_bytes = Some(m << 20);
    }
    let started = Instant::now();
    let out = synthesize(&examples, &options)?;
    let best = out.solutions.first();
    Ok(serde_json::json!({
        "infixes": out.stats.infixes,
        "table_bytes": out.stats.table_bytes,
        "peak_mib": peak_mib(),
        "millis": started.elapsed().as_millis() as u64,
        "languages": out.stats.languages,
        "budgeted_attempts": out.stats.budgeted_attempts,
        "rounds": out.stats.rounds,
        "examples_searched": out.stats.examples_searched,
        "cost": best.map(|s| s.cost),
        "regex": best.map(|s| s.regex.to_string()),
        "stop_reason": out.stop_reason,
    }))
}

/// `bin infer --json` on one file, peak memory from `/usr/bin/time` where it exists.
fn run_binary(
    bin: &str,
    file: &Path,
    name: &str,
    timeout: f64,
) -> Result<serde_json::Value, Box<dyn std::error::Error>> {
    let started = Instant::now();
    let out = Command::new("/usr/bin/time")
        .args([
            "-f",
            "%M",
            bin,
            "infer",
            "--cost",
            "table4",
            "--json",
            "--timeout",
            &timeout.to_string(),
        ])
        .arg(file)
        .output()?;
    let millis = started.elapsed().as_millis() as u64;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let peak = stderr
        .lines()
        .last()
        .and_then(|l| l.trim().parse::<f64>().ok())
        .map(|k| k / 1024.0);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_default();
    Ok(serde_json::json!({
        "name": name,
        "binary": bin,
        "infixes": report["stats"]["infixes"],
        "table_bytes": report["stats"]["table_bytes"],
        "peak_mib": peak,
        "millis": millis,
        "languages": report["stats"]["languages"],
        "cost": report["cost"],
        "regex": report["regex"],
        "stop_reason": report["stop_reason"],
    }))
}

/// `VmHWM` of this process in MiB, where `/proc` has it.
fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<f64>().ok()? / 1024.0)
}

fn print_row(r: &serde_json::Value) {
    let s = |v: &serde_json::Value| match v {
        serde_json::Value::Null => "-".to_string(),
        serde_json::Value::String(x) => x.clone(),
        other => other.to_string(),
    };
    let mib = |v: &serde_json::Value| v.as_f64().map_or("-".into(), |b| format!("{:.1}", b));
    let binary = s(&r["binary"]);
    println!(
        "{:<12} {:<8} {:>8} {:>10} {:>9} {:>9} {:>9} {:>6}  {:<8} {} (cost {})",
        s(&r["name"]),
        binary.rsplit('/').next().unwrap_or(""),
        s(&r["infixes"]),
        r["table_bytes"]
            .as_f64()
            .map_or("-".into(), |b| format!("{:.1}", b / 1048576.0)),
        mib(&r["peak_mib"]),
        s(&r["millis"]),
        s(&r["languages"]),
        match (&r["rounds"], &r["examples_searched"]) {
            (serde_json::Value::Number(n), e) if n.as_u64() != Some(0) => format!("{n}:{}", s(e)),
            _ => "-".into(),
        },
        s(&r["stop_reason"]),
        s(&r["regex"]),
        s(&r["cost"]),
    );
}
