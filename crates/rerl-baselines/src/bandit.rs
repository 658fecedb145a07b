//! The contextual-bandit baselines of appendix A: one classifier per arm predicting the reward
//! of pulling that arm in a context.
//!
//! Contexts are binary strings of different lengths; [`ContextEncoder`] pads them to one length
//! and one-hot encodes every position over the symbols and a padding symbol. Logistic
//! regression, the decision tree and the random forest are smartcore's (seeded); the MLP is a
//! small candle network trained on the squared error; [`RandomModel`] is the random policy.
//! All implement [`RewardModel`]: `fit` on `(context, reward > 0)` pairs, `score` = predicted
//! reward in `[0, 1]`.

use std::cell::RefCell;

use candle_core::{DType, Device, Tensor, D};
use candle_nn::{AdamW, Linear, Module, Optimizer, ParamsAdamW, VarBuilder, VarMap};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_lang::Alphabet;
use rerl_reward::{Labelled, RewardError, RewardModel, ScoreKind};
use smartcore::ensemble::random_forest_classifier::{
    RandomForestClassifier, RandomForestClassifierParameters,
};
use smartcore::error::Failed;
use smartcore::linalg::basic::arrays::Array;
use smartcore::linalg::basic::matrix::DenseMatrix;
use smartcore::linear::logistic_regression::{LogisticRegression, LogisticRegressionParameters};
use smartcore::tree::decision_tree_classifier::{DecisionTreeClassifier, DecisionTreeClassifierParameters};

use crate::params::Layout;
use crate::BaselineError;

/// Pads contexts to `max_len` symbols and one-hot encodes each position over the alphabet's
/// symbols plus padding: `max_len * (alphabet.len() + 1)` features, each 0 or 1.
#[derive(Debug, Clone, PartialEq)]
pub struct ContextEncoder {
    alphabet: Alphabet,
    max_len: usize,
}

impl ContextEncoder {
    /// An encoder for contexts of at most `max_len` symbols of `alphabet`.
    pub fn new(alphabet: Alphabet, max_len: usize) -> Self {
        ContextEncoder { alphabet, max_len }
    }

    /// An encoder whose padded length is that of the longest of `contexts` (the bandit's
    /// context set), over the given alphabet.
    pub fn for_contexts<S: AsRef<str>>(alphabet: Alphabet, contexts: &[S]) -> Self {
        let max_len = contexts
            .iter()
            .map(|c| c.as_ref().chars().count())
            .max()
            .unwrap_or(0);
        ContextEncoder { alphabet, max_len }
    }

    /// Number of features.
    pub fn width(&self) -> usize {
        self.max_len * (self.alphabet.len() + 1)
    }

    /// The padded length.
    pub fn max_len(&self) -> usize {
        self.max_len
    }

    /// The one-hot features of `context`, appended to `out`.
    pub fn encode_into(&self, context: &str, model: &str, out: &mut Vec<f64>) -> Result<(), BaselineError> {
        let symbols = crate::lstm::encode(&self.alphabet, context, model)?;
        if symbols.len() > self.max_len {
            return Err(BaselineError::ContextTooLong {
                model: model.to_string(),
                context: context.to_string(),
                len: symbols.len(),
                max_len: self.max_len,
            });
        }
        let pad = self.alphabet.len();
        for position in 0..self.max_len {
            // (`Vec::get` is shadowed by smartcore's `Array::get` here.)
            let hot = if position < symbols.len() {
                symbols[position] as usize
            } else {
                pad
            };
            out.extend((0..=pad).map(|k| f64::from(u8::from(k == hot))));
        }
        Ok(())
    }

    /// The one-hot features of `context`.
    pub fn encode(&self, context: &str, model: &str) -> Result<Vec<f64>, BaselineError> {
        let mut out = Vec::with_capacity(self.width());
        self.encode_into(context, model, &mut out)?;
        Ok(out)
    }

    /// The design matrix and 0/1 targets of `data`.
    fn design(&self, data: &[Labelled], model: &str) -> Result<(Vec<f64>, Vec<i32>), BaselineError> {
        if data.is_empty() {
            return Err(BaselineError::EmptyData {
                model: model.to_string(),
            });
        }
        let mut x = Vec::with_capacity(data.len() * self.width());
        for l in data {
            self.encode_into(&l.trajectory, model, &mut x)?;
        }
        let y = data.iter().map(|l| i32::from(l.label)).collect();
        Ok((x, y))
    }

    fn matrix(&self, x: Vec<f64>, rows: usize, model: &str) -> Result<DenseMatrix<f64>, BaselineError> {
        DenseMatrix::new(rows, self.width(), x, false).map_err(|e| smartcore_err(model, e))
    }
}

fn smartcore_err(model: &str, e: Failed) -> BaselineError {
    BaselineError::Smartcore {
        model: model.to_string(),
        reason: e.to_string(),
    }
}

/// `Some(reward)` when all labels are equal.
fn single_class(data: &[Labelled]) -> Option<f64> {
    let first = data.first()?.label;
    data.iter()
        .all(|l| l.label == first)
        .then_some(f64::from(u8::from(first)))
}

type Lr = LogisticRegression<f64, i32, DenseMatrix<f64>, Vec<i32>>;
type Tree = DecisionTreeClassifier<f64, i32, DenseMatrix<f64>, Vec<i32>>;
type Forest = RandomForestClassifier<f64, i32, DenseMatrix<f64>, Vec<i32>>;

/// A smartcore classifier as a per-arm reward model: how to fit one and read its prediction.
pub trait Learner {
    /// The fitted smartcore model.
    type Fitted;
    /// The name for tables ("LogisticRegression", ...).
    const NAME: &'static str;
    /// Fits on a design matrix with 0/1 targets holding both classes.
    #[allow(clippy::ptr_arg)] // smartcore's target type is `Vec<i32>` itself.
    fn fit(&self, x: &DenseMatrix<f64>, y: &Vec<i32>) -> Result<Self::Fitted, Failed>;
    /// The predicted reward, in `[0, 1]`, of the single row of `x` (`features` is that row).
    fn predict(fitted: &Self::Fitted, x: &DenseMatrix<f64>, features: &[f64]) -> Result<f64, Failed>;
}

/// What a [`Classifier`] knows after `fit`: a model, or the one class seen (smartcore refuses
/// to fit a single class).
enum Fitted<M> {
    Constant(f64),
    Model(M),
}

/// One arm's reward model over a smartcore [`Learner`]: contexts one-hot encoded by a
/// [`ContextEncoder`], fit on `(context, reward > 0)`, refit from scratch on every `fit`.
pub struct Classifier<L: Learner> {
    encoder: ContextEncoder,
    learner: L,
    fitted: Option<Fitted<L::Fitted>>,
}

impl<L: Learner> Classifier<L> {
    /// An unfitted classifier.
    pub fn with_learner(encoder: ContextEncoder, learner: L) -> Self {
        Classifier {
            encoder,
            learner,
            fitted: None,
        }
    }
}

impl<L: Learner> RewardModel for Classifier<L> {
    fn name(&self) -> String {
        L::NAME.to_string()
    }

    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        let (x, y) = self.encoder.design(data, L::NAME)?;
        self.fitted = Some(match single_class(data) {
            Some(r) => Fitted::Constant(r),
            None => {
                let x = self.encoder.matrix(x, data.len(), L::NAME)?;
                Fitted::Model(self.learner.fit(&x, &y).map_err(|e| smartcore_err(L::NAME, e))?)
            }
        });
        Ok(())
    }

    fn score(&self, context: &str) -> Result<f64, RewardError> {
        match self.fitted.as_ref() {
            None => Err(RewardError::NotFitted {
                model: L::NAME.to_string(),
            }),
            Some(Fitted::Constant(r)) => Ok(*r),
            Some(Fitted::Model(m)) => {
                let features = self.encoder.encode(context, L::NAME)?;
                let x = self.encoder.matrix(features.clone(), 1, L::NAME)?;
                Ok(L::predict(m, &x, &features).map_err(|e| smartcore_err(L::NAME, e))?)
            }
        }
    }

    fn score_kind(&self) -> ScoreKind {
        ScoreKind::Probability
    }
}

/// Logistic regression (smartcore, L-BFGS on the log-loss with L2 penalty `alpha`; 1.0
/// mirrors scikit-learn's default `C = 1`); the prediction is `p(reward = 1)`.
#[derive(Debug, Clone, Copy)]
pub struct Logistic {
    /// The L2 penalty.
    pub alpha: f64,
}

impl Learner for Logistic {
    type Fitted = Lr;
    const NAME: &'static str = "LogisticRegression";

    fn fit(&self, x: &DenseMatrix<f64>, y: &Vec<i32>) -> Result<Lr, Failed> {
        Lr::fit(
            x,
            y,
            LogisticRegressionParameters::default().with_alpha(self.alpha),
        )
    }

    fn predict(lr: &Lr, _x: &DenseMatrix<f64>, features: &[f64]) -> Result<f64, Failed> {
        // Classes are sorted, [0, 1]: the sigmoid is p(reward = 1), as `predict` uses it.
        let w = lr.coefficients();
        let mut z = *lr.intercept().get((0, 0));
        for (j, xj) in features.iter().enumerate() {
            z += xj * *w.get((0, j));
        }
        Ok(1.0 / (1.0 + (-z).exp()))
    }
}

/// A decision tree (smartcore, Gini, grown to purity, seeded); the prediction is the leaf's
/// class.
#[derive(Debug, Clone, Copy)]
pub struct DecisionTree {
    /// The tree's seed.
    pub seed: u64,
}

impl Learner for DecisionTree {
    type Fitted = Tree;
    const NAME: &'static str = "DecisionTree";

    fn fit(&self, x: &DenseMatrix<f64>, y: &Vec<i32>) -> Result<Tree, Failed> {
        let params = DecisionTreeClassifierParameters {
            seed: Some(self.seed),
            ..DecisionTreeClassifierParameters::default()
        };
        Tree::fit(x, y, params)
    }

    fn predict(tree: &Tree, x: &DenseMatrix<f64>, _features: &[f64]) -> Result<f64, Failed> {
        Ok(*tree.predict_proba(x)?.get((0, 1)))
    }
}

/// A random forest (smartcore, `trees` Gini trees on bootstrap samples, seeded); the
/// prediction is the majority vote (smartcore 0.7 exposes no vote fractions).
#[derive(Debug, Clone, Copy)]
pub struct RandomForest {
    /// Number of trees (scikit-learn's and smartcore's default is 100).
    pub trees: u16,
    /// The forest's seed.
    pub seed: u64,
}

impl Learner for RandomForest {
    type Fitted = Forest;
    const NAME: &'static str = "RandomForest";

    fn fit(&self, x: &DenseMatrix<f64>, y: &Vec<i32>) -> Result<Forest, Failed> {
        let params = RandomForestClassifierParameters::default()
            .with_n_trees(self.trees)
            .with_seed(self.seed);
        Forest::fit(x, y, params)
    }

    fn predict(forest: &Forest, x: &DenseMatrix<f64>, _features: &[f64]) -> Result<f64, Failed> {
        Ok(f64::from(forest.predict(x)?[0]))
    }
}

/// Logistic regression per arm.
pub type LogisticRegressionModel = Classifier<Logistic>;
/// A decision tree per arm.
pub type DecisionTreeModel = Classifier<DecisionTree>;
/// A random forest per arm.
pub type RandomForestModel = Classifier<RandomForest>;

impl LogisticRegressionModel {
    /// An unfitted logistic regression with L2 penalty `alpha`.
    pub fn new(encoder: ContextEncoder, alpha: f64) -> Self {
        Classifier::with_learner(encoder, Logistic { alpha })
    }
}

impl DecisionTreeModel {
    /// An unfitted tree.
    pub fn new(encoder: ContextEncoder, seed: u64) -> Self {
        Classifier::with_learner(encoder, DecisionTree { seed })
    }
}

impl RandomForestModel {
    /// An unfitted forest of `trees` trees.
    pub fn new(encoder: ContextEncoder, trees: u16, seed: u64) -> Self {
        Classifier::with_learner(encoder, RandomForest { trees, seed })
    }
}

/// Hyper-parameters of [`MlpModel`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MlpConfig {
    /// Hidden ReLU units (32).
    pub hidden: usize,
    /// Full-batch Adam iterations per fit (200, scikit-learn's `max_iter`).
    pub iterations: usize,
    /// Adam's learning rate (0.01).
    pub learning_rate: f64,
    /// Seed of the weight initialisation.
    pub seed: u64,
}

impl Default for MlpConfig {
    fn default() -> Self {
        MlpConfig {
            hidden: 32,
            iterations: 200,
            learning_rate: 0.01,
            seed: 0,
        }
    }
}

/// A multi-layer perceptron on candle: `sigmoid(W2 relu(W1 x + b1) + b2)`, trained from a seeded
/// PyTorch-style initialisation by full-batch Adam on the squared error, the paper's
/// `min sum (r_i - f(s_i))^2`. Each fit starts afresh from the same seed.
pub struct MlpModel {
    encoder: ContextEncoder,
    config: MlpConfig,
    fitted: Option<(Linear, Linear)>,
}

impl MlpModel {
    /// An unfitted MLP.
    pub fn new(encoder: ContextEncoder, config: MlpConfig) -> Self {
        MlpModel {
            encoder,
            config,
            fitted: None,
        }
    }

    fn train(&self, data: &[Labelled]) -> Result<(Linear, Linear), BaselineError> {
        let name = "MLP";
        let (x, y) = self.encoder.design(data, name)?;
        let n = data.len();
        let x = Tensor::from_vec(x, (n, self.encoder.width()), &Device::Cpu)
            .and_then(|t| t.to_dtype(DType::F32))
            .map_err(BaselineError::candle(name))?;
        let y: Vec<f32> = y.iter().map(|&v| v as f32).collect();
        let y = Tensor::from_vec(y, (n, 1), &Device::Cpu).map_err(BaselineError::candle(name))?;
        let mut layout = Layout::default();
        layout.push_linear("l1", self.encoder.width(), self.config.hidden);
        layout.push_linear("l2", self.config.hidden, 1);
        let mut rng = ChaCha8Rng::seed_from_u64(self.config.seed);
        let varmap: VarMap = layout.to_varmap(&layout.init(&mut rng), name)?;
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &Device::Cpu);
        let l1 = candle_nn::linear(self.encoder.width(), self.config.hidden, vb.pp("l1"))
            .map_err(BaselineError::candle(name))?;
        let l2 =
            candle_nn::linear(self.config.hidden, 1, vb.pp("l2")).map_err(BaselineError::candle(name))?;
        let params = ParamsAdamW {
            lr: self.config.learning_rate,
            weight_decay: 0.0,
            ..ParamsAdamW::default()
        };
        let mut opt = AdamW::new(varmap.all_vars(), params).map_err(BaselineError::candle(name))?;
        for _ in 0..self.config.iterations {
            let loss = forward(&l1, &l2, &x)
                .and_then(|p| candle_nn::loss::mse(&p, &y))
                .map_err(BaselineError::candle(name))?;
            opt.backward_step(&loss).map_err(BaselineError::candle(name))?;
        }
        Ok((l1, l2))
    }
}

fn forward(l1: &Linear, l2: &Linear, x: &Tensor) -> candle_core::Result<Tensor> {
    let h = l1.forward(x)?.relu()?;
    candle_nn::ops::sigmoid(&l2.forward(&h)?)
}

impl RewardModel for MlpModel {
    fn name(&self) -> String {
        "MLP".to_string()
    }

    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        self.fitted = Some(self.train(data)?);
        Ok(())
    }

    fn score(&self, context: &str) -> Result<f64, RewardError> {
        let name = self.name();
        let Some((l1, l2)) = self.fitted.as_ref() else {
            return Err(RewardError::NotFitted { model: name });
        };
        let x: Vec<f32> = self
            .encoder
            .encode(context, &name)?
            .into_iter()
            .map(|v| v as f32)
            .collect();
        let p = Tensor::from_vec(x, (1, self.encoder.width()), &Device::Cpu)
            .and_then(|x| forward(l1, l2, &x))
            .and_then(|p| p.squeeze(D::Minus1))
            .and_then(|p| p.squeeze(0))
            .and_then(|p| p.to_scalar::<f32>())
            .map_err(BaselineError::candle(&name))?;
        Ok(f64::from(p))
    }

    fn score_kind(&self) -> ScoreKind {
        ScoreKind::Probability
    }
}

/// The random policy: every score is a fresh uniform draw from a seeded stream, so the arm
/// with the highest score is uniformly random. Fitting learns nothing.
pub struct RandomModel {
    rng: RefCell<ChaCha8Rng>,
}

impl RandomModel {
    /// A random scorer drawing from `seed`.
    pub fn new(seed: u64) -> Self {
        RandomModel {
            rng: RefCell::new(ChaCha8Rng::seed_from_u64(seed)),
        }
    }
}

impl RewardModel for RandomModel {
    fn name(&self) -> String {
        "Random".to_string()
    }

    fn fit(&mut self, _data: &[Labelled]) -> Result<(), RewardError> {
        Ok(())
    }

    fn score(&self, _context: &str) -> Result<f64, RewardError> {
        Ok(self.rng.borrow_mut().random::<f64>())
    }

    fn score_kind(&self) -> ScoreKind {
        ScoreKind::Probability
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn binary() -> Alphabet {
        Alphabet::new("01").unwrap()
    }

    /// Reward when the context starts with `1`.
    fn data() -> Vec<Labelled> {
        [
            "1", "10", "11", "101", "1100", "111", "0", "01", "00", "010", "0011", "000",
        ]
        .iter()
        .map(|s| Labelled::new(*s, s.starts_with('1')))
        .collect()
    }

    fn models() -> Vec<Box<dyn RewardModel>> {
        let enc = || ContextEncoder::new(binary(), 5);
        vec![
            Box::new(LogisticRegressionModel::new(enc(), 1.0)),
            Box::new(DecisionTreeModel::new(enc(), 0)),
            Box::new(RandomForestModel::new(enc(), 100, 0)),
            Box::new(MlpModel::new(enc(), MlpConfig::default())),
        ]
    }

    #[test]
    fn classifiers_learn_the_first_symbol_rule() {
        for mut m in models() {
            assert!(
                matches!(m.score("1"), Err(RewardError::NotFitted { .. })),
                "{}",
                m.name()
            );
            m.fit(&data()).unwrap();
            for (pos, neg) in [("1011", "0100"), ("1", "0"), ("11111", "00000")] {
                let (p, n) = (m.score(pos).unwrap(), m.score(neg).unwrap());
                assert!(p > n, "{}: score({pos}) = {p}, score({neg}) = {n}", m.name());
                assert!((0.0..=1.0).contains(&p) && (0.0..=1.0).contains(&n));
            }
        }
    }

    #[test]
    fn one_class_predicts_that_class() {
        let positives: Vec<Labelled> = ["1", "01"].iter().map(|s| Labelled::new(*s, true)).collect();
        for mut m in models() {
            m.fit(&positives).unwrap();
            let s = m.score("000").unwrap();
            assert!(s > 0.5, "{}: {s}", m.name());
        }
    }

    #[test]
    fn seeded_models_repeat_themselves() {
        for (mut a, mut b) in models().into_iter().zip(models()) {
            a.fit(&data()).unwrap();
            b.fit(&data()).unwrap();
            for c in ["0110", "1", "", "10101"] {
                assert_eq!(a.score(c).unwrap(), b.score(c).unwrap(), "{}", a.name());
            }
        }
        let (r1, r2) = (RandomModel::new(9), RandomModel::new(9));
        let draws = |r: &RandomModel| (0..5).map(|_| r.score("0").unwrap()).collect::<Vec<_>>();
        assert_eq!(draws(&r1), draws(&r2));
        assert_ne!(draws(&r1), draws(&RandomModel::new(10)));
    }

    #[test]
    fn bad_contexts_are_errors() {
        let mut m = LogisticRegressionModel::new(ContextEncoder::new(binary(), 3), 1.0);
        assert!(matches!(m.fit(&[]), Err(RewardError::Fit { .. })));
        let err = m.fit(&data()).unwrap_err().to_string();
        assert!(err.contains("1100") && err.contains("padded length 3"), "{err}");
        let mut m = DecisionTreeModel::new(ContextEncoder::new(binary(), 5), 0);
        m.fit(&data()).unwrap();
        let err = m.score("0120").unwrap_err().to_string();
        assert!(err.contains("'2'"), "{err}");
    }

    proptest! {
        /// Every position is one-hot: exactly `max_len` ones, the padding after the context.
        #[test]
        fn encoding_is_one_hot_per_position(context in "[01]{0,6}") {
            let enc = ContextEncoder::new(binary(), 6);
            let x = enc.encode(&context, "test").unwrap();
            prop_assert_eq!(x.len(), enc.width());
            for (position, cell) in x.chunks(3).enumerate() {
                prop_assert_eq!(cell.iter().sum::<f64>(), 1.0);
                let hot = cell.iter().position(|&v| v == 1.0).unwrap();
                let expected = match context.as_bytes().get(position) {
                    Some(b'0') => 0,
                    Some(_) => 1,
                    None => 2,
                };
                prop_assert_eq!(hot, expected);
            }
        }
    }

    #[test]
    fn encoder_for_contexts_takes_the_longest() {
        let enc = ContextEncoder::for_contexts(binary(), &["0", "0110", "11"]);
        assert_eq!(enc.max_len(), 4);
        assert_eq!(enc.width(), 12);
    }
}
