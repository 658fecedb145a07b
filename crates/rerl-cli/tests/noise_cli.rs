//! `rerl infer --noise LAMBDA`: the objective `cost + LAMBDA · errors` over every demonstration
//! (repeats counted, a string may carry both labels), and the misclassified lines it reports,
//! checked against `rerl match` on the file's own lines.

mod common;

use std::process::Output;

use common::{fixture, text};

fn rerl(args: &[&str], input: Option<&str>) -> Output {
    common::rerl_stdin(args, input.unwrap_or(""))
}

/// `rerl infer --json ARGS`, its exit status checked, its one object returned.
fn infer_json(args: &[&str], input: Option<&str>, status: i32) -> serde_json::Value {
    common::infer_json(args, input.unwrap_or(""), status)
}

/// The `(line, label)` of every `+ s` / `- s` line of `file_text`.
fn demonstrations(file_text: &str) -> Vec<(usize, bool, String)> {
    file_text
        .lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let label = match l.chars().next()? {
                '+' => true,
                '-' => false,
                _ => return None,
            };
            Some((i + 1, label, l[1..].trim().to_string()))
        })
        .collect()
}

/// The lines `regex` gets wrong, by `rerl match`, as `(line, label)`.
fn wrong_lines(regex: &str, demos: &[(usize, bool, String)]) -> Vec<(usize, bool)> {
    let mut args = vec!["match", "--json", regex];
    args.extend(demos.iter().map(|(_, _, s)| s.as_str()));
    let o = rerl(&args, None);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(&text(&o.stdout)).expect("JSON");
    let results = v["results"].as_array().expect("results");
    demos
        .iter()
        .zip(results)
        .filter(|((_, label, _), r)| r["accepted"].as_bool().expect("accepted") != *label)
        .map(|((line, label, _), _)| (*line, *label))
        .collect()
}

fn reported(solution: &serde_json::Value) -> Vec<(usize, bool)> {
    solution["misclassified"]
        .as_array()
        .expect("misclassified")
        .iter()
        .map(|w| {
            (
                w["line"].as_u64().expect("line") as usize,
                w["label"].as_bool().expect("label"),
            )
        })
        .collect()
}

#[test]
fn noise_trades_a_mislabelled_line_for_cost() {
    let file = fixture("noisy.txt");
    // Without noise tolerance the cheapest regex that gets every line right.
    let exact = infer_json(&[&file], None, 0);
    assert_eq!(exact["cost"], 115, "{exact}");
    assert_eq!(exact["solutions"][0]["errors"], 0);
    assert_eq!(exact["solutions"][0]["misclassified"], serde_json::json!([]));
    assert!(exact["solutions"][0].get("objective").is_none(), "{exact}");
    // With it, 0* (40) and one error at 50 beat it.
    let v = infer_json(&["--noise", "50", &file], None, 0);
    assert_eq!(v["stop_reason"], "found", "{v}");
    assert_eq!(v["regex"], "0*");
    assert_eq!(v["cost"], 40);
    let best = &v["solutions"][0];
    assert_eq!(best["errors"], 1);
    assert_eq!(best["objective"], 90, "{v}");
    assert_eq!(
        best["misclassified"],
        serde_json::json!([{"line": 10, "label": false}])
    );
    // Trimming set line 10 aside (no regex right on it costs below 40 + 50) and found the
    // answer; its floor under every consistent regex (90) proves it, so the consistent search
    // does not run. Without trimming (`--incremental never`) that search finds 0|(00)* (115),
    // and the answer is the same.
    assert_eq!(v["stats"]["lower_bound"], 90, "{v}");
    assert_eq!(v["stats"]["trimmed"]["objective"], 90, "{v}");
    assert_eq!(v["stats"]["trimmed"]["set_aside"], 1, "{v}");
    assert_eq!(v["stats"]["trimmed"]["answer"], true, "{v}");
    assert!(v["stats"].get("consistent_first").is_none(), "{v}");
    assert!(v["stats"].get("polished").is_none(), "{v}");
    let never = infer_json(&["--noise", "50", "--incremental", "never", &file], None, 0);
    assert_eq!(never["solutions"], v["solutions"], "{never}");
    assert_eq!(never["stats"]["consistent_first"]["cost"], 115, "{never}");
    assert_eq!(never["stats"]["consistent_first"]["answer"], false, "{never}");
    assert!(never["stats"].get("trimmed").is_none(), "{never}");
    // Whole floats are the same penalty; the text output names the line.
    let w = infer_json(&["--noise", "50.0", &file], None, 0);
    assert_eq!(w["solutions"], v["solutions"]);
    let o = rerl(&["infer", "--noise", "50", &file], None);
    assert_eq!(o.status.code(), Some(0));
    let out = text(&o.stdout);
    assert!(
        out.contains("0*\ncost: 40\n1 error: line 10 (-)\nobjective: 90\n"),
        "{out}"
    );
}

#[test]
fn misclassified_lines_are_what_match_says() {
    let file = fixture("noisy.txt");
    let demos = demonstrations(&std::fs::read_to_string(&file).unwrap());
    for lambda in ["0", "15", "100", "1000"] {
        let v = infer_json(&["--noise", lambda, "--top-k", "3", &file], None, 0);
        let solutions = v["solutions"].as_array().unwrap();
        assert!(!solutions.is_empty(), "{v}");
        for s in solutions {
            let regex = s["regex"].as_str().unwrap();
            let wrong = wrong_lines(regex, &demos);
            assert_eq!(reported(s), wrong, "lambda {lambda}, {regex}");
            assert_eq!(
                s["errors"].as_u64().unwrap() as usize,
                wrong.len(),
                "lambda {lambda}, {regex}"
            );
        }
    }
}

#[test]
fn repeats_count_and_a_string_may_carry_both_labels() {
    // Once positive and once negative: any regex of the least price that rejects 01 (20 under
    // Table 2) pays for line 1 alone.
    let once = "+ 01\n- 1\n- 01\n";
    let v = infer_json(&["--noise", "100", "-"], Some(once), 0);
    assert_eq!(v["cost"], 20, "{v}");
    assert_eq!(
        v["solutions"][0]["misclassified"],
        serde_json::json!([{"line": 1, "label": true}])
    );
    // Twice positive: accepting it (01, 45) and paying for the negative on line 3 is cheaper
    // than paying for both positives (20 + 2 x 100).
    let twice = "+ 01\n- 1\n- 01\n+ 01\n";
    let v = infer_json(&["--noise", "100", "-"], Some(twice), 0);
    assert_eq!(v["regex"], "01", "{v}");
    assert_eq!(v["solutions"][0]["errors"], 1);
    assert_eq!(
        v["solutions"][0]["misclassified"],
        serde_json::json!([{"line": 3, "label": false}])
    );
    // Without --noise the same text is still a contradiction naming both lines.
    let o = rerl(&["infer", "-"], Some(twice));
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(
        err.contains("\"01\"") && err.contains("line 1") && err.contains("line 3"),
        "{err}"
    );
}

#[test]
fn other_formats_name_their_own_lines() {
    let sections = "noisy zeros\n++\n0\n00\n--\n1\n000\n0000\n";
    let v = infer_json(&["--noise", "100", "-"], Some(sections), 0);
    for w in v["solutions"][0]["misclassified"].as_array().unwrap() {
        let line = w["line"].as_u64().unwrap() as usize;
        let content = sections.lines().nth(line - 1).unwrap();
        assert!(
            content.starts_with('0') || content.starts_with('1'),
            "line {line}: {content:?}"
        );
    }
    let jsonl = "{\"trajectory\": \"WI\", \"label\": true}\n\n{\"trajectory\": \"WI\", \"label\": false}\n";
    let v = infer_json(&["--noise", "100", "-"], Some(jsonl), 0);
    let wrong = reported(&v["solutions"][0]);
    assert_eq!(wrong.len(), 1, "{v}");
    assert!(wrong == [(1, true)] || wrong == [(3, false)], "{v}");
}

#[test]
fn bad_lambdas_are_refused_by_name() {
    for (bad, needle) in [
        ("0.5", "not a whole number"),
        ("-3", "negative"),
        ("lots", "not a number"),
        ("1e12", "larger than"),
    ] {
        let arg = format!("--noise={bad}");
        let o = rerl(&["infer", &arg, &fixture("noisy.txt")], None);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let err = text(&o.stderr);
        assert!(err.contains("--noise") && err.contains(needle), "{bad}: {err}");
    }
}

#[test]
fn a_limit_leaves_the_best_so_far_unproven() {
    // Every regex of cost <= 20 is considered, none proven least: exit 1, the answer kept.
    let v = infer_json(
        &["--noise", "50", "--max-cost", "20", &fixture("noisy.txt")],
        None,
        1,
    );
    assert_eq!(v["stop_reason"], "max_cost", "{v}");
    let best = &v["solutions"][0];
    assert_eq!(best["cost"], 20);
    let demos = demonstrations(&std::fs::read_to_string(fixture("noisy.txt")).unwrap());
    assert_eq!(
        reported(best),
        wrong_lines(best["regex"].as_str().unwrap(), &demos)
    );
}

/// A noisy search that a memory limit ends unproven polishes its answer: one edit takes the
/// cheap `(B|C|D|F)*` (14 errors) to one that pays for far fewer. The polished answer's
/// objective is its cost plus λ times its errors, the bound proven stays below it, and a
/// proven search (the test above) reports no polishing.
#[test]
fn a_partial_noisy_search_polishes_its_answer() {
    let file = fixture("noisy-partial.txt");
    let args = [
        "--noise",
        "200",
        "--cost",
        "table4",
        "--alphabet",
        "ABCDEF",
        "--threads",
        "1",
        "--timeout",
        "0",
        "--max-memory",
        "32",
        &file,
    ];
    let v = infer_json(&args, None, 1);
    assert_eq!(v["stop_reason"], "memory", "{v}");
    let best = &v["solutions"][0];
    let objective = best["cost"].as_u64().unwrap() + 200 * best["errors"].as_u64().unwrap();
    assert_eq!(best["objective"].as_u64(), Some(objective), "{v}");
    let p = &v["stats"]["polished"];
    assert_eq!(p["answer"], true, "{v}");
    assert_eq!(p["objective"].as_u64(), Some(objective), "{v}");
    assert!(p["from"].as_u64().unwrap() > objective, "{v}");
    assert!(p["moves"].as_u64().unwrap() >= 1, "{v}");
    let bound = v["stats"]["lower_bound"].as_u64().unwrap();
    assert!(bound < objective, "{v}");
    assert_eq!(
        best["misclassified"].as_array().unwrap().len() as u64,
        best["errors"].as_u64().unwrap()
    );
    // The same run twice gives the same answer (no time limit: the climb is deterministic).
    let again = infer_json(&args, None, 1);
    assert_eq!(again["solutions"], v["solutions"]);
    let out = text(&rerl(&["infer"].iter().chain(&args).copied().collect::<Vec<_>>(), None).stdout);
    assert!(out.contains("polishing last: objective "), "{out}");
    assert!(out.contains(&format!("\nobjective: {objective}\n")), "{out}");
    assert!(
        out.contains("stopped by memory before the answer's objective was proven least"),
        "{out}"
    );
    let gap = format!(
        "at least {bound} (the answer's {objective}, a gap of {})",
        objective - bound
    );
    assert!(out.contains(&gap), "{out}");
}
