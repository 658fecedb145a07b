//! The agent figure's protocol: its cells on a tiny spec checked against a reference (the agent
//! at each budget is the optimal agent of a model fitted afresh on that prefix of the run's
//! data), its smoke spec end to end, and its spec's checks.

#![allow(clippy::result_large_err)] // ExperimentError: see the crate's lib.rs

use std::path::{Path, PathBuf};

use rerl_experiments::protocol::agent::{AgentCell, AgentMetrics};
use rerl_experiments::registry::{ModelInput, ModelKind};
use rerl_experiments::world::GridTask;
use rerl_experiments::{expand, reproduce, CellSpec, Metrics, Request, RunContext, Spec, SpecFile};
use rerl_reward::{act_model, Labelled, RefineStop};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const TINY: &str = r#"
figure = "agent"
name = "tiny"
[agent]
tasks = ["c1", "f2"]
n = 3
train_envs = 1
shown_envs = 2
test_envs = 3
budgets = [0, 1, 3]
solved = 0.95
[agent.world]
test_environments = "first"
[[agent.models]]
model = "RERL"
[[agent.models]]
model = "RERL-unanimous"
k = 3
[[agent.models]]
model = "RPNI"
"#;

fn tiny() -> Spec {
    Spec::parse(TINY, Path::new("tiny.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The reference: the model of `cell` fitted afresh on the demonstrations and the first
/// `answers` answers of the run, and its optimal agent in each test environment. For models
/// whose refit is a fit from scratch (RERL, RERL-unanimous, RPNI) this is the run's model.
fn reference_agent(cell: &AgentCell, seed: u64, m: &AgentMetrics, answers: usize) -> Vec<Option<String>> {
    let task = GridTask::get(&cell.task).unwrap();
    let mut data = task
        .demonstrations(cell.n, cell.env_seed, &cell.world_options)
        .unwrap();
    data.extend(m.queries.iter().filter_map(|q| q.labelled()).take(answers));
    let alphabet = task.alphabet();
    let mut model = cell
        .model
        .build(
            &ModelInput {
                alphabet: &alphabet,
                contexts: &[],
                universe: &[],
            },
            seed,
        )
        .unwrap();
    let note = model.fit(&data, false);
    assert!(note.status.is_fitted(), "{note:?}");
    cell.test_seeds
        .iter()
        .map(|&s| {
            let world = task.test_world(s, &cell.world_options).unwrap();
            act_model(&world, model.as_dyn()).unwrap().map(|p| p.trajectory)
        })
        .collect()
}

#[test]
fn cells_record_the_optimal_agent_of_each_prefix_of_the_run() {
    check_cells(&tiny(), None);
}

/// With `shown_pool`, the shown environments are chosen from candidates whose first ones are
/// the environments drawn without it; every query is asked in a chosen one.
#[test]
fn cells_with_chosen_environments_ask_only_there() {
    let pooled = TINY.replace("shown_envs = 2", "shown_envs = 2\nshown_pool = 5");
    let spec = Spec::parse(&pooled, Path::new("pooled.toml")).unwrap_or_else(|e| panic!("{e}"));
    let drawn = expand(&tiny()).unwrap();
    for (cell, plain) in expand(&spec).unwrap().iter().zip(&drawn) {
        let (CellSpec::Agent(a), CellSpec::Agent(b)) = (&cell.spec, &plain.spec) else {
            unreachable!()
        };
        assert_eq!((cell.key.as_str(), cell.seed), (plain.key.as_str(), plain.seed));
        assert_eq!(a.shown_seeds.len(), 5);
        assert_eq!(
            &a.shown_seeds[..2],
            &b.shown_seeds[..],
            "the first candidates are the drawn ones"
        );
        assert_eq!((a.choose_shown, b.choose_shown), (Some(2), None));
    }
    check_cells(&spec, Some(5));
    let bad = TINY.replace("shown_envs = 2", "shown_envs = 2\nshown_pool = 1");
    let err = Spec::parse(&bad, Path::new("bad.toml")).unwrap_err().to_string();
    assert!(
        err.contains("agent.shown_pool") && err.contains("at least 2"),
        "{err}"
    );
}

fn check_cells(spec: &Spec, pool: Option<usize>) {
    let cells = expand(spec).unwrap();
    assert_eq!(cells.len(), 2 * 3);
    assert_eq!(cells[0].key, "agent/c1/train0/RERL");
    assert_eq!(cells[1].key, "agent/c1/train0/RERL-unanimous");
    let context = RunContext::new(&repo());
    let mut refined = 0;
    for cell in &cells {
        let CellSpec::Agent(agent) = &cell.spec else {
            panic!("{:?}", cell.spec)
        };
        // The models of a training environment share its environments.
        let CellSpec::Agent(first) = &cells[cells.len() / 2 * usize::from(agent.task == "f2")].spec else {
            unreachable!()
        };
        assert_eq!(
            (agent.env_seed, &agent.shown_seeds, &agent.test_seeds),
            (first.env_seed, &first.shown_seeds, &first.test_seeds)
        );
        let Metrics::Agent(m) = cell.spec.run(cell.seed, &context).unwrap() else {
            panic!("not agent metrics")
        };
        let task = GridTask::get(&agent.task).unwrap();
        match (pool, &m.shown) {
            (None, None) => {}
            (Some(pool), Some(shown)) => {
                assert_eq!(shown.len(), 3, "{}: {shown:?}", cell.key);
                assert_eq!(shown[0], 0);
                assert!(shown.iter().all(|&e| e <= pool), "{shown:?}");
                for q in &m.queries {
                    let (rerl_reward::Query::Label { env, .. }
                    | rerl_reward::Query::Demonstration { env, .. }) = q;
                    assert!(shown.contains(env), "{}: {q:?} outside {shown:?}", cell.key);
                }
            }
            other => panic!("{}: shown {other:?}", cell.key),
        }
        assert_eq!(m.budgets.len(), 3);
        assert!(m.queries.len() <= 3);
        assert_eq!(
            m.fits.len(),
            1 + m.queries.iter().filter(|q| q.labelled().is_some()).count()
        );
        if m.stop == RefineStop::Budget {
            assert_eq!(m.queries.len(), 3);
        }
        // The true reward's agent succeeds exactly where there is a positive.
        assert_eq!(m.truth, m.test_positive, "{}", cell.key);
        for at in &m.budgets {
            assert_eq!(at.queries, at.budget.min(m.queries.len()), "{}", cell.key);
            for ((agent, &success), &positive) in at.agent.iter().zip(&at.success).zip(&m.test_positive) {
                assert_eq!(success, agent.as_deref().is_some_and(|t| task.label(t)));
                assert!(!success || positive);
            }
            assert_eq!(
                at.agent,
                reference_agent(agent, cell.seed, &m, at.answers),
                "{} at budget {}",
                cell.key,
                at.budget
            );
        }
        refined += usize::from(!m.queries.is_empty());
        let json = serde_json::to_value(&m).unwrap();
        assert_eq!(serde_json::from_value::<AgentMetrics>(json).unwrap(), m);
    }
    // Some run asked something (otherwise the prefixes check nothing).
    assert!(refined > 0);
    let kinds: Vec<ModelKind> = spec_models(spec);
    assert_eq!(
        kinds,
        [ModelKind::Rerl, ModelKind::RerlUnanimous, ModelKind::Rpni]
    );
}

fn spec_models(spec: &Spec) -> Vec<ModelKind> {
    let rerl_experiments::spec::Protocol::Agent(p) = &spec.protocol else {
        panic!("not an agent spec")
    };
    p.models.iter().map(|m| m.kind()).collect()
}

/// CI's run of the agent figure: the smoke spec end to end, then again with nothing to run.
#[test]
fn agent_smoke_runs_and_draws() {
    std::env::set_var("RAYON_NUM_THREADS", "1");
    let spec = SpecFile::read(&repo().join("experiments/agent/smoke.toml")).unwrap();
    let out = tempfile::tempdir().unwrap();
    let dir = spec.spec.records_dir(out.path());
    let request = Request {
        spec: &spec,
        records: dir.clone(),
        figures: dir.clone(),
        root: repo(),
        jobs: 2,
        shard: None,
        quiet: true,
    };
    let first = reproduce(&request).unwrap();
    assert!(first.summary.total > 0 && first.summary.run == first.summary.total);
    for ext in ["png", "svg", "md"] {
        assert!(dir.join(format!("agent.{ext}")).exists(), "agent.{ext}");
    }
    let md = std::fs::read_to_string(dir.join("agent.md")).unwrap();
    assert!(md.contains("### c1: ISW*S") && md.contains("true reward"), "{md}");
    let again = reproduce(&request).unwrap();
    assert_eq!(again.summary.run, 0);
}

#[test]
fn budgets_must_increase_and_models_are_checked() {
    let bad = TINY.replace("budgets = [0, 1, 3]", "budgets = [0, 2, 2]");
    let err = Spec::parse(&bad, Path::new("bad.toml")).unwrap_err().to_string();
    assert!(err.contains("agent.budgets") && err.contains("increase"), "{err}");
    let bad = TINY.replace("k = 3", "k = 0");
    let err = Spec::parse(&bad, Path::new("bad.toml")).unwrap_err().to_string();
    assert!(err.contains("agent.models[1]"), "{err}");
    let bad = TINY.replace("shown_envs = 2", "shown_envs = 2\nshown = 1");
    let err = Spec::parse(&bad, Path::new("bad.toml")).unwrap_err().to_string();
    assert!(err.contains("shown"), "{err}");
    // The demonstrations a cell starts from are the training environment's.
    let cells = expand(&tiny()).unwrap();
    let CellSpec::Agent(c) = &cells[0].spec else {
        unreachable!()
    };
    let demos: Vec<Labelled> = GridTask::get("c1")
        .unwrap()
        .demonstrations(3, c.env_seed, &c.world_options)
        .unwrap();
    assert_eq!(demos.len(), 6);
}

/// `cargo xtask reproduce agent` in a fresh clone runs no cell: every cell of the paper spec is
/// recorded under its key with the same cell and seed.
#[test]
fn the_committed_records_hold_every_agent_paper_cell() {
    let spec = SpecFile::read(&repo().join("experiments/agent/paper.toml"))
        .unwrap()
        .spec;
    let dir = spec.records_dir(&repo().join("experiments/records"));
    let records = rerl_experiments::store::load_records(&dir).unwrap();
    let cells = expand(&spec).unwrap();
    assert_eq!(cells.len(), 15 * 8 * 4);
    let current = rerl_experiments::current_records(&spec, records.clone()).unwrap();
    assert_eq!(current.len(), cells.len(), "cells without a current record");
    for cell in &cells {
        let record = records.iter().find(|r| r.key == cell.key).unwrap();
        assert_eq!(
            (record.seed, &record.params),
            (cell.seed, &cell.spec),
            "{}",
            cell.key
        );
    }
}
