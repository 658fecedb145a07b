//! A cell of the agent figure: one refinement run of one model on one training environment,
//! with the optimal agent's success in the test environments at each budget.

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::rc::Rc;

use rerl_envs::{GridWorld, WorldKind};
use rerl_lang::Alphabet;
use rerl_reward::{
    act, act_model, refine, Ask, Automaton, Demonstrator, Labelled, Query, RefineOptions, RefineStop,
    RegexDemonstrator, Reply, RewardError, RewardModel, ScoreKind,
};
use serde::{Deserialize, Serialize};

use super::memo::Memo;
use crate::registry::{FitNote, Model, ModelInput, ModelSpec};
use crate::world::{GridTask, WorldOptions};
use crate::{DataProblem, ExperimentError, Result};
use rerl_reward::Table;

/// One refinement run: the model fitted on 2N demonstrations of the training environment,
/// refined by the task's regex on the agent's trajectories in the training environment and the
/// shown environments, the agent's success in the test environments at each budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentCell {
    /// The task id.
    pub task: String,
    /// The task's world.
    pub world: WorldKind,
    /// Demonstrations per class.
    pub n: usize,
    /// The training environment's index.
    pub train: usize,
    /// The model.
    pub model: ModelSpec,
    /// The training environment's seed.
    pub env_seed: u64,
    /// The seeds of the other environments the demonstrator sees (drawn as training
    /// environments are).
    pub shown_seeds: Vec<u64>,
    /// When set, `shown_seeds` are candidates and this many of them are shown, chosen after the
    /// first fit (`RefineOptions::show`); absent, every one is shown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choose_shown: Option<usize>,
    /// The test environments' seeds.
    pub test_seeds: Vec<u64>,
    /// The budgets recorded, increasing; the run asks at most the last.
    pub budgets: Vec<usize>,
    /// World choices.
    pub world_options: WorldOptions,
}

/// What the agent did at one budget: the run's first `budget` queries answered.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AtBudget {
    /// The budget.
    pub budget: usize,
    /// Queries asked within it (fewer when the run stopped earlier).
    pub queries: usize,
    /// Of those, the answers that joined the training data (labels and demonstrations given).
    pub answers: usize,
    /// The model's regexes there, where it has them.
    pub regexes: Option<Vec<String>>,
    /// The agent's trajectory in each test environment; `None` where the reward accepts nothing
    /// feasible (the agent has nothing to do: a failure).
    pub agent: Vec<Option<String>>,
    /// Whether it does the task, in each test environment.
    pub success: Vec<bool>,
}

/// What an agent cell records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentMetrics {
    /// Demonstrations given.
    pub demos: usize,
    /// Positive demonstrations among them.
    pub demo_positives: usize,
    /// Whether each test environment has a positive trajectory (those without are left out of
    /// the success rate, and counted).
    pub test_positive: Vec<bool>,
    /// Whether the agent on the true reward does the task in each test environment (the
    /// ceiling).
    pub truth: Vec<bool>,
    /// At each budget of the cell, in order.
    pub budgets: Vec<AtBudget>,
    /// The run's queries, in order.
    pub queries: Vec<Query>,
    /// Why the run stopped.
    pub stop: RefineStop,
    /// Each fit of the run: the first, then one per answer.
    pub fits: Vec<FitNote>,
    /// Where the shown environments were chosen: their positions among the training
    /// environment (0) and the candidates (1, 2, ...), in the order asked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shown: Option<Vec<usize>>,
}

impl AgentCell {
    /// Runs the refinement and the agents.
    pub fn run(&self, seed: u64) -> Result<AgentMetrics> {
        let task = GridTask::get(&self.task)?;
        let options = &self.world_options;
        let (train, demos) = task.training_world(self.n, self.env_seed, options)?;
        let mut shown = vec![Memo::new(train)];
        for &s in &self.shown_seeds {
            shown.push(Memo::new(task.training_world(0, s, options)?.0));
        }
        let tests = self
            .test_seeds
            .iter()
            .map(|&s| task.test_world(s, options).map(Memo::new))
            .collect::<Result<Vec<Memo>>>()?;
        let regex = task.parsed_regex()?;
        let alphabet = task.alphabet();
        let model = self.model.build(
            &ModelInput {
                alphabet: &alphabet,
                contexts: &[],
                // No test data: the K regexes of RERL-unanimous differ on the demonstrations'
                // infixes only.
                universe: &[],
            },
            seed,
        )?;
        let rounds = Rc::new(Cell::new(0));
        let mut watched = Watched {
            model,
            alphabet: &alphabet,
            table: None,
            scores: RefCell::new(HashMap::new()),
            tests: &tests,
            budgets: &self.budgets,
            rounds: Rc::clone(&rounds),
            made_at: 0,
            fits: Vec::new(),
            agents: Vec::new(),
        };
        let mut oracle = Counting {
            inner: RegexDemonstrator::new(regex.clone(), &alphabet)?,
            rounds,
        };
        let max_queries = self.budgets.last().copied().unwrap_or(0);
        let options = RefineOptions {
            max_queries,
            show: self.choose_shown,
        };
        let run = refine(&mut watched, &demos, &shown, &mut oracle, &options)?;
        // The last fit is the model of every budget from its round on (the largest included).
        watched.evaluate()?;
        let test_positive = tests
            .iter()
            .map(|w| w.trajectories().iter().any(|t| task.label(t)))
            .collect();
        let truth = tests
            .iter()
            .map(|w| Ok(act(w, &regex)?.is_some_and(|p| task.label(&p.trajectory))))
            .collect::<std::result::Result<Vec<bool>, RewardError>>()?;
        let budgets = self
            .budgets
            .iter()
            .map(|&budget| {
                let queries = budget.min(run.rounds.len());
                let answers = run.rounds[..queries]
                    .iter()
                    .filter(|r| r.query.labelled().is_some())
                    .count();
                let snapshot = run.rounds.get(budget).map_or(&run.end, |r| &r.before);
                // Fit `answers` (the first fit, then one per answer) is this budget's model;
                // the run evaluated it because this budget needs it.
                let agent = watched.agents[answers]
                    .clone()
                    .ok_or_else(|| ExperimentError::Data {
                        what: format!("agent cell {}/train{}", self.task, self.train),
                        detail: DataProblem::NotEvaluated { fit: answers, budget },
                    })?;
                let success = agent
                    .iter()
                    .map(|t| t.as_deref().is_some_and(|t| task.label(t)))
                    .collect();
                Ok(AtBudget {
                    budget,
                    queries,
                    answers,
                    regexes: snapshot.regexes.clone(),
                    agent,
                    success,
                })
            })
            .collect::<Result<Vec<AtBudget>>>()?;
        Ok(AgentMetrics {
            demos: demos.len(),
            demo_positives: demos.iter().filter(|d| d.label).count(),
            test_positive,
            truth,
            budgets,
            queries: run.rounds.into_iter().map(|r| r.query).collect(),
            stop: run.stop,
            fits: watched.fits,
            shown: self.choose_shown.map(|_| run.shown.clone()),
        })
    }
}

/// The task's regex as the demonstrator, counting the rounds of the run (each question is one:
/// a label, or a demonstration asked).
struct Counting {
    inner: RegexDemonstrator,
    rounds: Rc<Cell<usize>>,
}

impl Demonstrator for Counting {
    fn label(&mut self, ask: &Ask<'_>, trajectory: &str) -> std::result::Result<Reply<bool>, RewardError> {
        self.rounds.set(self.rounds.get() + 1);
        self.inner.label(ask, trajectory)
    }

    fn demonstrate(&mut self, ask: &Ask<'_>) -> std::result::Result<Reply<Option<String>>, RewardError> {
        self.rounds.set(self.rounds.get() + 1);
        self.inner.demonstrate(ask)
    }
}

/// The cell's model as the refinement sees it: each fit is recorded, and the agent acts in the
/// test environments (which the refinement never sees) with each fit that some budget's model
/// is, so that the model need not be refitted on a prefix of the data for the smaller budgets
/// (an LSTM's refit continues its training, so a fresh fit would not be the model of the run).
/// A fit is a budget's model when the budget lies between the rounds before it and the rounds
/// before the next fit; that is known when the next fit comes, before the model changes.
///
/// A fit that fails (a search limit before any regex) rewards nothing, as a failed fit scores
/// 0 in the other figures: the agent has nothing to do, and the refinement asks for
/// demonstrations.
///
/// It forwards [`RewardModel::automaton`] (as a [`Table`] with its dead states marked) and
/// [`RewardModel::regex_strings`] to the model, so that RERL, RERL-unanimous and RPNI act by the
/// exact search over their automaton, and the others (LSTM-CLS) by the best score over every
/// trajectory, ties by fewest steps, then by the string. Their scores are remembered per string
/// until the next fit (environments share most of their trajectories).
struct Watched<'a> {
    model: Model,
    alphabet: &'a Alphabet,
    /// The fitted model's automaton, with its dead states marked (see [`Table`]).
    table: Option<Table>,
    /// Scores of the current fit.
    scores: RefCell<HashMap<String, f64>>,
    tests: &'a [Memo],
    budgets: &'a [usize],
    /// Rounds of the run so far (the demonstrator counts them).
    rounds: Rc<Cell<usize>>,
    /// Rounds before the current fit.
    made_at: usize,
    fits: Vec<FitNote>,
    /// The agent's trajectories in the test environments under each fit, where a budget needs
    /// them.
    agents: Vec<Option<Vec<Option<String>>>>,
}

impl Watched<'_> {
    fn fitted(&self) -> bool {
        self.fits.last().is_some_and(|n| n.status.is_fitted())
    }

    /// The agent's trajectories in the test environments under the current fit.
    fn evaluate(&mut self) -> std::result::Result<(), RewardError> {
        let tests = self.tests;
        let agents = tests
            .iter()
            .map(|w| Ok(act_model(w, &*self)?.map(|plan| plan.trajectory)))
            .collect::<std::result::Result<Vec<_>, RewardError>>()?;
        if let Some(slot) = self.agents.last_mut() {
            *slot = Some(agents);
        }
        Ok(())
    }

    fn record(&mut self, data: &[Labelled], refit: bool) -> std::result::Result<(), RewardError> {
        let now = self.rounds.get();
        if refit && self.budgets.iter().any(|&b| self.made_at <= b && b < now) {
            self.evaluate()?;
        }
        let note = self.model.fit(data, refit);
        self.table = note
            .status
            .is_fitted()
            .then(|| {
                self.model
                    .as_dyn()
                    .automaton()
                    .map(|a| Table::of(a, self.alphabet))
            })
            .flatten();
        self.scores.borrow_mut().clear();
        self.fits.push(note);
        self.agents.push(None);
        self.made_at = now;
        Ok(())
    }
}

impl RewardModel for Watched<'_> {
    fn name(&self) -> String {
        self.model.as_dyn().name()
    }

    fn fit(&mut self, data: &[Labelled]) -> std::result::Result<(), RewardError> {
        self.record(data, false)
    }

    fn refit(&mut self, data: &[Labelled]) -> std::result::Result<(), RewardError> {
        self.record(data, true)
    }

    fn score(&self, trajectory: &str) -> std::result::Result<f64, RewardError> {
        if !self.fitted() {
            return Ok(0.0);
        }
        if let Some(&score) = self.scores.borrow().get(trajectory) {
            return Ok(score);
        }
        let score = self.model.as_dyn().score(trajectory)?;
        self.scores.borrow_mut().insert(trajectory.to_string(), score);
        Ok(score)
    }

    fn score_kind(&self) -> ScoreKind {
        if self.fitted() {
            self.model.as_dyn().score_kind()
        } else {
            ScoreKind::Probability
        }
    }

    fn automaton(&self) -> Option<&dyn Automaton> {
        self.table.as_ref().map(|t| t as &dyn Automaton)
    }

    fn regex_strings(&self) -> Option<Vec<String>> {
        self.model.as_dyn().regex_strings().filter(|_| self.fitted())
    }
}
