//! LSTM-LM: an autoregressive LSTM over trajectory tokens, conditioned on the reward.

use rerl_lang::Alphabet;
use rerl_reward::{Labelled, ScoreKind};

use crate::kernel::{self, Cache, LstmGrads, LstmWeights};
use crate::lstm::{self, sealed::Kernel, Head, Lstm, LstmConfig, Net, Objective};
use crate::params::{Layout, MomentumSgdConfig};
use crate::BaselineError;

/// The LM head: a linear layer from the hidden state to the next token (the symbols and `EOS`),
/// after a one-layer LSTM that reads `START_r` first.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Lm;

/// LSTM-LM (section 3.1.1 of the paper): `log p(tau | r)` by an LSTM that reads `START_r,
/// s_1, ..., s_m` and predicts `s_1, ..., s_m, EOS`; score `log p(tau | 1) - log p(tau | 0)`.
///
/// The loss of an iteration is the mean negative log-likelihood per predicted token over all
/// demonstrations (PyTorch's `CrossEntropyLoss` over the padded batch with padding ignored).
pub type LstmLm = Lstm<Lm>;

/// Hyper-parameters of [`LstmLm`]; the defaults are the paper's (appendix B.3), learning rate
/// 0.01 and momentum 0.9.
pub type LstmLmConfig = LstmConfig<Lm>;

impl Head for Lm {
    const NAME: &'static str = "LSTM-LM";
    const SCORE_KIND: ScoreKind = ScoreKind::Unbounded;
    const SGD: MomentumSgdConfig = MomentumSgdConfig {
        learning_rate: 0.01,
        momentum: 0.9,
    };
}

impl Kernel for Lm {
    fn layout(symbols: usize, hidden: usize) -> Layout {
        LmVocabulary { symbols }.layout(hidden)
    }

    fn objective(
        alphabet: &Alphabet,
        hidden: usize,
        data: &[Labelled],
    ) -> Result<Box<dyn Objective>, BaselineError> {
        Ok(Box::new(LmObjective::new(alphabet, hidden, data)?))
    }

    fn score(net: &Net, hidden: usize, trajectory: &str) -> Result<f64, BaselineError> {
        Ok(log_prob(net, hidden, trajectory, true)? - log_prob(net, hidden, trajectory, false)?)
    }
}

const NAME: &str = Lm::NAME;

/// The token indices of LSTM-LM for an alphabet of `n` symbols: inputs are the symbols
/// `0..n`, then `START` for reward 0 (`n`) and for reward 1 (`n + 1`); outputs are the symbols
/// `0..n`, then `EOS` (`n`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LmVocabulary {
    /// Number of task symbols.
    pub symbols: usize,
}

impl LmVocabulary {
    /// Size of the input one-hot vectors (symbols and the two start tokens).
    pub fn inputs(&self) -> usize {
        self.symbols + 2
    }
    /// Size of the output distribution (symbols and `EOS`).
    pub fn outputs(&self) -> usize {
        self.symbols + 1
    }
    /// The start token for `reward`.
    pub fn start(&self, reward: bool) -> u32 {
        (self.symbols + usize::from(reward)) as u32
    }
    /// The end-of-sequence token.
    pub fn eos(&self) -> u32 {
        self.symbols as u32
    }

    /// The parameter layout: `lstm.*` (PyTorch names) and `out.weight`, `out.bias`.
    pub fn layout(&self, hidden: usize) -> Layout {
        let mut layout = Layout::default();
        layout.push_lstm("lstm", "", self.inputs(), hidden);
        layout.push_linear("out", hidden, self.outputs());
        layout
    }
}

impl Lstm<Lm> {
    /// `log p(trajectory | reward)` under the model.
    pub fn log_prob(&self, trajectory: &str, reward: bool) -> Result<f64, BaselineError> {
        log_prob(self.fitted()?, self.config().hidden, trajectory, reward)
    }
}

/// `log p(trajectory | reward)` under the trained `net`.
fn log_prob(net: &Net, hidden: usize, trajectory: &str, reward: bool) -> Result<f64, BaselineError> {
    let vocab = LmVocabulary {
        symbols: net.alphabet.len(),
    };
    let symbols = net.encode(trajectory, NAME)?;
    let mut inputs = Vec::with_capacity(symbols.len() + 1);
    inputs.push(vocab.start(reward));
    inputs.extend_from_slice(&symbols);
    let mut targets = symbols;
    targets.push(vocab.eos());
    let dims = LmDims { hidden, vocab };
    let mut cache = Cache::new(dims.hidden, inputs.len());
    let mut logits = vec![0.0; vocab.outputs()];
    let lp = dims.sequence_log_prob(&net.params, &inputs, &targets, &mut cache, &mut logits);
    Ok(f64::from(lp))
}

/// Sizes of the LM network.
#[derive(Debug, Clone, Copy)]
struct LmDims {
    hidden: usize,
    vocab: LmVocabulary,
}

impl LmDims {
    fn sizes(&self) -> [usize; 6] {
        let g4 = 4 * self.hidden;
        let v_out = self.vocab.outputs();
        [
            g4 * self.vocab.inputs(),
            g4 * self.hidden,
            g4,
            g4,
            v_out * self.hidden,
            v_out,
        ]
    }

    /// Output logits at one step into `logits`, then log-softmax in place.
    fn log_probs(w_out: &[f32], b_out: &[f32], h: &[f32], logits: &mut [f32]) {
        for (o, l) in logits.iter_mut().enumerate() {
            let row = &w_out[o * h.len()..(o + 1) * h.len()];
            let mut s = b_out[o];
            for (a, b) in row.iter().zip(h) {
                s += a * b;
            }
            *l = s;
        }
        kernel::log_softmax(logits);
    }

    fn sequence_log_prob(
        &self,
        params: &[f32],
        inputs: &[u32],
        targets: &[u32],
        cache: &mut Cache,
        logits: &mut [f32],
    ) -> f32 {
        let [w_ih, w_hh, b_ih, b_hh, w_out, b_out] = kernel::split(params, self.sizes());
        let w = LstmWeights {
            w_ih,
            w_hh,
            b_ih,
            b_hh,
        };
        cache.set_bias(&w);
        kernel::forward(&w, self.vocab.inputs(), inputs, cache);
        let mut lp = 0.0;
        for (t, &target) in targets.iter().enumerate() {
            Self::log_probs(w_out, b_out, cache.h(t), logits);
            lp += logits[target as usize];
        }
        lp
    }
}

/// The LM loss over one batch, with its preallocated workspace.
struct LmObjective {
    dims: LmDims,
    /// Input tokens of all sequences, back to back.
    inputs: Vec<u32>,
    /// Target tokens, aligned with `inputs`.
    targets: Vec<u32>,
    /// Sequence `s` is `offsets[s]..offsets[s + 1]`.
    offsets: Vec<usize>,
    cache: Cache,
    dh_out: Vec<f32>,
    logits: Vec<f32>,
}

impl LmObjective {
    fn new(alphabet: &Alphabet, hidden: usize, data: &[Labelled]) -> Result<Self, BaselineError> {
        let vocab = LmVocabulary {
            symbols: alphabet.len(),
        };
        let mut inputs = Vec::new();
        let mut targets = Vec::new();
        let mut offsets = vec![0];
        let mut max_steps = 0;
        for l in data {
            let symbols = lstm::encode(alphabet, &l.trajectory, NAME)?;
            inputs.push(vocab.start(l.label));
            inputs.extend_from_slice(&symbols);
            targets.extend_from_slice(&symbols);
            targets.push(vocab.eos());
            offsets.push(inputs.len());
            max_steps = max_steps.max(symbols.len() + 1);
        }
        Ok(LmObjective {
            dims: LmDims { hidden, vocab },
            inputs,
            targets,
            offsets,
            cache: Cache::new(hidden, max_steps),
            dh_out: vec![0.0; hidden * max_steps],
            logits: vec![0.0; vocab.outputs()],
        })
    }
}

impl Objective for LmObjective {
    fn loss_grad(&mut self, params: &[f32], grads: &mut [f32]) -> f32 {
        let dims = self.dims;
        let hs = dims.hidden;
        let v_in = dims.vocab.inputs();
        let sizes = dims.sizes();
        grads.fill(0.0);
        let [w_ih, w_hh, b_ih, b_hh, w_out, b_out] = kernel::split(params, sizes);
        let [gw_ih, gw_hh, gb_ih, gb_hh, gw_out, gb_out] = kernel::split_mut(grads, sizes);
        let w = LstmWeights {
            w_ih,
            w_hh,
            b_ih,
            b_hh,
        };
        let mut g = LstmGrads {
            w_ih: gw_ih,
            w_hh: gw_hh,
            b: gb_ih,
        };
        self.cache.set_bias(&w);
        let scale = 1.0 / self.inputs.len() as f32;
        let mut loss = 0.0f32;
        for seq in self.offsets.windows(2) {
            let inputs = &self.inputs[seq[0]..seq[1]];
            let targets = &self.targets[seq[0]..seq[1]];
            kernel::forward(&w, v_in, inputs, &mut self.cache);
            for (t, &target) in targets.iter().enumerate() {
                let h = self.cache.h(t);
                LmDims::log_probs(w_out, b_out, h, &mut self.logits);
                loss -= self.logits[target as usize];
                let dh = &mut self.dh_out[t * hs..(t + 1) * hs];
                dh.fill(0.0);
                for (o, &lp) in self.logits.iter().enumerate() {
                    let d = (lp.exp() - f32::from(u8::from(o == target as usize))) * scale;
                    gb_out[o] += d;
                    let w_row = &w_out[o * hs..(o + 1) * hs];
                    let g_row = &mut gw_out[o * hs..(o + 1) * hs];
                    for k in 0..hs {
                        g_row[k] += d * h[k];
                        dh[k] += d * w_row[k];
                    }
                }
            }
            kernel::backward(&w, v_in, inputs, &self.dh_out, &mut self.cache, &mut g);
        }
        gb_hh.copy_from_slice(g.b);
        loss * scale
    }
}

#[cfg(test)]
mod tests {
    use rerl_reward::{RewardError, RewardModel};

    use super::*;

    fn toy() -> Vec<Labelled> {
        // Positives start with `a`, negatives with `b`.
        ["ab", "aab", "abb", "a", "aaab"]
            .iter()
            .map(|s| Labelled::new(*s, true))
            .chain(
                ["ba", "bba", "bab", "b", "bbba"]
                    .iter()
                    .map(|s| Labelled::new(*s, false)),
            )
            .collect()
    }

    fn config(iterations: usize, seed: u64) -> LstmLmConfig {
        LstmLmConfig {
            iterations,
            refit_iterations: iterations,
            seed,
            ..LstmLmConfig::default()
        }
    }

    #[test]
    fn learns_a_separable_toy_task() {
        let mut lm = LstmLm::new(config(400, 1));
        lm.fit(&toy()).unwrap();
        for (pos, neg) in [("aab", "bba"), ("ab", "ba"), ("abab", "baba")] {
            let (p, n) = (lm.score(pos).unwrap(), lm.score(neg).unwrap());
            assert!(p > n, "score({pos}) = {p} should beat score({neg}) = {n}");
        }
        assert_eq!(lm.score_kind(), ScoreKind::Unbounded);
    }

    #[test]
    fn same_seed_same_scores_other_seed_other_scores() {
        let scores = |seed| {
            let mut lm = LstmLm::new(config(20, seed));
            lm.fit(&toy()).unwrap();
            ["ab", "ba", "aaa", ""].map(|s| lm.score(s).unwrap())
        };
        assert_eq!(scores(5), scores(5));
        assert_ne!(scores(5), scores(6));
    }

    #[test]
    fn probabilities_of_all_short_strings_sum_below_one() {
        let mut lm = LstmLm::new(config(50, 2));
        lm.fit(&toy()).unwrap();
        // All strings over {a, b} of length <= 6: a partial sum of a distribution.
        let mut strings = vec![String::new()];
        let mut frontier = vec![String::new()];
        for _ in 0..6 {
            frontier = frontier
                .iter()
                .flat_map(|s| [format!("{s}a"), format!("{s}b")])
                .collect();
            strings.extend(frontier.iter().cloned());
        }
        for reward in [false, true] {
            let total: f64 = strings
                .iter()
                .map(|s| lm.log_prob(s, reward).unwrap().exp())
                .sum();
            assert!(total > 0.3 && total <= 1.0 + 1e-5, "sum {total}");
        }
    }

    #[test]
    fn refit_continues_training() {
        let mut lm = LstmLm::new(config(10, 3));
        lm.fit(&toy()).unwrap();
        lm.refit(&toy()).unwrap();
        assert_eq!(lm.iterations(), 20);
        let mut once = LstmLm::new(config(20, 3));
        once.fit(&toy()).unwrap();
        // Ten and ten more with the momentum kept is twenty in one go.
        assert_eq!(lm.score("ab").unwrap(), once.score("ab").unwrap());
        lm.fit(&toy()).unwrap();
        assert_eq!(lm.iterations(), 10);
    }

    #[test]
    fn save_and_load_round_trip() {
        let mut lm = LstmLm::new(config(15, 4));
        lm.fit(&toy()).unwrap();
        let path = std::env::temp_dir().join(format!("rerl-lm-{}.safetensors", std::process::id()));
        lm.save(&path).unwrap();
        let alphabet = lm.alphabet().unwrap().clone();
        let loaded = LstmLm::load(config(15, 4), alphabet, &path).unwrap();
        assert_eq!(loaded.score("abba").unwrap(), lm.score("abba").unwrap());
        let wrong = LstmLm::load(config(15, 4), Alphabet::new("abc").unwrap(), &path);
        std::fs::remove_file(&path).unwrap();
        match wrong {
            Err(BaselineError::ParameterShape { name, .. }) => assert_eq!(name, "lstm.weight_ih_l0"),
            Err(other) => panic!("wrong error {other}"),
            Ok(_) => panic!("loading into the wrong shape succeeded"),
        }
    }

    #[test]
    fn varmap_mirrors_the_trained_parameters() {
        let mut lm = LstmLm::new(config(5, 8));
        lm.fit(&toy()).unwrap();
        let varmap = lm.varmap().unwrap();
        let layout = LmVocabulary { symbols: 2 }.layout(8);
        let flat = layout.load(varmap, "test").unwrap();
        assert_eq!(flat, lm.fitted().unwrap().params);
        let names: Vec<String> = layout.segments().iter().map(|s| s.name.clone()).collect();
        assert_eq!(
            names,
            [
                "lstm.weight_ih_l0",
                "lstm.weight_hh_l0",
                "lstm.bias_ih_l0",
                "lstm.bias_hh_l0",
                "out.weight",
                "out.bias"
            ]
        );
    }

    #[test]
    fn errors_name_their_culprit() {
        let lm = LstmLm::new(config(5, 0));
        assert!(matches!(lm.score("ab"), Err(RewardError::NotFitted { .. })));
        let mut lm = LstmLm::new(config(5, 0));
        assert!(matches!(lm.fit(&[]), Err(RewardError::Fit { .. })));
        lm.fit(&toy()).unwrap();
        let err = lm.score("abz").unwrap_err().to_string();
        assert!(err.contains("'z'") && err.contains("abz"), "{err}");
    }
}
