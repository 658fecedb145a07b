//! Seeded rollouts of two policies, and the label of the paper (a soup served within 50 steps).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::sim::{event_string, Action, Event, EventKind, Overcooked, OvercookedState};
use crate::{Policy, Turn};

/// The paper's label horizon: positive when a soup is served within this many timesteps.
pub const LABEL_HORIZON: u32 = 50;

/// Options of [`rollout`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RolloutConfig {
    /// Steps to simulate.
    pub steps: u32,
    /// A rollout is positive when an `S` event happens at a timestep `< label_horizon`.
    pub label_horizon: u32,
    /// Keep every (state, joint action) pair in [`Rollout::steps`].
    pub record: bool,
}

impl Default for RolloutConfig {
    fn default() -> Self {
        RolloutConfig {
            steps: LABEL_HORIZON,
            label_horizon: LABEL_HORIZON,
            record: false,
        }
    }
}

/// The outcome of a rollout.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rollout {
    /// Both chefs' events in time order (chef 1 first within a tick), `X` events included.
    pub events: Vec<Event>,
    /// Timestep of the first serve, if any.
    pub first_serve: Option<u32>,
    /// Whether a soup was served before [`RolloutConfig::label_horizon`].
    pub label: bool,
    /// The (state, joint action) pairs, when [`RolloutConfig::record`] is set.
    pub steps: Vec<(OvercookedState, [Action; 2])>,
    /// The state after the last step.
    pub last: OvercookedState,
}

impl Rollout {
    /// The event string over `O P D S` (and `X` when `counter` is set).
    pub fn string(&self, counter: bool) -> String {
        event_string(&self.events, counter)
    }
}

/// Runs `policies` (chef 1's, chef 2's) from the start state for `config.steps` steps with a
/// `ChaCha8Rng` seeded by `seed`; the same seed gives the same rollout.
pub fn rollout(
    env: &Overcooked,
    policies: [&mut dyn Policy; 2],
    config: &RolloutConfig,
    seed: u64,
) -> Rollout {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut state = env.initial_state();
    let [p0, p1] = policies;
    let mut events = Vec::new();
    let mut steps = Vec::new();
    for _ in 0..config.steps {
        let turn = |chef| Turn {
            env,
            state: &state,
            chef,
        };
        let joint = [p0.act(turn(0), &mut rng), p1.act(turn(1), &mut rng)];
        if config.record {
            steps.push((state.clone(), joint));
        }
        events.extend(env.step(&mut state, joint));
    }
    let first_serve = events.iter().find(|e| e.kind == EventKind::Serve).map(|e| e.t);
    Rollout {
        label: first_serve.is_some_and(|t| t < config.label_horizon),
        first_serve,
        events,
        steps,
        last: state,
    }
}
