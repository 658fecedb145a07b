//! # rerl-baselines: the models RERL is compared with
//!
//! The paper measures RERL (a regex synthesised from demonstrations) against two neural reward
//! models, and, in the contextual-bandit experiment of appendix A, against four classifiers and
//! a random policy. This crate builds them all behind `rerl-reward`'s
//! [`RewardModel`](rerl_reward::RewardModel) trait, so experiments hold `Box<dyn RewardModel>`
//! and never see the difference.
//!
//! ## The two LSTMs (section 3.1.1, appendix B.3)
//!
//! - [`LstmLm`]: a one-layer LSTM with 8 hidden units reads `START_r, s_1, ..., s_m` (one start
//!   token per reward value `r`) and predicts `s_1, ..., s_m, EOS`; it is trained to maximise
//!   `log p(tau | r)` over all demonstrations and scores `log p(tau | 1) - log p(tau | 0)`
//!   ([`ScoreKind::Unbounded`](rerl_reward::ScoreKind::Unbounded)). Momentum SGD, learning
//!   rate 0.01, momentum 0.9.
//! - [`LstmCls`]: a bidirectional one-layer LSTM, 8 hidden units per direction, whose two final
//!   states go through a `16 x 2` linear layer; cross-entropy; score `p(r = 1 | tau)`
//!   ([`ScoreKind::Probability`](rerl_reward::ScoreKind::Probability)). Momentum SGD, learning
//!   rate 0.001, momentum 0.9.
//!
//! Both are one type, [`Lstm<H>`](Lstm), configured by one [`LstmConfig<H>`](LstmConfig),
//! generic over the [`Head`] on top of the recurrent layer: [`Lm`] or [`Cls`] (as the bandit's
//! [`Classifier<L>`](Classifier) is generic over its learner). `LstmLm` is `Lstm<Lm>`,
//! `LstmClsConfig` is `LstmConfig<Cls>`, and so on; the head fixes the name, the score, the
//! paper's optimizer ([`Head::SGD`], the config's default), the parameter layout and the fused
//! loss, while fitting, refitting, saving, loading and the [`Trainer`] are written once.
//!
//! Inputs are one-hot over the vocabulary (the alphabet given to `with_alphabet`, else the
//! symbols of the first training set), which is the same as an embedding lookup feeding the
//! LSTM. Weights start from PyTorch's default initialisation, `U(-1/sqrt(fan), 1/sqrt(fan))`,
//! drawn from a `ChaCha8Rng` seeded by the config's `seed`: same seed and data, same scores.
//!
//! **One iteration is one full-batch gradient step**: the loss over *all* demonstrations
//! (LSTM-LM: mean negative log-likelihood per predicted token; LSTM-CLS: mean cross-entropy per
//! demonstration), its exact gradient, one momentum-SGD update with PyTorch's semantics
//! (`v = mu v + g; p -= lr v`). [`fit`](rerl_reward::RewardModel::fit) trains `iterations`
//! (6000) from a fresh initialisation; [`refit`](rerl_reward::RewardModel::refit) continues for
//! `refit_iterations` (6000) more on the enlarged set, keeping the parameters and the momentum
//! buffer, as one long PyTorch run would. The vocabulary is fixed at initialisation: a new
//! symbol in refit data is an error unless the alphabet was given up front.
//!
//! ### Why a fused kernel, and where candle comes in
//!
//! Figure 2 alone trains 480 of these models for 6000 iterations each, on batches of 6 to 14
//! short sequences. At that size a tensor library spends its time in dispatch and allocation:
//! on 14 sequences of length <= 12, candle-nn's LSTM with autograd took 0.6 ms per iteration
//! here (1.1 ms for the bidirectional pair), the fused kernel 0.07 to 0.15 ms. The
//! training loop here is a hand-written forward pass and back-propagation through time over
//! one flat `f32` buffer (the `kernel` module): straight loops over 8-wide vectors, sequences
//! stored back to back without padding, no allocation inside an iteration
//! (`cargo xtask bench lstm` measures it against candle-nn).
//!
//! candle holds the parameters: each model keeps a candle [`VarMap`](candle_nn::VarMap) under
//! PyTorch's names (`lstm.weight_ih_l0`, `lstm.weight_hh_l0_reverse`, `out.weight`,
//! `fc.bias`, ...), brought up to date from the flat buffer whenever it is read
//! (`varmap()`, `save()`); `save`/`load` write and read safetensors. The flat buffer is the
//! training copy; the kernel is not a candle `CustomOp`, because nothing in the training loop
//! needs a candle graph. candle is also the yardstick: the [`reference`](mod@reference) module
//! builds the same networks from candle-nn's `LSTM` and `Linear`, trains them by autograd with
//! [`MomentumSgd`], and the tests check that the fused gradients match autograd and that both
//! give the same loss curve.
//!
//! ## The bandit classifiers (appendix A)
//!
//! [`LogisticRegressionModel`], [`DecisionTreeModel`], [`RandomForestModel`] (smartcore,
//! seeded, each a [`Classifier`] over a [`Learner`]), [`MlpModel`] (candle, squared error) and
//! [`RandomModel`] each model one arm: fit on `(context, reward > 0)`, score = predicted reward
//! in `[0, 1]`; when an arm's data holds one class only, the smartcore models predict that
//! class. [`ContextEncoder`] pads contexts to one length and one-hot encodes the symbols and
//! the padding. The paper retrains every model by squared error; the MLP does, while logistic
//! regression is smartcore's (L-BFGS on the regularised log-loss) and the tree and forest use
//! their usual Gini fitting on 0/1 targets.
//!
//! ## The behaviour-cloned Overcooked policy (section 3.2)
//!
//! [`ClonedPolicy`] is an MLP (two ReLU layers of 64) from `rerl-envs`' state features to the six
//! actions, trained on candle by Adam on human (state, action) pairs ([`demonstrations`]); it
//! implements `rerl-envs`' `Policy`. The `bc_overcooked` example trains it on the human trials
//! and reports its serve rate.
//!
//! ## The passive DFA learners (not in the paper)
//!
//! [`Rpni`] (Oncina & García 1992) and [`Edsm`] (Lang, Pearlmutter & Price 1998) learn a DFA
//! from the labelled demonstrations by red-blue state merging of the prefix tree and score 1 where
//! it accepts, 0 elsewhere. The [`automata`] module describes the algorithms, their merge
//! orders, where AALpy's RPNI order differs, and the references.
//!
//! ## Example
//!
//! ```
//! use rerl_baselines::{LstmCls, LstmClsConfig};
//! use rerl_reward::{Labelled, RewardModel};
//!
//! let data = [
//!     Labelled::new("ab", true),
//!     Labelled::new("aab", true),
//!     Labelled::new("ba", false),
//!     Labelled::new("bba", false),
//! ];
//! let config = LstmClsConfig { iterations: 50, seed: 7, ..LstmClsConfig::default() };
//! let mut model = LstmCls::new(config);
//! model.fit(&data)?;
//! let p = model.score("abb")?;
//! assert!((0.0..=1.0).contains(&p));
//! assert_eq!(model.iterations(), 50);
//! # Ok::<(), rerl_reward::RewardError>(())
//! ```
//!
//! ## Where it sits
//!
//! Above `rerl-reward` (whose trait it implements), `rerl-envs` (the Overcooked simulator and
//! `Policy`) and `rerl-lang` (alphabets); below
//! `rerl-cli` and `xtask`.
//!
//! **Architecture Invariant:** candle lives here and nowhere else.

pub mod automata;
mod bandit;
mod cloning;
mod cls;
mod error;
mod kernel;
mod lm;
mod lstm;
mod params;
pub mod reference;

pub use automata::{DfaLearner, DfaReward, Edsm, EdsmConfig, LearnedDfa, MergeOrder, Rpni, RpniConfig};
pub use bandit::{
    Classifier, ContextEncoder, DecisionTree, DecisionTreeModel, Learner, Logistic, LogisticRegressionModel,
    MlpConfig, MlpModel, RandomForest, RandomForestModel, RandomModel,
};
pub use cloning::{demonstrations, ClonedPolicy, CloningConfig, Demonstration};
pub use cls::{cls_layout, Cls, LstmCls, LstmClsConfig};
pub use error::BaselineError;
pub use lm::{Lm, LmVocabulary, LstmLm, LstmLmConfig};
pub use lstm::{Head, Lstm, LstmConfig, Trainer};
pub use params::{Layout, MomentumSgdConfig, Segment};
pub use reference::MomentumSgd;
