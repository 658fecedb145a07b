//! `rerl env` end to end: drawing, listing trajectories, fixed objects, and bad values.

mod common;

use common::{rerl, stderr, stdout};

#[test]
fn five_copies_list_five_trajectories() {
    let o = rerl(&[
        "env",
        "trajectories",
        "--world",
        "collection",
        "--objects",
        "01C,01C,01C,01C,01C",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "5");
    assert_eq!(
        lines[1..],
        ["01C", "01C01C", "01C01C01C", "01C01C01C01C", "01C01C01C01C01C"]
    );
}

#[test]
fn json_count_matches_the_list_and_is_seeded() {
    let args = [
        "env",
        "trajectories",
        "--world",
        "crafting",
        "--seed",
        "4",
        "--counts",
        "W=1,I=1,G=1",
        "--json",
    ];
    let o = rerl(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
    // 170 strings over W I S G with at most one W, I, G and two S (see rerl-envs' crafting tests).
    assert_eq!(v["count"], 170);
    assert_eq!(v["trajectories"].as_array().unwrap().len(), 170);
    assert_eq!(v["world"], "crafting");
    assert_eq!(stdout(&rerl(&args)), stdout(&o));
}

#[test]
fn show_draws_the_grid_and_a_route_and_writes_a_png() {
    let png = std::env::temp_dir().join(format!("rerl-env-cli-{}.png", std::process::id()));
    let png_arg = png.display().to_string();
    let o = rerl(&[
        "env", "show", "--world", "crafting", "--seed", "3", "--route", "ISWS", "--png", &png_arg,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("crafting, seed 3: "), "{}", lines[0]);
    assert_eq!(lines[1], "#".repeat(51));
    assert!(text.contains(" S ") && text.contains(" * "));
    assert!(text.contains("4. step"));
    let bytes = std::fs::read(&png).expect("the PNG was written");
    assert_eq!(&bytes[1..4], b"PNG");
    std::fs::remove_file(&png).ok();
}

#[test]
fn bad_values_name_the_bad_token() {
    let cases: [(&[&str], &str); 5] = [
        (&["--world", "collection", "--objects", "01C,0C1,10B"], "\"0C1\""),
        (&["--world", "crafting", "--counts", "W=2,I=x,G=1"], "\"I=x\""),
        (&["--world", "crafting", "--counts", "W=2,I=1"], "\"G\""),
        (&["--world", "kitchen"], "\"kitchen\""),
        (
            &["--world", "crafting", "--objects", "01C"],
            "--objects is for the collection",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["env", "trajectories"];
        args.extend_from_slice(extra);
        let o = rerl(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
    let o = rerl(&[
        "env",
        "trajectories",
        "--world",
        "crafting",
        "--counts",
        "W=9,I=9,G=9",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("more than the 2000000"), "{}", stderr(&o));
    let o = rerl(&["env", "show", "--world", "crafting", "--route", "SSS"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("station visits"), "{}", stderr(&o));
}

#[test]
fn tasks_lists_fifteen() {
    let o = rerl(&["env", "tasks", "--json"]);
    assert!(o.status.success());
    let lines: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 15);
    assert_eq!(lines[0]["id"], "c1");
    assert_eq!(lines[0]["regex"], "ISW*S");
}
