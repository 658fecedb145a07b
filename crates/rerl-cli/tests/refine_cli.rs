//! `rerl refine` end to end: the oracle, a dialogue with piped answers and `q`, an interrupted
//! dialogue that keeps its answers, each file format, and bad input.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use rerl_lang::Alphabet;
use rerl_synth::parse_examples;

mod common;

use common::text;

fn rerl(args: &[&str], stdin: &str) -> Output {
    common::rerl_stdin(args, stdin)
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
/// The environment: two wood, one iron, two gems; the demonstrations below leave the regex
/// `(W|I)*SG*` there, which takes three labels to become a pickaxe.
const ENV: [&str; 6] = ["--world", "crafting", "--counts", "W=2,I=1,G=2", "--seed", "3"];

fn args<'a>(file: &'a str, more: &[&'a str]) -> Vec<&'a str> {
    let mut all = vec!["refine", file];
    all.extend(ENV);
    all.extend(more);
    all
}

#[test]
fn the_oracle_refines_until_the_agent_does_the_task() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(dir.path(), "demos.txt", "+ IWSG\n+ WISGG\n- G\n");
    let p = path.to_str().unwrap();
    let o = rerl(&args(p, &["--oracle", PICKAXE]), "");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("stopped: the agent's trajectory is labelled positive"),
        "{out}"
    );
    assert!(out.contains("questions asked: 3"), "{out}");
    let agent = out
        .lines()
        .find_map(|l| l.strip_prefix("agent: "))
        .unwrap()
        .to_string();
    let alphabet = Alphabet::new("WISG").unwrap();
    let task = rerl_lang::Regex::parse(PICKAXE, &alphabet).unwrap();
    assert!(task.compile(&alphabet).unwrap().is_match(&agent), "{out}");
    // Every answer is in the file, after the lines it had, as `+`/`-` lines.
    let (pos, neg) = examples(&path, "WISG");
    assert_eq!(pos.len() + neg.len(), 6, "{out}");
    assert_eq!((pos[0].as_str(), neg[0].as_str()), ("IWSG", "G"));
    assert!(pos.contains(&agent));
    let written = std::fs::read_to_string(&path).unwrap();
    assert!(written.starts_with("+ IWSG\n+ WISGG\n- G\n"), "{written}");
    assert!(
        written
            .lines()
            .all(|l| l.starts_with("+ ") || l.starts_with("- ")),
        "{written}"
    );
    // No temporary file is left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    // Refining again asks nothing: the agent's trajectory is labelled positive already.
    let o = rerl(&args(p, &["--oracle", PICKAXE]), "");
    assert!(
        text(&o.stdout).contains("questions asked: 0"),
        "{}",
        text(&o.stdout)
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), written);
    // A budget of one question stops there.
    let path = file_with(dir.path(), "again.txt", "+ IWSG\n+ WISGG\n- G\n");
    let o = rerl(
        &args(
            path.to_str().unwrap(),
            &["--oracle", PICKAXE, "--max-queries", "1"],
        ),
        "",
    );
    let out = text(&o.stdout);
    assert!(
        out.contains("stopped: --max-queries reached; questions asked: 1"),
        "{out}"
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap().lines().count(), 4);
}

#[test]
fn a_dialogue_with_piped_answers_stops_at_q_and_keeps_the_answers() {
    let dir = tempfile::tempdir().unwrap();
    let original = "pickaxe\n++\nIWSG\nWISGG\n--\nG\n";
    let path = file_with(dir.path(), "demos.txt", original);
    let p = path.to_str().unwrap();
    // An answer that is not y/n/q is asked again; then no, then quit.
    let o = rerl(&args(p, &[]), "maybe\nn\nq\n");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert_eq!(out.matches("does this do the task? [y/n/q]").count(), 3, "{out}");
    assert!(out.contains("please answer y"), "{out}");
    assert!(
        out.contains("stopped: stopped on request; questions asked: 1"),
        "{out}"
    );
    // The first question's trajectory is now a negative, at the end of the `--` section.
    let asked: Vec<&str> = out
        .lines()
        .filter_map(|l| l.split_once(": does this do the task?").map(|(t, _)| t))
        .collect();
    let first = asked[0].to_string();
    assert_ne!(asked[0], asked[2], "the refitted agent acts differently: {out}");
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        format!("{original}{first}\n")
    );
    // The end of the input is a quit too, and `y` goes to the end of the `++` section.
    let o = rerl(&args(p, &[]), "y\n");
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("questions asked: 1"),
        "{}",
        text(&o.stdout)
    );
    let (pos, neg) = examples(&path, "WISG");
    assert_eq!(pos.len(), 3, "{}", text(&o.stdout));
    assert_eq!(neg, ["G".to_string(), first.clone()]);
    let written = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        written,
        format!("pickaxe\n++\nIWSG\nWISGG\n{}\n--\nG\n{first}\n", pos[2])
    );
}

#[cfg(unix)]
#[test]
fn an_interrupt_after_the_first_answer_leaves_the_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(
        dir.path(),
        "demos.jsonl",
        "{\"trajectory\": \"IWSG\", \"label\": true}\n{\"trajectory\": \"WISGG\", \"label\": true}\n\
         {\"trajectory\": \"G\", \"label\": false}\n",
    );
    let before = std::fs::read_to_string(&path).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rerl"))
        .args(args(path.to_str().unwrap(), &[]))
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
    assert_eq!(pos, ["IWSG", "WISGG"]);
    assert_eq!(neg.len(), 2);
    assert_eq!(neg[0], "G");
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
