//! `cargo xtask reproduce --spec FILE` and `cargo xtask plot --spec FILE` on bad spec files: the
//! process exits with status 2 and its error names the file and the key (issue 11).

use std::path::Path;
use std::process::Command;

/// A smoke spec that runs (figure 7's, in seconds), to break one key of.
fn good_spec() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    std::fs::read_to_string(root.join("experiments/fig7/smoke.toml")).expect("fig7 smoke spec")
}

/// Runs the xtask binary with `args`; returns (status code, stderr).
fn xtask(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("the xtask binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_refused(text: &str, key: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let file = path.to_str().unwrap();
    let out = dir.path().join("out");
    for args in [
        vec!["reproduce", "--spec", file, "--out", out.to_str().unwrap()],
        vec!["plot", "--spec", file, out.to_str().unwrap()],
    ] {
        let (code, stderr) = xtask(&args);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains("bad.toml"),
            "{args:?} does not name the file: {stderr}"
        );
        assert!(stderr.contains(key), "{args:?} does not name {key}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    assert!(!out.exists(), "a refused spec wrote nothing");
}

/// Each bad spec (one edit of the good one) and what its error must name.
#[test]
fn bad_specs_are_refused_with_status_2() {
    for (what, from, to, named) in [
        (
            "an unknown key",
            "train_envs = 1",
            "train_envs = 1\ntrain_env = 1",
            "train_env",
        ),
        (
            "an unknown world option",
            "station_visits = 2",
            "station_visit = 2",
            "station_visit",
        ),
        ("a wrong type", "k = 1 ", "k = \"one\" ", "k"),
        ("a missing required key", "test_envs = 1\n", "", "test_envs"),
        ("an unknown model", "model = \"EDSM\"", "model = \"EDSN\"", "EDSN"),
    ] {
        let text = good_spec().replacen(from, to, 1);
        assert_ne!(text, good_spec(), "{what}: `{from}` is not in the good spec");
        assert_refused(&text, named);
    }
}

/// The good path of the same commands, as docs/REPRODUCE.md's Slurm merge step runs them:
/// `reproduce --spec FILE --out DIR`, then `plot --spec FILE DIR/<figure>/<name>` redraws.
#[test]
fn a_good_spec_reproduces_and_redraws_from_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("good.toml");
    std::fs::write(&path, good_spec()).unwrap();
    let file = path.to_str().unwrap();
    let out = dir.path().join("out");
    let (code, stderr) = xtask(&["reproduce", "--spec", file, "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{stderr}");
    let records = out.join("fig7").join("smoke");
    let figure = records.join("fig7.md");
    let first = std::fs::read_to_string(&figure).unwrap();
    std::fs::remove_file(&figure).unwrap();
    let (code, stderr) = xtask(&["plot", "--spec", file, records.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(std::fs::read_to_string(&figure).unwrap(), first);
    // A figure name and a spec are two ways of saying the same thing: not both.
    let (code, _) = xtask(&["plot", "fig7", "--spec", file]);
    assert_ne!(code, Some(0));
}
