//! Seeded environments, their trajectory lists and demonstrations, pinned: the committed
//! experiment records under `experiments/records/` were computed from exactly these, so the
//! default world options must keep giving them bit for bit.
//!
//! Provenance: the pinned values are what `world_pin` and `demo_pin` returned on commit b18dc6a
//! (printed by a test of commit dfbf623 that looped over the seeds below and `DEMO_CASES`), before
//! the world options existed.

use rerl_envs::{
    sample_demos, sample_demos_with, DemoOptions, GridWorld, Task, World, WorldKind, WorldOptions,
};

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

/// `(number of trajectories, hash of the trajectory list, hash of the layout)`.
type WorldPin = (usize, u64, u64);

/// The [`WorldPin`] of the environment of `seed` in world `kind`.
fn world_pin(kind: WorldKind, seed: u64) -> WorldPin {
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

const DEMO_CASES: [(&str, usize, u64); 6] = [
    ("c1", 2, 0),
    ("c5", 10, 3),
    ("n3", 5, 11),
    ("f2", 3, 5),
    ("f4", 10, 1),
    ("f5", 1, 99),
];

#[test]
fn default_worlds_keep_their_trajectory_lists() {
    #[rustfmt::skip]
    let pins: [(WorldKind, u64, WorldPin); 8] = [
        (WorldKind::Crafting,   0,     (7364, 11022357817306113645, 16225827893221140918)),
        (WorldKind::Crafting,   1,     (1840, 6570041419104416288,  5617449826517339478)),
        (WorldKind::Crafting,   7,     (170,  8927686852453420280,  14643478066968329906)),
        (WorldKind::Crafting,   12345, (522,  17628933470721573991, 4889186797575512327)),
        (WorldKind::Collection, 0,     (63,   15980118179242492313, 14610965918849566835)),
        (WorldKind::Collection, 1,     (325,  6347581942657028296,  13142785661636787242)),
        (WorldKind::Collection, 7,     (19,   9209628493539646724,  4570735108401544181)),
        (WorldKind::Collection, 12345, (89,   8400499606540871405,  10721679243902069513)),
    ];
    for (kind, seed, pin) in pins {
        assert_eq!(world_pin(kind, seed), pin, "{kind} seed {seed}");
        let options = WorldOptions::default();
        let with = World::sample_with(kind, seed, &options).expect("sampling works");
        assert_eq!(with, World::sample(kind, seed).expect("sampling works"));
    }
}

#[test]
fn default_demonstrations_stay_the_same() {
    let pins: [(u64, usize, u64); 6] = [
        (13080132717333068652, 1, 10637035072632770749),
        (11491721373609159005, 1, 2469247770862321596),
        (6579269898853536024, 1, 14405897559331055862),
        (3712401772566903643, 1, 13169394383627570953),
        (7424550030962593201, 1, 1513368925802004365),
        (11809936729537375456, 1, 5113602878625392828),
    ];
    for ((task, n, seed), pin) in DEMO_CASES.into_iter().zip(pins) {
        assert_eq!(demo_pin(task, n, seed), pin, "{task}, N = {n}, seed {seed}");
        let task = Task::get(task).expect("task");
        assert_eq!(
            sample_demos_with(task, n, seed, &DemoOptions::default()).expect("demos"),
            sample_demos(task, n, seed).expect("demos")
        );
    }
}
