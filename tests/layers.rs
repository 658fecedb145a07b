//! The layer table of ARCHITECTURE.md, enforced: a crate may depend only on crates of strictly
//! lower layers; and its heavy-dependency table: candle, the regex engine, plotters and pyo3
//! appear only in the crates it names. Reads `cargo metadata` (and `cargo tree` for what a
//! library compiles).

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
    ("rerl-py", 5),
    ("xtask", 5),
    ("tests", 6),
];

/// What `cargo ARGS` prints, run in the workspace; a failure fails the test with cargo's stderr.
fn cargo(args: &[&str]) -> Vec<u8> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo {} failed: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

fn metadata() -> serde_json::Value {
    let out = cargo(&["metadata", "--format-version", "1", "--no-deps", "--offline"]);
    serde_json::from_slice(&out).expect("cargo metadata prints JSON")
}

/// The workspace's packages in `cargo metadata`'s answer.
fn packages(meta: &serde_json::Value) -> &[serde_json::Value] {
    meta["packages"].as_array().expect("packages")
}

/// The dependencies of a package of [`packages`].
fn dependencies(package: &serde_json::Value) -> &[serde_json::Value] {
    package["dependencies"].as_array().expect("dependencies")
}

/// The name of a package or a dependency.
fn name(entry: &serde_json::Value) -> &str {
    entry["name"].as_str().expect("name")
}

/// Every edge `from -> to` between workspace crates that breaks the table (same or higher layer),
/// including dev- and build-dependencies.
fn violations(meta: &serde_json::Value, layers: &BTreeMap<&str, u32>) -> Vec<String> {
    let mut bad = Vec::new();
    for package in packages(meta) {
        let from = name(package);
        let Some(&from_layer) = layers.get(from) else {
            bad.push(format!("crate {from} is not in the layer table"));
            continue;
        };
        for dep in dependencies(package) {
            let to = name(dep);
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
    let names: Vec<&str> = packages(&meta).iter().map(name).collect();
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

/// How a crate may use a heavy dependency.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Use {
    /// Any dependency kind.
    Any,
    /// Only as an optional normal dependency (behind a cargo feature).
    Optional,
    /// Only as a dev-dependency (tests, examples).
    Dev,
}

/// (heavy dependency, the crates that may use it and how). Keep in sync with the heavy
/// dependency table of ARCHITECTURE.md. A crate named here need not exist (`rerl-py` is added
/// by the Python binding); a crate not named may not use the dependency at all.
const HOMES: &[(&str, &[(&str, Use)])] = &[
    ("candle-core", &[("rerl-baselines", Use::Any)]),
    ("candle-nn", &[("rerl-baselines", Use::Any)]),
    ("regex-automata", &[("rerl-lang", Use::Any)]),
    ("regex-syntax", &[("rerl-lang", Use::Any)]),
    (
        "plotters",
        &[
            ("rerl-envs", Use::Optional),
            ("rerl-baselines", Use::Dev),
            ("rerl-experiments", Use::Any),
            ("xtask", Use::Any),
        ],
    ),
    ("pyo3", &[("rerl-py", Use::Any)]),
];

/// Libraries that must not compile plotters, even through another crate's default features.
const WITHOUT_PLOTTERS: &[&str] = &[
    "rerl-lang",
    "rerl-eval",
    "rerl-synth",
    "rerl-reward",
    "rerl-baselines",
];

/// Every dependency edge on a heavy dependency that [`HOMES`] does not allow.
fn misplaced(meta: &serde_json::Value) -> Vec<String> {
    let mut bad = Vec::new();
    for package in packages(meta) {
        let from = name(package);
        for dep in dependencies(package) {
            let to = name(dep);
            let Some((_, homes)) = HOMES.iter().find(|(name, _)| *name == to) else {
                continue;
            };
            let kind = dep["kind"].as_str().unwrap_or("normal");
            let optional = dep["optional"].as_bool().unwrap_or(false);
            let allowed = homes.iter().find(|(name, _)| *name == from).map(|&(_, how)| how);
            let ok = match allowed {
                None => false,
                Some(Use::Any) => true,
                Some(Use::Optional) => optional && kind == "normal",
                Some(Use::Dev) => kind == "dev",
            };
            if !ok {
                let how = if optional {
                    format!("optional {kind}")
                } else {
                    kind.to_string()
                };
                let rule = match allowed {
                    None => "not allowed there".to_string(),
                    Some(how) => format!("allowed there only as {how:?}"),
                };
                bad.push(format!("{from} -> {to} ({how} dependency; {rule})"));
            }
        }
    }
    bad
}

#[test]
fn heavy_dependencies_live_where_the_table_says() {
    let bad = misplaced(&metadata());
    assert!(
        bad.is_empty(),
        "misplaced heavy dependencies:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_check_catches_a_misplaced_heavy_dependency() {
    let dep = |name: &str, kind: Option<&str>, optional: bool| serde_json::json!({"name": name, "kind": kind, "optional": optional});
    let meta = serde_json::json!({"packages": [
        {"name": "rerl-lang", "dependencies": [dep("regex-automata", None, false)]},
        {"name": "rerl-reward", "dependencies": [dep("candle-core", None, false)]},
        {"name": "rerl-envs", "dependencies": [dep("plotters", None, false)]},
        {"name": "rerl-baselines", "dependencies": [dep("plotters", Some("dev"), false), dep("candle-nn", None, false)]},
        {"name": "xtask", "dependencies": [dep("plotters", None, false), dep("pyo3", None, false)]},
    ]});
    assert_eq!(
        misplaced(&meta),
        vec![
            "rerl-reward -> candle-core (normal dependency; not allowed there)".to_string(),
            "rerl-envs -> plotters (normal dependency; allowed there only as Optional)".to_string(),
            "xtask -> pyo3 (normal dependency; not allowed there)".to_string(),
        ]
    );
}

/// The rows of ARCHITECTURE.md's `| dependency | allowed in |` table, as (dependency, crate,
/// use) triples; a crate marked `(optional)` or `(dev)` may use it only so.
fn documented_homes() -> Vec<(String, String, Use)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../ARCHITECTURE.md");
    let text = std::fs::read_to_string(path).expect("ARCHITECTURE.md exists");
    let mut lines = text
        .lines()
        .skip_while(|l| !l.starts_with("| dependency | allowed in |"));
    assert!(
        lines.next().is_some(),
        "ARCHITECTURE.md has a `| dependency | allowed in |` table"
    );
    let mut out = Vec::new();
    for line in lines.skip(1).take_while(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let [_, deps, crates, _] = cells.as_slice() else {
            panic!("ARCHITECTURE.md: a heavy-dependency row has two cells: {line}");
        };
        for dep in deps.split(',') {
            for home in crates.split(',') {
                let home = home.trim();
                let (name, how) = match home.split_once(' ') {
                    None => (home, Use::Any),
                    Some((name, "(optional)")) => (name, Use::Optional),
                    Some((name, "(dev)")) => (name, Use::Dev),
                    Some(_) => panic!("ARCHITECTURE.md: cannot read {home:?} in {line}"),
                };
                out.push((
                    dep.trim().trim_matches('`').to_string(),
                    name.trim_matches('`').to_string(),
                    how,
                ));
            }
        }
    }
    out
}

#[test]
fn architecture_md_states_the_same_homes() {
    let mut documented = documented_homes();
    documented.sort();
    let mut enforced: Vec<(String, String, Use)> = HOMES
        .iter()
        .flat_map(|&(dep, homes)| {
            homes
                .iter()
                .map(move |&(c, how)| (dep.to_string(), c.to_string(), how))
        })
        .collect();
    enforced.sort();
    assert_eq!(
        documented, enforced,
        "ARCHITECTURE.md's heavy-dependency table and HOMES in tests/layers.rs differ"
    );
}

#[test]
fn libraries_below_the_binaries_do_not_compile_plotters() {
    let meta = metadata();
    let names: Vec<&str> = packages(&meta).iter().map(name).collect();
    for krate in WITHOUT_PLOTTERS.iter().filter(|c| names.contains(c)) {
        // One crate at a time: features are resolved as `cargo build -p CRATE` would.
        let out = cargo(&[
            "tree",
            "--offline",
            "-e",
            "normal,build",
            "--prefix",
            "none",
            "-p",
            krate,
        ]);
        let tree = String::from_utf8_lossy(&out);
        assert!(
            !tree.lines().any(|l| l.starts_with("plotters ")),
            "{krate} compiles plotters (a rerl-envs dependency without `default-features = false`?)"
        );
    }
}
