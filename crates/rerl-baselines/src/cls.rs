//! LSTM-CLS: a bidirectional LSTM classifier of whole trajectories.

use std::path::Path;

use candle_nn::VarMap;
use rerl_lang::Alphabet;
use rerl_reward::{Labelled, RewardError, RewardModel, ScoreKind};

use crate::kernel::{self, Cache, LstmGrads, LstmWeights};
use crate::net::{self, Architecture, Core, Objective, Settings, Trainer};
use crate::params::{Layout, MomentumSgdConfig};
use crate::BaselineError;

const NAME: &str = "LSTM-CLS";

const ARCH: Architecture = Architecture {
    name: NAME,
    layout: cls_layout,
    objective: |alphabet, hidden, data| Ok(Box::new(ClsObjective::new(alphabet, hidden, data)?)),
};

/// Hyper-parameters of [`LstmCls`]; the defaults are the paper's (appendix B.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LstmClsConfig {
    /// Hidden units per direction (8; the classifier reads `2 * hidden`).
    pub hidden: usize,
    /// Iterations of [`RewardModel::fit`] (6000).
    pub iterations: usize,
    /// Further iterations of [`RewardModel::refit`] (6000).
    pub refit_iterations: usize,
    /// The optimizer (learning rate 0.001, momentum 0.9).
    pub sgd: MomentumSgdConfig,
    /// Seed of the weight initialisation.
    pub seed: u64,
}

impl LstmClsConfig {
    fn settings(&self) -> Settings {
        Settings {
            hidden: self.hidden,
            iterations: self.iterations,
            refit_iterations: self.refit_iterations,
            sgd: self.sgd,
            seed: self.seed,
        }
    }
}

impl Default for LstmClsConfig {
    fn default() -> Self {
        LstmClsConfig {
            hidden: 8,
            iterations: 6000,
            refit_iterations: 6000,
            sgd: MomentumSgdConfig {
                learning_rate: 0.001,
                momentum: 0.9,
            },
            seed: 0,
        }
    }
}

/// The parameter layout of LSTM-CLS over `symbols` input symbols: `lstm.*` (forward),
/// `lstm.*_reverse` (backward direction), `fc.weight` (`2 x 2H`), `fc.bias` (PyTorch names).
pub fn cls_layout(symbols: usize, hidden: usize) -> Layout {
    let mut layout = Layout::default();
    layout.push_lstm("lstm", "", symbols, hidden);
    layout.push_lstm("lstm", "_reverse", symbols, hidden);
    layout.push_linear("fc", 2 * hidden, 2);
    layout
}

/// LSTM-CLS (section 3.1.1 of the paper): a bidirectional one-layer LSTM reads the trajectory;
/// the final states of both directions, concatenated, go through a `16 x 2` linear layer and a
/// softmax; the score is `p(r = 1 | tau)`.
///
/// The loss of an iteration is the mean cross-entropy over all demonstrations. The backward
/// direction reads each sequence reversed within its own length (what PyTorch does on a packed
/// batch). The empty trajectory leaves both final states at zero.
pub struct LstmCls {
    config: LstmClsConfig,
    core: Core,
}

impl LstmCls {
    /// An untrained model whose vocabulary will be the symbols of the first training set.
    pub fn new(config: LstmClsConfig) -> Self {
        LstmCls {
            core: Core::new(ARCH, config.settings(), None),
            config,
        }
    }

    /// An untrained model over a given alphabet (scores any string over it, seen or not).
    pub fn with_alphabet(config: LstmClsConfig, alphabet: Alphabet) -> Self {
        LstmCls {
            core: Core::new(ARCH, config.settings(), Some(alphabet)),
            config,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &LstmClsConfig {
        &self.config
    }

    /// A trainer over `data`: it initialises the parameters if the model has none (from
    /// `config.seed`), else continues from the current ones and their momentum. A symbol
    /// outside the vocabulary fixed at initialisation is an error.
    pub fn trainer(&mut self, data: &[Labelled]) -> Result<Trainer<'_>, BaselineError> {
        self.core.trainer(data)
    }

    /// Trains `iterations` more iterations on `data` (initialising first if needed); returns the
    /// loss before each.
    pub fn train(&mut self, data: &[Labelled], iterations: usize) -> Result<Vec<f32>, BaselineError> {
        self.core.train(data, iterations)
    }

    /// `p(r = 1 | trajectory)`.
    pub fn probability(&self, trajectory: &str) -> Result<f64, BaselineError> {
        let net = self.core.fitted()?;
        let tokens = net.encode(trajectory, NAME)?;
        let reversed: Vec<u32> = tokens.iter().rev().copied().collect();
        let dims = ClsDims {
            hidden: self.config.hidden,
            symbols: net.alphabet.len(),
        };
        let mut fwd = Cache::new(dims.hidden, tokens.len());
        let mut bwd = Cache::new(dims.hidden, tokens.len());
        let logits = dims.logits(&net.params, &tokens, &reversed, &mut fwd, &mut bwd);
        Ok(f64::from(logits[1].exp()))
    }

    /// The parameters as a candle `VarMap` (PyTorch names), up to date.
    pub fn varmap(&self) -> Result<&VarMap, BaselineError> {
        self.core.varmap()
    }

    /// The vocabulary, once fitted.
    pub fn alphabet(&self) -> Option<&Alphabet> {
        self.core.alphabet()
    }

    /// Iterations trained so far.
    pub fn iterations(&self) -> usize {
        self.core.iterations()
    }

    /// Saves the parameters as safetensors.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), BaselineError> {
        self.core.save(path.as_ref())
    }

    /// A model with parameters loaded from a safetensors file written by [`LstmCls::save`] for
    /// the same alphabet and hidden size. The momentum buffer starts at zero.
    pub fn load(
        config: LstmClsConfig,
        alphabet: Alphabet,
        path: impl AsRef<Path>,
    ) -> Result<Self, BaselineError> {
        let core = Core::load(ARCH, config.settings(), alphabet, path.as_ref())?;
        Ok(LstmCls { config, core })
    }
}

impl RewardModel for LstmCls {
    fn name(&self) -> String {
        NAME.to_string()
    }

    fn fit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        Ok(self.core.fit(data)?)
    }

    /// Continues training (same parameters, same momentum buffer) for
    /// `config.refit_iterations` on the enlarged set.
    fn refit(&mut self, data: &[Labelled]) -> Result<(), RewardError> {
        Ok(self.core.refit(data)?)
    }

    fn score(&self, trajectory: &str) -> Result<f64, RewardError> {
        Ok(self.probability(trajectory)?)
    }

    fn score_kind(&self) -> ScoreKind {
        ScoreKind::Probability
    }
}

/// Sizes of the CLS network.
#[derive(Debug, Clone, Copy)]
struct ClsDims {
    hidden: usize,
    symbols: usize,
}

impl ClsDims {
    fn sizes(&self) -> [usize; 10] {
        let g4 = 4 * self.hidden;
        let (w_ih, w_hh) = (g4 * self.symbols, g4 * self.hidden);
        [w_ih, w_hh, g4, g4, w_ih, w_hh, g4, g4, 4 * self.hidden, 2]
    }

    /// Log-probabilities of the two classes after running both directions.
    fn logits(
        &self,
        params: &[f32],
        tokens: &[u32],
        reversed: &[u32],
        fwd: &mut Cache,
        bwd: &mut Cache,
    ) -> [f32; 2] {
        let [w_ih, w_hh, b_ih, b_hh, rw_ih, rw_hh, rb_ih, rb_hh, w_fc, b_fc] =
            kernel::split(params, self.sizes());
        let wf = LstmWeights {
            w_ih,
            w_hh,
            b_ih,
            b_hh,
        };
        let wb = LstmWeights {
            w_ih: rw_ih,
            w_hh: rw_hh,
            b_ih: rb_ih,
            b_hh: rb_hh,
        };
        fwd.set_bias(&wf);
        bwd.set_bias(&wb);
        kernel::forward(&wf, self.symbols, tokens, fwd);
        kernel::forward(&wb, self.symbols, reversed, bwd);
        classify(w_fc, b_fc, fwd.h_final(tokens.len()), bwd.h_final(tokens.len()))
    }
}

/// `log_softmax(W [h_f; h_b] + b)` for the two classes.
fn classify(w_fc: &[f32], b_fc: &[f32], hf: &[f32], hb: &[f32]) -> [f32; 2] {
    let hs = hf.len();
    let mut logits = [0.0f32; 2];
    for (c, l) in logits.iter_mut().enumerate() {
        let row = &w_fc[c * 2 * hs..(c + 1) * 2 * hs];
        let mut s = b_fc[c];
        for k in 0..hs {
            s += row[k] * hf[k] + row[hs + k] * hb[k];
        }
        *l = s;
    }
    kernel::log_softmax(&mut logits);
    logits
}

/// The CLS loss over one batch, with its preallocated workspace.
struct ClsObjective {
    dims: ClsDims,
    tokens: Vec<u32>,
    /// Each sequence reversed in place (same offsets as `tokens`).
    reversed: Vec<u32>,
    offsets: Vec<usize>,
    labels: Vec<bool>,
    fwd: Cache,
    bwd: Cache,
    dh_f: Vec<f32>,
    dh_b: Vec<f32>,
}

impl ClsObjective {
    fn new(alphabet: &Alphabet, hidden: usize, data: &[Labelled]) -> Result<Self, BaselineError> {
        let mut tokens = Vec::new();
        let mut reversed = Vec::new();
        let mut offsets = vec![0];
        let mut labels = Vec::with_capacity(data.len());
        let mut max_steps = 0;
        for l in data {
            let symbols = net::encode(alphabet, &l.trajectory, NAME)?;
            max_steps = max_steps.max(symbols.len());
            tokens.extend_from_slice(&symbols);
            reversed.extend(symbols.iter().rev());
            offsets.push(tokens.len());
            labels.push(l.label);
        }
        Ok(ClsObjective {
            dims: ClsDims {
                hidden,
                symbols: alphabet.len(),
            },
            tokens,
            reversed,
            offsets,
            labels,
            fwd: Cache::new(hidden, max_steps),
            bwd: Cache::new(hidden, max_steps),
            dh_f: vec![0.0; hidden * max_steps],
            dh_b: vec![0.0; hidden * max_steps],
        })
    }
}

impl Objective for ClsObjective {
    fn loss_grad(&mut self, params: &[f32], grads: &mut [f32]) -> f32 {
        let dims = self.dims;
        let hs = dims.hidden;
        let v = dims.symbols;
        let sizes = dims.sizes();
        grads.fill(0.0);
        let [w_ih, w_hh, b_ih, b_hh, rw_ih, rw_hh, rb_ih, rb_hh, w_fc, b_fc] = kernel::split(params, sizes);
        let [gw_ih, gw_hh, gb_ih, gb_hh, grw_ih, grw_hh, grb_ih, grb_hh, gw_fc, gb_fc] =
            kernel::split_mut(grads, sizes);
        let wf = LstmWeights {
            w_ih,
            w_hh,
            b_ih,
            b_hh,
        };
        let wb = LstmWeights {
            w_ih: rw_ih,
            w_hh: rw_hh,
            b_ih: rb_ih,
            b_hh: rb_hh,
        };
        let mut gf = LstmGrads {
            w_ih: gw_ih,
            w_hh: gw_hh,
            b: gb_ih,
        };
        let mut gb = LstmGrads {
            w_ih: grw_ih,
            w_hh: grw_hh,
            b: grb_ih,
        };
        self.fwd.set_bias(&wf);
        self.bwd.set_bias(&wb);
        let scale = 1.0 / self.labels.len() as f32;
        let mut loss = 0.0f32;
        for (seq, &label) in self.offsets.windows(2).zip(&self.labels) {
            let tokens = &self.tokens[seq[0]..seq[1]];
            let reversed = &self.reversed[seq[0]..seq[1]];
            let n = tokens.len();
            kernel::forward(&wf, v, tokens, &mut self.fwd);
            kernel::forward(&wb, v, reversed, &mut self.bwd);
            let hf = self.fwd.h_final(n);
            let hb = self.bwd.h_final(n);
            let logp = classify(w_fc, b_fc, hf, hb);
            let label = usize::from(label);
            loss -= logp[label];
            if n == 0 {
                // Both final states are the constant zero state: only the bias learns.
                for (c, &lp) in logp.iter().enumerate() {
                    gb_fc[c] += (lp.exp() - f32::from(u8::from(c == label))) * scale;
                }
                continue;
            }
            let last = (n - 1) * hs;
            self.dh_f[..n * hs].fill(0.0);
            self.dh_b[..n * hs].fill(0.0);
            for (c, &lp) in logp.iter().enumerate() {
                let d = (lp.exp() - f32::from(u8::from(c == label))) * scale;
                gb_fc[c] += d;
                let w_row = &w_fc[c * 2 * hs..(c + 1) * 2 * hs];
                let g_row = &mut gw_fc[c * 2 * hs..(c + 1) * 2 * hs];
                for k in 0..hs {
                    g_row[k] += d * hf[k];
                    g_row[hs + k] += d * hb[k];
                    self.dh_f[last + k] += d * w_row[k];
                    self.dh_b[last + k] += d * w_row[hs + k];
                }
            }
            kernel::backward(&wf, v, tokens, &self.dh_f, &mut self.fwd, &mut gf);
            kernel::backward(&wb, v, reversed, &self.dh_b, &mut self.bwd, &mut gb);
        }
        gb_hh.copy_from_slice(gf.b);
        grb_hh.copy_from_slice(gb.b);
        loss * scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toy() -> Vec<Labelled> {
        // Positives end with `a`, negatives with `b`: only the backward direction sees it first.
        ["ba", "bba", "aba", "a", "abba"]
            .iter()
            .map(|s| Labelled::new(*s, true))
            .chain(
                ["ab", "aab", "bab", "b", "baab"]
                    .iter()
                    .map(|s| Labelled::new(*s, false)),
            )
            .collect()
    }

    fn config(iterations: usize, seed: u64, learning_rate: f64) -> LstmClsConfig {
        LstmClsConfig {
            iterations,
            refit_iterations: iterations,
            seed,
            sgd: MomentumSgdConfig {
                learning_rate,
                momentum: 0.9,
            },
            ..LstmClsConfig::default()
        }
    }

    #[test]
    fn learns_a_separable_toy_task() {
        // A larger learning rate than the paper's so that a few hundred iterations suffice.
        let mut cls = LstmCls::new(config(300, 1, 0.1));
        cls.fit(&toy()).unwrap();
        for (pos, neg) in [("bba", "aab"), ("aaba", "bbab"), ("a", "b")] {
            let (p, n) = (cls.score(pos).unwrap(), cls.score(neg).unwrap());
            assert!(p > 0.5 && n < 0.5, "p({pos}) = {p}, p({neg}) = {n}");
        }
        assert_eq!(cls.score_kind(), ScoreKind::Probability);
    }

    #[test]
    fn same_seed_same_scores_other_seed_other_scores() {
        let scores = |seed| {
            let mut cls = LstmCls::new(config(20, seed, 0.001));
            cls.fit(&toy()).unwrap();
            ["ab", "ba", "aaa", ""].map(|s| cls.score(s).unwrap())
        };
        assert_eq!(scores(5), scores(5));
        assert_ne!(scores(5), scores(6));
    }

    #[test]
    fn refit_continues_training() {
        let mut cls = LstmCls::new(config(10, 3, 0.01));
        cls.fit(&toy()).unwrap();
        cls.refit(&toy()).unwrap();
        assert_eq!(cls.iterations(), 20);
        let mut once = LstmCls::new(config(20, 3, 0.01));
        once.fit(&toy()).unwrap();
        assert_eq!(cls.score("ab").unwrap(), once.score("ab").unwrap());
    }

    #[test]
    fn save_and_load_round_trip() {
        let mut cls = LstmCls::new(config(15, 4, 0.01));
        cls.fit(&toy()).unwrap();
        let path = std::env::temp_dir().join(format!("rerl-cls-{}.safetensors", std::process::id()));
        cls.save(&path).unwrap();
        let alphabet = cls.alphabet().unwrap().clone();
        let loaded = LstmCls::load(config(15, 4, 0.01), alphabet, &path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(loaded.score("abba").unwrap(), cls.score("abba").unwrap());
        let names: Vec<String> = loaded
            .varmap()
            .unwrap()
            .data()
            .lock()
            .unwrap()
            .keys()
            .cloned()
            .collect();
        assert!(
            names.contains(&"lstm.weight_hh_l0_reverse".to_string()),
            "{names:?}"
        );
        assert!(names.contains(&"fc.weight".to_string()), "{names:?}");
    }

    #[test]
    fn errors_name_their_culprit() {
        let mut cls = LstmCls::new(config(5, 0, 0.01));
        assert!(matches!(cls.score("ab"), Err(RewardError::NotFitted { .. })));
        assert!(matches!(cls.fit(&[]), Err(RewardError::Fit { .. })));
        cls.fit(&toy()).unwrap();
        let err = cls.score("aXb").unwrap_err().to_string();
        assert!(err.contains("'X'") && err.contains("aXb"), "{err}");
    }
}
