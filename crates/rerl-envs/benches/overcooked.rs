//! Simulator throughput: joint steps per second in cramped_room, with random and greedy chefs.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_envs::overcooked::{rollout, Action, GreedyAgent, Layout, Overcooked, RolloutConfig};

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

criterion_group!(benches, bench);
criterion_main!(benches);
