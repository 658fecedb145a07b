//! `rerl act` end to end: a plan that matches, no plan, JSON shape, a bad regex.

mod common;

use common::{rerl, text};

#[test]
fn json_plan_is_accepted_and_feasible() {
    let o = rerl(&[
        "act",
        "--world",
        "crafting",
        "--counts",
        "W=1,I=1,G=1",
        "--seed",
        "4",
        "--task",
        "c5",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let t = v["trajectory"].as_str().unwrap();
    // With one of each object, a pickaxe and one gem is the only way to satisfy c5.
    assert!(t == "WISG" || t == "IWSG", "{t}");
    let steps = v["steps"].as_u64().unwrap();
    assert_eq!(v["actions"].as_array().unwrap().len() as u64, steps);
    assert!(
        v["actions"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|a| a == &"toggle")
            .count()
            == 1
    );
}

#[test]
fn no_plan_exits_1_and_bad_regex_exits_2() {
    let o = rerl(&["act", "--world", "crafting", "--seed", "0", "--regex", "GGG"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stdout).contains("no feasible trajectory"));
    let o = rerl(&["act", "--world", "crafting", "--seed", "0", "--regex", "WX"]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(err.contains("'X'") && err.contains("position 1"), "{err}");
}
