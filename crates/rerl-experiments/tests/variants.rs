//! The sensitivity sweep's variant specs (`experiments/sensitivity.toml`): each one parses,
//! expands, records into its own folder, and differs from its figure's `paper.toml` in exactly
//! one choice (besides its name, title, figures folder, and running only the tasks or models the
//! choice bears on).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use rerl_experiments::variants::VariantList;
use rerl_experiments::{expand, SpecFile};
use toml::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The spec as leaf paths: models keyed by their `model`, lists of strings as sets; `name`,
/// `title` and `figures` left out.
fn leaves(value: &Value, path: String, out: &mut BTreeMap<String, Value>) {
    match value {
        Value::Table(t) => {
            for (k, v) in t {
                if path.is_empty() && ["name", "title", "figures"].contains(&k.as_str()) {
                    continue;
                }
                leaves(v, format!("{path}.{k}"), out);
            }
        }
        Value::Array(items) if items.iter().all(Value::is_table) => {
            for item in items {
                let model = item.get("model").and_then(Value::as_str).unwrap_or("?");
                leaves(item, format!("{path}[{model}]"), out);
            }
        }
        other => {
            out.insert(path, other.clone());
        }
    }
}

fn flat(path: &Path) -> BTreeMap<String, Value> {
    let value: Value = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut out = BTreeMap::new();
    leaves(&value, String::new(), &mut out);
    out
}

fn strings(v: &Value) -> BTreeSet<String> {
    v.as_array()
        .map(|a| a.iter().filter_map(|s| s.as_str().map(str::to_string)).collect())
        .unwrap_or_default()
}

/// The keys whose values `variant` changes from `paper` (tasks may be a subset).
fn changes(paper: &BTreeMap<String, Value>, variant: &BTreeMap<String, Value>, shown: &str) -> Vec<String> {
    let mut changed = Vec::new();
    // Keys paper.toml leaves at their defaults.
    let defaults: BTreeMap<&str, Value> = [
        ("distinct_on", Value::String("test".into())),
        ("ties", Value::String("first".into())),
        ("test_objects", Value::String("same".into())),
    ]
    .into_iter()
    .collect();
    for (key, value) in variant {
        let default = key.rsplit('.').next().and_then(|leaf| defaults.get(leaf));
        let before = paper
            .get(key)
            .or(default)
            .unwrap_or_else(|| panic!("{shown}: {key} is not in paper.toml"));
        if key.ends_with(".tasks") {
            assert!(strings(value).is_subset(&strings(before)), "{shown}: tasks");
        } else if value != before {
            changed.push(key.clone());
        }
    }
    changed
}

#[test]
fn every_variant_differs_from_its_paper_spec_in_one_choice() {
    let list = VariantList::read(&repo().join("experiments/sensitivity.toml")).unwrap();
    assert!(list.variants.len() >= 18, "{} variants", list.variants.len());
    let mut folders = BTreeSet::new();
    for path in list.specs() {
        let shown = path.display().to_string();
        let spec = SpecFile::read(&path).unwrap_or_else(|e| panic!("{e}"));
        let stem = path.file_stem().unwrap().to_str().unwrap();
        let figure = path.parent().unwrap().file_name().unwrap().to_str().unwrap();
        assert_eq!(spec.spec.name, stem, "{shown}");
        assert_eq!(spec.spec.figure, figure, "{shown}");
        assert!(folders.insert((figure.to_string(), stem.to_string())), "{shown}");
        assert!(!expand(&spec.spec).unwrap().is_empty(), "{shown}: no cells");
        let paper = flat(&path.with_file_name("paper.toml"));
        let variant = flat(&path);
        let changed = changes(&paper, &variant, &shown);
        let entry = &list.variants[list.specs().iter().position(|p| *p == path).unwrap()];
        if entry.combines.is_empty() {
            // One choice; K > 1 with its solutions distinct on the training demonstrations (the
            // inductive reading) is one reading of RERL's posterior, in two keys.
            let inductive_k =
                changed == [".bars.models[RERL].distinct_on", ".bars.models[RERL].k"].map(String::from);
            assert!(changed.len() == 1 || inductive_k, "{shown}: changes {changed:?}");
        } else {
            // A combination changes exactly what its single-choice variants change, to their
            // values.
            assert_eq!(entry.combines.len(), 2, "{shown}: combines two choices");
            let mut expected = BTreeMap::new();
            for single in &entry.combines {
                let single_path = list.path.parent().unwrap().join(single);
                let single_flat = flat(&single_path);
                for key in changes(&paper, &single_flat, &shown) {
                    expected.insert(key.clone(), single_flat[&key].clone());
                }
            }
            let got: BTreeMap<String, Value> =
                changed.iter().map(|k| (k.clone(), variant[k].clone())).collect();
            assert_eq!(got, expected, "{shown}: changes {changed:?}");
        }
        // Models left out are whole models: every key of a model present is present.
        for key in paper.keys().filter(|k| !variant.contains_key(*k)) {
            let model = key.split(']').next().unwrap();
            assert!(
                !variant.keys().any(|k| k.starts_with(model) && k.contains(']')),
                "{shown}: {key} left out of a model it keeps"
            );
        }
    }
}

/// The inductive K > 1 specs (issue 23): each is its transductive
/// counterpart with the K solutions distinct on the training demonstrations, the same cells
/// (keys and seeds) otherwise.
#[test]
fn the_inductive_specs_differ_from_the_transductive_in_distinct_on_only() {
    use rerl_experiments::registry::DistinctOn;
    use rerl_experiments::{CellSpec, ModelSpec};
    for (figure, k) in [("fig2", 3), ("fig2", 10), ("fig7", 3), ("fig7", 10)] {
        let dir = repo().join("experiments").join(figure);
        let (ours, theirs) = (
            dir.join(format!("rerl-k{k}-inductive.toml")),
            dir.join(format!("rerl-k{k}.toml")),
        );
        let (a, b) = (flat(&ours), flat(&theirs));
        let differ: Vec<&String> = a.keys().filter(|key| b.get(*key) != a.get(*key)).collect();
        assert_eq!(differ, [".bars.models[RERL].distinct_on"], "{}", ours.display());
        let cells = expand(&SpecFile::read(&ours).unwrap().spec).unwrap();
        let before = expand(&SpecFile::read(&theirs).unwrap().spec).unwrap();
        assert_eq!(cells.len(), before.len());
        for (c, d) in cells.iter().zip(&before) {
            assert_eq!((&c.key, c.seed), (&d.key, d.seed));
            let CellSpec::Bars(bars) = &c.spec else {
                panic!("{}", c.key)
            };
            let ModelSpec::Rerl(rerl) = &bars.model else {
                panic!("{}", c.key)
            };
            assert_eq!((rerl.k, rerl.distinct_on), (k, DistinctOn::Train), "{}", c.key);
        }
    }
}
