//! Refinement against a brute-force reference on small worlds: the loop's queries are exactly
//! the optimal agent's trajectories, and it stops as stated.

use std::collections::HashMap;

use rerl_envs::{crafting_alphabet, Collection, Crafting, GridWorld, World};
use rerl_lang::{Alphabet, Regex};
use rerl_reward::{
    act_model, act_scored, refine, Ask, Demonstrator, Labelled, Query, RefineOptions, RefineStop, Refinement,
    RegexDemonstrator, Reply, Rerl, RerlConfig, RewardError, RewardModel, Round, Unanimous,
};

fn config(alphabet: &Alphabet) -> RerlConfig {
    RerlConfig {
        alphabet: Some(alphabet.clone()),
        threads: Some(1),
        ..RerlConfig::default()
    }
}

/// `(trajectory, label)` pairs as demonstrations.
fn labelled(pairs: &[(&str, bool)]) -> Vec<Labelled> {
    pairs.iter().map(|&(t, label)| Labelled::new(t, label)).collect()
}

/// The optimal agent by brute force: of every trajectory the model scores highest (a positive
/// score), the fewest steps, then the least string.
fn brute_agent(world: &dyn GridWorld, model: &dyn RewardModel) -> Option<String> {
    let trajectories = world.trajectories();
    let scores: Vec<f64> = trajectories.iter().map(|t| model.score(t).unwrap()).collect();
    let best = scores.iter().copied().fold(0.0, f64::max);
    if best <= 0.0 {
        return None;
    }
    trajectories
        .iter()
        .zip(&scores)
        .filter(|(_, &s)| s == best)
        .map(|(t, _)| (world.route(t).unwrap().steps(), t.clone()))
        .min()
        .map(|(_, t)| t)
}

/// Replays `run` with fresh models and the brute-force agent: each round's agent trajectories,
/// the environment asked, the answer, and the stop reason.
fn check_against_reference(
    run: &Refinement,
    demos: &[Labelled],
    envs: &[World],
    task: &Regex,
    budget: usize,
    fresh: &dyn Fn() -> Box<dyn RewardModel>,
) {
    let dfa = task.compile(&envs[0].alphabet()).unwrap();
    let mut data = demos.to_vec();
    let mut asked_demo = vec![false; envs.len()];
    for r in 0..=run.rounds.len() {
        let mut model = fresh();
        model.fit(&data).unwrap();
        let agent: Vec<Option<String>> = envs.iter().map(|w| brute_agent(w, model.as_ref())).collect();
        let snapshot = run.rounds.get(r).map_or(&run.end, |round| &round.before);
        assert_eq!(snapshot.agent, agent, "round {r}");
        assert_eq!(snapshot.regexes, model.regex_strings(), "round {r}");
        let mut known: HashMap<&str, bool> = HashMap::new();
        for d in &data {
            *known.entry(d.trajectory.as_str()).or_default() |= d.label;
        }
        let first = agent.iter().enumerate().find(|(e, t)| match t {
            Some(t) => !known.contains_key(t.as_str()),
            None => !asked_demo[*e],
        });
        let all_positive = agent
            .iter()
            .all(|t| t.as_deref().and_then(|t| known.get(t)) == Some(&true));
        let Some(round) = run.rounds.get(r) else {
            let expected = if all_positive {
                RefineStop::AllPositive
            } else if first.is_none() {
                RefineStop::NothingToAsk
            } else {
                assert_eq!(run.rounds.len(), budget);
                RefineStop::Budget
            };
            assert_eq!(run.stop, expected);
            assert_eq!(run.data, data);
            return;
        };
        assert!(
            !all_positive && r < budget,
            "round {r} should not have been asked"
        );
        let (env, trajectory) = first.expect("something to ask");
        match (&round.query, trajectory) {
            (
                Query::Label {
                    env: e,
                    trajectory: t,
                    label,
                },
                Some(expected),
            ) => {
                assert_eq!((e, t), (&env, expected), "round {r}");
                assert_eq!(*label, dfa.is_match(t));
                data.push(Labelled::new(t.clone(), *label));
            }
            (
                Query::Demonstration {
                    env: e,
                    trajectory: t,
                },
                None,
            ) => {
                assert_eq!(*e, env);
                asked_demo[env] = true;
                let expected = rerl_reward::act(&envs[env], task).unwrap().map(|p| p.trajectory);
                assert_eq!(t, &expected);
                if let Some(t) = t {
                    data.push(Labelled::new(t.clone(), true));
                }
            }
            (query, expected) => panic!("round {r}: {query:?} where the agent takes {expected:?}"),
        }
    }
}

/// Refines a model made by `fresh` on `demos` with a demonstrator of `task` and at most `budget`
/// queries, checks the run against the reference, and returns the run and the refined model.
fn refine_checked<M: RewardModel + 'static>(
    fresh: &dyn Fn() -> M,
    demos: &[Labelled],
    envs: &[World],
    task: &Regex,
    budget: usize,
) -> (Refinement, M) {
    let mut model = fresh();
    let mut oracle = RegexDemonstrator::new(task.clone(), &envs[0].alphabet()).unwrap();
    let options = RefineOptions {
        max_queries: budget,
        show: None,
    };
    let run = refine(&mut model, demos, envs, &mut oracle, &options).unwrap();
    check_against_reference(&run, demos, envs, task, budget, &|| Box::new(fresh()));
    (run, model)
}

fn crafting_envs() -> Vec<World> {
    [(1, 1, 1, 0), (2, 1, 1, 1), (1, 2, 1, 2), (2, 1, 2, 3)]
        .iter()
        .map(|&(w, i, g, seed)| World::Crafting(Crafting::with_counts(w, i, g, seed).unwrap()))
        .collect()
}

/// A problem in the worlds of [`crafting_envs`]: the alphabet, the worlds, the task regex
/// `task` and the demonstrations `demos`.
fn crafting_problem(task: &str, demos: &[(&str, bool)]) -> (Alphabet, Vec<World>, Regex, Vec<Labelled>) {
    let alphabet = crafting_alphabet();
    let task = Regex::parse(task, &alphabet).unwrap();
    (alphabet, crafting_envs(), task, labelled(demos))
}

#[test]
fn queries_are_the_optimal_agents_trajectories_crafting() {
    // Make a pickaxe, mine gems; three demonstrations leave the cheapest regex, `(W|I)*SG*`, too
    // general: an agent only visits the station.
    let (alphabet, envs, task, demos) =
        crafting_problem("(WI|IW)SGG*", &[("IWSG", true), ("WISGG", true), ("G", false)]);
    let mut full = None;
    for budget in [8, 0, 1, 2] {
        let (run, _) = refine_checked(&|| Rerl::new(config(&alphabet)), &demos, &envs, &task, budget);
        let full: &Refinement = full.get_or_insert(run.clone());
        assert_eq!(full.stop, RefineStop::AllPositive, "{full:#?}");
        assert!(full.queries() >= 3, "{full:#?}");
        // A smaller budget is a prefix of the run.
        if budget < full.queries() {
            assert_eq!(run.stop, RefineStop::Budget);
            assert_eq!(run.rounds[..], full.rounds[..budget]);
            assert_eq!(run.end.agent, full.agent_after(budget));
        }
    }
}

#[test]
fn queries_are_the_optimal_agents_trajectories_for_models_without_one_regex() {
    // K = 3 has no automaton (scores of several levels): the agent scans every trajectory.
    let (alphabet, envs, task, demos) =
        crafting_problem("ISW*S", &[("ISWS", true), ("ISWWS", true), ("IS", false)]);
    let k3 = RerlConfig {
        k: 3,
        ..config(&alphabet)
    };
    let (_, model) = refine_checked(&|| Rerl::new(k3.clone()), &demos, &envs, &task, 6);
    assert!(model.automaton().is_none());
    // And the unanimous model, whose automaton is an intersection.
    refine_checked(&|| Unanimous::new(k3.clone()), &demos, &envs, &task, 6);
}

#[test]
fn an_over_specific_regex_asks_for_a_demonstration_and_widens() {
    // f2, "any number of large blue objects", from one demonstration of one ball: the cheapest
    // regex is about balls, and an environment with large blue cubes only has nothing to do.
    let alphabet = rerl_envs::collection_alphabet();
    let task = Regex::parse("(01(B|C))*", &alphabet).unwrap();
    let envs = vec![
        World::Collection(Collection::with_objects(&["01B", "00C", "10B"], 0).unwrap()),
        World::Collection(Collection::with_objects(&["01C", "11C", "10B"], 1).unwrap()),
    ];
    let demos = labelled(&[("01B", true), ("00C", false), ("10B", false)]);
    let (run, _) = refine_checked(&|| Rerl::new(config(&alphabet)), &demos, &envs, &task, 8);
    assert!(
        run.rounds
            .iter()
            .any(|r| matches!(&r.query, Query::Demonstration { env: 1, trajectory: Some(t) } if t == "01C")),
        "{run:#?}"
    );
    assert_eq!(run.stop, RefineStop::AllPositive);
    let dfa = task.compile(&alphabet).unwrap();
    assert!(run.end.agent.iter().flatten().all(|t| dfa.is_match(t)));
}

/// Says yes to everything, and counts the questions.
struct Yes(usize);

impl Demonstrator for Yes {
    fn label(&mut self, _ask: &Ask<'_>, _trajectory: &str) -> Result<Reply<bool>, RewardError> {
        self.0 += 1;
        Ok(Reply::Answer(true))
    }
}

#[test]
fn a_labeler_that_always_says_yes_stops_after_one_round() {
    let alphabet = crafting_alphabet();
    let env = [Crafting::with_counts(2, 1, 1, 4).unwrap()];
    let demos = labelled(&[("WISG", true), ("IWSG", true), ("WIG", false)]);
    let mut model = Rerl::new(config(&alphabet));
    let mut yes = Yes(0);
    let run = refine(&mut model, &demos, &env, &mut yes, &RefineOptions::default()).unwrap();
    assert_eq!((run.queries(), yes.0), (1, 1));
    assert_eq!(run.stop, RefineStop::AllPositive);
    let Query::Label {
        trajectory,
        label: true,
        env: 0,
    } = &run.rounds[0].query
    else {
        panic!("{:?}", run.rounds[0].query)
    };
    // The answer joined the data; the refitted agent takes the trajectory it was told is right.
    assert_eq!(run.data.last(), Some(&Labelled::new(trajectory.clone(), true)));
    assert_eq!(run.end.agent, vec![Some(trajectory.clone())]);
    assert_eq!(run.agent_after(0), &run.rounds[0].before.agent[..]);
    assert_eq!(run.agent_after(1), &run.end.agent[..]);
    // In several environments yes is asked at most once per environment.
    let envs = crafting_envs();
    let mut yes = Yes(0);
    let run = refine(&mut model, &demos, &envs, &mut yes, &RefineOptions::default()).unwrap();
    assert_eq!(run.stop, RefineStop::AllPositive);
    assert!(run.queries() <= envs.len() && run.queries() == yes.0);
}

/// Says yes to everything and gives no demonstrations.
struct YesWithoutDemonstrations;

impl Demonstrator for YesWithoutDemonstrations {
    fn label(&mut self, _ask: &Ask<'_>, _trajectory: &str) -> Result<Reply<bool>, RewardError> {
        Ok(Reply::Answer(true))
    }

    fn demonstrates(&self) -> bool {
        false
    }
}

#[test]
fn without_demonstrations_an_environment_with_nothing_to_do_is_skipped_and_not_counted() {
    let alphabet = crafting_alphabet();
    // No gem in the first environment: the regex, which wants one, accepts nothing feasible there.
    let envs = [
        Crafting::with_counts(1, 1, 0, 0).unwrap(),
        Crafting::with_counts(2, 1, 1, 4).unwrap(),
    ];
    let demos = labelled(&[("WISG", true), ("IWSG", true), ("WIG", false)]);
    let mut model = Rerl::new(config(&alphabet));
    model.fit(&demos).unwrap();
    assert_eq!(
        act_model(&envs[0], &model).unwrap(),
        None,
        "{:?}",
        model.regex_strings()
    );
    let one = RefineOptions {
        max_queries: 1,
        show: None,
    };
    let run = refine(&mut model, &demos, &envs, &mut YesWithoutDemonstrations, &one).unwrap();
    assert!(
        matches!(
            run.rounds[..],
            [Round {
                query: Query::Label { env: 1, .. },
                ..
            }]
        ),
        "{run:#?}"
    );
    assert_eq!(run.stop, RefineStop::NothingToAsk);
    // A demonstrator that demonstrates (here: gives none) is asked there first, and that counts.
    let run = refine(&mut model, &demos, &envs, &mut Yes(0), &one).unwrap();
    assert_eq!(
        run.rounds.iter().map(|r| r.query.clone()).collect::<Vec<_>>(),
        vec![Query::Demonstration {
            env: 0,
            trajectory: None
        }]
    );
    assert_eq!(run.stop, RefineStop::Budget);
}

/// Answers once, then stops; or gives a demonstration the environment does not allow.
struct Quitter {
    answers: usize,
}

impl Demonstrator for Quitter {
    fn label(&mut self, _ask: &Ask<'_>, _trajectory: &str) -> Result<Reply<bool>, RewardError> {
        if self.answers == 0 {
            return Ok(Reply::Stop);
        }
        self.answers -= 1;
        Ok(Reply::Answer(false))
    }

    fn demonstrate(&mut self, _ask: &Ask<'_>) -> Result<Reply<Option<String>>, RewardError> {
        Ok(Reply::Answer(Some("GGGGG".to_string())))
    }
}

#[test]
fn stop_keeps_what_was_answered_and_a_bad_demonstration_is_an_error() {
    let alphabet = crafting_alphabet();
    let envs = crafting_envs();
    let demos = labelled(&[("IWSG", true), ("WISGG", true), ("G", false)]);
    let mut model = Rerl::new(config(&alphabet));
    let run = refine(
        &mut model,
        &demos,
        &envs,
        &mut Quitter { answers: 1 },
        &RefineOptions::default(),
    )
    .unwrap();
    assert_eq!(run.stop, RefineStop::Stopped);
    assert_eq!(run.queries(), 1);
    assert_eq!(run.data.len(), 4);
    assert_eq!(run.rounds[0].query.labelled(), run.data.last().cloned());
    assert!(!run.data[3].label);
    // A regex that accepts nothing here: the demonstration asked for is infeasible.
    let demos = labelled(&[("WWIIGG", true), ("WIG", false)]);
    let err = refine(
        &mut model,
        &demos,
        &envs[..1],
        &mut Quitter { answers: 1 },
        &RefineOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, RewardError::Demonstrator { .. }), "{err}");
    assert!(err.to_string().contains("GGGGG"), "{err}");
}

#[test]
fn nothing_to_ask_when_no_demonstration_exists() {
    // The task wants three gems, which no environment here has: no demonstration can be given.
    let alphabet = crafting_alphabet();
    let task = Regex::parse("GGG", &alphabet).unwrap();
    let envs = [Crafting::with_counts(1, 1, 1, 0).unwrap()];
    let demos = labelled(&[("GGG", true), ("G", false), ("GG", false)]);
    let mut model = Rerl::new(config(&alphabet));
    let mut oracle = RegexDemonstrator::new(task, &alphabet).unwrap();
    let run = refine(&mut model, &demos, &envs, &mut oracle, &RefineOptions::default()).unwrap();
    assert_eq!(run.stop, RefineStop::NothingToAsk);
    assert_eq!(
        run.rounds.iter().map(|r| r.query.clone()).collect::<Vec<_>>(),
        vec![Query::Demonstration {
            env: 0,
            trajectory: None
        }]
    );
    assert_eq!(run.end.agent, vec![None]);
}

#[test]
fn the_unanimous_automaton_is_its_score_and_acting_agrees_with_the_scan() {
    let alphabet = crafting_alphabet();
    let demos = labelled(&[("ISWS", true), ("ISWWS", true), ("IS", false)]);
    let mut unanimous = Unanimous::with_default_k(config(&alphabet));
    unanimous.fit(&demos).unwrap();
    let members = unanimous.rerl().dfas();
    assert!(members.len() > 1);
    for world in crafting_envs() {
        for t in world.trajectories() {
            let all = members.iter().all(|d| d.is_match(&t));
            assert_eq!(unanimous.score(&t).unwrap(), if all { 1.0 } else { 0.0 }, "{t}");
            assert_eq!(unanimous.automaton().unwrap().accepts(&t), all, "{t}");
        }
        assert_eq!(
            act_model(&world, &unanimous).unwrap(),
            act_scored(&world, &unanimous).unwrap()
        );
    }
    // With K = 1 it is RERL.
    let mut one = Unanimous::new(config(&alphabet));
    let mut rerl = Rerl::new(config(&alphabet));
    one.fit(&demos).unwrap();
    rerl.fit(&demos).unwrap();
    for t in crafting_envs()[3].trajectories() {
        assert_eq!(one.score(&t).unwrap(), rerl.score(&t).unwrap(), "{t}");
    }
}

#[test]
fn records_serialise() {
    let (alphabet, envs, task, demos) =
        crafting_problem("(WI|IW)SGG*", &[("WISG", true), ("IWSG", true), ("WIG", false)]);
    let mut model = Rerl::new(config(&alphabet));
    let mut oracle = RegexDemonstrator::new(task, &alphabet).unwrap();
    let run = refine(&mut model, &demos, &envs, &mut oracle, &RefineOptions::default()).unwrap();
    let json = serde_json::to_string(&run).unwrap();
    assert!(json.contains("\"stop\":\"all_positive\""), "{json}");
    assert!(json.contains("\"kind\":\"label\""), "{json}");
    let back: Refinement = serde_json::from_str(&json).unwrap();
    assert_eq!(back, run);
}
