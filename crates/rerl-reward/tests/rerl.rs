//! RERL end to end on sampled demonstrations, the posterior with K > 1, noise tolerance.

use rerl_envs::{sample_demos, GridWorld, Task, World};
use rerl_lang::CostModel;
use rerl_reward::{Labelled, Rerl, RerlConfig, RewardModel};

/// `(trajectory, label)` pairs as training data.
fn examples(pairs: &[(&str, bool)]) -> Vec<Labelled> {
    pairs.iter().map(|&(t, label)| Labelled::new(t, label)).collect()
}

fn labelled(task: &Task, n: usize, seed: u64) -> (Vec<Labelled>, World) {
    let demos = sample_demos(task, n, seed).unwrap();
    let data = demos.demos.iter().map(Labelled::from).collect();
    (data, demos.world)
}

#[test]
fn fitted_regex_is_consistent_with_the_demonstrations() {
    for id in ["c1", "c5", "f1"] {
        let task = Task::get(id).unwrap();
        let (data, _) = labelled(task, 3, 11);
        let mut model = Rerl::new(RerlConfig::default());
        model.fit(&data).unwrap();
        for d in &data {
            let expected = if d.label { 1.0 } else { 0.0 };
            assert_eq!(
                model.score(&d.trajectory).unwrap(),
                expected,
                "{id}: {:?}",
                d.trajectory
            );
        }
        let explained = model.explain();
        assert_eq!(explained.len(), 1);
        assert_eq!(explained[0].weight, 1.0);
        assert_eq!(explained[0].cost, CostModel::table4().cost(model.regexes()[0]));
    }
}

#[test]
fn top_k_posterior_on_a_test_universe() {
    let task = Task::get("c5").unwrap();
    let (data, _) = labelled(task, 3, 5);
    let test = World::sample(task.world, 999).unwrap();
    let universe = test.trajectories();
    let mut model = Rerl::new(RerlConfig {
        k: 4,
        universe: universe.clone(),
        ..RerlConfig::default()
    });
    model.fit(&data).unwrap();
    let ex = model.explain();
    assert_eq!(ex.len(), 4, "{ex:?}");
    assert!(ex
        .windows(2)
        .all(|w| w[0].cost <= w[1].cost && w[0].weight >= w[1].weight));
    assert!((ex.iter().map(|e| e.weight).sum::<f64>() - 1.0).abs() < 1e-12);
    for t in &universe {
        let s = model.score(t).unwrap();
        assert!((0.0..=1.0 + 1e-12).contains(&s));
    }
    // Every training example is classified correctly by every member, so scores are 0 or 1 there.
    for d in &data {
        let expected = if d.label { 1.0 } else { 0.0 };
        let score = model.score(&d.trajectory).unwrap();
        assert!((score - expected).abs() < 1e-12, "{d:?} scored {score}; {ex:?}");
    }
}

#[test]
fn contradiction_names_the_string_and_noise_tolerance_fits() {
    let data = examples(&[("WIS", true), ("WIS", false), ("IWS", true), ("SG", false)]);
    let err = Rerl::new(RerlConfig::default())
        .fit(&data)
        .unwrap_err()
        .to_string();
    assert!(err.contains("\"WIS\""), "{err}");
    let noisy = examples(&[
        ("WIS", true),
        ("IWS", true),
        ("WWS", true),
        ("SG", false),
        ("GS", false),
        ("IIS", true),
    ]);
    // IIS is no outlier: (I|W)*S (Table 4: 10 + 10 + 20 + 20 + 10 + 5 = 75) fits all six. An
    // erring regex pays 50 an error on top of its own cost, so it would have to cost under 25:
    // a lone symbol, ε or ∅, which accept no string of three symbols. The fit has no error.
    assert_eq!(noisy_answer(50, &noisy), ("(I|W)*S".to_string(), 75, 0));
}

/// The one regex a noise-tolerant fit with penalty `lambda` keeps: (regex, cost, errors).
fn noisy_answer(lambda: u32, data: &[Labelled]) -> (String, u32, usize) {
    let mut tolerant = Rerl::new(RerlConfig {
        noise_lambda: Some(lambda),
        ..RerlConfig::default()
    });
    tolerant.fit(data).unwrap();
    let ex = tolerant.explain();
    assert_eq!(ex.len(), 1, "{ex:?}");
    (ex[0].regex.clone(), ex[0].cost, ex[0].errors)
}

/// Under noise every demonstration counts with its multiplicity, and a trajectory may carry both
/// labels: `WIS` twice rewarding and once not, beside two more rewarding ones, is fitted (the
/// noiseless fit refuses it) and the answer pays for the one contrary demonstration.
#[test]
fn noise_tolerance_counts_demonstrations_with_their_multiplicity() {
    let data = examples(&[
        ("WIS", true),
        ("WIS", true),
        ("WIS", false),
        ("IWS", true),
        ("WWS", true),
        ("SG", false),
        ("GS", false),
    ]);
    assert!(Rerl::new(RerlConfig::default()).fit(&data).is_err());
    // (I|W)*S gets only the negative WIS wrong; rejecting WIS would cost its two positives.
    assert_eq!(noisy_answer(50, &data), ("(I|W)*S".to_string(), 75, 1));
}

#[test]
fn degree_of_match_rewards_progress() {
    let data = examples(&[("WISG", true), ("WIS", false), ("G", false)]);
    let mut model = Rerl::new(RerlConfig::default());
    model.fit(&data).unwrap();
    let full = model.degree_of_match("WISG").unwrap();
    assert_eq!(full, 1.0);
    let part = model.degree_of_match("WIS").unwrap();
    let less = model.degree_of_match("W").unwrap();
    assert!(part > less && less > 0.0, "WIS {part}, W {less}");
    assert_eq!(model.degree_of_match("GGGG").unwrap(), 0.0);
}

#[test]
fn object_safe_and_not_fitted_error() {
    let model: Box<dyn RewardModel> = Box::new(Rerl::new(RerlConfig::default()));
    assert!(model.score("W").is_err());
}
