//! Trial records (the human-data format): reading, replaying in the simulator, windows.
//!
//! The fixture `tests/data/overcooked_fixture.jsonl` holds two simulated cramped_room games in
//! the format that `cargo xtask data overcooked` writes for the human trials. It was produced by
//! this file's `fixture_trials()` with `RERL_BLESS=1 cargo test -p rerl-envs --test overcooked_human`.

use std::path::Path;

use rerl_envs::overcooked::human::{load_trials, windows, write_trials, TrialRecord, WindowScope};
use rerl_envs::overcooked::{rollout, GreedyAgent, NoisyGreedyAgent, Overcooked, RandomAgent};
use rerl_envs::EnvError;

mod common;
use common::{cramped, recorded};

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/overcooked_fixture.jsonl");

fn fixture_trials() -> Vec<TrialRecord> {
    let env = cramped();
    let config = recorded(60);
    let greedy = rollout(&env, [&mut GreedyAgent, &mut GreedyAgent], &config, 1);
    let noisy = rollout(
        &env,
        [&mut NoisyGreedyAgent::new(0.3), &mut RandomAgent],
        &config,
        2,
    );
    vec![
        TrialRecord::from_rollout(&env, &greedy, "fixture", 1),
        TrialRecord::from_rollout(&env, &noisy, "fixture", 2),
    ]
}

#[test]
fn the_fixture_is_what_the_simulator_writes() {
    let trials = fixture_trials();
    if std::env::var("RERL_BLESS").is_ok() {
        write_trials(Path::new(FIXTURE), &trials).expect("write fixture");
    }
    let stored = load_trials(Path::new(FIXTURE)).expect("fixture loads");
    assert!(
        stored == trials,
        "the simulator no longer writes the fixture (re-bless it if that is intended)"
    );
}

#[test]
fn replaying_recorded_actions_reproduces_the_recorded_states() {
    for trial in load_trials(Path::new(FIXTURE)).expect("fixture") {
        let env = Overcooked::new(trial.layout().expect("layout"));
        let steps = trial.transitions(&env).expect("states convert");
        assert_eq!(steps.len(), trial.n_timesteps as usize);
        let mut state = steps[0].0.clone();
        let mut events = Vec::new();
        for (k, (recorded, joint)) in steps.iter().enumerate() {
            let mut expected = recorded.clone();
            expected.served = state.served;
            assert_eq!(state, expected, "worker {} step {k}", trial.worker);
            events.extend(env.step(&mut state, *joint));
        }
        let letters: Vec<(u32, usize, char)> =
            events.iter().map(|e| (e.t, e.chef, e.kind.symbol())).collect();
        assert_eq!(letters, trial.events);
    }
}

#[test]
fn windows_are_labelled_by_a_serve_inside_them() {
    let trials = load_trials(Path::new(FIXTURE)).expect("fixture");
    let greedy = &trials[0];
    let w = windows(greedy, 50, WindowScope::Joint, false);
    assert_eq!(w.len(), 1); // 60 steps: one full window
    assert!(
        w[0].label,
        "the greedy pair serves before t = 50: {}",
        w[0].string
    );
    assert_eq!(
        w[0].string,
        greedy
            .events
            .iter()
            .filter(|e| e.0 < 50)
            .map(|e| e.2)
            .collect::<String>()
    );
    let short = windows(greedy, 20, WindowScope::Joint, false);
    assert_eq!(short.len(), 3);
    assert!(!short[0].label);
    let per_player: String = [0, 1]
        .iter()
        .map(|&p| {
            windows(greedy, 60, WindowScope::Player(p), true)[0]
                .string
                .len()
                .to_string()
        })
        .collect();
    assert_eq!(
        per_player,
        format!(
            "{}{}",
            greedy.players[0].string.len(),
            greedy.players[1].string.len()
        )
    );
}

#[test]
fn malformed_lines_are_reported_with_their_number() {
    let dir = std::env::temp_dir().join(format!("rerl-envs-human-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let path = dir.join("bad.jsonl");
    let good = std::fs::read_to_string(FIXTURE).expect("fixture");
    std::fs::write(
        &path,
        format!("{}\n{{\"split\": 3}}\n", good.lines().next().expect("a line")),
    )
    .expect("write");
    assert!(matches!(
        load_trials(&path),
        Err(EnvError::BadRecord { line: 2, .. })
    ));
    assert!(matches!(
        load_trials(&dir.join("missing.jsonl")),
        Err(EnvError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).ok();
}
