//! Trains the behaviour-cloned Overcooked policy on the human trials of one layout and reports
//! its action accuracy and its serve rate (the paper's label: a soup served within 50 steps).
//!
//! ```text
//! cargo xtask data overcooked      # writes experiments/data/overcooked/{train,test}_trials.jsonl
//! RAYON_NUM_THREADS=1 cargo run -p rerl-baselines --release --example bc_overcooked -- \
//!     experiments/data/overcooked cramped_room [EPOCHS] [LEARNING_RATE] [KEY=VALUE...]
//! ```
//!
//! `KEY=VALUE` sets a field of `CloningConfig`: `hidden`, `epochs`, `batch`, `lr`, `seed`,
//! `stay_weight`, `temperature`, `unstick`.

use std::path::PathBuf;

use rerl_baselines::{demonstrations, ClonedPolicy, CloningConfig, Demonstration};
use rerl_envs::overcooked::human::load_trials;
use rerl_envs::overcooked::{rollout, Action, GreedyAgent, RandomAgent, RolloutConfig};
use rerl_envs::{Overcooked, Policy};

const ROLLOUTS: u64 = 200;

fn load(
    dir: &std::path::Path,
    split: &str,
    layout: &str,
) -> Result<(Overcooked, Vec<Demonstration>), Box<dyn std::error::Error>> {
    let trials = load_trials(&dir.join(format!("{split}_trials.jsonl")))?;
    let mut env = None;
    let mut data = Vec::new();
    for t in trials.iter().filter(|t| t.layout == layout) {
        let e = Overcooked::new(t.layout()?);
        data.extend(demonstrations(&e, &t.transitions(&e)?));
        env = Some(e);
    }
    let env = env.ok_or_else(|| format!("no {split} trial on layout {layout}"))?;
    Ok((env, data))
}

/// Fraction of seeded rollouts of `steps` steps with a serve before `horizon`.
fn serve_rate(env: &Overcooked, mut make: impl FnMut() -> [Box<dyn Policy>; 2], horizon: u32) -> f64 {
    let config = RolloutConfig {
        steps: horizon,
        label_horizon: horizon,
        ..RolloutConfig::default()
    };
    let served = (0..ROLLOUTS)
        .filter(|&seed| {
            let [mut a, mut b] = make();
            rollout(env, [a.as_mut(), b.as_mut()], &config, seed).label
        })
        .count();
    served as f64 / ROLLOUTS as f64
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "experiments/data/overcooked".into()),
    );
    let layout = args.next().unwrap_or_else(|| "cramped_room".into());
    let (env, train) = load(&dir, "train", &layout)?;
    let (_, test) = load(&dir, "test", &layout)?;
    let mut config = CloningConfig::default();
    for (i, arg) in args.enumerate() {
        let (key, value) = match arg.split_once('=') {
            Some(kv) => kv,
            None if i == 0 => ("epochs", arg.as_str()),
            None if i == 1 => ("lr", arg.as_str()),
            None => return Err(format!("argument {arg:?} is not KEY=VALUE").into()),
        };
        match key {
            "hidden" => config.hidden = value.parse()?,
            "epochs" => config.epochs = value.parse()?,
            "batch" => config.batch = value.parse()?,
            "lr" => config.learning_rate = value.parse()?,
            "seed" => config.seed = value.parse()?,
            "stay_weight" => config.stay_weight = value.parse()?,
            "temperature" => config.temperature = value.parse()?,
            "unstick" => config.unstick = value.parse()?,
            _ => return Err(format!("unknown key {key:?}").into()),
        }
    }
    println!("{config:?}");
    let start = std::time::Instant::now();
    let policy = ClonedPolicy::fit(&train, &config)?;
    println!(
        "{layout}: {} train and {} test (state, action) pairs; trained in {:.1} s ({} epochs)",
        train.len(),
        test.len(),
        start.elapsed().as_secs_f64(),
        config.epochs
    );
    let stay = train.iter().filter(|d| d.action == Action::Stay).count() as f64 / train.len() as f64;
    println!(
        "action accuracy (most likely action): train {:.3}, test {:.3}; share of Stay in train {stay:.3}",
        policy.accuracy(&train),
        policy.accuracy(&test)
    );
    let moves = |d: &[Demonstration]| -> Vec<Demonstration> {
        d.iter().filter(|d| d.action != Action::Stay).cloned().collect()
    };
    println!(
        "on the frames whose action is not Stay: train {:.3}, test {:.3}",
        policy.accuracy(&moves(&train)),
        policy.accuracy(&moves(&test))
    );
    type Pair = Box<dyn Fn() -> [Box<dyn Policy>; 2]>;
    let (sampling, likely) = (policy.clone(), policy.clone().deterministic());
    let with_greedy = policy.clone();
    let pairs: [(&str, Pair); 5] = [
        (
            "BC (sampling)",
            Box::new(move || [Box::new(sampling.clone()), Box::new(sampling.clone())]),
        ),
        (
            "BC (most likely)",
            Box::new(move || [Box::new(likely.clone()), Box::new(likely.clone())]),
        ),
        (
            "BC + greedy",
            Box::new(move || [Box::new(with_greedy.clone()), Box::new(GreedyAgent)]),
        ),
        (
            "greedy",
            Box::new(|| [Box::new(GreedyAgent), Box::new(GreedyAgent)]),
        ),
        (
            "random",
            Box::new(|| [Box::new(RandomAgent), Box::new(RandomAgent)]),
        ),
    ];
    println!(
        "{:<18} {:>16} {:>16}   ({ROLLOUTS} seeded rollouts)",
        "pair", "served < 50", "served < 400"
    );
    for (name, make) in &pairs {
        let (a, b) = (serve_rate(&env, make, 50), serve_rate(&env, make, 400));
        println!("{name:<18} {a:>16.3} {b:>16.3}");
    }
    Ok(())
}
