//! Seeded environments, their trajectory lists and demonstrations, pinned: the committed
//! experiment records under `experiments/records/` were computed from exactly these, so the
//! default world options must keep giving them bit for bit.
//!
//! Provenance: the pinned values were printed by this file's `print_pins` (run with
//! `cargo test -p rerl-envs --test pinned_worlds -- --nocapture print_pins`) on commit b18dc6a,
//! before the world options existed.

use rerl_envs::{sample_demos, GridWorld, Task, World, WorldKind};

/// 64-bit FNV-1a over the strings, each followed by a newline: a fixed hash, unlike `std`'s.
fn fnv(strings: impl IntoIterator<Item = String>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for s in strings {
        for b in s.bytes().chain([b'\n']) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// The layout as text: `code@x,y` per object, then the agent's pose.
fn layout(world: &World) -> Vec<String> {
    let grid = world.grid();
    let mut out: Vec<String> = grid
        .objects()
        .iter()
        .map(|o| format!("{}@{},{}", o.kind.code(), o.pos.x, o.pos.y))
        .collect();
    let a = grid.agent();
    out.push(format!("agent@{},{},{:?}", a.pos.x, a.pos.y, a.dir));
    out
}

/// `(kind, seed, number of trajectories, hash of the trajectory list, hash of the layout)`.
fn world_pin(kind: WorldKind, seed: u64) -> (usize, u64, u64) {
    let world = World::sample(kind, seed).expect("sampling works");
    let t = world.trajectories();
    (t.len(), fnv(t), fnv(layout(&world)))
}

/// `(env seed, tries, hash of the demonstrations in order, labels included)`.
fn demo_pin(task: &str, n: usize, seed: u64) -> (u64, usize, u64) {
    let demos = sample_demos(Task::get(task).expect("task"), n, seed).expect("demos");
    let lines = demos
        .demos
        .iter()
        .map(|d| format!("{}{}", if d.positive { '+' } else { '-' }, d.trajectory));
    (demos.env_seed, demos.tries, fnv(lines))
}

const WORLD_SEEDS: [u64; 4] = [0, 1, 7, 12345];
const DEMO_CASES: [(&str, usize, u64); 6] = [
    ("c1", 2, 0),
    ("c5", 10, 3),
    ("n3", 5, 11),
    ("f2", 3, 5),
    ("f4", 10, 1),
    ("f5", 1, 99),
];

#[test]
fn print_pins() {
    for kind in [WorldKind::Crafting, WorldKind::Collection] {
        for seed in WORLD_SEEDS {
            println!("({kind:?}, {seed}) => {:?}", world_pin(kind, seed));
        }
    }
    for (task, n, seed) in DEMO_CASES {
        println!("({task:?}, {n}, {seed}) => {:?}", demo_pin(task, n, seed));
    }
}
