//! Refinement: the demonstrator labels the agent's own behaviour.
//!
//! See [`refine`].

use std::collections::HashMap;

use rerl_envs::GridWorld;
use rerl_lang::{Alphabet, Dfa, Regex};

use crate::{act, act_model, Labelled, RewardError, RewardModel};

/// A demonstrator's reply: an answer, or "stop asking" (a person who quits).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply<T> {
    /// The answer.
    Answer(T),
    /// Stop the refinement; what was answered before stays.
    Stop,
}

/// Where a question to the [`Demonstrator`] is asked: the environment, and the model whose
/// agent acted there.
#[derive(Clone, Copy)]
pub struct Ask<'a> {
    /// The environment's position in the list given to [`refine`].
    pub env: usize,
    /// The environment.
    pub world: &'a dyn GridWorld,
    /// The current model's regexes, where it has them (to show a person).
    pub regexes: Option<&'a [String]>,
}

/// Who labels the agent's trajectories: in the experiments the task's own regex
/// ([`RegexDemonstrator`]), at the command line a person, in Python a callable.
pub trait Demonstrator {
    /// Whether `trajectory`, the agent's in `ask.world`, does the task.
    fn label(&mut self, ask: &Ask<'_>, trajectory: &str) -> Result<Reply<bool>, RewardError>;

    /// A trajectory of `ask.world` that does the task, asked where the model rewards nothing
    /// feasible; `Answer(None)` when there is none or the demonstrator has none to give (the
    /// environment is then left alone). The default gives none.
    fn demonstrate(&mut self, ask: &Ask<'_>) -> Result<Reply<Option<String>>, RewardError> {
        let _ = ask;
        Ok(Reply::Answer(None))
    }

    /// Whether this demonstrator is asked for demonstrations at all. When false, an environment
    /// where the model rewards nothing feasible is skipped: nothing is asked there and no query
    /// is counted (Python's `Rerl.refine` without `demonstrate`). The default is true.
    fn demonstrates(&self) -> bool {
        true
    }
}

/// The demonstrator of the experiments: the task's regex labels, and demonstrates with the
/// cheapest feasible trajectory it accepts ([`act`]).
#[derive(Debug, Clone)]
pub struct RegexDemonstrator {
    regex: Regex,
    dfa: Dfa,
}

impl RegexDemonstrator {
    /// A demonstrator whose task is `regex` over `alphabet`.
    pub fn new(regex: Regex, alphabet: &Alphabet) -> Result<RegexDemonstrator, RewardError> {
        let dfa = regex
            .compile(alphabet)
            .map_err(|e| RewardError::Demonstrator { source: e.into() })?;
        Ok(RegexDemonstrator { regex, dfa })
    }

    /// The task.
    pub fn regex(&self) -> &Regex {
        &self.regex
    }
}

impl Demonstrator for RegexDemonstrator {
    fn label(&mut self, _ask: &Ask<'_>, trajectory: &str) -> Result<Reply<bool>, RewardError> {
        Ok(Reply::Answer(self.dfa.is_match(trajectory)))
    }

    fn demonstrate(&mut self, ask: &Ask<'_>) -> Result<Reply<Option<String>>, RewardError> {
        Ok(Reply::Answer(
            act(ask.world, &self.regex)?.map(|plan| plan.trajectory),
        ))
    }
}

/// Settings of [`refine`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RefineOptions {
    /// Most queries in all: labels, and demonstrations asked (whether or not one was given).
    pub max_queries: usize,
    /// `None`: every environment is shown, in order. `Some(k)`: `envs[0]` (the training
    /// environment) and `k` of the rest (a pool the demonstrator could be shown), chosen once,
    /// after the first fit, by [`choose_shown`]; [`Refinement::shown`] names them, and queries
    /// name environments by their position in the whole list.
    ///
    /// Environments drawn at random may all be ones where the agent already looks right: an
    /// over-specific regex (`01C` for "any number of large blue objects", fitted where the only
    /// large blue object was a cube) whose agent finds a large blue cube in every environment
    /// shown is never asked about, and fails wherever there is none. Choosing, among more
    /// environments, those where the agent would do nothing or something not yet seen puts its
    /// gaps before the demonstrator within the same number of environments shown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub show: Option<usize>,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            max_queries: 8,
            show: None,
        }
    }
}

/// What the model did at one point of the loop.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    /// The model's regexes ([`RewardModel::regex_strings`]), where it has them.
    pub regexes: Option<Vec<String>>,
    /// The agent's trajectory in each environment shown ([`Refinement::shown`]), in order;
    /// `None` where the model rewards nothing feasible.
    pub agent: Vec<Option<String>>,
}

/// One question to the demonstrator and its answer.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Query {
    /// The agent's trajectory in environment `env`, labelled.
    Label {
        /// The environment's position in the list.
        env: usize,
        /// The agent's trajectory there.
        trajectory: String,
        /// The demonstrator's label.
        label: bool,
    },
    /// A demonstration asked in environment `env`, where the model rewarded nothing feasible.
    Demonstration {
        /// The environment's position in the list.
        env: usize,
        /// The positive trajectory given, or `None` when the demonstrator had none.
        trajectory: Option<String>,
    },
}

impl Query {
    /// The labelled trajectory the query added to the training data, if any.
    pub fn labelled(&self) -> Option<Labelled> {
        match self {
            Query::Label {
                trajectory, label, ..
            } => Some(Labelled::new(trajectory.clone(), *label)),
            Query::Demonstration { trajectory, .. } => trajectory.clone().map(|t| Labelled::new(t, true)),
        }
    }
}

/// A round of [`refine`]: the model as it was, and the question asked about it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Round {
    /// The model before the answer.
    pub before: Snapshot,
    /// The question and its answer.
    pub query: Query,
}

/// Why [`refine`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RefineStop {
    /// Every environment's agent trajectory is labelled positive.
    AllPositive,
    /// The query budget is spent and something was still to ask.
    Budget,
    /// Not every agent trajectory is labelled positive, but there is nothing left to ask: in
    /// each remaining environment the agent takes a trajectory already labelled negative (a model
    /// that does not fit its data exactly), or the model rewards nothing feasible and the
    /// demonstrator had no demonstration.
    NothingToAsk,
    /// The demonstrator said stop.
    Stopped,
}

/// The record of a refinement run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Refinement {
    /// The positions (in the list given) of the environments shown, in the order they are asked
    /// about; [`Snapshot::agent`] follows this order. [`refine`] shows every environment, in
    /// order, unless [`RefineOptions::show`] chose some: the first and those chosen from the rest.
    #[serde(default)]
    pub shown: Vec<usize>,
    /// Every round, in order: one query each.
    pub rounds: Vec<Round>,
    /// The refined model, after the last answer.
    pub end: Snapshot,
    /// Why the loop stopped.
    pub stop: RefineStop,
    /// The training data at the end: the demonstrations, then each answer in order.
    pub data: Vec<Labelled>,
}

impl Refinement {
    /// The number of queries asked (labels and demonstrations).
    pub fn queries(&self) -> usize {
        self.rounds.len()
    }

    /// The agent's trajectories after the first `budget` queries (or at the end, when the run
    /// asked fewer): a prefix of the run is the run with the smaller budget.
    pub fn agent_after(&self, budget: usize) -> &[Option<String>] {
        match self.rounds.get(budget) {
            Some(round) => &round.before.agent,
            None => &self.end.agent,
        }
    }
}

/// The label a trajectory already has in `data`: positive when it is anywhere labelled so.
fn labels(data: &[Labelled]) -> HashMap<&str, bool> {
    let mut labels = HashMap::new();
    for d in data {
        *labels.entry(d.trajectory.as_str()).or_insert(false) |= d.label;
    }
    labels
}

/// Fits `model` on `demonstrations`, then refines it with `demonstrator`'s labels of the agent's
/// trajectories in `envs`. The model is left refined, on the [`Refinement::data`] returned.
///
/// A reward is learned so that an agent can be trained on it, and an agent optimising a reward
/// learned from a few demonstrations finds its cheapest loophole: the shortest trajectory that
/// the reward accepts and that no demonstration ruled out. This loop shows the demonstrator
/// exactly those trajectories. In each of a fixed list of environments the demonstrator can
/// see, the agent's trajectory is the one [`act_model`] takes (for a regex, the cheapest
/// feasible accepted trajectory; for any model, the best-scoring, ties by fewest steps, then by
/// the string). Each round asks about the first environment, in the list's order, whose agent
/// trajectory is not yet labelled; the answer joins the training data and the model is refitted
/// (one label per refit). Where the model rewards nothing feasible in an environment, the
/// demonstrator is asked for a positive trajectory there (a demonstration, counted as a query),
/// so that an over-specific model can widen too; a demonstrator that gives none
/// ([`Demonstrator::demonstrates`] false) is not asked, and such an environment is skipped.
/// With [`RefineOptions::show`], the environments shown are the first and a few of the rest
/// chosen by the first model's agent ([`choose_shown`]).
///
/// The loop stops ([`RefineStop`]) when every environment's agent trajectory is labelled
/// positive, when the query budget is spent, when nothing is left to ask, or when the
/// demonstrator says stop. A trajectory counts as labelled when the training data holds it with
/// any label (labels are of strings: the task is a language).
///
/// Errors from fitting, acting and the demonstrator end the loop and are returned; the model is
/// then as the last successful fit left it. A demonstration that is not a trajectory of its
/// environment is a [`RewardError::Demonstrator`].
///
/// ```
/// use rerl_envs::{crafting_alphabet, Crafting, GridWorld};
/// use rerl_lang::Regex;
/// use rerl_reward::{refine, Labelled, RefineOptions, RefineStop, RegexDemonstrator, Rerl, RerlConfig};
/// let alphabet = crafting_alphabet();
/// let task = Regex::parse("(WI|IW)SGG*", &alphabet)?; // make a pickaxe, then mine gems
/// let envs = [Crafting::with_counts(1, 1, 1, 0)?, Crafting::with_counts(2, 1, 2, 3)?];
/// let demos = [Labelled::new("IWSG", true), Labelled::new("WISGG", true), Labelled::new("G", false)];
/// let mut model = Rerl::new(RerlConfig { alphabet: Some(alphabet.clone()), ..RerlConfig::default() });
/// let mut oracle = RegexDemonstrator::new(task.clone(), &alphabet)?;
/// let run = refine(&mut model, &demos, &envs, &mut oracle, &RefineOptions::default())?;
/// assert_eq!(run.stop, RefineStop::AllPositive);
/// assert_eq!(run.end.regexes, Some(vec!["(IWS|WISG)G".to_string()])); // still not the intent
/// println!("{} questions: {:?}", run.queries(), run.rounds.iter().map(|r| &r.query).collect::<Vec<_>>());
/// let dfa = task.compile(&alphabet)?;
/// assert!(run.end.agent.iter().all(|t| dfa.is_match(t.as_deref().unwrap())));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn refine<M, W>(
    model: &mut M,
    demonstrations: &[Labelled],
    envs: &[W],
    demonstrator: &mut dyn Demonstrator,
    options: &RefineOptions,
) -> Result<Refinement, RewardError>
where
    M: RewardModel + ?Sized,
    W: GridWorld,
{
    let mut data = demonstrations.to_vec();
    model.fit(&data)?;
    let shown = match options.show {
        None => (0..envs.len()).collect(),
        Some(count) => choose_shown(&*model, envs, count, &data, demonstrator.demonstrates())?,
    };
    let mut rounds = Vec::new();
    // Environments where a demonstration was asked: asked again, the demonstrator would repeat.
    let mut demonstration_asked = vec![false; envs.len()];
    loop {
        let agent = shown
            .iter()
            .map(|&e| Ok(act_model(&envs[e], model)?.map(|plan| plan.trajectory)))
            .collect::<Result<Vec<_>, RewardError>>()?;
        let snapshot = Snapshot {
            regexes: model.regex_strings(),
            agent,
        };
        let known = labels(&data);
        let all_positive = snapshot
            .agent
            .iter()
            .all(|t| t.as_deref().and_then(|t| known.get(t)) == Some(&true));
        let next = snapshot
            .agent
            .iter()
            .enumerate()
            .map(|(j, t)| (shown[j], t))
            .find(|(env, t)| match t {
                Some(t) => !known.contains_key(t.as_str()),
                None => demonstrator.demonstrates() && !demonstration_asked[*env],
            });
        let asked = match next {
            _ if all_positive => Err(RefineStop::AllPositive),
            None => Err(RefineStop::NothingToAsk),
            Some(_) if rounds.len() >= options.max_queries => Err(RefineStop::Budget),
            Some(found) => Ok(found),
        };
        let (env, trajectory) = match asked {
            Ok(found) => found,
            Err(stop) => {
                return Ok(Refinement {
                    shown,
                    rounds,
                    end: snapshot,
                    stop,
                    data,
                })
            }
        };
        let world = &envs[env];
        let ask = Ask {
            env,
            world,
            regexes: snapshot.regexes.as_deref(),
        };
        let reply = match trajectory {
            Some(t) => match demonstrator.label(&ask, t)? {
                Reply::Answer(label) => Reply::Answer(Query::Label {
                    env,
                    trajectory: t.clone(),
                    label,
                }),
                Reply::Stop => Reply::Stop,
            },
            None => {
                demonstration_asked[env] = true;
                match demonstrator.demonstrate(&ask)? {
                    Reply::Answer(demo) => {
                        if let Some(t) = demo.as_ref().filter(|t| !world.is_feasible(t)) {
                            return Err(RewardError::Demonstrator {
                                source: format!(
                                    "the demonstration {t:?} is not a trajectory of environment {env}"
                                )
                                .into(),
                            });
                        }
                        Reply::Answer(Query::Demonstration {
                            env,
                            trajectory: demo,
                        })
                    }
                    Reply::Stop => Reply::Stop,
                }
            }
        };
        let Reply::Answer(query) = reply else {
            return Ok(Refinement {
                shown,
                rounds,
                end: snapshot,
                stop: RefineStop::Stopped,
                data,
            });
        };
        let added = query.labelled();
        rounds.push(Round {
            before: snapshot,
            query,
        });
        if let Some(example) = added {
            data.push(example);
            model.refit(&data)?;
        }
    }
}

/// Which environments [`refine`] shows with [`RefineOptions::show`], from the model's agent in each ([`act_model`]):
/// `envs[0]`, then up to `count` of `envs[1..]`: first those where the model rewards nothing
/// feasible (a demonstration will be asked there; only when `demonstrates`), then those whose
/// agent trajectory is neither labelled in `data` nor the trajectory of one already chosen (a
/// behaviour not yet seen), then the rest; each group in list order. Deterministic: a function
/// of the model, the environments and the data.
pub fn choose_shown<M, W>(
    model: &M,
    envs: &[W],
    count: usize,
    data: &[Labelled],
    demonstrates: bool,
) -> Result<Vec<usize>, RewardError>
where
    M: RewardModel + ?Sized,
    W: GridWorld,
{
    let agent = envs
        .iter()
        .map(|w| Ok(act_model(w, model)?.map(|plan| plan.trajectory)))
        .collect::<Result<Vec<_>, RewardError>>()?;
    let known = labels(data);
    let mut shown = Vec::with_capacity(count + 1);
    if envs.is_empty() {
        return Ok(shown);
    }
    shown.push(0);
    let mut seen: Vec<&str> = agent[0].as_deref().into_iter().collect();
    let want = (count + 1).min(envs.len());
    let nothing = (1..envs.len()).filter(|&e| demonstrates && agent[e].is_none());
    for e in nothing {
        if shown.len() < want {
            shown.push(e);
        }
    }
    for (e, t) in agent.iter().enumerate().skip(1) {
        if shown.len() >= want {
            break;
        }
        if let Some(t) = t.as_deref() {
            if !shown.contains(&e) && !known.contains_key(t) && !seen.contains(&t) {
                seen.push(t);
                shown.push(e);
            }
        }
    }
    for e in 1..envs.len() {
        if shown.len() >= want {
            break;
        }
        if !shown.contains(&e) {
            shown.push(e);
        }
    }
    Ok(shown)
}
