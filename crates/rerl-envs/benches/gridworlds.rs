//! Gridworld costs: enumerating trajectories, planning routes, sampling B.4 demonstrations.

use criterion::{criterion_group, criterion_main, Criterion};
use rerl_envs::{sample_demos, Collection, Crafting, GridWorld, Task};

fn bench(c: &mut Criterion) {
    let small = Crafting::with_counts(1, 1, 1, 0).expect("layout");
    let large = Crafting::with_counts(2, 2, 2, 0).expect("layout");
    let distinct = Collection::with_objects(&["00B", "01B", "10C", "11B", "11C"], 0).expect("layout");

    let mut group = c.benchmark_group("trajectories");
    group.bench_function("crafting_1_1_1", |b| b.iter(|| small.trajectories()));
    group.bench_function("crafting_2_2_2", |b| b.iter(|| large.trajectories()));
    group.bench_function("collection_5_distinct", |b| b.iter(|| distinct.trajectories()));
    group.finish();

    let mut group = c.benchmark_group("route");
    let longest = large.trajectories().pop().expect("non-empty");
    group.bench_function("crafting_2_2_2_longest", |b| {
        b.iter(|| large.route(&longest).expect("feasible"))
    });
    let longest = distinct.trajectories().pop().expect("non-empty");
    group.bench_function("collection_5_distinct_longest", |b| {
        b.iter(|| distinct.route(&longest).expect("feasible"))
    });
    group.finish();

    let c5 = Task::get("c5").expect("task");
    c.bench_function("sample_demos_c5_n5", |b| {
        b.iter(|| sample_demos(c5, 5, 1).expect("demos"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
