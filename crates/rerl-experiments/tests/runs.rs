//! Running specs end to end: smoke specs, resuming, the refusal to mix cells, the lock, shards.

#![allow(clippy::result_large_err)] // ExperimentError: see the crate's lib.rs

use std::path::{Path, PathBuf};

use rerl_experiments::protocol::grid::BarsMetrics;
use rerl_experiments::store::{load_records, Record, Store};
use rerl_experiments::{reproduce, ExperimentError, ModelSpec, Outcome, Request, SpecFile};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn smoke(figure: &str) -> SpecFile {
    SpecFile::read(&repo().join(format!("experiments/{figure}/smoke.toml"))).unwrap()
}

/// Runs `spec` into `out/<figure>/<name>`, figures beside the records.
fn run(
    spec: &SpecFile,
    out: &Path,
    jobs: usize,
    shard: Option<(usize, usize)>,
) -> rerl_experiments::Result<Outcome> {
    std::env::set_var("RAYON_NUM_THREADS", "1");
    let dir = spec.spec.records_dir(out);
    reproduce(&Request {
        spec,
        records: dir.clone(),
        figures: dir,
        root: repo(),
        jobs,
        shard,
        quiet: true,
    })
}

/// Records without their timings (the one field that differs between runs), sorted by key.
fn comparable(dir: &Path) -> Vec<Record> {
    let mut records = load_records(dir).unwrap();
    for r in &mut records {
        r.millis = 0;
    }
    records.sort_by(|a, b| a.key.cmp(&b.key));
    records
}

/// CI's check of the reproduction: figure 2's smoke spec end to end, resumed after a finished
/// run and after a run killed mid-line.
#[test]
fn fig2_smoke_runs_resumes_and_repairs() {
    let out = tempfile::tempdir().unwrap();
    let spec = smoke("fig2");
    let first = run(&spec, out.path(), 2, None).unwrap();
    let dir = spec.spec.records_dir(out.path());
    let cells = first.summary.total;
    assert!(cells > 0);
    assert_eq!(first.summary.run, cells);
    assert!(first.written.iter().any(|p| p.ends_with("fig2.png")));
    let reference = comparable(&dir);
    assert_eq!(reference.len(), cells);
    for record in &reference {
        let m: BarsMetrics = record.metrics_as().unwrap();
        assert!(
            m.aucs.ap.iter().all(|ap| (0.0..=1.0).contains(ap)),
            "{}",
            record.key
        );
        // ROC-AUC beside AP and the trapezoid, one per test environment.
        assert_eq!(m.aucs.roc_auc.len(), m.aucs.ap.len(), "{}", record.key);
        assert!(
            m.aucs.roc_auc.iter().all(|r| (0.0..=1.0).contains(r)),
            "{}",
            record.key
        );
    }

    // A finished sweep rerun adds nothing, and leaves the manifest as it was (a redraw).
    let manifest_before = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
    let second = run(&spec, out.path(), 1, None).unwrap();
    assert_eq!((second.summary.skipped, second.summary.run), (cells, 0));
    assert_eq!(comparable(&dir), reference);
    assert_eq!(
        std::fs::read_to_string(dir.join("manifest.json")).unwrap(),
        manifest_before
    );

    // A kill mid-line: keep the first record and half of the second.
    let path = dir.join("records.jsonl");
    let text = std::fs::read_to_string(&path).unwrap();
    let first_end = text.find('\n').map_or(0, |i| i + 1);
    let second_len = text[first_end..].find('\n').unwrap_or(0);
    std::fs::write(&path, &text[..first_end + second_len / 2]).unwrap();
    let third = run(&spec, out.path(), 1, None).unwrap();
    assert_eq!((third.summary.skipped, third.summary.run), (1, cells - 1));
    assert_eq!(comparable(&dir), reference);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["previous_runs"].as_array().map(Vec::len), Some(1));
    assert_eq!(manifest["cells_run"], serde_json::json!(cells - 1));
    assert_eq!(manifest["spec_text"], serde_json::json!(spec.text));
    assert_eq!(manifest["spec_hash"], serde_json::json!(spec.spec.hash()));
}

/// The issue's "done when": a copy of fig7's smoke spec with K = 3 runs, and its manifest and
/// records show the changed value.
#[test]
fn a_changed_spec_runs_and_records_the_change() {
    let out = tempfile::tempdir().unwrap();
    let original = smoke("fig7");
    let path = out.path().join("k3.toml");
    let text = original.text.replacen("k = 1 ", "k = 3 ", 1);
    assert_ne!(text, original.text);
    std::fs::write(&path, &text).unwrap();
    let spec = SpecFile::read(&path).unwrap();
    run(&spec, out.path(), 1, None).unwrap();
    let dir = spec.spec.records_dir(out.path());
    let manifest = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
    assert!(manifest.contains("k = 3 "), "the manifest keeps the spec text");
    let rerl: Vec<Record> = load_records(&dir)
        .unwrap()
        .into_iter()
        .filter(|r| r.key.ends_with("/RERL"))
        .collect();
    assert!(!rerl.is_empty());
    for record in rerl {
        let rerl_experiments::CellSpec::Bars(cell) = &record.params else {
            panic!()
        };
        let ModelSpec::Rerl(r) = &cell.model else { panic!() };
        assert_eq!(r.k, 3);
    }
}

/// A key already recorded that the spec now gives a different cell is refused, naming the key
/// and both cells; nothing is run or written.
#[test]
fn a_changed_cell_under_a_recorded_key_is_refused() {
    let out = tempfile::tempdir().unwrap();
    let spec = smoke("fig7");
    run(&spec, out.path(), 1, None).unwrap();
    let dir = spec.spec.records_dir(out.path());
    let before = std::fs::read_to_string(dir.join("records.jsonl")).unwrap();
    let path = out.path().join("changed.toml");
    std::fs::write(
        &path,
        spec.text.replacen("time_limit_s = 60", "time_limit_s = 30", 1),
    )
    .unwrap();
    let changed = SpecFile::read(&path).unwrap();
    match run(&changed, out.path(), 1, None) {
        Err(e @ ExperimentError::Refused { .. }) => {
            let message = e.to_string();
            assert!(message.contains("fig7/n1/n3/train0/RERL"), "{message}");
            assert!(
                message.contains("\"time_limit_s\":60") && message.contains("\"time_limit_s\":30"),
                "{message}"
            );
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("records.jsonl")).unwrap(),
        before
    );
    // Adding a model reuses the recorded cells and runs only the new ones.
    let path = out.path().join("more.toml");
    std::fs::write(
        &path,
        format!("{}\n[[bars.models]]\nmodel = \"Random\"\n", spec.text),
    )
    .unwrap();
    let more = run(&SpecFile::read(&path).unwrap(), out.path(), 1, None).unwrap();
    let recorded = rerl_experiments::expand(&spec.spec).unwrap().len();
    assert_eq!((more.summary.skipped, more.summary.run), (recorded, 1));
}

/// One writer per records file: a live holder refuses a second, a dead one's lock is taken over.
#[test]
fn the_records_file_is_locked() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path(), None).unwrap();
    match Store::open(dir.path(), None) {
        Err(ExperimentError::Locked { holder, .. }) => {
            assert_eq!(holder.pid, std::process::id());
            assert_eq!(holder.host, rerl_experiments::lock::host_name());
        }
        other => panic!("expected the lock to refuse, got {:?}", other.err()),
    }
    drop(store);
    // The lock went with the store.
    drop(Store::open(dir.path(), None).unwrap());
    // A stale lock: a process that has exited.
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    std::fs::write(dir.path().join("records.jsonl.lock"), dead.to_string()).unwrap();
    drop(Store::open(dir.path(), None).unwrap());
    assert!(!dir.path().join("records.jsonl.lock").exists());
    // Shards write their own files, in parallel.
    let sharded = tempfile::tempdir().unwrap();
    let first = Store::open(sharded.path(), Some((0, 2))).unwrap();
    let second = Store::open(sharded.path(), Some((1, 2))).unwrap();
    drop((first, second));
}

/// A lock held on another host (a node sharing the file system) is never judged from here: it
/// is refused with its holder named, even when a local process has that pid, and `unlock`
/// breaks it on purpose.
#[test]
fn a_lock_held_on_another_host_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let lock = dir.path().join("records.jsonl.lock");
    let holder = format!(
        r#"{{"host":"node17.cluster.example","pid":{},"boot_id":"b","start_ticks":1}}"#,
        std::process::id()
    );
    std::fs::write(&lock, &holder).unwrap();
    match Store::open(dir.path(), None) {
        Err(e @ ExperimentError::LockedElsewhere { .. }) => {
            let text = e.to_string();
            assert!(text.contains("node17.cluster.example"), "{text}");
            assert!(text.contains(&std::process::id().to_string()), "{text}");
            assert!(text.contains("records unlock"), "{text}");
        }
        other => panic!("expected a refusal naming the other host, got {:?}", other.err()),
    }
    assert_eq!(
        std::fs::read_to_string(&lock).unwrap(),
        holder,
        "the lock is left alone"
    );
    let broken = rerl_experiments::store::unlock(dir.path(), false).unwrap();
    assert_eq!(broken.len(), 1);
    assert_eq!(broken[0].holder.as_ref().unwrap().host, "node17.cluster.example");
    drop(Store::open(dir.path(), None).unwrap());
    // A live local holder is not broken without force.
    let store = Store::open(dir.path(), None).unwrap();
    assert!(matches!(
        rerl_experiments::store::unlock(dir.path(), false),
        Err(ExperimentError::Locked { .. })
    ));
    drop(store);
}

/// A sharded folder remembers its shard count: a run with another count, or unsharded, is
/// refused with both counts named; the same count resumes.
#[test]
fn a_sharded_folder_refuses_another_shard_count() {
    let dir = tempfile::tempdir().unwrap();
    drop(Store::open(dir.path(), Some((3, 16))).unwrap());
    let sweep = std::fs::read_to_string(dir.path().join("sweep.json")).unwrap();
    assert_eq!(sweep.trim(), r#"{"shards":16}"#);
    for other in [Some((0, 1)), Some((1, 4)), None] {
        match Store::open(dir.path(), other) {
            Err(e @ ExperimentError::ShardCount { recorded: 16, .. }) => {
                let text = e.to_string();
                assert!(text.contains("16 shard(s)"), "{text}");
                let asked = other.map_or("unsharded".to_string(), |(_, n)| format!("{n} shard(s)"));
                assert!(text.contains(&asked), "{text}");
            }
            wrong => panic!("{other:?}: expected the count refused, got {:?}", wrong.err()),
        }
    }
    drop(Store::open(dir.path(), Some((7, 16))).unwrap());
    // A folder of an earlier rerl: its shard files' names carry the count.
    let legacy = tempfile::tempdir().unwrap();
    std::fs::write(legacy.path().join("records.shard-0-of-4.jsonl"), "").unwrap();
    assert!(matches!(
        Store::open(legacy.path(), Some((0, 8))),
        Err(ExperimentError::ShardCount {
            recorded: 4,
            requested: Some(8),
            ..
        })
    ));
}

/// Shards that start at the same moment (a Slurm array) all open the fresh folder: none reads
/// `sweep.json` while another is writing it (it once read an empty file and failed with "not a
/// sweep file").
#[test]
fn shards_starting_together_all_open_the_folder() {
    for round in 0..40 {
        let dir = tempfile::tempdir().unwrap();
        let shards = 8;
        let start = std::sync::Barrier::new(shards);
        std::thread::scope(|scope| {
            let opened: Vec<_> = (0..shards)
                .map(|index| {
                    let (dir, start) = (dir.path(), &start);
                    scope.spawn(move || {
                        start.wait();
                        Store::open(dir, Some((index, shards))).map(drop)
                    })
                })
                .collect();
            for (index, handle) in opened.into_iter().enumerate() {
                if let Err(e) = handle.join().unwrap() {
                    panic!("round {round}: shard {index} of {shards} was refused: {e}");
                }
            }
        });
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|entry| entry.unwrap().file_name().into_string().unwrap())
            .filter(|name| !name.starts_with("records.shard-") && name != "sweep.json")
            .collect();
        assert!(left.is_empty(), "staging files left behind: {left:?}");
    }
}

/// A figure is not drawn from incomplete records unless asked, and then says so on its face;
/// a sharded sweep draws once, whichever shard completes it.
#[test]
fn incomplete_records_are_refused_and_marked() {
    let spec = smoke("fig7");
    let out = tempfile::tempdir().unwrap();
    let dir = spec.spec.records_dir(out.path());
    let cells = rerl_experiments::expand(&spec.spec).unwrap().len();
    let first = run(&spec, out.path(), 1, Some((0, 2))).unwrap();
    assert!(first.written.is_empty(), "a figure needs every shard");
    let missing = cells - first.summary.run;
    match rerl_experiments::redraw(&spec.spec, &dir, &dir, false) {
        Err(e @ ExperimentError::Incomplete { .. }) => {
            let text = e.to_string();
            assert!(text.contains(&format!("{missing} of {cells} cells")), "{text}");
            assert!(text.contains("--allow-missing"), "{text}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert!(!dir.join("fig7.md").exists());
    rerl_experiments::redraw(&spec.spec, &dir, &dir, true).unwrap();
    let md = std::fs::read_to_string(dir.join("fig7.md")).unwrap();
    let notice = format!("INCOMPLETE: {} of {cells} cells", cells - missing);
    assert!(md.lines().next().unwrap().contains(&notice), "{md}");
    std::fs::remove_file(dir.join("fig7.md")).unwrap();
    let second = run(&spec, out.path(), 1, Some((1, 2))).unwrap();
    assert!(
        second.written.iter().any(|p| p.ends_with("fig7.md")),
        "the completing shard draws"
    );
    assert!(!std::fs::read_to_string(dir.join("fig7.md"))
        .unwrap()
        .contains("INCOMPLETE"));
    assert!(rerl_experiments::drawing_marker(&dir, &spec.spec).exists());
    // A resubmitted shard that finds the sweep complete does not draw again.
    let again = run(&spec, out.path(), 1, Some((0, 2))).unwrap();
    assert_eq!(again.summary.run, 0);
    assert!(again.written.is_empty(), "drawn once per sweep");
}

/// Two shards into one folder draw the same figure as one unsharded run.
#[test]
fn two_shards_merge_into_the_unsharded_figure() {
    let spec = smoke("fig7");
    let whole = tempfile::tempdir().unwrap();
    run(&spec, whole.path(), 1, None).unwrap();
    let sharded = tempfile::tempdir().unwrap();
    let first = run(&spec, sharded.path(), 1, Some((0, 2))).unwrap();
    assert!(first.written.is_empty(), "a figure needs every shard");
    let second = run(&spec, sharded.path(), 1, Some((1, 2))).unwrap();
    let cells = rerl_experiments::expand(&spec.spec).unwrap().len();
    assert_eq!(first.summary.run + second.summary.run, cells);
    let md = |dir: &Path| std::fs::read_to_string(spec.spec.records_dir(dir).join("fig7.md")).unwrap();
    assert_eq!(md(sharded.path()), md(whole.path()));
    assert_eq!(
        comparable(&spec.spec.records_dir(sharded.path())),
        comparable(&spec.spec.records_dir(whole.path()))
    );
}
