//! PNG pictures of a grid and a route, drawn with plotters (the cargo feature `render`).

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::EnvError;
use crate::grid::{Action, Features, Grid, ObjectKind, Position, SIZE};
use crate::plan::Route;

/// Pixels per cell in PNG output.
pub const CELL_PX: u32 = 48;

/// Height in pixels of the title strip above the grid.
const TITLE_PX: u32 = 32;

/// Image size in pixels `(width, height)` of [`png`] and [`rgb`].
pub fn image_size() -> (u32, u32) {
    (SIZE as u32 * CELL_PX, SIZE as u32 * CELL_PX + TITLE_PX)
}

/// Draws the grid (and route) into an RGB buffer of [`image_size`], row-major, 3 bytes a pixel.
pub fn rgb(grid: &Grid, route: Option<&Route>, title: &str) -> Result<Vec<u8>, EnvError> {
    let (w, h) = image_size();
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&area, grid, route, title).map_err(|reason| EnvError::Io {
            path: "(memory)".into(),
            reason,
        })?;
        area.present().map_err(|e| EnvError::Io {
            path: "(memory)".into(),
            reason: e.to_string(),
        })?;
    }
    Ok(buf)
}

/// Writes the picture as a PNG file.
pub fn png(grid: &Grid, route: Option<&Route>, title: &str, path: &Path) -> Result<(), EnvError> {
    let io = |reason: String| EnvError::Io {
        path: path.display().to_string(),
        reason,
    };
    let area = BitMapBackend::new(path, image_size()).into_drawing_area();
    draw(&area, grid, route, title).map_err(io)?;
    area.present().map_err(|e| io(e.to_string()))
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // DejaVu Sans is embedded in the `dejavu` crate, so no system font is needed. A failure
        // here only loses the text, and `draw` then reports the missing font.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

const WALL: RGBColor = RGBColor(100, 100, 100);
const FLOOR: RGBColor = RGBColor(245, 245, 240);
const GRID_LINE: RGBColor = RGBColor(215, 215, 210);
const AGENT: RGBColor = RGBColor(220, 30, 30);
const WOOD: RGBColor = RGBColor(240, 200, 30);
const IRON: RGBColor = RGBColor(150, 150, 160);
const GEM: RGBColor = RGBColor(40, 110, 230);
const STATION: RGBColor = RGBColor(245, 140, 30);
const ITEM_RED: RGBColor = RGBColor(215, 50, 50);
const ITEM_BLUE: RGBColor = RGBColor(40, 90, 215);

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    grid: &Grid,
    route: Option<&Route>,
    title: &str,
) -> Result<(), String> {
    register_font();
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let c = CELL_PX as i32;
    let top = TITLE_PX as i32;
    let corner = |p: Position| (p.x as i32 * c, top + p.y as i32 * c);
    let centre = |p: Position| (p.x as i32 * c + c / 2, top + p.y as i32 * c + c / 2);

    area.fill(&WHITE).map_err(e)?;
    let title_style = ("sans-serif", 18)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    area.draw(&Text::new(title.to_string(), (8, top / 2), title_style))
        .map_err(e)?;

    for y in 0..SIZE {
        for x in 0..SIZE {
            let p = Position::new(x, y);
            let (x0, y0) = corner(p);
            let fill = if p.is_interior() { FLOOR } else { WALL };
            area.draw(&Rectangle::new([(x0, y0), (x0 + c, y0 + c)], fill.filled()))
                .map_err(e)?;
            area.draw(&Rectangle::new(
                [(x0, y0), (x0 + c, y0 + c)],
                GRID_LINE.stroke_width(1),
            ))
            .map_err(e)?;
        }
    }

    if let Some(r) = route {
        draw_route(area, r, &centre).map_err(e)?;
    }

    for o in grid.objects() {
        draw_object(area, o.kind, centre(o.pos)).map_err(e)?;
    }

    if let Some(r) = route {
        // Interaction order, as small numbers in each object's top-left corner.
        for (i, o) in grid.objects().iter().enumerate() {
            let order: Vec<String> = r
                .interactions
                .iter()
                .enumerate()
                .filter(|&(_, &k)| k == i)
                .map(|(n, _)| (n + 1).to_string())
                .collect();
            if order.is_empty() {
                continue;
            }
            let (x0, y0) = corner(o.pos);
            let style = ("sans-serif", 12)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Top));
            area.draw(&Text::new(order.join(","), (x0 + 2, y0 + 1), style))
                .map_err(e)?;
        }
    }

    let agent = grid.agent();
    let (cx, cy) = centre(agent.pos);
    let (dx, dy) = agent.dir.vector();
    let (dx, dy) = (dx as i32, dy as i32);
    let r = c * 2 / 5;
    let tip = (cx + dx * r, cy + dy * r);
    let left = (cx - dx * r + dy * r * 3 / 4, cy - dy * r - dx * r * 3 / 4);
    let right = (cx - dx * r - dy * r * 3 / 4, cy - dy * r + dx * r * 3 / 4);
    area.draw(&Polygon::new(vec![tip, left, right], AGENT.filled()))
        .map_err(e)?;
    Ok(())
}

/// One colour per leg (the walk to one interaction), so that legs over the same cells stay
/// apart; each leg is also shifted by a few pixels.
const LEG_COLOURS: [RGBColor; 5] = [
    RGBColor(30, 160, 70),
    RGBColor(150, 60, 200),
    RGBColor(230, 120, 0),
    RGBColor(0, 150, 170),
    RGBColor(200, 40, 140),
];

fn draw_route<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    route: &Route,
    centre: &dyn Fn(Position) -> (i32, i32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut leg = 0;
    let mut pos = route.start.pos;
    let mut last = centre(pos);
    for (action, state) in route.actions.iter().zip(&route.states) {
        let shift = 4 * (leg as i32 % 3) - 4;
        let colour = LEG_COLOURS[leg % LEG_COLOURS.len()];
        if state.pos != pos {
            let (ax, ay) = centre(pos);
            let (bx, by) = centre(state.pos);
            let (a, b) = ((ax + shift, ay + shift), (bx + shift, by + shift));
            // A new leg starts a few pixels off the last one's end: join them with an elbow.
            let elbow = (a.0, last.1);
            for (p, q) in [(last, elbow), (elbow, a), (a, b)] {
                // Wide segments as rectangles: plotters' wide polylines break where they double back.
                let corners = [
                    (p.0.min(q.0) - 2, p.1.min(q.1) - 2),
                    (p.0.max(q.0) + 2, p.1.max(q.1) + 2),
                ];
                area.draw(&Rectangle::new(corners, colour.filled()))?;
            }
            pos = state.pos;
            last = b;
        }
        if matches!(action, Action::PickUp | Action::Toggle) {
            area.draw(&Circle::new(last, 5, colour.filled()))?;
            leg += 1;
        }
    }
    Ok(())
}

fn draw_object<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    kind: ObjectKind,
    (cx, cy): (i32, i32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let c = CELL_PX as i32;
    let label = |text: String, size: i32, colour: RGBColor| {
        let style = ("sans-serif", size)
            .into_font()
            .color(&colour)
            .pos(Pos::new(HPos::Center, VPos::Center));
        Text::new(text, (cx, cy), style)
    };
    match kind {
        ObjectKind::Station => {
            let h = c / 2 - 7;
            area.draw(&Rectangle::new(
                [(cx - h, cy - h), (cx + h, cy + h)],
                STATION.filled(),
            ))?;
            area.draw(&label("S".into(), 18, BLACK))?;
        }
        ObjectKind::Wood | ObjectKind::Iron | ObjectKind::Gem => {
            let colour = match kind {
                ObjectKind::Wood => WOOD,
                ObjectKind::Iron => IRON,
                _ => GEM,
            };
            area.draw(&Circle::new((cx, cy), c / 2 - 8, colour.filled()))?;
            let text_colour = if kind == ObjectKind::Gem { WHITE } else { BLACK };
            area.draw(&label(kind.code(), 18, text_colour))?;
        }
        ObjectKind::Item(f) => draw_item(area, f, (cx, cy))?,
    }
    Ok(())
}

fn draw_item<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: Features,
    (cx, cy): (i32, i32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let c = CELL_PX as i32;
    let colour = if f.blue { ITEM_BLUE } else { ITEM_RED };
    let half = if f.small { c / 6 } else { c / 3 };
    let cy = cy - c / 8;
    if f.cube {
        area.draw(&Rectangle::new(
            [(cx - half, cy - half), (cx + half, cy + half)],
            colour.filled(),
        ))?;
    } else {
        area.draw(&Circle::new((cx, cy), half, colour.filled()))?;
    }
    let style = ("sans-serif", 11)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Bottom));
    area.draw(&Text::new(f.code(), (cx, cy + c / 8 + c / 2 - 1), style))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Crafting, GridWorld};

    fn pixel(buf: &[u8], x: u32, y: u32) -> (u8, u8, u8) {
        let i = ((y * image_size().0 + x) * 3) as usize;
        (buf[i], buf[i + 1], buf[i + 2])
    }

    #[test]
    fn rgb_paints_walls_floor_and_agent() {
        let env = Crafting::with_counts(2, 1, 2, 4).unwrap();
        let route = env.route("WIS").unwrap();
        let buf = rgb(env.grid(), Some(&route), "test").unwrap();
        let (w, h) = image_size();
        assert_eq!(buf.len(), (w * h * 3) as usize);
        let wall = (WALL.0, WALL.1, WALL.2);
        assert_eq!(pixel(&buf, CELL_PX / 2, TITLE_PX + CELL_PX / 2), wall);
        let agent = env.grid().agent().pos;
        let (cx, cy) = (
            agent.x as u32 * CELL_PX + CELL_PX / 2,
            TITLE_PX + agent.y as u32 * CELL_PX + CELL_PX / 2,
        );
        assert_eq!(pixel(&buf, cx, cy), (AGENT.0, AGENT.1, AGENT.2));
        // Some route pixel exists.
        let green = (LEG_COLOURS[0].0, LEG_COLOURS[0].1, LEG_COLOURS[0].2);
        assert!(buf.chunks(3).any(|p| (p[0], p[1], p[2]) == green));
    }
}
