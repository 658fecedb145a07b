//! LSTM-CLS: a bidirectional LSTM classifier of whole trajectories.

use rerl_lang::Alphabet;
use rerl_reward::{Labelled, ScoreKind};

use crate::kernel::{self, Cache, LstmGrads, LstmWeights};
use crate::lstm::{self, sealed::Kernel, Head, Lstm, LstmConfig, Net, Objective};
use crate::params::{Layout, MomentumSgdConfig};
use crate::BaselineError;

/// The CLS head: a `2 x 2H` linear layer and a softmax over the final states of both
/// directions of a bidirectional one-layer LSTM.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Cls;

/// LSTM-CLS (section 3.1.1 of the paper): a bidirectional one-layer LSTM reads the trajectory;
/// the final states of both directions, concatenated, go through a `16 x 2` linear layer and a
/// softmax; the score is `p(r = 1 | tau)`.
///
/// The loss of an iteration is the mean cross-entropy over all demonstrations. The backward
/// direction reads each sequence reversed within its own length (what PyTorch does on a packed
/// batch). The empty trajectory leaves both final states at zero.
pub type LstmCls = Lstm<Cls>;

/// Hyper-parameters of [`LstmCls`]; the defaults are the paper's (appendix B.3), learning rate
/// 0.001 and momentum 0.9.
pub type LstmClsConfig = LstmConfig<Cls>;

impl Head for Cls {
    const NAME: &'static str = "LSTM-CLS";
    const SCORE_KIND: ScoreKind = ScoreKind::Probability;
    const SGD: MomentumSgdConfig = MomentumSgdConfig {
        learning_rate: 0.001,
        momentum: 0.9,
    };
}

impl Kernel for Cls {
    fn layout(symbols: usize, hidden: usize) -> Layout {
        cls_layout(symbols, hidden)
    }

    fn objective(
        alphabet: &Alphabet,
        hidden: usize,
        data: &[Labelled],
    ) -> Result<Box<dyn Objective>, BaselineError> {
        Ok(Box::new(ClsObjective::new(alphabet, hidden, data)?))
    }

    fn score(net: &Net, hidden: usize, trajectory: &str) -> Result<f64, BaselineError> {
        probability(net, hidden, trajectory)
    }
}

const NAME: &str = Cls::NAME;

/// The parameter layout of LSTM-CLS over `symbols` input symbols: `lstm.*` (forward),
/// `lstm.*_reverse` (backward direction), `fc.weight` (`2 x 2H`), `fc.bias` (PyTorch names).
pub fn cls_layout(symbols: usize, hidden: usize) -> Layout {
    let mut layout = Layout::default();
    layout.push_lstm("lstm", "", symbols, hidden);
    layout.push_lstm("lstm", "_reverse", symbols, hidden);
    layout.push_linear("fc", 2 * hidden, 2);
    layout
}

impl Lstm<Cls> {
    /// `p(r = 1 | trajectory)`.
    pub fn probability(&self, trajectory: &str) -> Result<f64, BaselineError> {
        probability(self.fitted()?, self.config().hidden, trajectory)
    }
}

/// `p(r = 1 | trajectory)` under the trained `net`.
fn probability(net: &Net, hidden: usize, trajectory: &str) -> Result<f64, BaselineError> {
    let tokens = net.encode(trajectory, NAME)?;
    let reversed: Vec<u32> = tokens.iter().rev().copied().collect();
    let dims = ClsDims {
        hidden,
        symbols: net.alphabet.len(),
    };
    let mut fwd = Cache::new(dims.hidden, tokens.len());
    let mut bwd = Cache::new(dims.hidden, tokens.len());
    let logits = dims.logits(&net.params, &tokens, &reversed, &mut fwd, &mut bwd);
    Ok(f64::from(logits[1].exp()))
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
        let ClsWeights { wf, wb, w_fc, b_fc } = self.weights(params);
        fwd.set_bias(&wf);
        bwd.set_bias(&wb);
        kernel::forward(&wf, self.symbols, tokens, fwd);
        kernel::forward(&wb, self.symbols, reversed, bwd);
        classify(w_fc, b_fc, fwd.h_final(tokens.len()), bwd.h_final(tokens.len()))
    }

    /// `params` cut into the two directions' weights and the head.
    fn weights<'a>(&self, params: &'a [f32]) -> ClsWeights<'a> {
        let [w_ih, w_hh, b_ih, b_hh, rw_ih, rw_hh, rb_ih, rb_hh, w_fc, b_fc] =
            kernel::split(params, self.sizes());
        ClsWeights {
            wf: LstmWeights {
                w_ih,
                w_hh,
                b_ih,
                b_hh,
            },
            wb: LstmWeights {
                w_ih: rw_ih,
                w_hh: rw_hh,
                b_ih: rb_ih,
                b_hh: rb_hh,
            },
            w_fc,
            b_fc,
        }
    }
}

/// The parameters of LSTM-CLS by part: the forward and the backward direction, the linear head.
struct ClsWeights<'a> {
    wf: LstmWeights<'a>,
    wb: LstmWeights<'a>,
    w_fc: &'a [f32],
    b_fc: &'a [f32],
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
            let symbols = lstm::encode(alphabet, &l.trajectory, NAME)?;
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
        grads.fill(0.0);
        let ClsWeights { wf, wb, w_fc, b_fc } = dims.weights(params);
        let [gw_ih, gw_hh, gb_ih, gb_hh, grw_ih, grw_hh, grb_ih, grb_hh, gw_fc, gb_fc] =
            kernel::split_mut(grads, dims.sizes());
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
    use rerl_reward::{RewardError, RewardModel};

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
