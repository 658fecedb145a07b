//! What the two LSTM models share: the parameters (flat buffer and `VarMap` mirror), the
//! momentum buffer, the vocabulary, and the training loop.

use std::path::Path;

use candle_nn::VarMap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_lang::Alphabet;

use crate::params::{Layout, MomentumSgdConfig};
use crate::BaselineError;

/// A loss whose gradient the fused kernel computes over a fixed batch.
pub(crate) trait Objective {
    /// Writes the gradient of the loss at `params` into `grads` (overwriting it) and returns the
    /// loss.
    fn loss_grad(&mut self, params: &[f32], grads: &mut [f32]) -> f32;
}

/// The trained state of an LSTM model.
pub(crate) struct Net {
    pub alphabet: Alphabet,
    pub layout: Layout,
    pub params: Vec<f32>,
    pub velocity: Vec<f32>,
    pub varmap: VarMap,
    pub iterations: usize,
}

impl Net {
    /// Fresh parameters drawn from `seed` with PyTorch's default initialisation.
    pub fn init(alphabet: Alphabet, layout: Layout, seed: u64, model: &str) -> Result<Net, BaselineError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let params = layout.init(&mut rng);
        Net::from_params(alphabet, layout, params, model)
    }

    pub fn from_params(
        alphabet: Alphabet,
        layout: Layout,
        params: Vec<f32>,
        model: &str,
    ) -> Result<Net, BaselineError> {
        let varmap = layout.to_varmap(&params, model)?;
        Ok(Net {
            alphabet,
            velocity: vec![0.0; params.len()],
            layout,
            params,
            varmap,
            iterations: 0,
        })
    }

    /// The `VarMap`, brought up to date with the flat parameters.
    pub fn varmap(&self, model: &str) -> Result<&VarMap, BaselineError> {
        self.layout.store(&self.params, &self.varmap, model)?;
        Ok(&self.varmap)
    }

    pub fn save(&self, path: &Path, model: &str) -> Result<(), BaselineError> {
        self.varmap(model)?
            .save(path)
            .map_err(BaselineError::candle(model))
    }

    /// Encodes `s` as symbol indices.
    pub fn encode(&self, s: &str, model: &str) -> Result<Vec<u32>, BaselineError> {
        encode(&self.alphabet, s, model)
    }
}

/// Symbol indices of `s` in `alphabet`; an unknown symbol is an error naming it.
pub(crate) fn encode(alphabet: &Alphabet, s: &str, model: &str) -> Result<Vec<u32>, BaselineError> {
    alphabet.check(s).map_err(|source| BaselineError::Vocabulary {
        model: model.to_string(),
        source,
    })?;
    Ok(s.chars()
        .filter_map(|c| alphabet.index_of(c))
        .map(|i| i as u32)
        .collect())
}

/// The vocabulary: the one given, else the symbols of the data.
pub(crate) fn vocabulary(
    given: Option<&Alphabet>,
    data: &[rerl_reward::Labelled],
    model: &str,
) -> Result<Alphabet, BaselineError> {
    match given {
        Some(a) => Ok(a.clone()),
        None => {
            let strings: Vec<&str> = data.iter().map(|l| l.trajectory.as_str()).collect();
            Alphabet::from_examples(&strings).map_err(|source| BaselineError::Vocabulary {
                model: model.to_string(),
                source,
            })
        }
    }
}

/// Full-batch training of one model on one data set: each [`Trainer::step`] is one iteration.
///
/// Made by `LstmLm::trainer` or `LstmCls::trainer`; it borrows the model, so the model's
/// parameters are the trainer's. Nothing is allocated per step.
pub struct Trainer<'m> {
    pub(crate) net: &'m mut Net,
    pub(crate) sgd: MomentumSgdConfig,
    pub(crate) objective: Box<dyn Objective>,
    pub(crate) grads: Vec<f32>,
}

impl Trainer<'_> {
    /// One iteration: the loss and its gradient over the whole batch, then one momentum-SGD
    /// update. Returns the loss before the update.
    pub fn step(&mut self) -> f32 {
        let loss = self.objective.loss_grad(&self.net.params, &mut self.grads);
        self.sgd
            .step(&mut self.net.params, &mut self.net.velocity, &self.grads);
        self.net.iterations += 1;
        loss
    }

    /// The loss at the current parameters, and its gradient (same layout as the parameters),
    /// without updating anything.
    pub fn loss_and_gradient(&mut self) -> (f32, &[f32]) {
        let loss = self.objective.loss_grad(&self.net.params, &mut self.grads);
        (loss, &self.grads)
    }

    /// `iterations` steps; the loss before each.
    pub fn run(&mut self, iterations: usize) -> Vec<f32> {
        (0..iterations).map(|_| self.step()).collect()
    }

    /// The parameter layout (names, shapes, offsets).
    pub fn layout(&self) -> &Layout {
        &self.net.layout
    }

    /// The current parameters, flat.
    pub fn parameters(&self) -> &[f32] {
        &self.net.params
    }
}
