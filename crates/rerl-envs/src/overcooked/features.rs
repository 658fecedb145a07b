//! A fixed-length, layout-independent featurisation of a state from one chef's point of view, for
//! learned policies (the behaviour-cloned MLP of `rerl-baselines`).

use super::layout::{Direction, Pos, Tile};
use super::sim::{Item, Overcooked, OvercookedState};

/// Length of [`Overcooked::features`].
pub const FEATURE_LEN: usize = 68;

const TILES: [Tile; 6] = [
    Tile::Floor,
    Tile::Counter,
    Tile::Pot,
    Tile::OnionDispenser,
    Tile::DishDispenser,
    Tile::Serve,
];

fn one_hot(out: &mut Vec<f32>, n: usize, hot: usize) {
    out.extend((0..n).map(|i| f32::from(u8::from(i == hot))));
}

fn held_index(held: Option<Item>) -> usize {
    match held {
        None => 0,
        Some(Item::Onion) => 1,
        Some(Item::Dish) => 2,
        Some(Item::Soup) => 3,
    }
}

impl Overcooked {
    /// The state as chef `chef` (0 or 1) sees it, [`FEATURE_LEN`] numbers:
    ///
    /// - own facing (4, one-hot N S E W) and held item (4: none, onion, dish, soup);
    /// - partner's facing (4), held item (4), offset from self (dx / width, dy / height);
    /// - the faced tile (6: floor, counter, pot, onion, dish, serve), whether the partner stands
    ///   there (1), the item on it if a counter (4);
    /// - for the nearest (Manhattan) onion dispenser, dish dispenser, serving window, counter
    ///   with an onion, with a dish, with a soup, and empty counter: offset (2) and present (1);
    /// - for the two pots nearest to the chef: present, onions / 3, ticks / cook time, ready,
    ///   offset (2);
    /// - own position (x / width, y / height) and, per direction N S E W, whether that
    ///   neighbour is not floor (4).
    ///
    /// `chef` values other than 0 are read as 1.
    pub fn features(&self, state: &OvercookedState, chef: usize) -> Vec<f32> {
        let layout = self.layout();
        let chef = chef.min(1);
        let me = state.chefs[chef];
        let other = state.chefs[1 - chef];
        let (w, h) = (layout.width() as f32, layout.height() as f32);
        let offset = |p: Pos| [(p.x - me.pos.x) as f32 / w, (p.y - me.pos.y) as f32 / h];
        let mut f = Vec::with_capacity(FEATURE_LEN);
        one_hot(&mut f, 4, me.facing.index());
        one_hot(&mut f, 4, held_index(me.held));
        one_hot(&mut f, 4, other.facing.index());
        one_hot(&mut f, 4, held_index(other.held));
        f.extend(offset(other.pos));
        let faced = me.faced();
        let tile = layout.tile(faced).unwrap_or(Tile::Counter);
        one_hot(&mut f, 6, TILES.iter().position(|&t| t == tile).unwrap_or(1));
        f.push(f32::from(u8::from(other.pos == faced)));
        one_hot(&mut f, 4, held_index(state.counter(layout, faced)));
        let dist = |p: Pos| (p.x - me.pos.x).abs() + (p.y - me.pos.y).abs();
        let counters = layout.positions_of(Tile::Counter);
        let with = |item: Option<Item>| -> Vec<Pos> {
            counters
                .iter()
                .copied()
                .filter(|&p| state.counter(layout, p) == item)
                .collect()
        };
        let groups = [
            layout.positions_of(Tile::OnionDispenser),
            layout.positions_of(Tile::DishDispenser),
            layout.positions_of(Tile::Serve),
            with(Some(Item::Onion)),
            with(Some(Item::Dish)),
            with(Some(Item::Soup)),
            with(None),
        ];
        for group in &groups {
            match group.iter().copied().min_by_key(|&p| (dist(p), p)) {
                Some(p) => {
                    f.extend(offset(p));
                    f.push(1.0);
                }
                None => f.extend([0.0, 0.0, 0.0]),
            }
        }
        let mut pots: Vec<usize> = (0..layout.pots().len()).collect();
        pots.sort_by_key(|&i| (dist(layout.pots()[i]), i));
        for k in 0..2 {
            match pots.get(k) {
                Some(&i) => {
                    let pot = state.pots[i];
                    f.push(1.0);
                    f.push(f32::from(pot.onions) / 3.0);
                    f.push(pot.ticks.unwrap_or(0) as f32 / self.cook_time() as f32);
                    f.push(f32::from(u8::from(pot.is_ready(self.cook_time()))));
                    f.extend(offset(layout.pots()[i]));
                }
                None => f.extend([0.0; 6]),
            }
        }
        f.push(me.pos.x as f32 / w);
        f.push(me.pos.y as f32 / h);
        for d in Direction::ALL {
            f.push(f32::from(u8::from(!layout.is_floor(me.pos.step(d)))));
        }
        debug_assert_eq!(f.len(), FEATURE_LEN);
        f
    }
}
