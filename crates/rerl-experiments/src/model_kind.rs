//! [`ModelKind`]: which model a spec names, without its settings (the registry's
//! [`ModelSpec`](crate::registry::ModelSpec) has them).

/// Which model a [`ModelSpec`](crate::registry::ModelSpec) is, without its settings: the identity that keys, tables and
/// legends name and that figures compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ModelKind {
    /// [`ModelSpec::Rerl`](crate::registry::ModelSpec::Rerl).
    Rerl,
    /// [`ModelSpec::LstmLm`](crate::registry::ModelSpec::LstmLm).
    LstmLm,
    /// [`ModelSpec::LstmCls`](crate::registry::ModelSpec::LstmCls).
    LstmCls,
    /// [`ModelSpec::LogisticRegression`](crate::registry::ModelSpec::LogisticRegression).
    LogisticRegression,
    /// [`ModelSpec::DecisionTree`](crate::registry::ModelSpec::DecisionTree).
    DecisionTree,
    /// [`ModelSpec::RandomForest`](crate::registry::ModelSpec::RandomForest).
    RandomForest,
    /// [`ModelSpec::Mlp`](crate::registry::ModelSpec::Mlp).
    Mlp,
    /// [`ModelSpec::Random`](crate::registry::ModelSpec::Random).
    Random,
    /// [`ModelSpec::Rpni`](crate::registry::ModelSpec::Rpni).
    Rpni,
    /// [`ModelSpec::Edsm`](crate::registry::ModelSpec::Edsm).
    Edsm,
    /// [`ModelSpec::RerlUnanimous`](crate::registry::ModelSpec::RerlUnanimous).
    RerlUnanimous,
}

impl ModelKind {
    /// The LSTM baselines of the paper.
    pub const LSTMS: [ModelKind; 2] = [ModelKind::LstmLm, ModelKind::LstmCls];
    /// The state-merging DFA learners.
    pub const AUTOMATA: [ModelKind; 2] = [ModelKind::Rpni, ModelKind::Edsm];

    /// The name in keys, records, tables and legends (the spec's `model = ...`).
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Rerl => "RERL",
            ModelKind::LstmLm => "LSTM-LM",
            ModelKind::LstmCls => "LSTM-CLS",
            ModelKind::LogisticRegression => "Logistic regression",
            ModelKind::DecisionTree => "Decision tree",
            ModelKind::RandomForest => "Random forest",
            ModelKind::Mlp => "MLP",
            ModelKind::Random => "Random",
            ModelKind::Rpni => "RPNI",
            ModelKind::Edsm => "EDSM",
            ModelKind::RerlUnanimous => "RERL-unanimous",
        }
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
