//! Pictures of a grid and of a route: ASCII for the terminal, PNG for documents.
//!
//! Both draw the layout as built (every object at its cell), the agent at its start pose, and
//! optionally a [`Route`]: the cells it walks through and the order of its interactions. Colours
//! follow Figure 8 of the paper: a red triangle for the agent; wood a yellow ball, iron a grey
//! ball, a gem a blue ball, the station an orange tile; featured objects red or blue, balls
//! round and cubes square, large or small.
//!
//! The PNG half ([`png`], [`rgb`]) needs the default-on cargo feature `render` (plotters and an
//! embedded font); crates that only list trajectories turn default features off and never
//! compile plotters.

#[cfg(feature = "render")]
mod bitmap;

#[cfg(feature = "render")]
pub use bitmap::{image_size, png, rgb, CELL_PX};

use crate::grid::{Action, Grid, ObjectKind, Position, SIZE};
use crate::plan::Route;

/// The ASCII picture: three characters per cell; `###` walls, ` . ` free cells, the agent's
/// direction arrow (` > `), crafting objects by letter (` W `), featured objects by code
/// (`01C`), and ` * ` for the cells a route walks through. With a route, a line per interaction
/// follows the grid.
///
/// ```
/// use rerl_envs::{render, Crafting, GridWorld};
/// let env = Crafting::with_counts(1, 1, 1, 0)?;
/// let route = env.route("WSG")?;
/// let text = render::ascii(env.grid(), Some(&route));
/// assert_eq!(text.lines().next().unwrap(), "#".repeat(51));
/// assert!(text.contains(" * ") && text.contains(" S "));
/// # Ok::<(), rerl_envs::EnvError>(())
/// ```
pub fn ascii(grid: &Grid, route: Option<&Route>) -> String {
    let on_route: Vec<Position> = route.map(Route::cells).unwrap_or_default();
    let agent = grid.agent();
    let mut out = String::new();
    for y in 0..SIZE {
        for x in 0..SIZE {
            let p = Position::new(x, y);
            let cell = if !p.is_interior() {
                "###".to_string()
            } else if p == agent.pos {
                format!(" {} ", agent.dir.arrow())
            } else if let Some(o) = grid.object_at_given(p, Default::default()) {
                match grid.objects()[o].kind {
                    ObjectKind::Item(f) => f.code(),
                    k => format!(" {} ", k.code()),
                }
            } else if on_route.contains(&p) {
                " * ".to_string()
            } else {
                " . ".to_string()
            };
            out.push_str(&cell);
        }
        out.push('\n');
    }
    if let Some(r) = route {
        out.push_str(&format!(
            "route: {} steps, {} interactions\n",
            r.steps(),
            r.interactions.len()
        ));
        let mut i = 0;
        for (step, (action, state)) in r.actions.iter().zip(&r.states).enumerate() {
            if matches!(action, Action::PickUp | Action::Toggle) {
                if let Some(&o) = r.interactions.get(i) {
                    let obj = grid.objects()[o];
                    out.push_str(&format!(
                        "  {}. step {:>3}: {} {} at ({}, {}) from ({}, {})\n",
                        i + 1,
                        step + 1,
                        action.name(),
                        obj.kind.code(),
                        obj.pos.x,
                        obj.pos.y,
                        state.pos.x,
                        state.pos.y
                    ));
                }
                i += 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Collection, Crafting, GridWorld};

    #[test]
    fn ascii_shows_every_object_and_the_agent() {
        let env = Collection::with_objects(&["01C", "10B", "10B"], 3).unwrap();
        let text = ascii(env.grid(), None);
        assert_eq!(text.lines().count(), SIZE);
        assert_eq!(text.matches("01C").count(), 1);
        assert_eq!(text.matches("10B").count(), 2);
        let arrow = env.grid().agent().dir.arrow();
        assert_eq!(text.matches(&format!(" {arrow} ")).count(), 1);
    }

    #[test]
    fn ascii_route_marks_cells_and_lists_interactions() {
        let env = Crafting::with_counts(1, 1, 1, 2).unwrap();
        let route = env.route("ISWS").unwrap();
        let text = ascii(env.grid(), Some(&route));
        assert!(text.contains(&format!("route: {} steps, 4 interactions", route.steps())));
        assert!(text.contains("4. step"));
        // Stars: the distinct walked cells, less the start (arrow) and cells of collected objects.
        let mut stars: Vec<Position> = route.cells();
        stars.sort();
        stars.dedup();
        stars.retain(|&p| p != route.start.pos && env.grid().object_at(p).is_none());
        assert_eq!(text.matches(" * ").count(), stars.len());
    }
}
