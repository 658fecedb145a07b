//! Checks an import of the Overcooked-AI human trials against this simulator and, when given, a
//! reference extraction (`cargo xtask data overcooked` runs it after the import).
//!
//! Every recorded transition is replayed (states and events must agree), and each player's event
//! string and 50-step windows are compared with the reference's; [`Report`] counts agreements and
//! lists the first differences.

use std::collections::BTreeMap;
use std::path::Path;

use super::human::{load_trials, windows, TrialRecord, WindowScope};
use super::{Event, Overcooked, LABEL_HORIZON};
use crate::EnvError;

fn read(path: &Path) -> Result<String, EnvError> {
    std::fs::read_to_string(path).map_err(|e| EnvError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

fn parse_line<T: serde::de::DeserializeOwned>(path: &Path, index: usize, line: &str) -> Result<T, EnvError> {
    serde_json::from_str(line).map_err(|e| EnvError::BadRecord {
        file: path.display().to_string(),
        line: index + 1,
        reason: e.to_string(),
    })
}

/// The outcome of the checks.
#[derive(Debug, serde::Serialize, Default)]
pub struct Report {
    /// Trials read (both splits).
    pub trials: usize,
    /// Recorded transitions with a successor state to compare.
    pub transitions: usize,
    /// Transitions whose next state the simulator reproduces exactly.
    pub transitions_replayed: usize,
    /// Trials whose events (time, player, letter) the simulator reproduces exactly.
    pub trials_events_replayed: usize,
    /// (player, trial) event strings compared with the reference.
    pub reference_compared: usize,
    /// Of those, how many are equal.
    pub reference_equal: usize,
    /// Reference strings with no extracted trial of their key.
    pub reference_missing: usize,
    /// The differing ones: key, letters only in the reference, letters only here.
    pub reference_differences: Vec<Difference>,
    /// Per-player 50-step windows (X kept) compared with the reference `windows_50.jsonl`.
    pub windows_compared: usize,
    /// Of those, how many are equal (string and label).
    pub windows_equal: usize,
    /// Joint (both players, `O P D S`) 50-step windows per layout: (windows, positives).
    pub joint_windows: BTreeMap<String, (usize, usize)>,
    /// The first (at most 10) transitions the simulator does not reproduce.
    pub first_replay_failures: Vec<String>,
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

/// An event string that differs from the reference.
#[derive(Debug, serde::Serialize)]
pub struct Difference {
    /// `split/layout/worker W/run/player P`.
    pub key: String,
    /// Events (time, letter) only in the reference.
    pub only_reference: Vec<(u32, char)>,
    /// Events only in the extracted trials.
    pub only_extracted: Vec<(u32, char)>,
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

fn replay(trial: &TrialRecord, report: &mut Report) -> Result<(), EnvError> {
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

/// Checks the imported trials in `out` (`train_trials.jsonl`, `test_trials.jsonl`): every recorded
/// transition replayed in the simulator, and, with a `reference` folder, each player's event
/// string and 50-step windows compared with `{train,test}_events.jsonl` and `windows_50.jsonl`.
pub fn crosscheck(out: &Path, reference: Option<&Path>) -> Result<Report, EnvError> {
    let mut report = Report::default();
    let mut extracted = BTreeMap::new();
    let mut player_windows = BTreeMap::new();
    for split in ["train", "test"] {
        let path = out.join(format!("{split}_trials.jsonl"));
        let trials = load_trials(&path)?;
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
        return Ok(report);
    };
    for split in ["train", "test"] {
        let path = reference.join(format!("{split}_events.jsonl"));
        let text = read(&path)?;
        for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let r: ReferenceRecord = parse_line(&path, i, line)?;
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
            let r: ReferenceWindow = parse_line(&path, i, line)?;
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
        let fixture =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/overcooked_fixture.jsonl");
        let dir = std::env::temp_dir().join(format!("rerl-envs-crosscheck-{}", std::process::id()));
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
        let report = crosscheck(&dir, Some(&dir)).expect("check");
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(report.trials, 4);
        assert_eq!(report.transitions, report.transitions_replayed);
        assert_eq!(report.trials_events_replayed, 4);
        assert_eq!((report.reference_compared, report.reference_equal), (8, 6));
    }
}
