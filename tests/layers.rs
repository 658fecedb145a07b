//! The layer table of ARCHITECTURE.md, enforced: a crate may depend only on crates of strictly
//! lower layers. Reads `cargo metadata`.

use std::collections::BTreeMap;
use std::process::Command;

/// (crate, layer). Keep in sync with ARCHITECTURE.md.
const LAYERS: &[(&str, u32)] = &[
    ("rerl-lang", 0),
    ("rerl-eval", 0),
    ("rerl-synth", 1),
    ("rerl-envs", 1),
    ("rerl-reward", 2),
    ("rerl-baselines", 3),
    ("rerl-experiments", 4),
    ("rerl-cli", 5),
    ("xtask", 5),
    ("tests", 6),
];

fn metadata() -> serde_json::Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON")
}

/// Every edge `from -> to` between workspace crates that breaks the table (same or higher layer),
/// including dev- and build-dependencies.
fn violations(meta: &serde_json::Value, layers: &BTreeMap<&str, u32>) -> Vec<String> {
    let mut bad = Vec::new();
    for package in meta["packages"].as_array().expect("packages") {
        let from = package["name"].as_str().expect("name");
        let Some(&from_layer) = layers.get(from) else {
            bad.push(format!("crate {from} is not in the layer table"));
            continue;
        };
        for dep in package["dependencies"].as_array().expect("dependencies") {
            let to = dep["name"].as_str().expect("dependency name");
            if let Some(&to_layer) = layers.get(to) {
                if to_layer >= from_layer {
                    bad.push(format!("{from} (layer {from_layer}) -> {to} (layer {to_layer})"));
                }
            }
        }
    }
    bad
}

#[test]
fn crates_depend_only_on_lower_layers() {
    let layers: BTreeMap<&str, u32> = LAYERS.iter().copied().collect();
    let bad = violations(&metadata(), &layers);
    assert!(bad.is_empty(), "layer violations:\n{}", bad.join("\n"));
}

#[test]
fn the_check_catches_an_upward_edge() {
    let meta = serde_json::json!({"packages": [
        {"name": "rerl-lang", "dependencies": [{"name": "rerl-synth"}]},
        {"name": "rerl-synth", "dependencies": [{"name": "rerl-lang"}]},
    ]});
    let layers: BTreeMap<&str, u32> = LAYERS.iter().copied().collect();
    assert_eq!(
        violations(&meta, &layers),
        vec!["rerl-lang (layer 0) -> rerl-synth (layer 1)".to_string()]
    );
}

#[test]
fn every_workspace_crate_is_in_the_table() {
    let meta = metadata();
    let names: Vec<&str> = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    for (name, _) in LAYERS {
        assert!(
            names.contains(name),
            "layer table names {name}, which is not a workspace crate"
        );
    }
}

/// The `| layer | crates |` table of ARCHITECTURE.md, as (crate, layer) pairs.
fn documented_layers() -> Vec<(String, u32)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../ARCHITECTURE.md");
    let text = std::fs::read_to_string(path).expect("ARCHITECTURE.md exists");
    let mut out = Vec::new();
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // A row looks like `| 1 | `rerl-synth`, `rerl-envs` |`.
        let [_, layer, crates, _] = cells.as_slice() else {
            continue;
        };
        let Ok(layer) = layer.parse::<u32>() else { continue };
        for name in crates.split(',') {
            out.push((name.trim().trim_matches('`').to_string(), layer));
        }
    }
    out
}

#[test]
fn architecture_md_states_the_same_layers() {
    let mut documented = documented_layers();
    documented.sort();
    let mut enforced: Vec<(String, u32)> = LAYERS.iter().map(|&(c, l)| (c.to_string(), l)).collect();
    enforced.sort();
    assert_eq!(
        documented, enforced,
        "ARCHITECTURE.md's layer table and LAYERS in tests/layers.rs differ"
    );
}
