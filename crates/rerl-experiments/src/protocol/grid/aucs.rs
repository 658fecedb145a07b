//! A model's areas under its curves on test environments: the shape every figure-2, 3, 4 and 7
//! record keeps, and what the tie census computes for each least-cost regex.

use serde::{Deserialize, Serialize};

use crate::cell::nan;

/// A model's areas under its curves, one entry per test environment (per round in figure 4).
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct Aucs {
    /// Average precision (the headline AUC).
    #[serde(deserialize_with = "nan::vec")]
    pub ap: Vec<f64>,
    /// Trapezoidal PR-AUC.
    #[serde(deserialize_with = "nan::vec")]
    pub trapezoid: Vec<f64>,
    /// ROC-AUC (empty in records made before it was recorded).
    #[serde(default, deserialize_with = "nan::vec", skip_serializing_if = "Vec::is_empty")]
    pub roc_auc: Vec<f64>,
}

impl Aucs {
    pub(super) fn extend(&mut self, more: Aucs) {
        self.ap.extend(more.ap);
        self.trapezoid.extend(more.trapezoid);
        self.roc_auc.extend(more.roc_auc);
    }
}
