//! What the two LSTM models share: the parameters (flat buffer and `VarMap` mirror), the
//! momentum buffer, the vocabulary, and the training loop.

use std::path::Path;

use candle_nn::VarMap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_lang::Alphabet;
use rerl_reward::Labelled;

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
    data: &[Labelled],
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

/// The hyper-parameters both LSTM configs carry.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings {
    pub hidden: usize,
    pub iterations: usize,
    pub refit_iterations: usize,
    pub sgd: MomentumSgdConfig,
    pub seed: u64,
}

/// Builds an architecture's loss over `(alphabet, hidden, data)`.
pub(crate) type MakeObjective =
    fn(&Alphabet, usize, &[Labelled]) -> Result<Box<dyn Objective>, BaselineError>;

/// How one architecture lays out its parameters and builds its loss.
pub(crate) struct Architecture {
    pub name: &'static str,
    /// The layout for `(symbols, hidden)`.
    pub layout: fn(usize, usize) -> Layout,
    /// The loss over a batch, for `(alphabet, hidden, data)`.
    pub objective: MakeObjective,
}

/// The state and behaviour both LSTM models share; `LstmLm` and `LstmCls` wrap it.
pub(crate) struct Core {
    pub arch: Architecture,
    pub settings: Settings,
    /// The vocabulary given at construction, if any.
    pub alphabet: Option<Alphabet>,
    pub net: Option<Net>,
}

impl Core {
    pub fn new(arch: Architecture, settings: Settings, alphabet: Option<Alphabet>) -> Self {
        Core {
            arch,
            settings,
            alphabet,
            net: None,
        }
    }

    pub fn trainer(&mut self, data: &[Labelled]) -> Result<Trainer<'_>, BaselineError> {
        let name = self.arch.name;
        if data.is_empty() {
            return Err(BaselineError::EmptyData {
                model: name.to_string(),
            });
        }
        let hidden = self.settings.hidden;
        if hidden == 0 {
            return Err(BaselineError::Config {
                model: name.to_string(),
                reason: "hidden size 0".to_string(),
            });
        }
        let net = match self.net.take() {
            Some(net) => net,
            None => {
                let alphabet = vocabulary(self.alphabet.as_ref(), data, name)?;
                let layout = (self.arch.layout)(alphabet.len(), hidden);
                Net::init(alphabet, layout, self.settings.seed, name)?
            }
        };
        let net = self.net.insert(net);
        let objective = (self.arch.objective)(&net.alphabet, hidden, data)?;
        Ok(Trainer {
            grads: vec![0.0; net.params.len()],
            net,
            sgd: self.settings.sgd,
            objective,
        })
    }

    pub fn train(&mut self, data: &[Labelled], iterations: usize) -> Result<Vec<f32>, BaselineError> {
        Ok(self.trainer(data)?.run(iterations))
    }

    pub fn fit(&mut self, data: &[Labelled]) -> Result<(), BaselineError> {
        self.net = None;
        self.train(data, self.settings.iterations).map(drop)
    }

    pub fn refit(&mut self, data: &[Labelled]) -> Result<(), BaselineError> {
        if self.net.is_none() {
            return self.fit(data);
        }
        self.train(data, self.settings.refit_iterations).map(drop)
    }

    pub fn fitted(&self) -> Result<&Net, BaselineError> {
        self.net.as_ref().ok_or_else(|| BaselineError::NotFitted {
            model: self.arch.name.to_string(),
        })
    }

    pub fn varmap(&self) -> Result<&VarMap, BaselineError> {
        self.fitted()?.varmap(self.arch.name)
    }

    pub fn save(&self, path: &Path) -> Result<(), BaselineError> {
        self.fitted()?.save(path, self.arch.name)
    }

    pub fn load(
        arch: Architecture,
        settings: Settings,
        alphabet: Alphabet,
        path: &Path,
    ) -> Result<Self, BaselineError> {
        let layout = (arch.layout)(alphabet.len(), settings.hidden);
        let params = layout.load_file(path, arch.name)?;
        let net = Net::from_params(alphabet.clone(), layout, params, arch.name)?;
        Ok(Core {
            arch,
            settings,
            alphabet: Some(alphabet),
            net: Some(net),
        })
    }

    pub fn alphabet(&self) -> Option<&Alphabet> {
        self.net.as_ref().map(|n| &n.alphabet)
    }

    pub fn iterations(&self) -> usize {
        self.net.as_ref().map_or(0, |n| n.iterations)
    }
}
