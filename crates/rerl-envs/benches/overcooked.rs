//! Simulator throughput: joint steps per second in cramped_room, with random and greedy chefs.
//! Before timing, prints the scripted agents' serve statistics over 100 seeded 50-step rollouts
//! (the label of the paper: a soup served within 50 timesteps).

use criterion::{criterion_group, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_envs::overcooked::{
    rollout, Action, GreedyAgent, Layout, NoisyGreedyAgent, Overcooked, RandomAgent, RolloutConfig,
};
use rerl_envs::Policy;

const CRAMPED_ROOM: [&str; 4] = ["XXPXX", "O  2O", "X1  X", "XDXSX"];
const STEPS: u64 = 1000;

fn bench(c: &mut Criterion) {
    let env = Overcooked::new(Layout::from_rows("cramped_room", &CRAMPED_ROOM).expect("layout"));
    let mut group = c.benchmark_group("overcooked");
    group.throughput(Throughput::Elements(STEPS));
    group.bench_function("step_random_joint_actions", |b| {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let actions: Vec<[Action; 2]> = (0..STEPS)
            .map(|_| {
                [
                    Action::ALL[rng.random_range(0..6)],
                    Action::ALL[rng.random_range(0..6)],
                ]
            })
            .collect();
        b.iter(|| {
            let mut state = env.initial_state();
            let mut events = 0;
            for &joint in &actions {
                events += env.step(&mut state, joint).len();
            }
            std::hint::black_box((state, events))
        })
    });
    group.bench_function("rollout_greedy_pair", |b| {
        let config = RolloutConfig {
            steps: STEPS as u32,
            ..RolloutConfig::default()
        };
        b.iter(|| std::hint::black_box(rollout(&env, [&mut GreedyAgent, &mut GreedyAgent], &config, 3)))
    });
    group.finish();
}

/// Makes one scripted chef.
type MakeChef = fn() -> Box<dyn Policy>;

fn serve_statistics(env: &Overcooked) {
    let config = RolloutConfig::default();
    let pairs: [(&str, MakeChef); 4] = [
        ("random", || Box::new(RandomAgent)),
        ("greedy", || Box::new(GreedyAgent)),
        ("noisy greedy eps 0.1", || Box::new(NoisyGreedyAgent::new(0.1))),
        ("noisy greedy eps 0.3", || Box::new(NoisyGreedyAgent::new(0.3))),
    ];
    println!("cramped_room, 100 rollouts of 50 steps (seeds 0..100), both chefs alike:");
    for (name, make) in pairs {
        let (mut a, mut b) = (make(), make());
        let runs: Vec<_> = (0..100)
            .map(|seed| rollout(env, [a.as_mut(), b.as_mut()], &config, seed))
            .collect();
        let served = runs.iter().filter(|r| r.label).count();
        let firsts: Vec<u32> = runs.iter().filter_map(|r| r.first_serve).collect();
        let first = match (firsts.iter().min(), firsts.iter().max()) {
            (Some(lo), Some(hi)) => {
                let mean = firsts.iter().map(|&t| f64::from(t)).sum::<f64>() / firsts.len() as f64;
                format!("first serve at t = {mean:.1} on average ({lo} to {hi})")
            }
            _ => "no serve".to_string(),
        };
        println!("  {name:<22} serve rate {served:>3}/100, {first}");
    }
}

criterion_group!(benches, bench);

fn main() {
    let env = Overcooked::new(Layout::from_rows("cramped_room", &CRAMPED_ROOM).expect("layout"));
    serve_statistics(&env);
    benches();
    Criterion::default().configure_from_args().final_summary();
}
