//! Checks of spec values shared by the protocols; an error is `(key, message)`, the key
//! relative to the protocol's table.

use crate::registry::ModelSpec;
use crate::world::GridTask;

/// A failed check: the key and what is wrong.
pub type Check = std::result::Result<(), (String, String)>;

/// A non-empty list.
pub fn non_empty<T>(key: &str, values: &[T]) -> Check {
    if values.is_empty() {
        return Err((key.into(), "must not be empty".into()));
    }
    Ok(())
}

/// A positive count.
pub fn positive(key: &str, value: usize) -> Check {
    if value == 0 {
        return Err((key.into(), "must be at least 1".into()));
    }
    Ok(())
}

/// Every task id exists.
pub fn known_tasks(key: &str, tasks: &[String]) -> Check {
    non_empty(key, tasks)?;
    for id in tasks {
        GridTask::get(id).map_err(|e| (key.to_string(), e.to_string()))?;
    }
    Ok(())
}

/// Every model resolves, and no model is listed twice.
pub fn valid_models(key: &str, models: &[ModelSpec]) -> Check {
    non_empty(key, models)?;
    let mut seen = std::collections::BTreeSet::new();
    for (i, model) in models.iter().enumerate() {
        model.resolve().map_err(|m| (format!("{key}[{i}]"), m))?;
        if !seen.insert(model.name()) {
            return Err((
                format!("{key}[{i}]"),
                format!("model {} is listed twice", model.name()),
            ));
        }
    }
    Ok(())
}
