//! The behaviour-cloned Overcooked policy of section 3.2: an MLP from a chef's state features
//! to a distribution over the six actions, trained on (state, action) pairs of human trials.
//!
//! The state featurisation is `rerl-envs`' [`Overcooked::features`] (68 numbers, the same for
//! both chefs, from each one's point of view). The network has two ReLU layers of 64 units, like
//! the behaviour-cloning agents of the Overcooked-AI study; it is trained on candle by Adam on
//! the cross-entropy, over seeded shuffled minibatches. After training the weights are copied
//! out of candle so that acting is an infallible, allocation-light forward pass.

use candle_core::{DType, Device, Tensor};
use candle_nn::{AdamW, Linear, Module, Optimizer, ParamsAdamW, VarBuilder};
use rand::seq::SliceRandom;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_envs::overcooked::{Action, FEATURE_LEN};
use rerl_envs::{Overcooked, OvercookedState, Policy};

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
pub struct ClonedPolicy {
    layers: [Dense; 3],
    sample: bool,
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
        let mut order: Vec<usize> = (0..data.len()).collect();
        let mut x = Vec::with_capacity(config.batch * FEATURE_LEN);
        let mut y = Vec::with_capacity(config.batch);
        for _ in 0..config.epochs {
            order.shuffle(&mut rng);
            for chunk in order.chunks(config.batch) {
                x.clear();
                y.clear();
                for &i in chunk {
                    x.extend_from_slice(&data[i].features);
                    y.push(data[i].action.index() as u32);
                }
                let xs = Tensor::from_slice(&x, (chunk.len(), FEATURE_LEN), &Device::Cpu);
                let ys = Tensor::from_slice(&y, chunk.len(), &Device::Cpu);
                let loss = xs
                    .and_then(|xs| logits(&layers, &xs))
                    .and_then(|l| ys.and_then(|ys| candle_nn::loss::cross_entropy(&l, &ys)))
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

impl Policy for ClonedPolicy {
    fn act(
        &mut self,
        env: &Overcooked,
        state: &OvercookedState,
        chef: usize,
        rng: &mut dyn RngCore,
    ) -> Action {
        let features = env.features(state, chef);
        if !self.sample {
            return self.most_likely(&features);
        }
        let p = self.probabilities(&features);
        let mut u: f32 = rng.random();
        for (i, &pi) in p.iter().enumerate() {
            if u < pi {
                return Action::ALL[i];
            }
            u -= pi;
        }
        Action::Stay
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

    #[test]
    fn bad_input_is_an_error() {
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
