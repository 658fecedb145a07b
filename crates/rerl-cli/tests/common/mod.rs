//! What the CLI's end-to-end tests share: the fixtures' paths, running the built binary (with an
//! input on stdin or without), and reading what it printed.

// Each test file uses its own part of this module.
#![allow(dead_code)]

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

/// The path of `tests/fixtures/NAME`.
pub fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
        .display()
        .to_string()
}

/// Runs `rerl ARGS` to its end, stdin inherited.
pub fn rerl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rerl"))
        .args(args)
        .output()
        .expect("the rerl binary runs")
}

/// Runs `rerl ARGS` with `input` on stdin (closed after it), to its end.
pub fn rerl_stdin(args: &[&str], input: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rerl"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rerl binary runs");
    // A child that exits before reading (bad input) closes the pipe; that is its answer.
    let _ = child.stdin.take().expect("stdin").write_all(input.as_bytes());
    child.wait_with_output().expect("rerl finishes")
}

/// Output bytes as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("UTF-8 output")
}

/// What a run printed on stdout.
pub fn stdout(o: &Output) -> String {
    text(&o.stdout)
}

/// What a run printed on stderr.
pub fn stderr(o: &Output) -> String {
    text(&o.stderr)
}

/// `rerl infer --json ARGS` with `input` on stdin, its exit status checked, its one object
/// returned.
pub fn infer_json(args: &[&str], input: &str, status: i32) -> serde_json::Value {
    let mut all = vec!["infer", "--json"];
    all.extend_from_slice(args);
    let o = rerl_stdin(&all, input);
    assert_eq!(o.status.code(), Some(status), "{args:?}: stderr {}", stderr(&o));
    serde_json::from_str(stdout(&o).trim()).unwrap_or_else(|e| panic!("{args:?}: not one JSON object: {e}"))
}
