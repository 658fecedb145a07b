//! The behaviour-cloned Overcooked policy of section 3.2: an MLP from a chef's state features
//! to a distribution over the six actions, trained on (state, action) pairs of human trials.
//!
//! The state featurisation is `rerl-envs`' [`Overcooked::features`] (68 numbers, the same for
//! both chefs, from each one's point of view). The network has two ReLU layers of 64 units, like
//! the behaviour-cloning agents of the Overcooked-AI study; it is trained on candle by Adam on
//! the cross-entropy, over seeded shuffled minibatches. After training the weights are copied
//! out of candle so that acting is an infallible, allocation-light forward pass.
//!
//! Two departures from plain cloning make the policy serve (measured by the `bc_overcooked`
//! example on cramped_room, 200 seeded 50-step rollouts of a cloned pair): about 72% of the
//! human frames are `Stay`, so with the plain cross-entropy the sampled pair serves within 50
//! steps in none of them. [`CloningConfig::stay_weight`] (0.2) down-weights those frames in the
//! loss, and [`CloningConfig::unstick`] applies Overcooked-AI's rule that a chef which has not
//! moved, turned or picked anything up for 3 steps does not repeat what it tried; together the
//! sampled pair serves within 50 steps in about 40% of rollouts (the human pairs: 277 of 380
//! 50-step windows), the most-likely pair in about 70%.

use candle_core::{DType, Device, Tensor};
use candle_nn::{AdamW, Linear, Module, Optimizer, ParamsAdamW, VarBuilder};
use rand::seq::SliceRandom;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_envs::overcooked::{Action, Chef, FEATURE_LEN};
use rerl_envs::{Overcooked, OvercookedState, Policy, Turn};

use crate::params::Layout;
use crate::BaselineError;

const NAME: &str = "BC";
const ACTIONS: usize = 6;

/// Hyper-parameters of [`ClonedPolicy::fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloningConfig {
    /// Units of each of the two hidden ReLU layers (64).
    pub hidden: usize,
    /// Passes over the data (100).
    pub epochs: usize,
    /// Minibatch size (256).
    pub batch: usize,
    /// Adam's learning rate (0.001).
    pub learning_rate: f64,
    /// Seed of the initialisation and of the minibatch order.
    pub seed: u64,
    /// Act by sampling from the predicted distribution (`true`, the default: a deterministic
    /// cloned policy gets stuck where humans hesitate) or by its most likely action.
    pub sample: bool,
    /// Weight of the frames whose action is `Stay` in the cross-entropy (0.2): most human
    /// frames are idle time, and a policy fitted to them mostly waits. 1 is the plain
    /// cross-entropy, 0 drops those frames.
    pub stay_weight: f32,
    /// Temperature of the sampled distribution (1): logits are divided by it before the
    /// softmax, so below 1 sharpens towards the most likely action.
    pub temperature: f32,
    /// Overcooked-AI's unsticking rule (3): when the chef's position, facing and held item
    /// have stayed the same for this many steps of a rollout, the actions it took in them are
    /// ruled out for the next one. 0 turns it off.
    pub unstick: usize,
}

impl Default for CloningConfig {
    fn default() -> Self {
        CloningConfig {
            hidden: 64,
            epochs: 100,
            batch: 256,
            learning_rate: 0.001,
            seed: 0,
            sample: true,
            stay_weight: 0.2,
            temperature: 1.0,
            unstick: 3,
        }
    }
}

/// One training example: a chef's features and the action it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    /// [`Overcooked::features`] of the state for that chef.
    pub features: Vec<f32>,
    /// The action taken.
    pub action: Action,
}

/// Both chefs' examples from a trial's (state, joint action) pairs.
pub fn demonstrations(
    env: &Overcooked,
    transitions: &[(OvercookedState, [Action; 2])],
) -> Vec<Demonstration> {
    transitions
        .iter()
        .flat_map(|(state, joint)| {
            (0..2).map(move |chef| Demonstration {
                features: env.features(state, chef),
                action: joint[chef],
            })
        })
        .collect()
}

/// A dense layer copied out of candle: `out = W x + b`, `W` row-major `out x in`.
#[derive(Debug, Clone)]
struct Dense {
    w: Vec<f32>,
    b: Vec<f32>,
}

impl Dense {
    fn from_linear(l: &Linear) -> Result<Dense, BaselineError> {
        let flat = |t: &Tensor| {
            t.flatten_all()
                .and_then(|t| t.to_vec1::<f32>())
                .map_err(BaselineError::candle(NAME))
        };
        let b = l.bias().ok_or_else(|| BaselineError::Config {
            model: NAME.to_string(),
            reason: "linear layer without bias".to_string(),
        })?;
        Ok(Dense {
            w: flat(l.weight())?,
            b: flat(b)?,
        })
    }

    fn forward(&self, x: &[f32], out: &mut Vec<f32>, relu: bool) {
        out.clear();
        for (o, &b) in self.b.iter().enumerate() {
            let row = &self.w[o * x.len()..(o + 1) * x.len()];
            let s = row.iter().zip(x).fold(b, |s, (w, v)| s + w * v);
            out.push(if relu { s.max(0.0) } else { s });
        }
    }
}

/// The behaviour-cloned policy. Implements `rerl-envs`' [`Policy`] for either chef.
#[derive(Debug, Clone)]
///
/// Acting keeps a short memory of the chef's recent (timestep, chef, action) triples for the
/// unsticking rule; it starts afresh whenever a rollout's timesteps do not follow on, so one
/// clone per chef and rollout (or a clone reused across rollouts) acts the same.
pub struct ClonedPolicy {
    layers: [Dense; 3],
    sample: bool,
    temperature: f32,
    unstick: usize,
    history: Vec<(u32, Chef, Action)>,
}

fn mlp(vb: &VarBuilder<'_>, hidden: usize) -> candle_core::Result<[Linear; 3]> {
    Ok([
        candle_nn::linear(FEATURE_LEN, hidden, vb.pp("l1"))?,
        candle_nn::linear(hidden, hidden, vb.pp("l2"))?,
        candle_nn::linear(hidden, ACTIONS, vb.pp("l3"))?,
    ])
}

fn logits(layers: &[Linear; 3], x: &Tensor) -> candle_core::Result<Tensor> {
    let h = layers[0].forward(x)?.relu()?;
    let h = layers[1].forward(&h)?.relu()?;
    layers[2].forward(&h)
}

/// The mean of the cross-entropies of a minibatch, each weighted by `w`, over their sum `total`.
fn weighted_cross_entropy(
    layers: &[Linear; 3],
    x: &[f32],
    y: &[u32],
    w: &[f32],
    total: f32,
) -> candle_core::Result<Tensor> {
    let n = y.len();
    let xs = Tensor::from_slice(x, (n, FEATURE_LEN), &Device::Cpu)?;
    let ys = Tensor::from_slice(y, (n, 1), &Device::Cpu)?;
    let ws = Tensor::from_slice(w, n, &Device::Cpu)?;
    let log_p = candle_nn::ops::log_softmax(&logits(layers, &xs)?, 1)?;
    let picked = log_p.gather(&ys, 1)?.squeeze(1)?;
    picked
        .mul(&ws)?
        .sum_all()?
        .affine(-1.0 / f64::from(total.max(f32::MIN_POSITIVE)), 0.0)
}

impl ClonedPolicy {
    /// Trains on `data`; the same data, config and seed give the same policy.
    pub fn fit(data: &[Demonstration], config: &CloningConfig) -> Result<Self, BaselineError> {
        if data.is_empty() {
            return Err(BaselineError::EmptyData {
                model: NAME.to_string(),
            });
        }
        if let Some(bad) = data.iter().find(|d| d.features.len() != FEATURE_LEN) {
            return Err(BaselineError::Config {
                model: NAME.to_string(),
                reason: format!(
                    "a demonstration has {} features, the featurisation has {FEATURE_LEN}",
                    bad.features.len()
                ),
            });
        }
        if config.hidden == 0 || config.batch == 0 {
            return Err(BaselineError::Config {
                model: NAME.to_string(),
                reason: "hidden size and batch size must be positive".to_string(),
            });
        }
        if !(config.stay_weight.is_finite() && config.stay_weight >= 0.0) {
            return Err(BaselineError::Config {
                model: NAME.to_string(),
                reason: format!("stay weight {} is not a finite number >= 0", config.stay_weight),
            });
        }
        if !(config.temperature.is_finite() && config.temperature > 0.0) {
            return Err(BaselineError::Config {
                model: NAME.to_string(),
                reason: format!("temperature {} is not a finite number > 0", config.temperature),
            });
        }
        let weight = |d: &Demonstration| {
            if d.action == Action::Stay {
                config.stay_weight
            } else {
                1.0
            }
        };
        // Frames of weight 0 take no part in training at all.
        let mut order: Vec<usize> = (0..data.len()).filter(|&i| weight(&data[i]) > 0.0).collect();
        if order.is_empty() {
            return Err(BaselineError::Config {
                model: NAME.to_string(),
                reason: "every demonstration is Stay and the stay weight is 0".to_string(),
            });
        }
        let err = BaselineError::candle(NAME);
        let mut layout = Layout::default();
        layout.push_linear("l1", FEATURE_LEN, config.hidden);
        layout.push_linear("l2", config.hidden, config.hidden);
        layout.push_linear("l3", config.hidden, ACTIONS);
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let varmap = layout.to_varmap(&layout.init(&mut rng), NAME)?;
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &Device::Cpu);
        let layers = mlp(&vb, config.hidden).map_err(err)?;
        let params = ParamsAdamW {
            lr: config.learning_rate,
            weight_decay: 0.0,
            ..ParamsAdamW::default()
        };
        let mut opt = AdamW::new(varmap.all_vars(), params).map_err(BaselineError::candle(NAME))?;
        let mut x = Vec::with_capacity(config.batch * FEATURE_LEN);
        let mut y = Vec::with_capacity(config.batch);
        let mut wts = Vec::with_capacity(config.batch);
        for _ in 0..config.epochs {
            order.shuffle(&mut rng);
            for chunk in order.chunks(config.batch) {
                x.clear();
                y.clear();
                wts.clear();
                for &i in chunk {
                    x.extend_from_slice(&data[i].features);
                    y.push(data[i].action.index() as u32);
                    wts.push(weight(&data[i]));
                }
                let total: f32 = wts.iter().sum();
                let loss = weighted_cross_entropy(&layers, &x, &y, &wts, total)
                    .map_err(BaselineError::candle(NAME))?;
                opt.backward_step(&loss).map_err(BaselineError::candle(NAME))?;
            }
        }
        let [l1, l2, l3] = &layers;
        Ok(ClonedPolicy {
            layers: [
                Dense::from_linear(l1)?,
                Dense::from_linear(l2)?,
                Dense::from_linear(l3)?,
            ],
            sample: config.sample,
            temperature: config.temperature,
            unstick: config.unstick,
            history: Vec::new(),
        })
    }

    /// The predicted action distribution for `features` (in [`Action::ALL`] order).
    pub fn probabilities(&self, features: &[f32]) -> [f32; ACTIONS] {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        self.layers[0].forward(features, &mut a, true);
        self.layers[1].forward(&a, &mut b, true);
        self.layers[2].forward(&b, &mut a, false);
        let max = a.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let mut p = [0.0; ACTIONS];
        for (pi, &l) in p.iter_mut().zip(&a) {
            *pi = (l - max).exp();
        }
        let sum: f32 = p.iter().sum();
        p.map(|v| v / sum)
    }

    /// The most likely action for `features`.
    pub fn most_likely(&self, features: &[f32]) -> Action {
        let p = self.probabilities(features);
        let best = (0..ACTIONS).fold(0, |best, i| if p[i] > p[best] { i } else { best });
        Action::ALL[best]
    }

    /// The same network acting by its most likely action.
    pub fn deterministic(self) -> Self {
        ClonedPolicy {
            sample: false,
            ..self
        }
    }

    /// Fraction of `data` whose action is the most likely one.
    pub fn accuracy(&self, data: &[Demonstration]) -> f64 {
        let hits = data
            .iter()
            .filter(|d| self.most_likely(&d.features) == d.action)
            .count();
        hits as f64 / data.len().max(1) as f64
    }
}

impl ClonedPolicy {
    /// The distribution [`Policy::act`] samples from: [`ClonedPolicy::probabilities`] at the
    /// configured temperature, with the actions of a stuck spell ruled out (see
    /// [`CloningConfig::unstick`]). `tried` lists those actions.
    fn acting_distribution(&self, features: &[f32], tried: &[Action]) -> [f32; ACTIONS] {
        let mut p = self.probabilities(features);
        if self.temperature != 1.0 {
            let inv = 1.0 / self.temperature;
            for v in &mut p {
                *v = v.max(f32::MIN_POSITIVE).powf(inv);
            }
        }
        for a in tried {
            p[a.index()] = 0.0;
        }
        let sum: f32 = p.iter().sum();
        if sum > 0.0 && sum.is_finite() {
            p.map(|v| v / sum)
        } else {
            // Everything likely was tried: any untried action, evenly.
            let mut q = [0.0; ACTIONS];
            for (i, v) in q.iter_mut().enumerate() {
                if !tried.contains(&Action::ALL[i]) {
                    *v = 1.0;
                }
            }
            let n: f32 = q.iter().sum();
            q.map(|v| v / n.max(1.0))
        }
    }

    /// The actions of the last [`CloningConfig::unstick`] steps when the chef stood still
    /// through them (same position, facing and held item as now), `Stay` included; else none.
    fn stuck_actions(&mut self, state: &OvercookedState, me: Chef) -> Vec<Action> {
        if self
            .history
            .last()
            .is_some_and(|&(t, _, _)| t + 1 != state.timestep)
        {
            self.history.clear();
        }
        let k = self.unstick;
        if k == 0 || self.history.len() < k {
            return Vec::new();
        }
        let recent = &self.history[self.history.len() - k..];
        if recent.iter().all(|&(_, c, _)| c == me) {
            let mut tried = vec![Action::Stay];
            tried.extend(recent.iter().map(|&(_, _, a)| a));
            tried
        } else {
            Vec::new()
        }
    }
}

impl Policy for ClonedPolicy {
    fn act(&mut self, Turn { env, state, chef }: Turn<'_>, rng: &mut dyn RngCore) -> Action {
        let features = env.features(state, chef);
        let me = state.chefs[chef.min(1)];
        let tried = self.stuck_actions(state, me);
        let action = if !self.sample && tried.is_empty() {
            self.most_likely(&features)
        } else {
            let p = self.acting_distribution(&features, &tried);
            let mut u: f32 = rng.random();
            let mut pick = None;
            for (i, &pi) in p.iter().enumerate() {
                if pi > 0.0 && u < pi {
                    pick = Some(Action::ALL[i]);
                    break;
                }
                u -= pi;
            }
            // Rounding can leave `u` just above the total: take the last possible action.
            pick.or_else(|| (0..ACTIONS).rev().find(|&i| p[i] > 0.0).map(|i| Action::ALL[i]))
                .unwrap_or(Action::Stay)
        };
        self.history.push((state.timestep, me, action));
        let keep = self.unstick.max(1);
        if self.history.len() > keep {
            self.history.drain(..self.history.len() - keep);
        }
        action
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rerl_envs::overcooked::{rollout, GreedyAgent, Layout as Grid, NoisyGreedyAgent, RolloutConfig};

    fn cramped() -> Overcooked {
        Overcooked::new(Grid::from_rows("cramped_room", &["XXPXX", "O  2O", "X1  X", "XDXSX"]).unwrap())
    }

    /// Demonstrations from noisy greedy chefs: a simulator fixture standing in for human trials.
    fn fixture(env: &Overcooked) -> Vec<Demonstration> {
        let config = RolloutConfig {
            steps: 120,
            record: true,
            ..RolloutConfig::default()
        };
        let mut data = Vec::new();
        for seed in 0..4 {
            let (mut a, mut b) = (NoisyGreedyAgent::new(0.1), NoisyGreedyAgent::new(0.1));
            let r = rollout(env, [&mut a, &mut b], &config, seed);
            data.extend(demonstrations(env, &r.steps));
        }
        data
    }

    fn small() -> CloningConfig {
        CloningConfig {
            epochs: 30,
            batch: 64,
            learning_rate: 0.01,
            seed: 1,
            ..CloningConfig::default()
        }
    }

    #[test]
    fn clones_the_demonstrator_better_than_the_majority_action() {
        let env = cramped();
        let data = fixture(&env);
        let policy = ClonedPolicy::fit(&data, &small()).unwrap();
        let mut counts = [0usize; ACTIONS];
        for d in &data {
            counts[d.action.index()] += 1;
        }
        let majority = *counts.iter().max().unwrap() as f64 / data.len() as f64;
        let accuracy = policy.accuracy(&data);
        assert!(
            accuracy > majority + 0.2,
            "accuracy {accuracy}, majority {majority}"
        );
        let p = policy.probabilities(&data[0].features);
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn seeded_training_and_acting_repeat() {
        let env = cramped();
        let data = fixture(&env);
        let config = CloningConfig { epochs: 2, ..small() };
        let a = ClonedPolicy::fit(&data, &config).unwrap();
        let b = ClonedPolicy::fit(&data, &config).unwrap();
        assert_eq!(
            a.probabilities(&data[5].features),
            b.probabilities(&data[5].features)
        );
        let run = |p: &ClonedPolicy| {
            let (mut x, mut y) = (p.clone(), p.clone());
            rollout(&env, [&mut x, &mut y], &RolloutConfig::default(), 3).string(true)
        };
        assert_eq!(run(&a), run(&b));
        let greedy = rollout(
            &env,
            [&mut GreedyAgent, &mut GreedyAgent],
            &RolloutConfig::default(),
            0,
        );
        assert!(greedy.label, "the greedy pair serves within 50 steps");
    }

    /// The fixture with every action replaced by `Stay`: a demonstrator that never moves.
    fn idle(env: &Overcooked) -> Vec<Demonstration> {
        fixture(env)
            .into_iter()
            .map(|d| Demonstration {
                action: Action::Stay,
                ..d
            })
            .collect()
    }

    fn mean_stay(policy: &ClonedPolicy, data: &[Demonstration]) -> f32 {
        let sum: f32 = data
            .iter()
            .map(|d| policy.probabilities(&d.features)[Action::Stay.index()])
            .sum();
        sum / data.len() as f32
    }

    #[test]
    fn down_weighted_stay_frames_make_stay_less_likely() {
        let env = cramped();
        // Half the frames of the fixture turned into idle time.
        let mut data = fixture(&env);
        let n = data.len();
        data.extend(idle(&env).into_iter().take(n));
        let fit = |stay_weight| {
            let config = CloningConfig {
                stay_weight,
                ..small()
            };
            ClonedPolicy::fit(&data, &config).unwrap()
        };
        let (plain, down, dropped) = (fit(1.0), fit(0.1), fit(0.0));
        let (p1, p01, p0) = (
            mean_stay(&plain, &data),
            mean_stay(&down, &data),
            mean_stay(&dropped, &data),
        );
        assert!(p1 > p01 + 0.1 && p01 > p0, "P(Stay): {p1} {p01} {p0}");
    }

    #[test]
    fn a_stuck_chef_is_unstuck_after_the_configured_steps() {
        let env = cramped();
        let data = idle(&env);
        let config = |unstick| CloningConfig {
            stay_weight: 1.0,
            unstick,
            ..small()
        };
        let moves = |unstick| {
            let policy = ClonedPolicy::fit(&data, &config(unstick))
                .unwrap()
                .deterministic();
            let (mut a, mut b) = (policy.clone(), policy);
            let record = RolloutConfig {
                steps: 20,
                record: true,
                ..RolloutConfig::default()
            };
            let r = rollout(&env, [&mut a, &mut b], &record, 5);
            r.steps
                .iter()
                .filter(|(_, joint)| joint[0] != Action::Stay)
                .count()
        };
        assert_eq!(moves(0), 0, "a policy cloned from idle chefs stays put");
        let unstuck = moves(3);
        assert!(unstuck >= 3, "{unstuck} non-Stay actions in 20 steps");
        assert!(
            unstuck <= 10,
            "{unstuck} non-Stay actions: it is unstuck too often"
        );
    }

    #[test]
    fn bad_input_is_an_error() {
        let env = cramped();
        let data = fixture(&env);
        for bad in [
            CloningConfig {
                temperature: 0.0,
                ..small()
            },
            CloningConfig {
                temperature: f32::NAN,
                ..small()
            },
            CloningConfig {
                stay_weight: -1.0,
                ..small()
            },
        ] {
            assert!(matches!(
                ClonedPolicy::fit(&data, &bad),
                Err(BaselineError::Config { .. })
            ));
        }
        let no_weight = CloningConfig {
            stay_weight: 0.0,
            ..small()
        };
        assert!(matches!(
            ClonedPolicy::fit(&idle(&env), &no_weight),
            Err(BaselineError::Config { .. })
        ));
        assert!(matches!(
            ClonedPolicy::fit(&[], &small()),
            Err(BaselineError::EmptyData { .. })
        ));
        let short = [Demonstration {
            features: vec![0.0; 3],
            action: Action::Stay,
        }];
        assert!(matches!(
            ClonedPolicy::fit(&short, &small()),
            Err(BaselineError::Config { .. })
        ));
    }
}
