//! The Overcooked simulator: layouts, movement and collisions, cooking, events, agents.

use proptest::prelude::*;
use rerl_envs::overcooked::{
    rollout, Action, Direction, EventKind, GreedyAgent, Item, Layout, NoisyGreedyAgent, Overcooked,
    OvercookedState, Pos, RandomAgent, Tile, FEATURE_LEN,
};
use rerl_envs::EnvError;

mod common;
use common::{data_dir, recorded, steps, CRAMPED_ROOM};

/// cramped_room, as in Overcooked-AI's `cramped_room.layout` (copied as the file writes it).
const CRAMPED_ROOM_FILE: &str = r#"{
    "grid":  """XXPXX
                O  2O
                X1  X
                XDXSX""",
    "start_bonus_orders": [],
    "start_all_orders" : [
        { "ingredients" : ["onion", "onion", "onion"]}
    ],
    "rew_shaping_params": None
}"#;

fn cramped() -> Overcooked {
    Overcooked::new(Layout::parse("cramped_room", CRAMPED_ROOM_FILE).expect("cramped_room parses"))
}

use Action::{East as E, Interact as I, North as N, South as S, Stay as Z, West as W};

#[test]
fn parses_the_layout_file_format() {
    let env = cramped();
    let l = env.layout();
    assert_eq!((l.width(), l.height()), (5, 4));
    assert_eq!(l.starts(), [Pos::new(1, 2), Pos::new(3, 1)]);
    assert_eq!(l.pots(), &[Pos::new(2, 0)]);
    assert_eq!(
        l.positions_of(Tile::OnionDispenser),
        vec![Pos::new(0, 1), Pos::new(4, 1)]
    );
    assert_eq!(l.positions_of(Tile::DishDispenser), vec![Pos::new(1, 3)]);
    assert_eq!(l.positions_of(Tile::Serve), vec![Pos::new(3, 3)]);
    assert_eq!(l.rows(), CRAMPED_ROOM);
    assert_eq!(
        Layout::from_rows("cramped_room", &CRAMPED_ROOM).expect("rows"),
        *l
    );
}

#[test]
fn rejects_bad_layouts_naming_the_row() {
    // (rows, the line the error names): a short row, an unknown tile, no second chef, a tomato
    // dispenser, an open border.
    let bad: [(&[&str], usize); 5] = [
        (&["XXPXX", "O 2O", "X1  X"], 2),
        (&["XXPXX", "O  2O", "X1 QX", "XXXXX"], 3),
        (&["XXPXX", "O   O", "X1  X", "XXXXX"], 0),
        (&["XXPXX", "T  2O", "X1  X", "XXXXX"], 2),
        (&["XXPXX", "   2O", "X1  X", "XXXXX"], 2),
    ];
    for (rows, line) in bad {
        let err = Layout::from_rows("bad", rows).expect_err("must fail");
        assert!(
            matches!(err, EnvError::BadLayout { line: l, .. } if l == line),
            "{rows:?}: {err:?}"
        );
    }
    assert!(Layout::parse("bad", "{\"grid\": \"\"\"XXX").is_err());
}

#[test]
fn reads_every_onion_layout_of_the_shared_data() {
    let Some(dir) = data_dir("RERL_DATA", "the Overcooked-AI layout files") else {
        return;
    };
    let dir = dir.join("overcooked/layouts");
    let mut parsed = 0;
    for entry in std::fs::read_dir(&dir).expect("layout folder") {
        let path = entry.expect("entry").path();
        let text = std::fs::read_to_string(&path).expect("read");
        // Tomato kitchens, one-chef test kitchens and three-chef kitchens are out of scope.
        let grid = text.split("\"\"\"").nth(1).unwrap_or("");
        match Layout::load(&path) {
            Ok(_) => parsed += 1,
            Err(e) => assert!(
                grid.contains('T') || !grid.contains('2') || grid.contains('3'),
                "{}: {e}",
                path.display()
            ),
        }
    }
    assert!(parsed >= 20, "{parsed} layouts parsed");
}

fn run(env: &Overcooked, state: &mut OvercookedState, script: &[[Action; 2]]) -> Vec<(u32, usize, char)> {
    let mut events = Vec::new();
    for &joint in script {
        events.extend(
            env.step(state, joint)
                .into_iter()
                .map(|e| (e.t, e.chef, e.kind.symbol())),
        );
        env.validate(state).expect("valid state");
    }
    events
}

#[test]
fn moving_into_a_non_floor_cell_only_turns() {
    let env = cramped();
    let mut s = env.initial_state();
    run(&env, &mut s, &[[W, E]]);
    assert_eq!(
        (s.chefs[0].pos, s.chefs[0].facing),
        (Pos::new(1, 2), Direction::West)
    );
    assert_eq!(
        (s.chefs[1].pos, s.chefs[1].facing),
        (Pos::new(3, 1), Direction::East)
    );
}

#[test]
fn chefs_entering_one_cell_both_stay_but_turn() {
    let env = cramped();
    let mut s = env.initial_state();
    run(&env, &mut s, &[[N, W]]); // chef 1 -> (1,1), chef 2 -> (2,1)
    assert_eq!([s.chefs[0].pos, s.chefs[1].pos], [Pos::new(1, 1), Pos::new(2, 1)]);
    run(&env, &mut s, &[[S, S]]); // (1,2) and (2,2): no conflict
    run(&env, &mut s, &[[E, Z]]); // chef 1 into chef 2's cell while it stays: both stay
    assert_eq!([s.chefs[0].pos, s.chefs[1].pos], [Pos::new(1, 2), Pos::new(2, 2)]);
    assert_eq!(s.chefs[0].facing, Direction::East);
    run(&env, &mut s, &[[N, N]]); // (1,1), (2,1)
    run(&env, &mut s, &[[S, W]]); // chef 1 -> (1,2), chef 2 -> (1,1): fine, it was vacated
    assert_eq!([s.chefs[0].pos, s.chefs[1].pos], [Pos::new(1, 2), Pos::new(1, 1)]);
    run(&env, &mut s, &[[E, S]]); // (2,2) and (1,2): chef 2 enters the vacated cell
    assert_eq!([s.chefs[0].pos, s.chefs[1].pos], [Pos::new(2, 2), Pos::new(1, 2)]);
    run(&env, &mut s, &[[W, E]]); // swap: both stay, both turn
    assert_eq!([s.chefs[0].pos, s.chefs[1].pos], [Pos::new(2, 2), Pos::new(1, 2)]);
    assert_eq!(
        [s.chefs[0].facing, s.chefs[1].facing],
        [Direction::West, Direction::East]
    );
    run(&env, &mut s, &[[N, N]]); // (2,1), (1,1)
    run(&env, &mut s, &[[W, Z]]); // into (1,1) held by a staying chef: both stay
    assert_eq!([s.chefs[0].pos, s.chefs[1].pos], [Pos::new(2, 1), Pos::new(1, 1)]);
    run(&env, &mut s, &[[E, E]]); // chef 1 to (3,1), chef 2 follows into (2,1)
    assert_eq!([s.chefs[0].pos, s.chefs[1].pos], [Pos::new(3, 1), Pos::new(2, 1)]);
}

/// One chef cooks and serves a soup alone; chef 2 stays put on its start cell (3, 1).
fn solo_script() -> Vec<[Action; 2]> {
    let mut a = vec![N, W, I, E, N, I, W, I, E, N, I, W, I, E, N, I]; // t 0..=15: 3 onions in
    a.extend([W, S, I, N, E, N]); // t 16..=21: dish, back facing the pot
    a.extend([I; 14]); // t 22..=35: the soup is ready at t 35 (20 ticks after t 15)
    a.extend([S, E, S, I]); // t 36..=39: serve
    a.into_iter().map(|x| [x, Z]).collect()
}

#[test]
fn a_scripted_solo_soup_gives_the_expected_events() {
    let env = cramped();
    let mut s = env.initial_state();
    let events = run(&env, &mut s, &solo_script());
    let expect: Vec<(u32, usize, char)> = [
        (2, 'O'),
        (5, 'P'),
        (7, 'O'),
        (10, 'P'),
        (12, 'O'),
        (15, 'P'),
        (18, 'D'),
        (35, 'P'),
        (39, 'S'),
    ]
    .into_iter()
    .map(|(t, c)| (t, 0, c))
    .collect();
    assert_eq!(events, expect);
    assert_eq!(s.served, 1);
    assert_eq!(s.chefs[0].held, None);
    assert_eq!(s.timestep, 40);
}

#[test]
fn a_full_pot_cooks_for_exactly_twenty_ticks() {
    let env = cramped();
    let mut s = env.initial_state();
    run(&env, &mut s, &solo_script()[..16]);
    assert_eq!((s.pots[0].onions, s.pots[0].ticks), (3, Some(1)));
    // A fourth onion does not fit.
    let mut extra = s.clone();
    extra.chefs[0].held = Some(Item::Onion);
    assert!(run(&env, &mut extra, &[[I, Z]]).is_empty());
    assert_eq!(extra.chefs[0].held, Some(Item::Onion));
    run(&env, &mut s, &solo_script()[16..34]); // up to t = 34
    assert_eq!(s.pots[0].ticks, Some(19));
    assert!(!s.pots[0].is_ready(env.cook_time()));
    assert_eq!(s.chefs[0].held, Some(Item::Dish));
    assert!(run(&env, &mut s, &[[I, Z]]).is_empty()); // t = 34: not ready yet
    assert!(s.pots[0].is_ready(env.cook_time()));
    assert_eq!(run(&env, &mut s, &[[I, Z]]), vec![(35, 0, 'P')]);
    assert_eq!(s.chefs[0].held, Some(Item::Soup));
    assert_eq!((s.pots[0].onions, s.pots[0].ticks), (0, None));
}

#[test]
fn counters_hold_one_item_and_events_are_x() {
    let env = cramped();
    let mut s = env.initial_state();
    // Chef 2 at (3,1): take an onion east, put it on the counter (4,2)? (4,2) is X: face it from (3,2).
    let events = run(
        &env,
        &mut s,
        &[[Z, E], [Z, I], [Z, S], [Z, E], [Z, I], [Z, I], [Z, I]],
    );
    assert_eq!(events, vec![(1, 1, 'O'), (4, 1, 'X'), (5, 1, 'X'), (6, 1, 'X')]);
    assert_eq!(s.counter(env.layout(), Pos::new(4, 2)), Some(Item::Onion));
    assert_eq!(s.chefs[1].held, None);
}

#[test]
fn the_greedy_pair_serves_in_cramped_room_within_fifty_steps() {
    let env = cramped();
    let config = steps(200);
    for seed in 0..10 {
        let r = rollout(&env, [&mut GreedyAgent, &mut GreedyAgent], &config, seed);
        let first = r.first_serve.expect("serves");
        assert!((30..=40).contains(&first), "seed {seed}: first serve at {first}");
        assert!(r.label);
        assert!(
            r.last.served >= 4,
            "seed {seed}: only {} soups in 200 steps",
            r.last.served
        );
        assert!(r.string(false).starts_with("OOP"), "{}", r.string(false));
    }
}

#[test]
fn the_greedy_pair_keeps_serving_in_a_ring_kitchen() {
    // coordination_ring of Overcooked-AI: the chefs must pass each other around the centre.
    let layout = Layout::from_rows(
        "coordination_ring",
        &["XXXPX", "X 1 P", "D2X X", "O   X", "XOSXX"],
    )
    .expect("ring");
    let env = Overcooked::new(layout);
    let config = steps(300);
    for seed in 0..5 {
        let r = rollout(&env, [&mut GreedyAgent, &mut GreedyAgent], &config, seed);
        assert!(
            r.last.served >= 5,
            "seed {seed}: {} soups in 300 steps: {}",
            r.last.served,
            r.string(true)
        );
    }
}

#[test]
fn the_greedy_pair_hands_items_over_in_a_split_kitchen() {
    // forced_coordination of Overcooked-AI: onions and dishes on the left, pots and the serving
    // window on the right, a wall of counters between the chefs.
    let rows = ["XXXPX", "O X1P", "O2X X", "D X X", "XXXSX"];
    let env = Overcooked::new(Layout::from_rows("forced_coordination", &rows).expect("layout"));
    let config = steps(200);
    let r = rollout(&env, [&mut GreedyAgent, &mut GreedyAgent], &config, 0);
    assert!(
        r.last.served >= 3,
        "{} soups in 200 steps: {}",
        r.last.served,
        r.string(true)
    );
    assert!(r.string(true).contains('X'), "items cross the counters");
    // Chef 1 (right) never touches a dispenser; chef 2 (left) never a pot or the window.
    assert!(r.events.iter().all(|e| match e.chef {
        0 => !matches!(e.kind, EventKind::Onion | EventKind::Dish),
        _ => !matches!(e.kind, EventKind::Pot | EventKind::Serve),
    }));
}

#[test]
fn rollouts_are_reproducible_and_labelled_by_the_first_serve() {
    let env = cramped();
    let config = steps(80);
    let a = rollout(
        &env,
        [&mut NoisyGreedyAgent::new(0.3), &mut RandomAgent],
        &config,
        11,
    );
    let b = rollout(
        &env,
        [&mut NoisyGreedyAgent::new(0.3), &mut RandomAgent],
        &config,
        11,
    );
    assert_eq!(a, b);
    assert_eq!(a.label, a.first_serve.is_some_and(|t| t < 50));
    assert!(a
        .events
        .windows(2)
        .all(|w| (w[0].t, w[0].chef) < (w[1].t, w[1].chef)));
    assert!(!a.string(false).contains('X'));
}

#[test]
fn features_have_a_fixed_length() {
    let env = cramped();
    let r = rollout(&env, [&mut GreedyAgent, &mut RandomAgent], &recorded(60), 5);
    for (s, _) in &r.steps {
        for chef in 0..2 {
            let f = env.features(s, chef);
            assert_eq!(f.len(), FEATURE_LEN);
            assert!(f.iter().all(|x| x.is_finite()));
        }
    }
    let s = env.initial_state();
    assert_ne!(env.features(&s, 0), env.features(&s, 1));
}

/// Every onion and dish ever taken from a dispenser is somewhere: held, on a counter, in a pot,
/// or in a soup (held, on a counter, or served).
fn conserved(
    env: &Overcooked,
    s: &OvercookedState,
    onions_taken: usize,
    dishes_taken: usize,
) -> Result<(), String> {
    let items = s
        .chefs
        .iter()
        .filter_map(|c| c.held)
        .chain(s.counters.iter().filter_map(|c| *c));
    let (mut onions, mut dishes, mut soups) = (0, 0, s.served as usize);
    for item in items {
        match item {
            Item::Onion => onions += 1,
            Item::Dish => dishes += 1,
            Item::Soup => soups += 1,
        }
    }
    let in_pots: usize = s.pots.iter().map(|p| usize::from(p.onions)).sum();
    env.validate(s)?;
    if onions + in_pots + 3 * soups != onions_taken {
        return Err(format!(
            "{onions} + {in_pots} + 3 x {soups} onions, {onions_taken} taken"
        ));
    }
    if dishes + soups != dishes_taken {
        return Err(format!("{dishes} dishes + {soups} soups, {dishes_taken} taken"));
    }
    Ok(())
}

proptest! {
    #[test]
    fn random_joint_actions_keep_states_valid_and_objects_conserved(
        actions in proptest::collection::vec((0usize..6, 0usize..6), 1..400),
        greedy_mix in any::<bool>(),
    ) {
        let env = cramped();
        let mut s = env.initial_state();
        let (mut onions, mut dishes) = (0, 0);
        for (k, (a, b)) in actions.into_iter().enumerate() {
            // Half the cases steer chef 1 greedily every other step, to reach cooking and serving.
            let a = if greedy_mix && k % 2 == 0 {
                use rand::SeedableRng;
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(k as u64);
                let turn = rerl_envs::Turn { env: &env, state: &s, chef: 0 };
                rerl_envs::Policy::act(&mut GreedyAgent, turn, &mut rng)
            } else {
                Action::ALL[a]
            };
            for e in env.step(&mut s, [a, Action::ALL[b]]) {
                match e.kind {
                    EventKind::Onion => onions += 1,
                    EventKind::Dish => dishes += 1,
                    _ => {}
                }
            }
            prop_assert!(conserved(&env, &s, onions, dishes).is_ok(), "{:?}", conserved(&env, &s, onions, dishes));
        }
    }
}
