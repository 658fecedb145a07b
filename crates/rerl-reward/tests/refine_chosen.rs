//! `RefineOptions::show`: the environments shown chosen by the model's own agent, then the loop of
//! `refine` on them.

use rerl_envs::{GridWorld, World, WorldKind};
use rerl_lang::Regex;
use rerl_reward::{
    act_model, choose_shown, refine, Labelled, Query, RefineOptions, RefineStop, RegexDemonstrator, Rerl,
    RerlConfig, RewardModel,
};

fn collection(seeds: std::ops::Range<u64>) -> Vec<World> {
    seeds
        .map(|s| World::sample(WorldKind::Collection, s).unwrap())
        .collect()
}

/// Fitted where the only large blue object was a cube: the cheapest consistent regex is `01C`,
/// over-specific for "any number of large blue objects".
fn demos() -> Vec<Labelled> {
    vec![
        Labelled::new("01C", true),
        Labelled::new("00C", false),
        Labelled::new("11C", false),
        Labelled::new("01C10B", false),
    ]
}

fn model(alphabet: &rerl_lang::Alphabet) -> Rerl {
    Rerl::new(RerlConfig {
        alphabet: Some(alphabet.clone()),
        threads: Some(1),
        ..RerlConfig::default()
    })
}

#[test]
fn the_agent_chooses_where_it_would_do_nothing_then_what_is_new() {
    let envs = collection(0..24);
    let alphabet = envs[0].alphabet();
    let mut fitted = model(&alphabet);
    fitted.fit(&demos()).unwrap();
    assert_eq!(fitted.regex_strings(), Some(vec!["01C".to_string()]));
    let agent: Vec<Option<String>> = envs
        .iter()
        .map(|w| act_model(w, &fitted).unwrap().map(|p| p.trajectory))
        .collect();
    let nothing: Vec<usize> = (1..envs.len()).filter(|&e| agent[e].is_none()).collect();
    assert!(
        !nothing.is_empty(),
        "the draw must hold environments without a large blue cube: {agent:?}"
    );
    for count in [0, 1, 3, 8, 30] {
        let shown = choose_shown(&fitted, &envs, count, &demos(), true).unwrap();
        assert_eq!(shown[0], 0, "the training environment comes first");
        assert_eq!(shown.len(), (count + 1).min(envs.len()));
        let mut sorted = shown.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), shown.len(), "{shown:?} repeats an environment");
        // Where the agent would do nothing comes first, in list order.
        let first: Vec<usize> = nothing.iter().copied().take(count).collect();
        assert_eq!(&shown[1..1 + first.len()], &first[..], "count {count}");
        // Then environments whose agent does something not yet seen (here: every agent that
        // acts collects the one cube `01C`, which a demonstration labels): none is new, so the
        // rest follow in list order.
        let rest: Vec<usize> = (1..envs.len()).filter(|e| !first.contains(e)).collect();
        assert_eq!(&shown[1 + first.len()..], &rest[..shown.len() - 1 - first.len()]);
    }
    // A demonstrator that gives no demonstrations: nothing to gain where the agent does nothing.
    let shown = choose_shown(&fitted, &envs, 3, &demos(), false).unwrap();
    assert_eq!(shown, vec![0, 1, 2, 3]);
}

#[test]
fn a_new_behaviour_is_chosen_before_a_repeated_one() {
    let envs = collection(0..24);
    let alphabet = envs[0].alphabet();
    // Rewards any single object: the agent collects the nearest, which differs between
    // environments.
    let mut fitted = model(&alphabet);
    fitted
        .fit(&[
            Labelled::new("01C", true),
            Labelled::new("10B", true),
            Labelled::new("00B", true),
            Labelled::new("11C", true),
            Labelled::new("", false),
            Labelled::new("01C10B", false),
        ])
        .unwrap();
    let agent: Vec<String> = envs
        .iter()
        .map(|w| act_model(w, &fitted).unwrap().unwrap().trajectory)
        .collect();
    let shown = choose_shown(&fitted, &envs, 4, &[], true).unwrap();
    // The first environment of each behaviour not yet seen (the training environment's seen
    // first), in list order.
    let mut seen = vec![agent[0].as_str()];
    let mut new_first = Vec::new();
    for (e, t) in agent.iter().enumerate().skip(1) {
        if !seen.contains(&t.as_str()) {
            seen.push(t);
            new_first.push(e);
        }
    }
    assert!(new_first.len() >= 2, "too few behaviours to test: {agent:?}");
    let take = new_first.len().min(4);
    assert_eq!(&shown[1..1 + take], &new_first[..take], "{agent:?}");
}

/// `refine` with `show` is `refine` on the list it chose, with queries naming environments by their
/// position in the pool.
#[test]
fn refining_on_the_chosen_is_refining_on_that_list() {
    let envs = collection(0..16);
    let alphabet = envs[0].alphabet();
    let task = Regex::parse("(01(B|C))*", &alphabet).unwrap();
    let options = RefineOptions {
        max_queries: 6,
        show: None,
    };
    let chosen_options = RefineOptions {
        show: Some(4),
        ..options
    };
    let mut chosen_model = model(&alphabet);
    let mut oracle = RegexDemonstrator::new(task.clone(), &alphabet).unwrap();
    let chosen = refine(&mut chosen_model, &demos(), &envs, &mut oracle, &chosen_options).unwrap();
    assert_eq!(chosen.shown.len(), 5);
    let list: Vec<World> = chosen.shown.iter().map(|&e| envs[e].clone()).collect();
    let mut plain_model = model(&alphabet);
    let plain = refine(&mut plain_model, &demos(), &list, &mut oracle, &options).unwrap();
    assert_eq!(plain.shown, vec![0, 1, 2, 3, 4]);
    assert_eq!(chosen.stop, plain.stop);
    assert_eq!(chosen.end, plain.end);
    assert_eq!(chosen.data, plain.data);
    assert_eq!(chosen.rounds.len(), plain.rounds.len());
    for (a, b) in chosen.rounds.iter().zip(&plain.rounds) {
        assert_eq!(a.before, b.before);
        let env = |q: &Query| match q {
            Query::Label { env, .. } | Query::Demonstration { env, .. } => *env,
        };
        assert_eq!(env(&a.query), chosen.shown[env(&b.query)]);
        assert_eq!(a.query.labelled(), b.query.labelled());
    }
    // The over-specific `01C` widened: an environment without a large blue cube was shown and a
    // demonstration asked there.
    assert!(chosen.rounds.iter().any(|r| matches!(
        r.query,
        Query::Demonstration {
            trajectory: Some(_),
            ..
        }
    )));
    assert_ne!(chosen.stop, RefineStop::Budget);
    assert_ne!(chosen.end.regexes, Some(vec!["01C".to_string()]));
}
