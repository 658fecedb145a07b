//! The reference implementations: the same two networks built from candle-nn's
//! [`LSTM`] and [`Linear`] and trained by candle's autograd with
//! [`MomentumSgd`].
//!
//! They exist to check the fused kernel (gradients, loss curves) and to measure what it saves;
//! they are about ten times slower. Batches are padded to the longest sequence: candle-nn has no
//! packing, so padded steps are computed and then masked out of the loss (LSTM-LM) or skipped by
//! selecting each sequence's own final state (LSTM-CLS). candle-nn's LSTM has no bidirectional
//! mode: the backward direction is a second LSTM (`Direction::Backward`, PyTorch's `_reverse`
//! names) run over the sequences reversed within their lengths.

use candle_core::{DType, Device, Tensor, Var, D};
use candle_nn::rnn::{Direction, LSTMConfig, RNN};
use candle_nn::{Linear, Module, Optimizer, VarBuilder, VarMap, LSTM};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_lang::Alphabet;
use rerl_reward::Labelled;

use crate::lm::LmVocabulary;
use crate::lstm::{encode, Head, LstmConfig};
use crate::params::MomentumSgdConfig;
use crate::{BaselineError, Cls, Lm};

const NAME: &str = "reference";

/// PyTorch's `torch.optim.SGD` with momentum (no dampening, no Nesterov, no weight decay) as a
/// candle [`Optimizer`]: `v = momentum * v + g; p -= lr * v`. candle-nn's own `SGD` has no
/// momentum.
pub struct MomentumSgd {
    vars: Vec<Var>,
    velocity: Vec<Option<Tensor>>,
    config: MomentumSgdConfig,
}

impl Optimizer for MomentumSgd {
    type Config = MomentumSgdConfig;

    fn new(vars: Vec<Var>, config: MomentumSgdConfig) -> candle_core::Result<Self> {
        let velocity = vec![None; vars.len()];
        Ok(MomentumSgd {
            vars,
            velocity,
            config,
        })
    }

    fn step(&mut self, grads: &candle_core::backprop::GradStore) -> candle_core::Result<()> {
        for (var, v) in self.vars.iter().zip(self.velocity.iter_mut()) {
            let Some(g) = grads.get(var) else { continue };
            let next = match v.take() {
                None => g.clone(),
                Some(prev) => ((prev * self.config.momentum)? + g)?,
            };
            var.set(&var.sub(&(&next * self.config.learning_rate)?)?)?;
            *v = Some(next);
        }
        Ok(())
    }

    fn learning_rate(&self) -> f64 {
        self.config.learning_rate
    }

    fn set_learning_rate(&mut self, lr: f64) {
        self.config.learning_rate = lr;
    }
}

fn candle_err(source: candle_core::Error) -> BaselineError {
    BaselineError::Candle {
        model: NAME.to_string(),
        source,
    }
}

/// One-hot rows for `tokens`, padded with zero rows to `len`.
fn one_hot_rows(tokens: &[u32], width: usize, len: usize, out: &mut Vec<f32>) {
    for t in 0..len {
        for k in 0..width {
            out.push(f32::from(u8::from(tokens.get(t) == Some(&(k as u32)))));
        }
    }
}

/// A batch encoded for a reference network: each trajectory's symbol indices, with its label.
pub struct Batch {
    /// Task symbols.
    symbols: usize,
    seqs: Vec<(Vec<u32>, bool)>,
}

impl Batch {
    /// `data` encoded over `alphabet`.
    pub fn encode(alphabet: &Alphabet, data: &[Labelled]) -> Result<Batch, BaselineError> {
        let seqs = data
            .iter()
            .map(|l| Ok((encode(alphabet, &l.trajectory, NAME)?, l.label)))
            .collect::<Result<_, BaselineError>>()?;
        Ok(Batch {
            symbols: alphabet.len(),
            seqs,
        })
    }
}

/// LSTM-LM built from candle-nn: loss = mean token NLL of `data`, as [`crate::LstmLm`] defines it.
pub struct ReferenceLm {
    lstm: LSTM,
    out: Linear,
    /// `[B, T, inputs]` one-hot, zero rows past each sequence's end.
    inputs: Tensor,
    /// `[B, T, outputs]` one-hot targets, zero rows past the end (so they drop out of the loss).
    targets: Tensor,
    tokens: usize,
}

impl ReferenceLm {
    /// Binds to the variables of `vb` (training changes them in place) and prepares the padded
    /// batch.
    pub fn new(vb: &VarBuilder<'_>, hidden: usize, batch: &Batch) -> Result<Self, BaselineError> {
        let vocab = LmVocabulary {
            symbols: batch.symbols,
        };
        let lstm = candle_nn::lstm(vocab.inputs(), hidden, LSTMConfig::default(), vb.pp("lstm"))
            .map_err(candle_err)?;
        let out = candle_nn::linear(hidden, vocab.outputs(), vb.pp("out")).map_err(candle_err)?;
        let mut seqs = Vec::with_capacity(batch.seqs.len());
        for (symbols, label) in &batch.seqs {
            let mut input = vec![vocab.start(*label)];
            input.extend_from_slice(symbols);
            let mut target = symbols.clone();
            target.push(vocab.eos());
            seqs.push((input, target));
        }
        let steps = seqs.iter().map(|(i, _)| i.len()).max().unwrap_or(0);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for (input, target) in &seqs {
            one_hot_rows(input, vocab.inputs(), steps, &mut x);
            one_hot_rows(target, vocab.outputs(), steps, &mut y);
        }
        let b = seqs.len();
        let inputs = Tensor::from_vec(x, (b, steps, vocab.inputs()), &Device::Cpu).map_err(candle_err)?;
        let targets = Tensor::from_vec(y, (b, steps, vocab.outputs()), &Device::Cpu).map_err(candle_err)?;
        Ok(ReferenceLm {
            lstm,
            out,
            inputs,
            targets,
            tokens: seqs.iter().map(|(i, _)| i.len()).sum(),
        })
    }

    /// The loss as a candle graph (call `.backward()` on it for gradients).
    pub fn loss(&self) -> Result<Tensor, BaselineError> {
        let states = self.lstm.seq(&self.inputs).map_err(candle_err)?;
        let h = self.lstm.states_to_tensor(&states).map_err(candle_err)?;
        let logits = self.out.forward(&h).map_err(candle_err)?;
        let logp = candle_nn::ops::log_softmax(&logits, D::Minus1).map_err(candle_err)?;
        (logp * &self.targets)
            .and_then(|t| t.sum_all())
            .and_then(|t| t.affine(-1.0 / self.tokens as f64, 0.0))
            .map_err(candle_err)
    }
}

/// LSTM-CLS built from candle-nn: loss = mean cross-entropy of `data`, as [`crate::LstmCls`]
/// defines it.
pub struct ReferenceCls {
    fwd: LSTM,
    bwd: LSTM,
    fc: Linear,
    /// `[B, T, symbols]`, each sequence left-aligned, zero rows after it.
    inputs: Tensor,
    /// The same with each sequence reversed within its length.
    reversed: Tensor,
    /// `[B, T, 1]`: 1 at each sequence's last step (all 0 for the empty sequence).
    last: Tensor,
    /// `[B, 2]` one-hot labels.
    labels: Tensor,
}

impl ReferenceCls {
    /// Binds to the variables of `vb` and prepares the padded batch.
    pub fn new(vb: &VarBuilder<'_>, hidden: usize, batch: &Batch) -> Result<Self, BaselineError> {
        let v = batch.symbols;
        let fwd = candle_nn::lstm(v, hidden, LSTMConfig::default(), vb.pp("lstm")).map_err(candle_err)?;
        let backward = LSTMConfig {
            direction: Direction::Backward,
            ..LSTMConfig::default()
        };
        let bwd = candle_nn::lstm(v, hidden, backward, vb.pp("lstm")).map_err(candle_err)?;
        let fc = candle_nn::linear(2 * hidden, 2, vb.pp("fc")).map_err(candle_err)?;
        // candle-nn cannot run zero steps: pad to at least one.
        let steps = batch.seqs.iter().map(|(s, _)| s.len()).max().unwrap_or(0).max(1);
        let (mut x, mut xr, mut last, mut labels) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (s, label) in &batch.seqs {
            let rev: Vec<u32> = s.iter().rev().copied().collect();
            one_hot_rows(s, v, steps, &mut x);
            one_hot_rows(&rev, v, steps, &mut xr);
            last.extend((0..steps).map(|t| f32::from(u8::from(t + 1 == s.len()))));
            labels.extend([f32::from(u8::from(!label)), f32::from(u8::from(*label))]);
        }
        let b = batch.seqs.len();
        let dev = &Device::Cpu;
        Ok(ReferenceCls {
            fwd,
            bwd,
            fc,
            inputs: Tensor::from_vec(x, (b, steps, v), dev).map_err(candle_err)?,
            reversed: Tensor::from_vec(xr, (b, steps, v), dev).map_err(candle_err)?,
            last: Tensor::from_vec(last, (b, steps, 1), dev).map_err(candle_err)?,
            labels: Tensor::from_vec(labels, (b, 2), dev).map_err(candle_err)?,
        })
    }

    fn final_state(lstm: &LSTM, inputs: &Tensor, last: &Tensor) -> candle_core::Result<Tensor> {
        let states = lstm.seq(inputs)?;
        let h = lstm.states_to_tensor(&states)?;
        h.broadcast_mul(last)?.sum(1)
    }

    /// The loss as a candle graph.
    pub fn loss(&self) -> Result<Tensor, BaselineError> {
        let b = self.labels.dim(0).map_err(candle_err)?;
        let hf = Self::final_state(&self.fwd, &self.inputs, &self.last).map_err(candle_err)?;
        let hb = Self::final_state(&self.bwd, &self.reversed, &self.last).map_err(candle_err)?;
        Tensor::cat(&[hf, hb], 1)
            .and_then(|h| self.fc.forward(&h))
            .and_then(|logits| candle_nn::ops::log_softmax(&logits, D::Minus1))
            .and_then(|logp| logp * &self.labels)
            .and_then(|t| t.sum_all())
            .and_then(|t| t.affine(-1.0 / b as f64, 0.0))
            .map_err(candle_err)
    }
}

/// One reference training iteration: the loss, its gradient by autograd, one optimizer step.
pub fn reference_step(loss: &Tensor, opt: &mut MomentumSgd) -> Result<f32, BaselineError> {
    let value = loss.to_scalar::<f32>().map_err(candle_err)?;
    opt.backward_step(loss).map_err(candle_err)?;
    Ok(value)
}

/// A head with a reference network: [`Lm`] and [`Cls`].
pub trait ReferenceHead: Head {
    /// The head's reference network over `batch`, with its variables from `vb`.
    fn net(vb: &VarBuilder<'_>, hidden: usize, batch: &Batch) -> Result<ReferenceNet, BaselineError>;
}

impl ReferenceHead for Lm {
    fn net(vb: &VarBuilder<'_>, hidden: usize, batch: &Batch) -> Result<ReferenceNet, BaselineError> {
        ReferenceLm::new(vb, hidden, batch).map(ReferenceNet::Lm)
    }
}

impl ReferenceHead for Cls {
    fn net(vb: &VarBuilder<'_>, hidden: usize, batch: &Batch) -> Result<ReferenceNet, BaselineError> {
        ReferenceCls::new(vb, hidden, batch).map(ReferenceNet::Cls)
    }
}

/// The reference network of either head.
pub enum ReferenceNet {
    /// LSTM-LM's.
    Lm(ReferenceLm),
    /// LSTM-CLS's.
    Cls(ReferenceCls),
}

impl ReferenceNet {
    /// The reference network of head `H` with `hidden` units, bound to the variables of `varmap`
    /// (as made by [`Layout::to_varmap`](crate::Layout::to_varmap); training changes them in
    /// place), over `data`.
    pub fn new<H: ReferenceHead>(
        varmap: &VarMap,
        hidden: usize,
        alphabet: &Alphabet,
        data: &[Labelled],
    ) -> Result<Self, BaselineError> {
        let vb = VarBuilder::from_varmap(varmap, DType::F32, &Device::Cpu);
        H::net(&vb, hidden, &Batch::encode(alphabet, data)?)
    }

    /// The loss as a candle graph (call `.backward()` on it for gradients).
    pub fn loss(&self) -> Result<Tensor, BaselineError> {
        match self {
            ReferenceNet::Lm(net) => net.loss(),
            ReferenceNet::Cls(net) => net.loss(),
        }
    }
}

/// A reference network with its optimizer, started from a fused [`Trainer`](crate::Trainer)'s
/// current parameters (copied into a fresh `VarMap`): the autograd twin of that trainer.
pub struct ReferenceTrainer {
    net: ReferenceNet,
    opt: MomentumSgd,
    varmap: VarMap,
}

impl ReferenceTrainer {
    /// The candle-nn twin of a fused trainer of head `H`, configured by `config`, over `data`.
    pub fn new<H: ReferenceHead>(
        fused: &crate::Trainer<'_>,
        config: &LstmConfig<H>,
        alphabet: &Alphabet,
        data: &[Labelled],
    ) -> Result<Self, BaselineError> {
        let varmap = fused.layout().to_varmap(fused.parameters(), NAME)?;
        let net = ReferenceNet::new::<H>(&varmap, config.hidden, alphabet, data)?;
        let opt = MomentumSgd::new(varmap.all_vars(), config.sgd).map_err(candle_err)?;
        Ok(ReferenceTrainer { net, opt, varmap })
    }

    /// One iteration (loss, autograd, optimizer step); returns the loss before the step.
    pub fn step(&mut self) -> Result<f32, BaselineError> {
        reference_step(&self.net.loss()?, &mut self.opt)
    }

    /// The variables being trained.
    pub fn varmap(&self) -> &VarMap {
        &self.varmap
    }
}

/// The benchmark shape of issue 6: 14 sequences over the 4 symbols `WISG`, each of a length drawn
/// uniformly from `1..=12` and uniform symbols, from `seed`; every other one is positive.
pub fn benchmark_batch(seed: u64) -> (Alphabet, Vec<Labelled>) {
    const SYMBOLS: [char; 4] = ['W', 'I', 'S', 'G'];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let data = (0..14)
        .map(|i| {
            let len = rng.random_range(1..=12);
            let s: String = (0..len).map(|_| SYMBOLS[rng.random_range(0..4)]).collect();
            Labelled::new(s, i % 2 == 0)
        })
        .collect();
    let alphabet = Alphabet::new("WISG").expect("WISG is a valid alphabet");
    (alphabet, data)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Layout, Lstm, LstmClsConfig, LstmLmConfig};
    use proptest::prelude::*;

    /// After `warmup` steps of a fused trainer of `config` over `data`: max |fused - autograd|
    /// over all parameters, and the largest gradient entry.
    fn gradient_error<H: ReferenceHead>(
        config: LstmConfig<H>,
        alphabet: &Alphabet,
        data: &[Labelled],
        warmup: usize,
    ) -> (f32, f32) {
        let mut model = Lstm::with_alphabet(config, alphabet.clone());
        let mut trainer = model.trainer(data).unwrap();
        trainer.run(warmup);
        let layout: Layout = trainer.layout().clone();
        let varmap = layout.to_varmap(trainer.parameters(), "test").unwrap();
        let (loss, grads) = trainer.loss_and_gradient();
        let reference = ReferenceNet::new::<H>(&varmap, config.hidden, alphabet, data)
            .unwrap()
            .loss()
            .unwrap();
        assert!(
            (loss - reference.to_scalar::<f32>().unwrap()).abs() < 1e-5,
            "losses differ: fused {loss}, candle {reference}"
        );
        let store = reference.backward().unwrap();
        let data = varmap.data().lock().unwrap();
        let (mut worst, mut largest) = (0.0f32, 0.0f32);
        for s in layout.segments() {
            let var = &data[&s.name];
            let expected = store
                .get(var.as_tensor())
                .unwrap_or_else(|| panic!("no gradient for {}", s.name))
                .flatten_all()
                .unwrap()
                .to_vec1::<f32>()
                .unwrap();
            for (a, b) in grads[s.range()].iter().zip(&expected) {
                worst = worst.max((a - b).abs());
                largest = largest.max(b.abs());
            }
        }
        (worst, largest)
    }

    fn lm_gradient_error(alphabet: &Alphabet, data: &[Labelled], seed: u64, warmup: usize) -> (f32, f32) {
        let config = LstmLmConfig {
            seed,
            ..LstmLmConfig::default()
        };
        gradient_error(config, alphabet, data, warmup)
    }

    fn cls_gradient_error(alphabet: &Alphabet, data: &[Labelled], seed: u64, warmup: usize) -> (f32, f32) {
        let config = LstmClsConfig {
            seed,
            // A larger step so that the warm-up moves the weights noticeably.
            sgd: MomentumSgdConfig {
                learning_rate: 0.1,
                momentum: 0.9,
            },
            ..LstmClsConfig::default()
        };
        gradient_error(config, alphabet, data, warmup)
    }

    type GradientError = fn(&Alphabet, &[Labelled], u64, usize) -> (f32, f32);

    /// On the benchmark batch of `batch`, before and after a warm-up: `model`'s fused gradient
    /// within 1e-4 of autograd's, and large enough for that to mean something.
    fn assert_gradients_match(model: &str, error: GradientError, batch: u64, seed: u64) {
        let (alphabet, data) = benchmark_batch(batch);
        for warmup in [0, 25] {
            let (err, largest) = error(&alphabet, &data, seed, warmup);
            println!(
                "{model} gradient, after {warmup} steps: max abs error {err:e} (largest entry {largest:e})"
            );
            assert!(err < 1e-4, "{model}: max abs gradient error {err}");
            assert!(
                largest > 1e-3,
                "{model}: gradient too small to test anything: {largest}"
            );
        }
    }

    #[test]
    fn lm_gradient_matches_candle_autograd() {
        assert_gradients_match("LSTM-LM", lm_gradient_error, 1, 3);
    }

    #[test]
    fn cls_gradient_matches_candle_autograd() {
        assert_gradients_match("LSTM-CLS", cls_gradient_error, 2, 4);
    }

    #[test]
    fn cls_gradient_with_an_empty_trajectory() {
        let alphabet = Alphabet::new("ab").unwrap();
        let data = [
            Labelled::new("", true),
            Labelled::new("ab", false),
            Labelled::new("b", true),
        ];
        let (err, _) = cls_gradient_error(&alphabet, &data, 5, 3);
        assert!(err < 1e-4, "max abs gradient error {err}");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

        /// Any batch over a 3-symbol alphabet: the fused gradients of both models match autograd.
        #[test]
        fn fused_gradients_match_autograd_on_any_batch(
            batch in prop::collection::vec(("[xyz]{0,7}", any::<bool>()), 1..6),
            seed in 0u64..1000,
        ) {
            let alphabet = Alphabet::new("xyz").unwrap();
            let data: Vec<Labelled> = batch.into_iter().map(|(s, l)| Labelled::new(s, l)).collect();
            let (err, _) = lm_gradient_error(&alphabet, &data, seed, 2);
            prop_assert!(err < 1e-4, "LSTM-LM max abs gradient error {}", err);
            let (err, _) = cls_gradient_error(&alphabet, &data, seed, 2);
            prop_assert!(err < 1e-4, "LSTM-CLS max abs gradient error {}", err);
        }
    }

    /// Golden check: the same initial weights and data give the same loss curve in the fused
    /// trainer and in candle-nn + autograd + `MomentumSgd`, for 100 iterations.
    #[test]
    fn lm_loss_curve_matches_reference() {
        let curve = compare_curves(LstmLmConfig::default(), 11, 100);
        assert!(curve[99] < curve[0] - 0.05, "the loss should fall: {curve:?}");
    }

    /// Steps a fused trainer of `config` and its reference on the benchmark batch of `batch` for
    /// `n` iterations, asserting equal losses; returns the fused curve.
    fn compare_curves<H: ReferenceHead>(config: LstmConfig<H>, batch: u64, n: usize) -> Vec<f32> {
        let (alphabet, data) = benchmark_batch(batch);
        let mut model = Lstm::with_alphabet(config, alphabet.clone());
        let mut fused = model.trainer(&data).unwrap();
        let mut reference = ReferenceTrainer::new(&fused, &config, &alphabet, &data).unwrap();
        (0..n)
            .map(|i| {
                let (a, b) = (fused.step(), reference.step().unwrap());
                assert!((a - b).abs() < 1e-4, "iteration {i}: fused {a}, candle {b}");
                a
            })
            .collect()
    }

    #[test]
    fn cls_loss_curve_matches_reference() {
        let curve = compare_curves(LstmClsConfig::default(), 12, 100);
        assert!(curve[99] < curve[0], "the loss should fall: {curve:?}");
    }

    #[test]
    fn momentum_sgd_follows_pytorch() {
        // torch.optim.SGD([p], lr=0.1, momentum=0.9) on loss = p**2 from p = 1:
        // grads 2.0, 1.6, 0.92; buffers 2.0, 3.4, 3.98; p = 0.8, 0.46, 0.062.
        let var = Var::new(&[1.0f32], &Device::Cpu).unwrap();
        let config = MomentumSgdConfig {
            learning_rate: 0.1,
            momentum: 0.9,
        };
        let mut opt = MomentumSgd::new(vec![var.clone()], config).unwrap();
        let mut flat = ([1.0f32], [0.0f32]);
        for expected in [0.8f32, 0.46, 0.062] {
            let loss = var.as_tensor().sqr().unwrap().sum_all().unwrap();
            opt.backward_step(&loss).unwrap();
            let p = var.as_tensor().to_vec1::<f32>().unwrap()[0];
            assert!((p - expected).abs() < 1e-6, "candle optimizer: {p} vs {expected}");
            let g = [2.0 * flat.0[0]];
            config.step(&mut flat.0, &mut flat.1, &g);
            assert!(
                (flat.0[0] - expected).abs() < 1e-6,
                "flat optimizer: {} vs {expected}",
                flat.0[0]
            );
        }
    }

    #[test]
    fn benchmark_batch_has_the_issue_shape() {
        let (alphabet, data) = benchmark_batch(0);
        assert_eq!(alphabet.len(), 4);
        assert_eq!(data.len(), 14);
        assert!(data.iter().all(|l| (1..=12).contains(&l.trajectory.len())));
        assert_eq!(data, benchmark_batch(0).1);
        assert_ne!(data, benchmark_batch(1).1);
    }
}
