//! `rerl refine` end to end: the oracle, a dialogue with piped answers and `q`, an interrupted
//! dialogue that keeps its answers, each file format, and bad input.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use rerl_lang::Alphabet;
use rerl_synth::parse_examples;

fn rerl(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rerl"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rerl binary runs");
    child.stdin.take().unwrap().write_all(stdin.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("UTF-8")
}

fn file_with(dir: &Path, name: &str, content: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    path
}

fn examples(path: &Path, alphabet: &str) -> (Vec<String>, Vec<String>) {
    let text = std::fs::read_to_string(path).unwrap();
    let e = parse_examples(&text, None, Some(&Alphabet::new(alphabet).unwrap())).unwrap();
    (e.positive().to_vec(), e.negative().to_vec())
}

const PICKAXE: &str = "(WI|IW)SGG*";

#[test]
fn the_oracle_refines_until_the_agent_does_the_task() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(dir.path(), "demos.txt", "+ WISG\n- WIG\n");
    let p = path.to_str().unwrap();
    let o = rerl(
        &[
            "refine", p, "--world", "crafting", "--seed", "3", "--oracle", PICKAXE,
        ],
        "",
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("stopped: the agent's trajectory is labelled positive"),
        "{out}"
    );
    let agent = out
        .lines()
        .find_map(|l| l.strip_prefix("agent: "))
        .unwrap()
        .to_string();
    let task = rerl_lang::Regex::parse(PICKAXE, &Alphabet::new("WISG").unwrap()).unwrap();
    assert!(
        task.compile(&Alphabet::new("WISG").unwrap())
            .unwrap()
            .is_match(&agent),
        "{out}"
    );
    // Every answer is in the file, after the two lines it had, as `+`/`-` lines.
    let (pos, neg) = examples(&path, "WISG");
    assert!(pos.len() + neg.len() > 2, "{out}");
    assert_eq!((pos[0].as_str(), neg[0].as_str()), ("WISG", "WIG"));
    assert!(pos.contains(&agent));
    let written = std::fs::read_to_string(&path).unwrap();
    assert!(written.starts_with("+ WISG\n- WIG\n"), "{written}");
    assert!(
        written
            .lines()
            .all(|l| l.starts_with("+ ") || l.starts_with("- ")),
        "{written}"
    );
    // No temporary file is left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    // Refining again asks nothing: the agent's trajectory is labelled positive already.
    let o = rerl(
        &[
            "refine", p, "--world", "crafting", "--seed", "3", "--oracle", PICKAXE,
        ],
        "",
    );
    assert!(
        text(&o.stdout).contains("questions asked: 0"),
        "{}",
        text(&o.stdout)
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), written);
}

#[test]
fn a_dialogue_with_piped_answers_stops_at_q_and_keeps_the_answers() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(dir.path(), "demos.txt", "pickaxe\n++\nWISG\n--\nWIG\n");
    let p = path.to_str().unwrap();
    // An answer that is not y/n/q is asked again; then no, then quit.
    let o = rerl(
        &["refine", p, "--world", "crafting", "--seed", "3"],
        "maybe\nn\nq\n",
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert_eq!(out.matches("does this do the task? [y/n/q]").count(), 3, "{out}");
    assert!(out.contains("please answer y"), "{out}");
    assert!(
        out.contains("stopped: stopped on request; questions asked: 1"),
        "{out}"
    );
    // The first question's trajectory is now a negative, at the end of the `--` section.
    let first = out
        .lines()
        .find_map(|l| {
            l.split(": does this do the task?")
                .next()
                .filter(|_| l.contains("does this"))
        })
        .unwrap()
        .to_string();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        format!("pickaxe\n++\nWISG\n--\nWIG\n{first}\n")
    );
    // The end of the input is a quit too, and `y` goes to the end of the `++` section.
    let o = rerl(&["refine", p, "--world", "crafting", "--seed", "3"], "y\n");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (pos, neg) = examples(&path, "WISG");
    assert_eq!(pos.len(), 2, "{}", text(&o.stdout));
    assert_eq!(neg, ["WIG".to_string(), first.clone()]);
    let written = std::fs::read_to_string(&path).unwrap();
    assert!(
        written.starts_with(&format!("pickaxe\n++\nWISG\n{}\n--\n", pos[1])),
        "{written}"
    );
}

#[cfg(unix)]
#[test]
fn an_interrupt_after_the_first_answer_leaves_the_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(
        dir.path(),
        "demos.jsonl",
        "{\"trajectory\": \"WISG\", \"label\": true}\n{\"trajectory\": \"WIG\", \"label\": false}\n",
    );
    let before = std::fs::read_to_string(&path).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rerl"))
        .args([
            "refine",
            path.to_str().unwrap(),
            "--world",
            "crafting",
            "--seed",
            "3",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    stdin.write_all(b"n\n").unwrap();
    stdin.flush().unwrap();
    // Wait for the answer to reach the file; the child then refits and waits for the next one.
    let start = Instant::now();
    while std::fs::read_to_string(&path).unwrap() == before {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the answer never reached the file"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let exit = child.wait().unwrap();
    assert!(!exit.success());
    drop(stdin);
    let (pos, neg) = examples(&path, "WISG");
    assert_eq!(pos, ["WISG"]);
    assert_eq!(neg.len(), 2);
    assert_eq!(neg[0], "WIG");
    let after = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        after,
        format!("{before}{{\"label\":false,\"trajectory\":\"{}\"}}\n", neg[1])
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn collection_world_and_an_over_specific_regex_get_a_demonstration() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(dir.path(), "f2.txt", "+ 01B\n- 00C\n- 10B\n");
    let p = path.to_str().unwrap();
    let o = rerl(
        &[
            "refine",
            p,
            "--world",
            "collection",
            "--objects",
            "01C,11C,10B",
            "--oracle",
            "(01(B|C))*",
        ],
        "",
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("stopped: the agent's trajectory is labelled positive"),
        "{out}"
    );
    let (pos, _) = examples(&path, "01BC");
    assert!(pos.contains(&"01C".to_string()), "{out}");
}

#[test]
fn bad_input_names_the_culprit() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(dir.path(), "demos.txt", "+ WISX\n");
    let p = path.to_str().unwrap();
    let o = rerl(&["refine", p, "--world", "crafting"], "");
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(err.contains("'X'") && err.contains("WISG"), "{err}");
    let o = rerl(&["refine", "-", "--world", "crafting"], "+ W\n");
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("not standard input"));
    let path = file_with(dir.path(), "ok.txt", "+ WISG\n");
    let o = rerl(
        &[
            "refine",
            path.to_str().unwrap(),
            "--world",
            "crafting",
            "--oracle",
            "WQ",
        ],
        "",
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--oracle"), "{}", text(&o.stderr));
}
