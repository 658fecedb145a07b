//! Overcooked: two chefs cook onion soup in a small kitchen (section 3.2 and appendix B.6 of the
//! paper).
//!
//! A simulator of the Overcooked-AI rules as the 2019 human-human data was recorded ("old
//! dynamics": a pot starts cooking by itself once it holds 3 onions, and cooks for 20 ticks).
//! [`Layout`] parses the layout files of Overcooked-AI; [`Overcooked`] steps an
//! [`OvercookedState`] by a joint [`Action`] and reports interaction [`Event`]s; a trajectory is
//! the string of both chefs' events over `O` (took an onion), `P` (used the pot), `D` (took a
//! dish), `S` (served), with `X` (counter) optional. Agents implement [`Policy`](crate::Policy):
//! [`RandomAgent`], [`GreedyAgent`], [`NoisyGreedyAgent`]; [`rollout`] runs two of them and
//! labels the run positive when a soup is served within 50 timesteps. The [`human`] module reads
//! and writes trial records in JSON Lines (the human data import and simulator fixtures).
//!
//! ```
//! use rerl_envs::overcooked::{rollout, GreedyAgent, Layout, Overcooked, RolloutConfig};
//! let layout = Layout::from_rows("cramped_room", &["XXPXX", "O  2O", "X1  X", "XDXSX"])?;
//! let env = Overcooked::new(layout);
//! let config = RolloutConfig { steps: 60, ..RolloutConfig::default() };
//! let run = rollout(&env, [&mut GreedyAgent, &mut GreedyAgent], &config, 7);
//! assert!(run.string(false).starts_with("OO"));
//! assert!(run.label);
//! # Ok::<(), rerl_envs::EnvError>(())
//! ```

mod agents;
pub mod crosscheck;
mod features;
pub mod human;
mod layout;
mod rollout;
mod sim;

pub use agents::{GreedyAgent, NoisyGreedyAgent, RandomAgent, Task};
pub use features::FEATURE_LEN;
pub use layout::{Direction, Layout, Pos, Tile};
pub use rollout::{rollout, Rollout, RolloutConfig, LABEL_HORIZON};
pub use sim::{
    event_string, Action, Chef, Event, EventKind, Item, Overcooked, OvercookedState, Pot, OLD_COOK_TIME,
    SOUP_ONIONS,
};
