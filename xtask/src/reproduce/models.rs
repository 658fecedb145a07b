//! The reward models compared in the gridworld figures, made from a name and a seed.

use std::time::Duration;

use rerl_lang::{Alphabet, CostModel};
use rerl_reward::{Labelled, Rerl, RerlConfig, RewardModel};
use rerl_synth::Limits;
use serde::Serialize;

/// A model of the gridworld figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ModelKind {
    /// RERL, Table 4 costs, K = 1.
    Rerl,
    /// The reward-conditioned LSTM language model.
    LstmLm,
    /// The bidirectional LSTM classifier.
    LstmCls,
}

impl ModelKind {
    /// The three models of figures 2, 4 and 7, in legend order.
    pub const ALL: [ModelKind; 3] = [ModelKind::Rerl, ModelKind::LstmLm, ModelKind::LstmCls];

    /// The name in records, tables and legends.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Rerl => "RERL",
            ModelKind::LstmLm => "LSTM-LM",
            ModelKind::LstmCls => "LSTM-CLS",
        }
    }

    /// The kind with this name.
    pub fn from_name(name: &str) -> Option<ModelKind> {
        ModelKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Training settings shared by a figure's cells.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ModelSettings {
    /// LSTM iterations per fit (and per refit in the interactive setting); the paper: 6000.
    pub lstm_iterations: usize,
    /// Wall-clock limit of one synthesis (seconds).
    pub synth_timeout_s: u64,
}

/// A model; RERL kept typed so that its regex can be recorded.
pub enum Model {
    /// RERL.
    Rerl(Rerl),
    /// Any other reward model.
    Other(Box<dyn RewardModel>),
}

impl Model {
    /// The model behind the common trait.
    pub fn as_dyn(&self) -> &dyn RewardModel {
        match self {
            Model::Rerl(m) => m,
            Model::Other(m) => m.as_ref(),
        }
    }

    fn as_dyn_mut(&mut self) -> &mut dyn RewardModel {
        match self {
            Model::Rerl(m) => m,
            Model::Other(m) => m.as_mut(),
        }
    }

    /// RERL's cheapest regex after a fit (empty for other models).
    pub fn regex(&self) -> String {
        match self {
            Model::Rerl(m) => m.explain().first().map(|e| e.regex.clone()).unwrap_or_default(),
            Model::Other(_) => String::new(),
        }
    }
}

/// A fresh, unfitted model.
pub fn make(kind: ModelKind, settings: &ModelSettings, alphabet: &Alphabet, seed: u64) -> Model {
    match kind {
        ModelKind::Rerl => Model::Rerl(Rerl::new(RerlConfig {
            cost: CostModel::table4(),
            k: 1,
            limits: Limits {
                timeout: Some(Duration::from_secs(settings.synth_timeout_s)),
                ..Limits::default()
            },
            alphabet: Some(alphabet.clone()),
            ..RerlConfig::default()
        })),
        ModelKind::LstmLm => Model::Other(Box::new(rerl_baselines::LstmLm::with_alphabet(
            rerl_baselines::LstmLmConfig {
                iterations: settings.lstm_iterations,
                refit_iterations: settings.lstm_iterations,
                seed,
                ..rerl_baselines::LstmLmConfig::default()
            },
            alphabet.clone(),
        ))),
        ModelKind::LstmCls => Model::Other(Box::new(rerl_baselines::LstmCls::with_alphabet(
            rerl_baselines::LstmClsConfig {
                iterations: settings.lstm_iterations,
                refit_iterations: settings.lstm_iterations,
                seed,
                ..rerl_baselines::LstmClsConfig::default()
            },
            alphabet.clone(),
        ))),
    }
}

/// What a fit produced, for the record.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct FitNote {
    /// `"ok"`, or why fitting failed (the cell then scores every trajectory 0, a constant
    /// ranking whose AP is the positive rate).
    pub status: String,
    /// RERL's regex (empty for the LSTMs).
    pub regex: String,
}

/// Fits `model` (or refits, continuing training), turning a fitting failure into a note: a
/// synthesis that hits its time limit is an outcome of the experiment, not a crash.
pub fn fit(model: &mut Model, data: &[Labelled], refit: bool) -> FitNote {
    let inner = model.as_dyn_mut();
    let outcome = if refit { inner.refit(data) } else { inner.fit(data) };
    match outcome {
        Ok(()) => FitNote {
            status: "ok".to_string(),
            regex: model.regex(),
        },
        Err(e) => FitNote {
            status: format!("failed: {e}"),
            regex: String::new(),
        },
    }
}

/// Scores of `trajectories` under a fitted model, or all zeros after a failed fit.
pub fn scores(model: &Model, note: &FitNote, trajectories: &[String]) -> anyhow::Result<Vec<f64>> {
    if note.status != "ok" {
        return Ok(vec![0.0; trajectories.len()]);
    }
    let refs: Vec<&str> = trajectories.iter().map(String::as_str).collect();
    Ok(model.as_dyn().score_all(&refs)?)
}
