//! The LSTM reward models: one type, [`Lstm<H>`], and one configuration, [`LstmConfig<H>`],
//! generic over the network's head ([`Lm`](crate::Lm) or [`Cls`](crate::Cls)), as the bandit's
//! [`Classifier<L>`](crate::Classifier) is generic over its learner.
//!
//! What every head shares lives here: the parameters (flat buffer and `VarMap` mirror), the
//! momentum buffer, the vocabulary, fitting and refitting, saving and loading, and the training
//! loop ([`Trainer`]). A head brings its parameter layout, its loss over a batch (the fused
//! kernel) and its score.

use std::fmt::Debug;
use std::path::Path;

use candle_nn::VarMap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_lang::Alphabet;
use rerl_reward::{Labelled, RewardError, RewardModel, ScoreKind};

use crate::params::{Layout, MomentumSgdConfig};
use crate::BaselineError;

/// The head of an [`Lstm`]: what the network puts on top of the recurrent layer, and so what it
/// is trained for and what its score means. Implemented by [`Lm`](crate::Lm) and
/// [`Cls`](crate::Cls) only (the kernel behind it is private to this crate).
pub trait Head: sealed::Kernel + Copy + Default + Debug + PartialEq {
    /// The model's name in tables and errors ("LSTM-LM", "LSTM-CLS").
    const NAME: &'static str;
    /// What the score is.
    const SCORE_KIND: ScoreKind;
    /// The paper's optimizer for this head (appendix B.3), the default of [`LstmConfig::sgd`].
    const SGD: MomentumSgdConfig;
}

pub(crate) mod sealed {
    use rerl_lang::Alphabet;
    use rerl_reward::Labelled;

    use crate::lstm::{Net, Objective};
    use crate::params::Layout;
    use crate::BaselineError;

    /// How a head lays out its parameters, builds its loss and scores: the crate-private half
    /// of [`Head`](super::Head).
    pub trait Kernel {
        /// The parameter layout for `symbols` task symbols and `hidden` units.
        fn layout(symbols: usize, hidden: usize) -> Layout;
        /// The loss over a batch, with its preallocated workspace.
        fn objective(
            alphabet: &Alphabet,
            hidden: usize,
            data: &[Labelled],
        ) -> Result<Box<dyn Objective>, BaselineError>;
        /// The score of `trajectory` under the trained `net`.
        fn score(net: &Net, hidden: usize, trajectory: &str) -> Result<f64, BaselineError>;
    }
}

/// Hyper-parameters of an [`Lstm`] with head `H`; the defaults are the paper's (appendix B.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LstmConfig<H> {
    /// Hidden units of the one-layer LSTM, per direction for LSTM-CLS (8; its classifier reads
    /// `2 * hidden`).
    pub hidden: usize,
    /// Iterations of [`RewardModel::fit`] (6000).
    pub iterations: usize,
    /// Further iterations of [`RewardModel::refit`] (6000).
    pub refit_iterations: usize,
    /// The optimizer ([`Head::SGD`]: learning rate 0.01 for LSTM-LM, 0.001 for LSTM-CLS,
    /// momentum 0.9).
    pub sgd: MomentumSgdConfig,
    /// Seed of the weight initialisation.
    pub seed: u64,
    /// The head ([`Lm`](crate::Lm) or [`Cls`](crate::Cls)); neither has settings of its own.
    pub head: H,
}

impl<H: Head> Default for LstmConfig<H> {
    fn default() -> Self {
        LstmConfig {
            hidden: 8,
            iterations: 6000,
            refit_iterations: 6000,
            sgd: H::SGD,
            seed: 0,
            head: H::default(),
        }
    }
}

/// An LSTM reward model with head `H`: [`LstmLm`](crate::LstmLm) is `Lstm<Lm>`,
/// [`LstmCls`](crate::LstmCls) is `Lstm<Cls>`.
///
/// [`fit`](RewardModel::fit) trains `config.iterations` full-batch iterations from a fresh
/// initialisation (seeded by `config.seed`); [`refit`](RewardModel::refit) continues for
/// `config.refit_iterations` on the enlarged set, keeping the parameters and the momentum buffer.
/// The vocabulary is fixed at initialisation: the alphabet given to [`Lstm::with_alphabet`], else
/// the symbols of the first training set.
pub struct Lstm<H: Head> {
    config: LstmConfig<H>,
    /// The vocabulary given at construction, if any.
    alphabet: Option<Alphabet>,
    net: Option<Net>,
}

impl<H: Head> Lstm<H> {
    /// An untrained model whose vocabulary will be the symbols of the first training set.
    pub fn new(config: LstmConfig<H>) -> Self {
        Lstm {
            config,
            alphabet: None,
            net: None,
        }
    }

    /// An untrained model over a given alphabet (scores any string over it, seen or not).
    pub fn with_alphabet(config: LstmConfig<H>, alphabet: Alphabet) -> Self {
        Lstm {
            config,
            alphabet: Some(alphabet),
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
        if data.is_empty() {
            return Err(BaselineError::EmptyData {
                model: H::NAME.to_string(),
            });
        }
        let hidden = self.config.hidden;
        if hidden == 0 {
            return Err(BaselineError::Config {
                model: H::NAME.to_string(),
                reason: "hidden size 0".to_string(),
            });
        }
        let net = match self.net.take() {
            Some(net) => net,
            None => {
                let alphabet = vocabulary(self.alphabet.as_ref(), data, H::NAME)?;
                let layout = H::layout(alphabet.len(), hidden);
                Net::init(alphabet, layout, self.config.seed, H::NAME)?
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

    /// A model with parameters loaded from a safetensors file written by [`Lstm::save`] for
    /// the same head, alphabet and hidden size. The momentum buffer starts at zero.
    pub fn load(
        config: LstmConfig<H>,
        alphabet: Alphabet,
        path: impl AsRef<Path>,
    ) -> Result<Self, BaselineError> {
        let layout = H::layout(alphabet.len(), config.hidden);
        let params = layout.load_file(path.as_ref(), H::NAME)?;
        let net = Net::from_params(alphabet.clone(), layout, params, H::NAME)?;
        Ok(Lstm {
            config,
            alphabet: Some(alphabet),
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
        Ok(H::score(self.fitted()?, self.config.hidden, trajectory)?)
    }

    fn score_kind(&self) -> ScoreKind {
        H::SCORE_KIND
    }
}

/// A loss whose gradient the fused kernel computes over a fixed batch.
pub trait Objective {
    /// Writes the gradient of the loss at `params` into `grads` (overwriting it) and returns the
    /// loss.
    fn loss_grad(&mut self, params: &[f32], grads: &mut [f32]) -> f32;
}

/// The trained state of an LSTM model.
pub struct Net {
    pub(crate) alphabet: Alphabet,
    pub(crate) layout: Layout,
    pub(crate) params: Vec<f32>,
    pub(crate) velocity: Vec<f32>,
    pub(crate) varmap: VarMap,
    pub(crate) iterations: usize,
}

impl Net {
    /// Fresh parameters drawn from `seed` with PyTorch's default initialisation.
    fn init(alphabet: Alphabet, layout: Layout, seed: u64, model: &str) -> Result<Net, BaselineError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let params = layout.init(&mut rng);
        Net::from_params(alphabet, layout, params, model)
    }

    fn from_params(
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
    fn varmap(&self, model: &str) -> Result<&VarMap, BaselineError> {
        self.layout.store(&self.params, &self.varmap, model)?;
        Ok(&self.varmap)
    }

    fn save(&self, path: &Path, model: &str) -> Result<(), BaselineError> {
        self.varmap(model)?
            .save(path)
            .map_err(BaselineError::candle(model))
    }

    /// Encodes `s` as symbol indices.
    pub(crate) fn encode(&self, s: &str, model: &str) -> Result<Vec<u32>, BaselineError> {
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
fn vocabulary(given: Option<&Alphabet>, data: &[Labelled], model: &str) -> Result<Alphabet, BaselineError> {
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
/// Made by [`Lstm::trainer`]; it borrows the model, so the model's parameters are the
/// trainer's. Nothing is allocated per step.
pub struct Trainer<'m> {
    net: &'m mut Net,
    sgd: MomentumSgdConfig,
    objective: Box<dyn Objective>,
    grads: Vec<f32>,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Cls, Lm};

    #[test]
    fn the_head_fixes_the_paper_defaults_name_and_score_kind() {
        let lm = LstmConfig::<Lm>::default();
        let cls = LstmConfig::<Cls>::default();
        assert_eq!((lm.sgd.learning_rate, lm.sgd.momentum), (0.01, 0.9));
        assert_eq!((cls.sgd.learning_rate, cls.sgd.momentum), (0.001, 0.9));
        assert_eq!(
            (lm.hidden, lm.iterations, lm.refit_iterations, lm.seed),
            (8, 6000, 6000, 0)
        );
        assert_eq!(
            (cls.hidden, cls.iterations, cls.refit_iterations, cls.seed),
            (8, 6000, 6000, 0)
        );
        assert_eq!(Lstm::new(lm).name(), "LSTM-LM");
        assert_eq!(Lstm::new(cls).score_kind(), ScoreKind::Probability);
    }

    /// The shared half behaves the same under either head.
    fn shared_errors<H: Head>() {
        let data = [Labelled::new("ab", true), Labelled::new("ba", false)];
        let mut model = Lstm::new(LstmConfig::<H> {
            iterations: 2,
            ..LstmConfig::default()
        });
        assert!(matches!(model.score("ab"), Err(RewardError::NotFitted { model }) if model == H::NAME));
        assert!(matches!(model.trainer(&[]), Err(BaselineError::EmptyData { model }) if model == H::NAME));
        model.fit(&data).unwrap();
        assert_eq!(model.iterations(), 2);
        assert_eq!(model.alphabet().map(Alphabet::len), Some(2));
        let mut zero = Lstm::new(LstmConfig::<H> {
            hidden: 0,
            ..LstmConfig::default()
        });
        assert!(matches!(zero.trainer(&data), Err(BaselineError::Config { model, .. }) if model == H::NAME));
    }

    #[test]
    fn the_shared_half_is_the_same_for_both_heads() {
        shared_errors::<Lm>();
        shared_errors::<Cls>();
    }
}
