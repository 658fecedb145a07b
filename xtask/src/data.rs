//! `cargo xtask data overcooked`: import the 2019 Overcooked-AI human-human trials.
//!
//! 1. makes a Python virtual environment (`python3 -m venv`);
//! 2. installs `overcooked-ai==1.1.0` (the PyPI package that ships the two pickles) and pandas;
//!    `--no-deps` skips the package's own dependencies (gym, pygame, ipython, ipywidgets), which
//!    reading the pickles does not need, for machines where they do not install;
//! 3. runs `xtask/scripts/extract_overcooked.py`, which writes `train_trials.jsonl` and
//!    `test_trials.jsonl` (format: `rerl_envs::overcooked::human`);
//! 4. checks the result: every recorded transition is replayed in the Rust simulator (states and
//!    events must agree), and, when a reference folder is given or `RERL_DATA` is set, each
//!    player's event string is compared with `human_events/{train,test}_events.jsonl`. The
//!    report goes to stdout and to `crosscheck.json` in the output folder.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result};

use crate::process::{run, workspace_root};
use rerl_envs::overcooked::human::{load_trials, windows, TrialRecord, WindowScope};
use rerl_envs::overcooked::LABEL_HORIZON;
use rerl_envs::overcooked::{Event, Overcooked};

/// Options of `cargo xtask data overcooked`.
#[derive(clap::Args)]
pub struct OvercookedArgs {
    /// Output folder for the JSON Lines files [default: experiments/data/overcooked].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Python virtual environment to create or reuse [default: target/overcooked-venv].
    #[arg(long)]
    venv: Option<PathBuf>,
    /// Python interpreter that creates the virtual environment.
    #[arg(long, default_value = "python3")]
    python: String,
    /// Install overcooked-ai without its dependencies (gym, pygame, ...); pandas is still installed.
    #[arg(long)]
    no_deps: bool,
    /// Skip the venv and the extraction; only check the files already in the output folder.
    #[arg(long)]
    check_only: bool,
    /// Folder with the reference `train_events.jsonl` and `test_events.jsonl`
    /// [default: $RERL_DATA/overcooked/human_events when RERL_DATA is set].
    #[arg(long)]
    reference: Option<PathBuf>,
}

/// Runs the command.
pub fn overcooked(args: OvercookedArgs) -> Result<()> {
    let root = workspace_root();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| root.join("experiments/data/overcooked"));
    if !args.check_only {
        let venv = args
            .venv
            .clone()
            .unwrap_or_else(|| root.join("target/overcooked-venv"));
        let python = venv.join("bin/python");
        if !python.exists() {
            run(Command::new(&args.python).args(["-m", "venv"]).arg(&venv))?;
        }
        let mut pip = Command::new(&python);
        pip.args(["-m", "pip", "install", "--quiet"]);
        if args.no_deps {
            run(Command::new(&python).args(["-m", "pip", "install", "--quiet", "pandas"]))?;
            pip.arg("--no-deps");
        } else {
            pip.arg("pandas");
        }
        run(pip.arg("overcooked-ai==1.1.0"))?;
        std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
        run(Command::new(&python)
            .arg(root.join("xtask/scripts/extract_overcooked.py"))
            .arg("--out")
            .arg(&out))?;
    }
    let reference = args
        .reference
        .clone()
        .or_else(|| std::env::var_os("RERL_DATA").map(|d| PathBuf::from(d).join("overcooked/human_events")));
    let report = check(&out, reference.as_deref())?;
    let text = serde_json::to_string_pretty(&report)?;
    std::fs::write(out.join("crosscheck.json"), format!("{text}\n"))?;
    println!("{text}");
    Ok(())
}

/// The outcome of the checks.
#[derive(serde::Serialize, Default)]
struct Report {
    trials: usize,
    transitions: usize,
    /// Transitions whose next state the simulator reproduces exactly.
    transitions_replayed: usize,
    /// Trials whose events (time, player, letter) the simulator reproduces exactly.
    trials_events_replayed: usize,
    /// (player, trial) event strings compared with the reference.
    reference_compared: usize,
    /// Of those, how many are equal.
    reference_equal: usize,
    reference_missing: usize,
    /// The differing ones: key, letters only in the reference, letters only here.
    reference_differences: Vec<Difference>,
    /// Per-player 50-step windows (X kept) compared with the reference `windows_50.jsonl`.
    windows_compared: usize,
    windows_equal: usize,
    /// Joint (both players, `O P D S`) 50-step windows per layout: (windows, positives).
    joint_windows: BTreeMap<String, (usize, usize)>,
    first_replay_failures: Vec<String>,
}

#[derive(serde::Deserialize)]
struct ReferenceWindow {
    layout: String,
    split: String,
    worker: u32,
    run: String,
    player: usize,
    t0: u32,
    string: String,
    label: u8,
}

#[derive(serde::Serialize)]
struct Difference {
    key: String,
    only_reference: Vec<(u32, char)>,
    only_extracted: Vec<(u32, char)>,
}

#[derive(serde::Deserialize)]
struct ReferenceRecord {
    layout: String,
    worker: u32,
    run: String,
    player: usize,
    string: String,
    events: Vec<(u32, char)>,
}

fn key(split: &str, layout: &str, worker: u32, run: &str, player: usize) -> String {
    format!("{split}/{layout}/worker {worker}/{run}/player {player}")
}

fn replay(trial: &TrialRecord, report: &mut Report) -> Result<()> {
    let env = Overcooked::new(trial.layout()?);
    let steps = trial.transitions(&env)?;
    let mut events: Vec<Event> = Vec::new();
    for (k, (state, joint)) in steps.iter().enumerate() {
        let mut next = state.clone();
        events.extend(env.step(&mut next, *joint));
        if let Some((recorded, _)) = steps.get(k + 1) {
            report.transitions += 1;
            next.served = recorded.served;
            if next == *recorded {
                report.transitions_replayed += 1;
            } else if report.first_replay_failures.len() < 10 {
                report.first_replay_failures.push(format!(
                    "{}/{} worker {} {} t {}",
                    trial.split, trial.layout, trial.worker, trial.run, state.timestep
                ));
            }
        }
    }
    let ours: Vec<(u32, usize, char)> = events.iter().map(|e| (e.t, e.chef, e.kind.symbol())).collect();
    // The last recorded step has no successor state, so its events cannot be compared.
    let last = steps.last().map_or(0, |(s, _)| s.timestep);
    let recorded: Vec<(u32, usize, char)> = trial.events.iter().copied().filter(|e| e.0 < last).collect();
    let ours: Vec<(u32, usize, char)> = ours.into_iter().filter(|e| e.0 < last).collect();
    if ours == recorded {
        report.trials_events_replayed += 1;
    }
    Ok(())
}

fn check(out: &Path, reference: Option<&Path>) -> Result<Report> {
    let mut report = Report::default();
    let mut extracted = BTreeMap::new();
    let mut player_windows = BTreeMap::new();
    for split in ["train", "test"] {
        let path = out.join(format!("{split}_trials.jsonl"));
        let trials = load_trials(&path).with_context(|| format!("reading {}", path.display()))?;
        for trial in &trials {
            report.trials += 1;
            replay(trial, &mut report)?;
            for p in &trial.players {
                let k = key(split, &trial.layout, trial.worker, &trial.run, p.player);
                extracted.insert(k.clone(), p.clone());
                for w in windows(trial, LABEL_HORIZON, WindowScope::Player(p.player), true) {
                    player_windows.insert(format!("{k}/t0 {}", w.t0), (w.string, w.label));
                }
            }
            let entry = report.joint_windows.entry(trial.layout.clone()).or_default();
            for w in windows(trial, LABEL_HORIZON, WindowScope::Joint, false) {
                entry.0 += 1;
                entry.1 += usize::from(w.label);
            }
        }
    }
    let Some(reference) = reference else {
        eprintln!("no reference folder (--reference or RERL_DATA): event strings not cross-checked");
        return Ok(report);
    };
    for split in ["train", "test"] {
        let path = reference.join(format!("{split}_events.jsonl"));
        let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let r: ReferenceRecord =
                serde_json::from_str(line).with_context(|| format!("{}, line {}", path.display(), i + 1))?;
            let k = key(split, &r.layout, r.worker, &r.run, r.player);
            let Some(mine) = extracted.get(&k) else {
                report.reference_missing += 1;
                continue;
            };
            report.reference_compared += 1;
            if mine.string == r.string {
                report.reference_equal += 1;
            } else {
                report.reference_differences.push(Difference {
                    only_reference: r
                        .events
                        .iter()
                        .copied()
                        .filter(|e| !mine.events.contains(e))
                        .collect(),
                    only_extracted: mine
                        .events
                        .iter()
                        .copied()
                        .filter(|e| !r.events.contains(e))
                        .collect(),
                    key: k,
                });
            }
        }
    }
    let path = reference.join("windows_50.jsonl");
    if let Ok(text) = std::fs::read_to_string(&path) {
        for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let r: ReferenceWindow =
                serde_json::from_str(line).with_context(|| format!("{}, line {}", path.display(), i + 1))?;
            let k = format!(
                "{}/t0 {}",
                key(&r.split, &r.layout, r.worker, &r.run, r.player),
                r.t0
            );
            report.windows_compared += 1;
            if player_windows.get(&k) == Some(&(r.string, r.label == 1)) {
                report.windows_equal += 1;
            }
        }
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The simulator fixture of rerl-envs stands in for both splits: every transition replays,
    /// and a reference that disagrees on one string is counted as a difference.
    #[test]
    fn check_replays_and_compares_a_fixture() {
        let fixture = workspace_root().join("crates/rerl-envs/tests/data/overcooked_fixture.jsonl");
        let dir = std::env::temp_dir().join(format!("xtask-overcooked-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("tmp");
        for split in ["train", "test"] {
            std::fs::copy(&fixture, dir.join(format!("{split}_trials.jsonl"))).expect("copy");
        }
        let trials = load_trials(&fixture).expect("fixture");
        let mut reference = String::new();
        for (i, t) in trials.iter().enumerate() {
            for p in &t.players {
                let string = if i == 0 && p.player == 0 {
                    format!("{}S", p.string)
                } else {
                    p.string.clone()
                };
                let events: Vec<_> = p
                    .events
                    .iter()
                    .map(|(t, c)| serde_json::json!([t, c.to_string()]))
                    .collect();
                let record = serde_json::json!({"layout": t.layout, "worker": t.worker, "run": t.run,
                    "player": p.player, "string": string, "events": events});
                reference.push_str(&format!("{record}\n"));
            }
        }
        for split in ["train", "test"] {
            std::fs::write(dir.join(format!("{split}_events.jsonl")), &reference).expect("write");
        }
        let report = check(&dir, Some(&dir)).expect("check");
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(report.trials, 4);
        assert_eq!(report.transitions, report.transitions_replayed);
        assert_eq!(report.trials_events_replayed, 4);
        assert_eq!((report.reference_compared, report.reference_equal), (8, 6));
    }
}
