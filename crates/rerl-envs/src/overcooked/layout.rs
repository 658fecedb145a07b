//! Kitchen layouts: the terrain grid and the chefs' start cells.

use std::path::Path;

use crate::EnvError;

/// A grid position `(x, y)`, `y` growing downwards (the Overcooked-AI convention).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub struct Pos {
    /// Column.
    pub x: i32,
    /// Row.
    pub y: i32,
}

impl Pos {
    /// The position `(x, y)`.
    pub const fn new(x: i32, y: i32) -> Pos {
        Pos { x, y }
    }

    /// The neighbouring position one step in `dir`.
    pub fn step(self, dir: Direction) -> Pos {
        let (dx, dy) = dir.delta();
        Pos::new(self.x + dx, self.y + dy)
    }
}

/// The four directions a chef can face, in the order of `overcooked_ai_py`'s `Direction`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Direction {
    /// Up, `(0, -1)`.
    North,
    /// Down, `(0, 1)`.
    South,
    /// Right, `(1, 0)`.
    East,
    /// Left, `(-1, 0)`.
    West,
}

impl Direction {
    /// All four, in index order.
    pub const ALL: [Direction; 4] = [
        Direction::North,
        Direction::South,
        Direction::East,
        Direction::West,
    ];

    /// The unit vector `(dx, dy)`.
    pub const fn delta(self) -> (i32, i32) {
        match self {
            Direction::North => (0, -1),
            Direction::South => (0, 1),
            Direction::East => (1, 0),
            Direction::West => (-1, 0),
        }
    }

    /// The direction of a unit vector, if it is one.
    pub fn from_delta(dx: i32, dy: i32) -> Option<Direction> {
        Direction::ALL.into_iter().find(|d| d.delta() == (dx, dy))
    }

    /// Index 0..4 in [`Direction::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One terrain cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Tile {
    /// Walkable floor (`' '`, and the start cells `1`, `2`).
    Floor,
    /// Counter `X`: holds at most one item.
    Counter,
    /// Pot `P`.
    Pot,
    /// Onion dispenser `O`.
    OnionDispenser,
    /// Dish dispenser `D`.
    DishDispenser,
    /// Serving window `S`.
    Serve,
}

impl Tile {
    /// The layout character (`' '` for floor).
    pub fn symbol(self) -> char {
        match self {
            Tile::Floor => ' ',
            Tile::Counter => 'X',
            Tile::Pot => 'P',
            Tile::OnionDispenser => 'O',
            Tile::DishDispenser => 'D',
            Tile::Serve => 'S',
        }
    }
}

/// A kitchen: a rectangular terrain grid, its pots in reading order, and two start cells.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    name: String,
    width: i32,
    height: i32,
    tiles: Vec<Tile>,
    pots: Vec<Pos>,
    starts: [Pos; 2],
}

impl Layout {
    /// Builds a layout from its rows (as in the `grid` field of an Overcooked-AI `.layout` file,
    /// one string per row). Each row is trimmed of surrounding whitespace first, as
    /// `overcooked_ai_py` does; the rows must then have equal lengths.
    ///
    /// Tomato dispensers (`T`) are rejected: this simulator knows onion soups only.
    pub fn from_rows<S: AsRef<str>>(name: &str, rows: &[S]) -> Result<Layout, EnvError> {
        let bad = |line: usize, reason: String| EnvError::BadLayout {
            name: name.to_string(),
            line,
            reason,
        };
        let rows: Vec<&str> = rows
            .iter()
            .map(|r| r.as_ref().trim())
            .filter(|r| !r.is_empty())
            .collect();
        if rows.is_empty() {
            return Err(bad(0, "empty grid".into()));
        }
        let width = rows[0].chars().count();
        let mut tiles = Vec::with_capacity(width * rows.len());
        let mut pots = Vec::new();
        let mut starts = [None, None];
        for (y, row) in rows.iter().enumerate() {
            if row.chars().count() != width {
                return Err(bad(
                    y + 1,
                    format!("row {row:?} has {} cells, row 1 has {width}", row.chars().count()),
                ));
            }
            for (x, c) in row.chars().enumerate() {
                let pos = Pos::new(x as i32, y as i32);
                let tile = match c {
                    ' ' => Tile::Floor,
                    '1' | '2' => {
                        let chef = if c == '1' { 0 } else { 1 };
                        if starts[chef].replace(pos).is_some() {
                            return Err(bad(y + 1, format!("start cell {c} appears twice")));
                        }
                        Tile::Floor
                    }
                    'X' => Tile::Counter,
                    'P' => {
                        pots.push(pos);
                        Tile::Pot
                    }
                    'O' => Tile::OnionDispenser,
                    'D' => Tile::DishDispenser,
                    'S' => Tile::Serve,
                    'T' => {
                        return Err(bad(
                            y + 1,
                            "tomato dispenser T: only onion layouts are supported".into(),
                        ))
                    }
                    other => return Err(bad(y + 1, format!("unknown cell {other:?}"))),
                };
                tiles.push(tile);
            }
        }
        let [Some(s1), Some(s2)] = starts else {
            return Err(bad(0, "the grid needs both start cells 1 and 2".into()));
        };
        let layout = Layout {
            name: name.to_string(),
            width: width as i32,
            height: rows.len() as i32,
            tiles,
            pots,
            starts: [s1, s2],
        };
        // A chef on the border could walk off the grid; the original layouts are walled.
        for y in 0..layout.height {
            for x in 0..layout.width {
                let p = Pos::new(x, y);
                let border = x == 0 || y == 0 || x == layout.width - 1 || y == layout.height - 1;
                if border && layout.tile(p) == Some(Tile::Floor) {
                    return Err(bad(
                        y as usize + 1,
                        format!("floor cell ({x}, {y}) on the border"),
                    ));
                }
            }
        }
        Ok(layout)
    }

    /// Parses the text of an Overcooked-AI `.layout` file (a Python dict literal whose `"grid"`
    /// entry is a triple-quoted string), or, when the text has no `"grid"` key, the bare rows.
    pub fn parse(name: &str, text: &str) -> Result<Layout, EnvError> {
        let bad = |reason: &str| EnvError::BadLayout {
            name: name.to_string(),
            line: 0,
            reason: reason.into(),
        };
        let Some(key) = text.find("\"grid\"") else {
            return Layout::from_rows(name, &text.lines().collect::<Vec<_>>());
        };
        let rest = &text[key..];
        let open = rest
            .find("\"\"\"")
            .ok_or_else(|| bad("\"grid\" has no triple-quoted string"))?;
        let body = &rest[open + 3..];
        let close = body
            .find("\"\"\"")
            .ok_or_else(|| bad("unterminated triple-quoted grid"))?;
        Layout::from_rows(name, &body[..close].lines().collect::<Vec<_>>())
    }

    /// Reads and parses a `.layout` file; the layout is named after the file stem.
    pub fn load(path: &Path) -> Result<Layout, EnvError> {
        let text = std::fs::read_to_string(path).map_err(|e| EnvError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Layout::parse(&name, &text)
    }

    /// The layout's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of columns.
    pub fn width(&self) -> i32 {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> i32 {
        self.height
    }

    /// The tile at `pos`, `None` outside the grid.
    pub fn tile(&self, pos: Pos) -> Option<Tile> {
        self.index(pos).map(|i| self.tiles[i])
    }

    /// Whether a chef may stand on `pos`.
    pub fn is_floor(&self, pos: Pos) -> bool {
        self.tile(pos) == Some(Tile::Floor)
    }

    /// Row-major cell index of `pos`, `None` outside the grid.
    pub fn index(&self, pos: Pos) -> Option<usize> {
        (pos.x >= 0 && pos.y >= 0 && pos.x < self.width && pos.y < self.height)
            .then(|| (pos.y * self.width + pos.x) as usize)
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.tiles.len()
    }

    /// The position of row-major cell `index`.
    pub fn pos_of(&self, index: usize) -> Pos {
        Pos::new(index as i32 % self.width, index as i32 / self.width)
    }

    /// The pots, in reading order (row by row, left to right).
    pub fn pots(&self) -> &[Pos] {
        &self.pots
    }

    /// Which pot stands at `pos`.
    pub fn pot_index(&self, pos: Pos) -> Option<usize> {
        self.pots.iter().position(|&p| p == pos)
    }

    /// The start cells of chef 1 and chef 2 (indices 0 and 1).
    pub fn starts(&self) -> [Pos; 2] {
        self.starts
    }

    /// Every position holding `tile`, in reading order.
    pub fn positions_of(&self, tile: Tile) -> Vec<Pos> {
        (0..self.tiles.len())
            .filter(|&i| self.tiles[i] == tile)
            .map(|i| self.pos_of(i))
            .collect()
    }

    /// The rows as layout characters (floor as `' '`, start cells as `1` and `2`).
    pub fn rows(&self) -> Vec<String> {
        (0..self.height)
            .map(|y| {
                (0..self.width)
                    .map(|x| {
                        let p = Pos::new(x, y);
                        match self.starts.iter().position(|&s| s == p) {
                            Some(0) => '1',
                            Some(_) => '2',
                            None => self.tiles[self.index(p).unwrap_or(0)].symbol(),
                        }
                    })
                    .collect()
            })
            .collect()
    }
}
