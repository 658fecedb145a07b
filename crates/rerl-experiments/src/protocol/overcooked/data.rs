//! Figure 5's data set: the layout, the demonstrator (the policy cloned from the human trials,
//! or the noisy greedy pair standing in for it), the rollouts and their split.

use std::path::PathBuf;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_baselines::{ClonedPolicy, CloningConfig};
use rerl_envs::overcooked::human::load_trials;
use rerl_envs::overcooked::{
    rollout, GreedyAgent, Layout, NoisyGreedyAgent, RandomAgent, Rollout, RolloutConfig,
};
use rerl_envs::{Overcooked, Policy};
use rerl_reward::Labelled;
use serde::{Deserialize, Serialize};

use super::{is_default, Demonstrator, RolloutTrajectory};
use crate::cell::RunContext;
use crate::seed::derive_seed;
use crate::{DataProblem, ExperimentError, Result};

/// The one layout built in (NOTES.md section 3), used when a spec names no `layouts` folder.
pub(super) const CRAMPED_ROOM_NAME: &str = "cramped_room";
/// cramped_room of the Overcooked-AI layouts, row by row.
const CRAMPED_ROOM: [&str; 4] = ["XXPXX", "O  2O", "X1  X", "XDXSX"];

/// How a demonstrator note of the cloned policy begins.
const CLONED: &str = "behaviour-cloned policy of the human trials";

pub(super) fn default_episode_steps() -> u32 {
    400
}

fn is_default_episode(steps: &u32) -> bool {
    *steps == default_episode_steps()
}

fn default_ladder_steps() -> usize {
    10
}

fn is_default_ladder_steps(steps: &usize) -> bool {
    *steps == default_ladder_steps()
}

/// Which policy demonstrated, and the sentence the figure prints about it. Recorded as the
/// sentence alone (the shape of every record); read back, the sentence says which it was.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "String", into = "String")]
pub struct DemonstratorNote {
    /// Whether the policy cloned from the human trials demonstrated (else the noisy greedy pair
    /// stood in for it).
    pub cloned: bool,
    /// The sentence.
    pub text: String,
}

impl DemonstratorNote {
    fn cloned(text: String) -> DemonstratorNote {
        DemonstratorNote { cloned: true, text }
    }

    fn stand_in(text: String) -> DemonstratorNote {
        DemonstratorNote { cloned: false, text }
    }
}

impl From<String> for DemonstratorNote {
    fn from(text: String) -> DemonstratorNote {
        DemonstratorNote {
            cloned: text.starts_with(CLONED),
            text,
        }
    }
}

impl From<DemonstratorNote> for String {
    fn from(note: DemonstratorNote) -> String {
        note.text
    }
}

fn default_trials() -> PathBuf {
    PathBuf::from("experiments/data/overcooked")
}

fn default_min_serve_rate() -> f64 {
    0.05
}

/// The settings of `[overcooked]` that figure 5's data set depends on, as the spec gives them
/// and as every rollout cell records them (with the data set's seed, [`RolloutData`]). Settings
/// added after the first records are left out of both at their defaults, so that the recorded
/// cell hashes stay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RolloutSettings {
    /// The layout's name.
    pub layout: String,
    /// Timesteps per rollout: 50, the label's horizon, so that a trajectory is the interaction
    /// string of the labelled window (the paper's examples, `OPOPOPDPS`, end at the serve).
    pub steps: u32,
    /// Demonstrator rollouts.
    pub demonstrator_rollouts: usize,
    /// Random-pair rollouts (more negatives).
    pub random_rollouts: usize,
    /// Probability of a random action of the noisy greedy demonstrator (when it stands in for
    /// the cloned policy): rollout i uses the i-th step (mod `ladder_steps`) of a ladder from the
    /// first to the second value, a demonstrator of varying skill that sometimes fails.
    pub demonstrator_epsilon: [f64; 2],
    /// Out-of-distribution heuristic rollouts added to the test set (greedy chef paired with a
    /// chef of noise `heuristic_epsilon`).
    pub heuristic_rollouts: usize,
    /// Noise of the heuristic policy's second chef (a ladder as for the demonstrator).
    pub heuristic_epsilon: [f64; 2],
    /// Epochs of behaviour cloning (when the human trials are imported).
    pub cloning_epochs: usize,
    /// Folder of the imported human trials (`cargo xtask data overcooked`), relative to the
    /// repository root. The policy cloned from them is the demonstrator when it serves in time
    /// often enough; else the noisy greedy pair stands in. Without them a cell with
    /// `demonstrator = "cloned"` is an error naming the missing file.
    #[serde(default = "default_trials")]
    pub trials: PathBuf,
    /// The smallest share of served-in-time rollouts for which the cloned policy is used.
    #[serde(default = "default_min_serve_rate")]
    pub min_serve_rate: f64,
    /// Which string of a rollout is its trajectory (default: the labelled window).
    #[serde(default, skip_serializing_if = "is_default")]
    pub trajectories: RolloutTrajectory,
    /// Timesteps of a whole episode, with `trajectories = "episode"` (default 400, the
    /// Overcooked-AI horizon; a cell records the default otherwise).
    #[serde(default = "default_episode_steps", skip_serializing_if = "is_default_episode")]
    pub episode_steps: u32,
    /// Who demonstrates (default: the cloned policy, see [`Demonstrator`]).
    #[serde(default, skip_serializing_if = "is_default")]
    pub demonstrator: Demonstrator,
    /// The folder of Overcooked-AI `.layout` files, relative to the repository root (default:
    /// none, the layout built in, cramped_room).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layouts: Option<PathBuf>,
    /// Steps of the epsilon ladders (default 10: rollout i takes step i mod 10).
    #[serde(
        default = "default_ladder_steps",
        skip_serializing_if = "is_default_ladder_steps"
    )]
    pub ladder_steps: usize,
}

/// Everything the data set of figure 5 depends on (cells with the same data share it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RolloutData {
    /// The spec's settings (`episode_steps` at its default unless the trajectories are whole
    /// episodes).
    #[serde(flatten)]
    pub settings: RolloutSettings,
    /// The data set's seed.
    pub seed: u64,
}

/// The layout `data` names: read from its `layouts` folder when it has one, else built in.
fn layout(data: &RolloutData, context: &RunContext) -> Result<Layout> {
    let name = data.settings.layout.as_str();
    match &data.settings.layouts {
        Some(dir) => {
            let path = context.path(dir).join(format!("{name}.layout"));
            if !path.exists() {
                return Err(ExperimentError::MissingData {
                    what: format!("layout {name}"),
                    path,
                    how: "`layouts` names the folder of the Overcooked-AI .layout files".into(),
                });
            }
            Ok(Layout::load(&path)?)
        }
        None if name == CRAMPED_ROOM_NAME => Ok(Layout::from_rows(name, &CRAMPED_ROOM)?),
        None => Err(ExperimentError::Data {
            what: format!("layout {name}"),
            detail: DataProblem::LayoutNotBuiltIn {
                built_in: CRAMPED_ROOM_NAME,
            },
        }),
    }
}

/// Labelled rollouts of a policy pair, each with its own seed.
fn rollouts(
    env: &Overcooked,
    make: &dyn Fn(usize) -> [Box<dyn Policy>; 2],
    count: usize,
    data: &RolloutData,
    tag: &str,
) -> Vec<Labelled> {
    let config = match data.settings.trajectories {
        RolloutTrajectory::Window | RolloutTrajectory::ToFirstServe => RolloutConfig {
            steps: data.settings.steps,
            ..RolloutConfig::default()
        },
        RolloutTrajectory::Episode => RolloutConfig {
            steps: data.settings.episode_steps,
            label_horizon: data.settings.steps,
            ..RolloutConfig::default()
        },
    };
    (0..count)
        .map(|i| {
            let [mut a, mut b] = make(i);
            let out = rollout(
                env,
                [a.as_mut(), b.as_mut()],
                &config,
                derive_seed(data.seed, &format!("{tag}{i}")),
            );
            Labelled::new(trajectory_of(&out, data.settings.trajectories), out.label)
        })
        .collect()
}

/// The trajectory string of a rollout under `rule`.
fn trajectory_of(out: &Rollout, rule: RolloutTrajectory) -> String {
    let mut string = out.string(false);
    if rule == RolloutTrajectory::ToFirstServe && out.label {
        if let Some(at) = string.find('S') {
            string.truncate(at + 1);
        }
    }
    string
}

/// The data set of figure 5: training pool, in-distribution test set, out-of-distribution set.
pub(super) struct DataSet {
    pub(super) train: Vec<Labelled>,
    pub(super) test: Vec<Labelled>,
    pub(super) heuristic: Vec<Labelled>,
    pub(super) demonstrator: DemonstratorNote,
}

/// Step `i % steps` of a ladder of `steps` values from `range.0` to `range.1` (`steps` >= 2,
/// by validation).
fn ladder(range: (f64, f64), steps: usize, i: usize) -> f64 {
    range.0 + (range.1 - range.0) * (i % steps) as f64 / (steps - 1) as f64
}

/// The paper's demonstrator: a policy cloned from the human trials of the layout. Trials that
/// are not imported are an error, never a silent stand-in: the cell would compute something
/// else under the same hash.
fn cloned_policy(
    config: &RolloutData,
    context: &RunContext,
    env: &Overcooked,
    seed: u64,
) -> Result<ClonedPolicy> {
    let path = context.path(&config.settings.trials).join("train_trials.jsonl");
    if !path.exists() {
        return Err(ExperimentError::MissingData {
            what: "fig5 human trials (the cloned demonstrator's)".into(),
            path,
            how: "run `cargo xtask data overcooked`, or set `demonstrator = \"greedy_ladder\"`".into(),
        });
    }
    let trials = load_trials(&path)?;
    let mut examples = Vec::new();
    for trial in trials.iter().filter(|t| t.layout == config.settings.layout) {
        let transitions = trial.transitions(env)?;
        examples.extend(rerl_baselines::demonstrations(env, &transitions));
    }
    if examples.is_empty() {
        return Err(ExperimentError::Data {
            what: "fig5 human trials".into(),
            detail: DataProblem::NoTrials {
                file: path.to_path_buf(),
                layout: config.settings.layout.clone(),
            },
        });
    }
    Ok(ClonedPolicy::fit(
        &examples,
        &CloningConfig {
            seed,
            epochs: config.settings.cloning_epochs,
            ..CloningConfig::default()
        },
    )?)
}

/// The demonstrator's pool of rollouts and the note that says who made it.
fn demonstrator_pool(
    config: &RolloutData,
    context: &RunContext,
    env: &Overcooked,
) -> Result<(Vec<Labelled>, DemonstratorNote)> {
    let steps = config.settings.steps;
    let served = |pool: &[Labelled]| pool.iter().filter(|l| l.label).count();
    let cloned_pool = match config.settings.demonstrator {
        Demonstrator::Cloned => {
            let policy = cloned_policy(config, context, env, derive_seed(config.seed, "cloning"))?;
            Some(rollouts(
                env,
                &|_| [Box::new(policy.clone()), Box::new(policy.clone())],
                config.settings.demonstrator_rollouts,
                config,
                "demonstrator",
            ))
        }
        Demonstrator::GreedyLadder => None,
    };
    // The cloned policy is the paper's demonstrator, but only if it succeeds often enough to
    // give positives; otherwise the noisy greedy pair stands in, and the note says why.
    let why = match cloned_pool {
        Some(pool) if served(&pool) as f64 >= config.settings.min_serve_rate * pool.len() as f64 => {
            let note = DemonstratorNote::cloned(format!(
                "{CLONED} ({} of {} rollouts served within {steps} timesteps)",
                served(&pool),
                pool.len()
            ));
            return Ok((pool, note));
        }
        Some(pool) => format!(
            "the policy cloned from the human trials served within {steps} timesteps in only {} \
             of {} rollouts",
            served(&pool),
            pool.len()
        ),
        None => "the spec asks for it (`demonstrator = \"greedy_ladder\"`)".into(),
    };
    let eps = (
        config.settings.demonstrator_epsilon[0],
        config.settings.demonstrator_epsilon[1],
    );
    let pool = rollouts(
        env,
        &|i| {
            let e = ladder(eps, config.settings.ladder_steps, i);
            [
                Box::new(NoisyGreedyAgent::new(e)),
                Box::new(NoisyGreedyAgent::new(e)),
            ]
        },
        config.settings.demonstrator_rollouts,
        config,
        "demonstrator",
    );
    let note = DemonstratorNote::stand_in(format!(
        "noisy greedy pair (epsilon {} to {}; {} of {} rollouts served within {steps} timesteps) \
         standing in for the cloned policy, because {why}",
        eps.0,
        eps.1,
        served(&pool),
        pool.len()
    ));
    Ok((pool, note))
}

/// Builds the data set of figure 5 from `config`.
pub(super) fn data_set(config: &RolloutData, context: &RunContext) -> Result<DataSet> {
    let seed = config.seed;
    let env = Overcooked::new(layout(config, context)?);
    let (mut pool, demonstrator) = demonstrator_pool(config, context, &env)?;
    pool.extend(rollouts(
        &env,
        &|_| [Box::new(RandomAgent), Box::new(RandomAgent)],
        config.settings.random_rollouts,
        config,
        "random",
    ));
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, "split"));
    pool.shuffle(&mut rng);
    let test = pool.split_off(pool.len() / 2);
    let h = (
        config.settings.heuristic_epsilon[0],
        config.settings.heuristic_epsilon[1],
    );
    let heuristic = rollouts(
        &env,
        &|i| {
            [
                Box::new(GreedyAgent),
                Box::new(NoisyGreedyAgent::new(ladder(h, config.settings.ladder_steps, i))),
            ]
        },
        config.settings.heuristic_rollouts,
        config,
        "heuristic",
    );
    Ok(DataSet {
        train: pool,
        test,
        heuristic,
        demonstrator,
    })
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn data(trajectories: RolloutTrajectory) -> RolloutData {
        RolloutData {
            settings: RolloutSettings {
                layout: CRAMPED_ROOM_NAME.into(),
                steps: 50,
                demonstrator_rollouts: 0,
                random_rollouts: 0,
                demonstrator_epsilon: [0.1, 0.7],
                heuristic_rollouts: 0,
                heuristic_epsilon: [0.0, 0.9],
                cloning_epochs: 0,
                trials: default_trials(),
                min_serve_rate: default_min_serve_rate(),
                trajectories,
                episode_steps: if trajectories == RolloutTrajectory::Episode {
                    200
                } else {
                    default_episode_steps()
                },
                demonstrator: Demonstrator::GreedyLadder,
                layouts: None,
                ladder_steps: default_ladder_steps(),
            },
            seed: 7,
        }
    }

    #[test]
    fn trajectory_rules_cut_the_same_rollouts() {
        let env = Overcooked::new(
            layout(&data(RolloutTrajectory::Window), &RunContext::new(Path::new("."))).unwrap(),
        );
        let pool = |rule| {
            rollouts(
                &env,
                &|i| {
                    let e = ladder((0.0, 0.5), 10, i);
                    [
                        Box::new(NoisyGreedyAgent::new(e)),
                        Box::new(NoisyGreedyAgent::new(e)),
                    ]
                },
                20,
                &data(rule),
                "demonstrator",
            )
        };
        let window = pool(RolloutTrajectory::Window);
        let cut = pool(RolloutTrajectory::ToFirstServe);
        let episode = pool(RolloutTrajectory::Episode);
        assert!(window.iter().any(|l| l.label) && window.iter().any(|l| !l.label));
        let mut longer = 0;
        for ((w, c), e) in window.iter().zip(&cut).zip(&episode) {
            // Same seeds, same first 50 timesteps, same labels.
            assert_eq!((w.label, c.label, e.label), (w.label, w.label, w.label));
            assert!(
                e.trajectory.starts_with(&w.trajectory),
                "{} / {}",
                w.trajectory,
                e.trajectory
            );
            assert!(w.trajectory.starts_with(&c.trajectory));
            if w.label {
                assert!(
                    c.trajectory.ends_with('S') && c.trajectory.matches('S').count() == 1,
                    "{}",
                    c.trajectory
                );
            } else {
                assert_eq!(c.trajectory, w.trajectory);
            }
            longer += usize::from(e.trajectory.len() > w.trajectory.len());
        }
        assert!(longer > 0, "no episode went on past its window");
    }

    #[test]
    fn a_cloned_demonstrator_without_the_trials_is_an_error_naming_them() {
        let dir = tempfile::tempdir().unwrap();
        let mut d = data(RolloutTrajectory::Window);
        d.settings.demonstrator = Demonstrator::Cloned;
        match data_set(&d, &RunContext::new(dir.path())) {
            Err(ExperimentError::MissingData { path, .. }) => {
                assert_eq!(
                    path,
                    dir.path().join("experiments/data/overcooked/train_trials.jsonl")
                );
            }
            Err(e) => panic!("{e}"),
            Ok(_) => panic!("a data set without the human trials"),
        }
        // A layout that is not built in, without a folder to read it from, is refused too.
        let mut d = data(RolloutTrajectory::Window);
        d.settings.layout = "asymmetric_advantages".into();
        assert!(layout(&d, &RunContext::new(dir.path())).is_err());
        d.settings.layouts = Some("layouts".into());
        assert!(matches!(
            layout(&d, &RunContext::new(dir.path())),
            Err(ExperimentError::MissingData { .. })
        ));
    }

    #[test]
    fn demonstrator_notes_keep_the_record_shape() {
        let note: DemonstratorNote =
            serde_json::from_str(&format!("\"{CLONED} (1 of 2 rollouts)\"")).unwrap();
        assert!(note.cloned);
        assert_eq!(
            serde_json::to_string(&note).unwrap(),
            format!("\"{CLONED} (1 of 2 rollouts)\"")
        );
        let note: DemonstratorNote = serde_json::from_str("\"noisy greedy pair\"").unwrap();
        assert!(!note.cloned);
    }

    #[test]
    fn defaults_stay_out_of_the_cell() {
        let mut d = data(RolloutTrajectory::Window);
        d.settings.demonstrator = Demonstrator::Cloned;
        let json = serde_json::to_value(d).unwrap();
        assert!(json.get("trajectories").is_none() && json.get("episode_steps").is_none());
        assert!(json.get("demonstrator").is_none());
        let mut d = data(RolloutTrajectory::Episode);
        d.settings.demonstrator = Demonstrator::Cloned;
        let json = serde_json::to_value(d).unwrap();
        assert_eq!(json["trajectories"], "episode");
        assert_eq!(json["episode_steps"], 200);
        assert!(json.get("demonstrator").is_none());
    }
}
