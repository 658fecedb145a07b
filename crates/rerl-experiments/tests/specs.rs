//! Specs against the repository: the committed paper records are current for the paper specs,
//! earlier records migrate without a changed metric, bad specs are errors naming key and file.

use std::path::{Path, PathBuf};

use rerl_experiments::manifest::Manifest;
use rerl_experiments::migrate::{legacy_params, migrate_dir};
use rerl_experiments::store::load_records;
use rerl_experiments::{current_records, expand, ExperimentError, Spec, SpecFile};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn spec(figure: &str, name: &str) -> Spec {
    let path = repo().join(format!("experiments/{figure}/{name}.toml"));
    SpecFile::read(&path).unwrap_or_else(|e| panic!("{e}")).spec
}

const FIGURES: [&str; 6] = ["fig2", "fig3", "fig4", "fig5", "fig6", "fig7"];

/// `cargo xtask reproduce figN` in a fresh clone runs no cell: every cell of every paper spec
/// is recorded under its key with the same cell hash and the same seed.
#[test]
fn the_committed_records_hold_every_paper_cell() {
    for figure in FIGURES {
        let spec = spec(figure, "paper");
        let dir = spec.records_dir(&repo().join("experiments/records"));
        let records = load_records(&dir).unwrap_or_else(|e| panic!("{e}"));
        let cells = expand(&spec).unwrap();
        let current = current_records(&spec, records.clone()).unwrap();
        assert_eq!(
            current.len(),
            cells.len(),
            "{figure}: cells without a current record"
        );
        for cell in &cells {
            let record = records.iter().find(|r| r.key == cell.key).unwrap();
            assert_eq!(record.seed, cell.seed, "{}", cell.key);
            assert_eq!(record.params, cell.spec, "{}", cell.key);
        }
    }
}

/// The committed records come from clean revisions that experiments/README.md names (issues
/// 23 and 20): every manifest under experiments/records is one run of all its cells (none
/// skipped, no earlier runs folded in), not dirty; the folders holding a noise-tolerant fit
/// (figure 5's) name one revision, and every other folder names one revision. Issue 20's change
/// after issue 23's rerun is in the noise-tolerant search only, which no other folder runs, so
/// only the noise-tolerant folders were rerun; the test fails once any folder of either group
/// names another revision than the rest of its group, until the README says what changed.
#[test]
fn every_committed_sweep_ran_at_the_revision_the_readme_names() {
    let root = repo().join("experiments/records");
    // Whether a cell's parameters hold a noise penalty (`noise_lambda` set, at any depth).
    fn noisy(v: &serde_json::Value) -> bool {
        match v {
            serde_json::Value::Object(m) => m
                .iter()
                .any(|(k, v)| (k == "noise_lambda" && !v.is_null()) || noisy(v)),
            serde_json::Value::Array(a) => a.iter().any(noisy),
            _ => false,
        }
    }
    // revision -> folders, for the noise-tolerant folders and for the others.
    let mut groups: [std::collections::BTreeMap<String, Vec<String>>; 2] = Default::default();
    for figure in std::fs::read_dir(&root).unwrap() {
        let figure = figure.unwrap().path();
        for folder in std::fs::read_dir(&figure).unwrap() {
            let folder = folder.unwrap().path();
            let path = folder.join("manifest.json");
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let m: Manifest =
                serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let name = folder.strip_prefix(&root).unwrap().display().to_string();
            assert!(!m.git_dirty, "{name}: run from a dirty tree");
            assert_eq!(m.cells_skipped, 0, "{name}: cells reused from an earlier run");
            assert_eq!(m.cells_run, m.cells_total, "{name}: cells missing");
            assert!(m.previous_runs.is_empty(), "{name}: earlier runs in the folder");
            let records = load_records(&folder).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(
                records.len(),
                m.cells_total,
                "{name}: records against the manifest"
            );
            let noise = records
                .iter()
                .any(|r| noisy(&serde_json::to_value(&r.params).unwrap()));
            groups[usize::from(noise)]
                .entry(m.git_revision)
                .or_default()
                .push(name);
        }
    }
    let readme = std::fs::read_to_string(repo().join("experiments/README.md")).unwrap();
    for (group, what) in groups.iter().zip(["noise-free", "noise-tolerant"]) {
        assert_eq!(
            group.len(),
            1,
            "the {what} folders name more than one revision: {group:?}"
        );
        let revision = group.keys().next().unwrap();
        assert!(
            readme.contains(&format!("names {}, clean", &revision[..7])),
            "experiments/README.md does not name {revision} ({what} folders)"
        );
    }
    assert!(
        groups[1].values().flatten().all(|f| f.starts_with("fig5/")),
        "noise-tolerant folders outside figure 5: {:?}",
        groups[1]
    );
}

/// Earlier records (the first lines of each figure's records before migration, kept as a
/// fixture) migrate to the paper specs' cells with every metric unchanged.
#[test]
fn migration_keeps_every_metric() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/legacy");
    for figure in FIGURES {
        let dir = tempfile::tempdir().unwrap();
        let text = std::fs::read_to_string(fixtures.join(format!("{figure}.jsonl"))).unwrap();
        std::fs::write(dir.path().join("records.jsonl"), &text).unwrap();
        let mut specs = vec![spec(figure, "paper")];
        if figure == "fig3" {
            specs.push(spec("fig3", "k8"));
        }
        let report = migrate_dir(dir.path(), &specs).unwrap_or_else(|e| panic!("{figure}: {e}"));
        let old: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        assert_eq!(report.migrated, old.len());
        // A key recorded twice (a cell rerun before the store skipped recorded keys) is read
        // back once, from its first line.
        let mut keys = std::collections::BTreeSet::new();
        let old: Vec<serde_json::Value> = old
            .into_iter()
            .filter(|o| keys.insert(o["key"].as_str().unwrap().to_string()))
            .collect();
        let new = load_records(dir.path()).unwrap();
        assert_eq!(new.len(), old.len());
        let cells: Vec<_> = specs.iter().flat_map(|s| expand(s).unwrap()).collect();
        for (o, n) in old.iter().zip(&new) {
            assert_eq!(o["key"], n.key.as_str());
            assert_eq!(o["metrics"], n.metrics, "{}", n.key);
            assert_eq!(o["seed"], n.seed);
            assert_eq!(o["millis"], n.millis);
            let params: serde_json::Map<String, serde_json::Value> =
                serde_json::from_value(o["params"].clone()).unwrap();
            assert_eq!(
                params.into_iter().collect::<std::collections::BTreeMap<_, _>>(),
                legacy_params(&n.params)
            );
            let cell = cells.iter().find(|c| c.key == n.key).unwrap();
            assert_eq!(n.cell_hash, cell.hash());
        }
        // A second migration changes nothing.
        let again = migrate_dir(dir.path(), &specs).unwrap();
        assert_eq!((again.migrated, again.current), (0, text.lines().count()));
    }
}

/// A record whose earlier params disagree with the spec's cell is not relabelled.
#[test]
fn migration_refuses_a_mismatch() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/legacy");
    let text = std::fs::read_to_string(fixtures.join("fig2.jsonl")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("records.jsonl"),
        text.replacen("\"n\":3", "\"n\":5", 1),
    )
    .unwrap();
    let err = migrate_dir(dir.path(), &[spec("fig2", "paper")])
        .unwrap_err()
        .to_string();
    assert!(err.contains("records.jsonl:1") && err.contains("differ"), "{err}");
}

fn parse_error(text: &str) -> (Option<String>, String) {
    match Spec::parse(text, Path::new("experiments/x/bad.toml")) {
        Err(e @ ExperimentError::Spec { .. }) => {
            let message = e.to_string();
            let ExperimentError::Spec { key, file, .. } = e else {
                unreachable!()
            };
            assert_eq!(file, Path::new("experiments/x/bad.toml"));
            assert!(message.starts_with("experiments/x/bad.toml: "), "{message}");
            (key, message)
        }
        other => panic!("expected a spec error, got {other:?}"),
    }
}

const GOOD: &str = r#"
figure = "fig6"
name = "t"
[bandit]
ks = [2]
rounds_per_arm = 5
runs = 1
epsilon = 0.1
window = 5
[[bandit.models]]
model = "Random"
"#;

#[test]
fn bad_specs_name_the_key_and_the_file() {
    assert!(Spec::parse(GOOD, Path::new("good.toml")).is_ok());
    // Unknown key.
    let (key, message) = parse_error(&GOOD.replace("runs = 1", "runs = 1\nrunz = 2"));
    assert_eq!(key.as_deref(), Some("bandit.runz"), "{message}");
    // Wrong type.
    let (key, message) = parse_error(&GOOD.replace("runs = 1", "runs = \"one\""));
    assert_eq!(key.as_deref(), Some("bandit.runs"), "{message}");
    assert!(message.contains("line "), "{message}");
    // Missing key.
    let (key, message) = parse_error(&GOOD.replace("window = 5\n", ""));
    assert_eq!(key.as_deref(), Some("bandit.window"), "{message}");
    // Unknown key inside a model's table.
    let (key, message) = parse_error(&GOOD.replace("model = \"Random\"", "model = \"MLP\"\nhiden = 3"));
    assert_eq!(key.as_deref(), Some("bandit.models[0].hiden"), "{message}");
    // A wrong type inside a model's table (read as a whole: the key is found by its value).
    let (key, message) =
        parse_error(&GOOD.replace("model = \"Random\"", "model = \"MLP\"\nhidden = \"many\""));
    assert_eq!(key.as_deref(), Some("bandit.models[0].hidden"), "{message}");
    // An unknown model.
    let (_, message) = parse_error(&GOOD.replace("\"Random\"", "\"Rndm\""));
    assert!(message.contains("Rndm"), "{message}");
    // A value out of range, found by validation.
    let (key, message) = parse_error(&GOOD.replace("ks = [2]", "ks = [99]"));
    assert_eq!(key.as_deref(), Some("bandit.ks"), "{message}");
    // No protocol table.
    let (key, _) = parse_error("figure = \"f\"\nname = \"n\"\n");
    assert_eq!(key.as_deref(), Some("protocol"));
}

#[test]
fn the_spec_hash_ignores_comments_and_layout() {
    let a = Spec::parse(GOOD, Path::new("a.toml")).unwrap();
    let b = Spec::parse(
        &format!("# a comment\n{}", GOOD.replace("runs = 1", "runs   =   1 # one")),
        Path::new("b.toml"),
    )
    .unwrap();
    assert_eq!(a.hash(), b.hash());
    let c = Spec::parse(
        &GOOD.replace("epsilon = 0.1", "epsilon = 0.2"),
        Path::new("c.toml"),
    )
    .unwrap();
    assert_ne!(a.hash(), c.hash());
}
