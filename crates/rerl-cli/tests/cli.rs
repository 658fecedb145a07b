//! The `rerl` binary end to end: each input format, the `--json` shape, exit statuses, and the
//! message of each kind of bad input. Instances are tiny so that debug builds run them fast.
//!
//! Expected costs were worked out by hand and are stated in the fixture files' comments.

mod common;

use std::process::Output;

use common::{fixture, rerl, rerl_stdin, stderr, stdout};

/// Runs with `--json`, checks the exit status, and returns the one object printed.
fn infer_json(args: &[&str], status: i32) -> serde_json::Value {
    common::infer_json(args, "", status)
}

/// Every string accepted (`true`) or rejected by `regex`, as `rerl match` says.
fn verdicts(regex: &str, strings: &[&str]) -> Vec<bool> {
    let mut args = vec!["match", "--json", regex];
    args.extend_from_slice(strings);
    let o = rerl(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    v["results"]
        .as_array()
        .expect("results")
        .iter()
        .map(|r| r["accepted"].as_bool().expect("accepted"))
        .collect()
}

/// Exit status 2, and stderr mentions every one of `needles`.
fn assert_bad_input(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
    assert!(stdout(o).is_empty(), "bad input printed to stdout: {}", stdout(o));
}

#[test]
fn lines_format_gives_minimal_regex_and_json_shape() {
    let o = rerl(&["infer", "--json", &fixture("lines.txt")]);
    let text = stdout(&o);
    assert!(text.starts_with("{\"regex\":") && text.ends_with("}\n"), "{text}");
    assert_eq!(text.lines().count(), 1, "{text}");
    let v = infer_json(&[&fixture("lines.txt")], 0);
    let obj = v.as_object().expect("an object");
    let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["cost", "regex", "solutions", "stats", "stop_reason"]);
    assert_eq!(v["cost"], 65);
    assert_eq!(v["stop_reason"], "found");
    let regex = v["regex"].as_str().expect("regex string");
    assert_eq!(verdicts(regex, &["0", "00", "", "1"]), [true, true, false, false]);
    let solutions = v["solutions"].as_array().expect("solutions");
    assert_eq!(solutions.len(), 1);
    assert_eq!(solutions[0]["regex"], regex);
    assert_eq!(solutions[0]["cost"], 65);
    for key in ["infixes", "languages", "millis"] {
        assert!(v["stats"][key].is_u64(), "stats.{key}: {}", v["stats"]);
    }
    // Infixes of {0, 00, ε, 1}: ε, 0, 00, 1.
    assert_eq!(v["stats"]["infixes"], 4);
}

#[test]
fn cost_preset_changes_the_minimum() {
    let v = infer_json(&["--cost", "table4", &fixture("lines.txt")], 0);
    assert_eq!(v["cost"], 45);
    let textual = "symbol=10,concat=5,union=20,star=20,option=100,epsilon=10";
    let w = infer_json(&["--cost", textual, &fixture("lines.txt")], 0);
    assert_eq!(w["cost"], 45);
}

#[test]
fn sections_format_with_quoted_empty_string() {
    let v = infer_json(&[&fixture("sections.txt")], 0);
    assert_eq!(v["cost"], 65);
    let regex = v["regex"].as_str().expect("regex");
    assert_eq!(
        verdicts(regex, &["0", "000", "", "1", "01"]),
        [true, true, false, false, false]
    );
    // The same file named explicitly.
    let w = infer_json(&["--format", "sections", &fixture("sections.txt")], 0);
    assert_eq!(w["cost"], 65);
}

#[test]
fn json_lines_format_with_alphabet() {
    // W|I: 10 + 10 + 20 under Table 4.
    let v = infer_json(
        &[
            "--cost",
            "table4",
            "--alphabet",
            "WISG",
            &fixture("examples.jsonl"),
        ],
        0,
    );
    assert_eq!(v["cost"], 40);
    let regex = v["regex"].as_str().expect("regex");
    assert_eq!(
        verdicts(regex, &["W", "I", "", "S", "WI", "G"]),
        [true, true, false, false, false, false]
    );
}

#[test]
fn top_k_lists_solutions_that_differ_on_the_infixes() {
    // The infixes of sections.txt are its examples plus "00": exactly two distinct
    // consistent languages exist on them (with and without "00"), so K = 3 exhausts.
    let v = infer_json(&["--top-k", "3", &fixture("sections.txt")], 0);
    assert_eq!(v["stop_reason"], "exhausted");
    let solutions = v["solutions"].as_array().expect("solutions");
    assert_eq!(solutions.len(), 2, "{v}");
    let costs: Vec<u64> = solutions
        .iter()
        .map(|s| s["cost"].as_u64().expect("cost"))
        .collect();
    assert_eq!(costs[0], 65);
    assert!(costs[0] <= costs[1], "{costs:?}");
    assert_eq!(v["regex"], solutions[0]["regex"]);
    let on_00: Vec<bool> = solutions
        .iter()
        .map(|s| verdicts(s["regex"].as_str().expect("regex"), &["00"])[0])
        .collect();
    assert_ne!(on_00[0], on_00[1], "{v}");
}

#[test]
fn stdin_and_human_output() {
    let o = rerl_stdin(&["infer", "-"], "+ 0\n+ 00\n-\n- 1\n");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("cost: 65"), "{out}");
    assert!(out.contains("infixes"), "{out}");
}

#[test]
fn verbose_reports_levels_on_stderr() {
    let o = rerl(&["infer", "--verbose", &fixture("lines.txt")]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("cost level"), "{}", stderr(&o));
}

#[test]
fn limit_reached_exits_1_with_null_regex() {
    // Every consistent regex costs at least 65 under Table 2.
    let v = infer_json(&["--max-cost", "30", &fixture("lines.txt")], 1);
    assert!(v["regex"].is_null(), "{v}");
    assert!(v["cost"].is_null(), "{v}");
    assert_eq!(v["stop_reason"], "max_cost");
    assert_eq!(v["solutions"], serde_json::json!([]));
    let o = rerl(&["infer", "--max-cost", "30", &fixture("lines.txt")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("no regex found"), "{}", stdout(&o));
}

#[test]
fn unknown_symbol_names_file_line_and_symbol() {
    let file = fixture("unknown_symbol.txt");
    let o = rerl(&["infer", "--alphabet", "01", &file]);
    assert_bad_input(&o, &[&file, "line 3", "'2'", "\"012\""]);
}

#[test]
fn contradiction_names_string_and_both_lines() {
    let file = fixture("contradiction.txt");
    let o = rerl(&["infer", &file]);
    assert_bad_input(&o, &[&file, "\"01\"", "line 1", "line 3"]);
}

#[test]
fn malformed_line_names_line_and_content() {
    let file = fixture("malformed.txt");
    let o = rerl(&["infer", &file]);
    assert_bad_input(&o, &[&file, "line 2", "\"* 1\""]);
    // The same text forced into the JSON Lines format fails on its first line.
    let o = rerl(&["infer", "--format", "jsonl", &file]);
    assert_bad_input(&o, &[&file, "line 1"]);
}

#[test]
fn unknown_cost_key_is_named() {
    let o = rerl(&[
        "infer",
        "--cost",
        "symbol=20,concat=5,union=30,star=20,option=20,epsilon=20,kleene=3",
        &fixture("lines.txt"),
    ]);
    assert_bad_input(&o, &["kleene"]);
    let o = rerl(&["cost", "--cost", "table9", "a*"]);
    assert_bad_input(&o, &["table9"]);
}

#[test]
fn empty_file_says_no_examples() {
    let file = fixture("empty.txt");
    let o = rerl(&["infer", &file]);
    assert_bad_input(&o, &[&file, "no examples"]);
}

#[test]
fn missing_file_and_bad_usage_exit_2() {
    let o = rerl(&["infer", "no/such/file.txt"]);
    assert_bad_input(&o, &["no/such/file.txt"]);
    let o = rerl(&["infer", "--format", "csv", &fixture("lines.txt")]);
    assert_bad_input(&o, &["csv"]);
    let o = rerl(&["infer", "--top-k", "0", &fixture("lines.txt")]);
    assert_bad_input(&o, &["top-k"]);
    let o = rerl(&["infer", "--alphabet", "0*", &fixture("lines.txt")]);
    assert_bad_input(&o, &["'*'"]);
    let o = rerl(&[]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn match_prints_accept_and_reject() {
    let o = rerl(&["match", "(0|1)*1", "01", "10", ""]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stdout(&o), "accept 01\nreject 10\nreject \"\"\n");
    // The paper's `+` for union, and a symbol the regex does not use.
    assert_eq!(verdicts("(0+1)*1", &["01", "10", "2"]), [true, false, false]);
}

#[test]
fn match_rejects_bad_regex_and_foreign_symbols() {
    let o = rerl(&["match", "(01", "0"]);
    assert_bad_input(&o, &["(01"]);
    let o = rerl(&["match", "--alphabet", "01", "0*", "02"]);
    assert_bad_input(&o, &["\"02\"", "'2'"]);
}

#[test]
fn cost_prints_total_and_explains() {
    // (0?1)* under Table 2: 0? = 40, then 1 = 20 and one concat 5, then star 20.
    let o = rerl(&["cost", "(0?1)*"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stdout(&o), "85\n");
    let o = rerl(&["cost", "--cost", "table4", "(W+I)G*"]);
    assert_eq!(stdout(&o), "75\n");
    let o = rerl(&["cost", "--cost", "table4", "--explain", "(W|I)G*"]);
    let out = stdout(&o);
    let first = out.lines().next().expect("a first row");
    assert!(first.starts_with("(W|I)G*") && first.contains("75"), "{out}");
    assert!(out.contains("union 1 x 20"), "{out}");
    assert_eq!(out.lines().count(), 6, "{out}");
}

#[test]
fn help_shows_examples() {
    for sub in ["infer", "match", "cost"] {
        let o = rerl(&[sub, "--help"]);
        assert_eq!(o.status.code(), Some(0));
        assert!(stdout(&o).contains("Examples:"), "{sub}: {}", stdout(&o));
    }
}

/// `rerl infer` with `flags` on (01)^5000: 20,000 infixes and about 10^8 splits, refused
/// before any table is built; it must exit 1.
fn infer_too_large(flags: &[&str]) -> Output {
    let input = format!("+ {}\n- 1\n", "01".repeat(5000));
    let args = [&["infer"], flags, &["-"]].concat();
    let o = rerl_stdin(&args, &input);
    assert_eq!(o.status.code(), Some(1), "stderr {}", stderr(&o));
    o
}

#[test]
fn tables_too_large_for_memory_exit_1_with_the_numbers() {
    let o = infer_too_large(&["--timeout", "5"]);
    let err = stderr(&o);
    assert!(
        err.contains("20000 distinct infixes") && err.contains("MiB") && err.contains("768 MiB"),
        "{err}"
    );
    assert!(
        stdout(&o).contains("no regex found: stopped by memory"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn long_strings_in_errors_are_cut() {
    let long = "0".repeat(3000);
    let input = format!("+ {long}\n- {long}\n");
    let o = rerl_stdin(&["infer", "-"], &input);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("(3000 characters)") && err.len() < 400, "{err}");
}

#[test]
fn threads_flag_gives_the_same_answer() {
    let one = infer_json(&["--threads", "1", &fixture("lines.txt")], 0);
    let two = infer_json(&["--threads", "2", &fixture("lines.txt")], 0);
    assert_eq!(one["regex"], two["regex"]);
    assert_eq!(one["stats"]["languages"], two["stats"]["languages"]);
}

#[test]
fn incremental_flag_keeps_the_cost_and_says_what_was_searched() {
    let never = infer_json(&["--incremental", "never", &fixture("lines.txt")], 0);
    let always = infer_json(&["--incremental", "always", &fixture("lines.txt")], 0);
    assert_eq!(never["cost"], 65);
    assert_eq!(always["cost"], 65);
    assert_eq!(never["stats"]["rounds"], 0);
    assert_eq!(never["stats"]["examples_searched"], 4);
    assert!(
        always["stats"]["rounds"].as_u64().is_some_and(|r| r >= 1),
        "{}",
        always["stats"]
    );
    let o = rerl(&[
        "infer",
        "--incremental",
        "always",
        "--verbose",
        &fixture("lines.txt"),
    ]);
    assert!(stdout(&o).contains("incremental: "), "{}", stdout(&o));
    assert!(
        stderr(&o).contains("round 1 of the incremental search, on 1 of the 4 examples"),
        "{}",
        stderr(&o)
    );
    let o = rerl(&["infer", "--incremental", "sometimes", &fixture("lines.txt")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("sometimes"), "{}", stderr(&o));
}

#[test]
fn max_memory_flag_sets_the_limit() {
    let o = infer_too_large(&["--max-memory", "100"]);
    assert!(stderr(&o).contains("limit of 100 MiB"), "{}", stderr(&o));
}
