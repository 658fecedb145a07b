//! One LSTM reward model, [`Lstm<H>`](Lstm), generic over its [`Head`]: what the LM and CLS
//! models share (the configuration, the parameters as a flat buffer and a `VarMap` mirror, the
//! momentum buffer, the vocabulary, the training loop, saving and loading); the heads (`lm.rs`,
//! `cls.rs`) add their parameter layout, their loss and their score.

use std::fmt::Debug;
use std::path::Path;

use candle_nn::VarMap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_lang::Alphabet;
use rerl_reward::{Labelled, RewardError, RewardModel, ScoreKind};
use serde::{Deserialize, Serialize};

use crate::error::BaselineError;
use crate::params::{Layout, MomentumSgdConfig};

/// A loss whose gradient the fused kernel computes over a fixed batch.
pub trait Objective {
    /// Writes the gradient of the loss at `params` into `grads` (overwriting it) and returns the
    /// loss.
    fn loss_grad(&mut self, params: &[f32], grads: &mut [f32]) -> f32;
}

/// The trained state of an LSTM model.
pub struct Net {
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
/// Made by [`Lstm::trainer`]; it borrows the model, so the model's parameters are the trainer's.
/// Nothing is allocated per step.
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

/// The head of an [`Lstm`]: what sits on the recurrent layer, and so the loss and the score.
/// Implemented by [`Lm`](crate::Lm) and [`Cls`](crate::Cls) (sealed: the kernel side is
/// internal).
pub trait Head: Kernel + Copy + Default + Debug + PartialEq + 'static {
    /// The model's name in tables and records ("LSTM-LM", "LSTM-CLS").
    const NAME: &'static str;
    /// What the scores mean.
    const SCORE_KIND: ScoreKind;
    /// The optimizer of appendix B.3 for this head.
    const PAPER_SGD: MomentumSgdConfig;
}

/// The internal half of a [`Head`]: the parameter layout, the loss and the score. Public in a
/// private module, so that no other crate implements a head.
pub trait Kernel: Sized {
    /// The parameter layout for `symbols` task symbols and `hidden` units.
    fn layout(symbols: usize, hidden: usize) -> Layout;
    /// The loss over one batch.
    fn objective(alphabet: &Alphabet, hidden: usize, data: &[Labelled]) -> Result<Box<dyn Objective>, BaselineError>;
    /// The reward score of `trajectory` under the trained `model`.
    fn score(model: &Lstm<Self>, trajectory: &str) -> Result<f64, BaselineError>;
}

/// Hyper-parameters of an [`Lstm`]; `Default` is the paper's for the head (appendix B.3: 8
/// hidden units, 6000 iterations, the head's learning rate, momentum 0.9). Read from protocol
/// files with serde; every field may be left out.
///
/// ```
/// use rerl_baselines::{LstmClsConfig, LstmLmConfig};
/// assert_eq!(LstmLmConfig::default().sgd.learning_rate, 0.01);
/// assert_eq!(LstmClsConfig::default().sgd.learning_rate, 0.001);
/// let c: LstmLmConfig = serde_json::from_str(r#"{"hidden": 16, "sgd": {"learning_rate": 0.1, "momentum": 0.5}}"#)?;
/// assert_eq!((c.hidden, c.iterations), (16, 6000));
/// # Ok::<(), serde_json::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, bound = "H: Head")]
pub struct LstmConfig<H> {
    /// Hidden units of the one-layer LSTM, per direction for LSTM-CLS (8).
    pub hidden: usize,
    /// Iterations of [`RewardModel::fit`] (6000).
    pub iterations: usize,
    /// Further iterations of [`RewardModel::refit`] (6000).
    pub refit_iterations: usize,
    /// The optimizer (LSTM-LM: learning rate 0.01; LSTM-CLS: 0.001; momentum 0.9).
    pub sgd: MomentumSgdConfig,
    /// Seed of the weight initialisation.
    pub seed: u64,
    /// The head (a marker without settings).
    #[serde(skip)]
    pub head: H,
}

impl<H: Head> Default for LstmConfig<H> {
    fn default() -> Self {
        LstmConfig {
            hidden: 8,
            iterations: 6000,
            refit_iterations: 6000,
            sgd: H::PAPER_SGD,
            seed: 0,
            head: H::default(),
        }
    }
}

/// An LSTM reward model with head `H`: [`LstmLm`](crate::LstmLm) = `Lstm<Lm>`,
/// [`LstmCls`](crate::LstmCls) = `Lstm<Cls>`.
///
/// [`fit`](RewardModel::fit) trains `config.iterations` from a fresh initialisation (drawn from
/// `config.seed`); [`refit`](RewardModel::refit) continues for `config.refit_iterations` on the
/// enlarged set, keeping the parameters and the momentum buffer.
pub struct Lstm<H> {
    pub(crate) config: LstmConfig<H>,
    /// The vocabulary given at construction, if any.
    pub(crate) given: Option<Alphabet>,
    pub(crate) net: Option<Net>,
}

impl<H: Head> Lstm<H> {
    /// An untrained model whose vocabulary will be the symbols of the first training set.
    pub fn new(config: LstmConfig<H>) -> Self {
        Lstm {
            config,
            given: None,
            net: None,
        }
    }

    /// An untrained model over a given alphabet (scores any string over it, seen or not).
    pub fn with_alphabet(config: LstmConfig<H>, alphabet: Alphabet) -> Self {
        Lstm {
            config,
            given: Some(alphabet),
            net: None,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &LstmConfig<H> {
        &self.config
    }

    /// A trainer over `data`: it initialises the parameters if the model has none (from
    /// `config.seed`), else continues from the current ones and their momentum. A symbol
    /// outside the vocabulary fixed at initialisation is an error.
    pub fn trainer(&mut self, data: &[Labelled]) -> Result<Trainer<'_>, BaselineError> {
        let name = H::NAME;
        if data.is_empty() {
            return Err(BaselineError::EmptyData {
                model: name.to_string(),
            });
        }
        let hidden = self.config.hidden;
        if hidden == 0 {
            return Err(BaselineError::Config {
                model: name.to_string(),
                reason: "hidden size 0".to_string(),
            });
        }
        let net = match self.net.take() {
            Some(net) => net,
            None => {
                let alphabet = vocabulary(self.given.as_ref(), data, name)?;
                let layout = H::layout(alphabet.len(), hidden);
                Net::init(alphabet, layout, self.config.seed, name)?
            }
        };
        let net = self.net.insert(net);
        let objective = H::objective(&net.alphabet, hidden, data)?;
        Ok(Trainer {
            grads: vec![0.0; net.params.len()],
            net,
            sgd: self.config.sgd,
            objective,
        })
    }

    /// Trains `iterations` more iterations on `data` (initialising first if needed); returns the
    /// loss before each.
    pub fn train(&mut self, data: &[Labelled], iterations: usize) -> Result<Vec<f32>, BaselineError> {
        Ok(self.trainer(data)?.run(iterations))
    }

    /// The trained state, or [`BaselineError::NotFitted`].
    pub(crate) fn fitted(&self) -> Result<&Net, BaselineError> {
        self.net.as_ref().ok_or_else(|| BaselineError::NotFitted {
            model: H::NAME.to_string(),
        })
    }

    /// The parameters as a candle `VarMap` (PyTorch names), up to date.
    pub fn varmap(&self) -> Result<&VarMap, BaselineError> {
        self.fitted()?.varmap(H::NAME)
    }

    /// The vocabulary, once fitted.
    pub fn alphabet(&self) -> Option<&Alphabet> {
        self.net.as_ref().map(|n| &n.alphabet)
    }

    /// Iterations trained so far.
    pub fn iterations(&self) -> usize {
        self.net.as_ref().map_or(0, |n| n.iterations)
    }

    /// Saves the parameters as safetensors.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), BaselineError> {
        self.fitted()?.save(path.as_ref(), H::NAME)
    }

    /// A model with parameters loaded from a safetensors file written by [`Lstm::save`] for the
    /// same alphabet and hidden size. The momentum buffer starts at zero.
    pub fn load(config: LstmConfig<H>, alphabet: Alphabet, path: impl AsRef<Path>) -> Result<Self, BaselineError> {
        let layout = H::layout(alphabet.len(), config.hidden);
        let params = layout.load_file(path.as_ref(), H::NAME)?;
        let net = Net::from_params(alphabet.clone(), layout, params, H::NAME)?;
        Ok(Lstm {
            config,
            given: Some(alphabet),
            net: Some(net),
        })
    }
}

impl<H: Head> RewardModel for Lstm<H> {
    fn name(&self) -> String {
        H::NAME.to_string()
    }

    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        self.net = None;
        self.train(data, self.config.iterations)?;
        Ok(())
    }

    /// Continues training (same parameters, same momentum buffer) for
    /// `config.refit_iterations` on the enlarged set.
    fn refit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        if self.net.is_none() {
            return self.fit(data);
        }
        self.train(data, self.config.refit_iterations)?;
        Ok(())
    }

    fn score(&self, trajectory: &str) -> Result<f64, RewardError> {
        Ok(H::score(self, trajectory)?)
    }

    fn score_kind(&self) -> ScoreKind {
        H::SCORE_KIND
    }
}
