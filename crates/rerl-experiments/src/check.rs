//! Checks of spec values shared by the protocols. A failed check is an [`Invalid`]: the key,
//! relative to the table checked, and the typed [`SpecProblem`].

use std::collections::BTreeSet;

pub use crate::problem::{Invalid, SpecProblem};
use crate::registry::ModelSpec;

/// The outcome of a check.
pub type Check = std::result::Result<(), Invalid>;

/// The keys of a table that none of its fields takes. A table with a flattened part (its
/// protocol's own settings) collects them here and its validation refuses them: serde's
/// `deny_unknown_fields` cannot see through a flattened struct, and reports what it finds
/// only as a sentence.
pub type UnknownKeys = std::collections::BTreeMap<String, toml::Value>;

/// No unknown key.
pub fn no_unknown_keys(unknown: &UnknownKeys) -> Check {
    match unknown.keys().next() {
        Some(key) => Err(Invalid::at(key.as_str(), SpecProblem::UnknownKey)),
        None => Ok(()),
    }
}

/// A non-empty list.
pub fn non_empty<T>(key: &str, values: &[T]) -> Check {
    if values.is_empty() {
        return Err(Invalid::at(key, SpecProblem::Empty));
    }
    Ok(())
}

/// A positive count.
pub fn positive(key: &str, value: usize) -> Check {
    if value == 0 {
        return Err(Invalid::at(key, SpecProblem::Zero));
    }
    Ok(())
}

/// A probability.
pub fn probability(key: &str, value: f64) -> Check {
    if !(0.0..=1.0).contains(&value) {
        return Err(Invalid::at(key, SpecProblem::NotAProbability));
    }
    Ok(())
}

/// Every task id exists.
pub fn known_tasks(key: &str, tasks: &[String]) -> Check {
    non_empty(key, tasks)?;
    for id in tasks {
        rerl_envs::Task::get(id).map_err(|e| Invalid::at(key, e))?;
    }
    Ok(())
}

/// Every model's settings are valid, and no model is listed twice.
pub fn valid_models(key: &str, models: &[ModelSpec]) -> Check {
    non_empty(key, models)?;
    let mut seen = BTreeSet::new();
    for (i, model) in models.iter().enumerate() {
        if let ModelSpec::Rerl(r) | ModelSpec::RerlUnanimous(r) = model {
            if r.k == 0 {
                return Err(Invalid::at(format!("{key}[{i}]"), SpecProblem::NoRegexes));
            }
            if r.ties != crate::registry::Ties::First && (r.k != 1 || r.noise_lambda.is_some()) {
                return Err(Invalid::at(
                    format!("{key}[{i}].ties"),
                    SpecProblem::TiesNeedOneExactRegex,
                ));
            }
        }
        if !seen.insert(model.kind()) {
            return Err(Invalid::at(
                format!("{key}[{i}]"),
                SpecProblem::ListedTwice(model.kind()),
            ));
        }
    }
    Ok(())
}
