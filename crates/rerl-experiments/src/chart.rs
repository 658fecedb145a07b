//! Figures: grouped bars with confidence intervals and line charts with shaded intervals, drawn
//! with plotters into PNG and SVG. Text uses DejaVu Sans compiled into the binary, so no system
//! font is needed.
//!
//! The figures' drawing code only: the figure modules of [`crate::protocol`] build panels from
//! records and call [`bars`] or [`lines`]; `cargo xtask plot` is the command that redraws them.

use std::path::{Path, PathBuf};

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{ExperimentError, Result};

/// The palette (matplotlib's tab10, the colours of the paper's figures).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

use rerl_envs::render::FONT;

/// A legend entry: name, palette index, dashed.
type LegendEntry = (String, usize, bool);

/// Registers the workspace's one font ([`rerl_envs::render::register_fonts`]).
fn register_fonts() -> Result<()> {
    if !rerl_envs::render::register_fonts() {
        return Err(ExperimentError::Plot {
            path: PathBuf::new(),
            message: "the embedded DejaVu Sans font did not load".into(),
        });
    }
    Ok(())
}

/// A mean with the half-width of its 95% confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The mean.
    pub mean: f64,
    /// Half-width of the interval (0 for a single run).
    pub half_width: f64,
}

/// One panel of grouped bars: for each group (task) one bar per series (model).
#[derive(Debug, Clone)]
pub struct BarPanel {
    /// Panel title ("Crafting, 2N = 6").
    pub title: String,
    /// Group labels along the x axis.
    pub groups: Vec<String>,
    /// `values[series][group]`; `None` draws nothing.
    pub values: Vec<Vec<Option<Estimate>>>,
}

/// One line of a line panel.
#[derive(Debug, Clone)]
pub struct LineSeries {
    /// `(x, estimate)` points in x order.
    pub points: Vec<(f64, Estimate)>,
    /// Dashed (reference lines such as RERL's in figure 3).
    pub dashed: bool,
    /// Index into [`PALETTE`].
    pub colour: usize,
}

/// One panel of lines with shaded intervals.
#[derive(Debug, Clone)]
pub struct LinePanel {
    /// Panel title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<LineSeries>,
    /// Fixed y range (AUC: 0..1); `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// The range the measured quantity can take (AUC: 0..1): bands are drawn clipped to it
    /// (tables keep the computed interval); `None`: clipped to the drawing only.
    pub clip: Option<(f64, f64)>,
    /// Label the x axis only at the points' x values (counts, rounds), formatted as integers.
    pub integer_x: bool,
}

impl LinePanel {
    /// A panel of AP (the headline AUC) against a count (demonstrations, rounds, K): y from 0 to
    /// 1.05, bands clipped to [0, 1], x labelled at the points.
    pub fn ap(title: String, x_label: String, series: Vec<LineSeries>) -> LinePanel {
        LinePanel {
            title,
            x_label,
            y_label: "AUC (AP)".into(),
            series,
            y_range: Some((0.0, 1.05)),
            clip: Some((0.0, 1.0)),
            integer_x: true,
        }
    }
}

/// What a figure says on its face above its panels: the spec's title (or the protocol's own) and,
/// for a figure drawn from incomplete records, how many of the spec's cells it shows.
#[derive(Debug, Clone, Copy, Default)]
pub struct Heading<'a> {
    /// The spec's `title`, if it has one.
    pub title: Option<&'a str>,
    /// `(recorded, total)` cells when some of the spec's cells are not recorded.
    pub incomplete: Option<(usize, usize)>,
}

/// Where a figure goes and what its face says: `base`.{png,svg,md}, under `heading`.
#[derive(Debug, Clone, Copy)]
pub struct Canvas<'a> {
    /// The title and the incompleteness notice.
    pub heading: Heading<'a>,
    /// The files' path without its extension.
    pub base: &'a std::path::Path,
}

impl Heading<'_> {
    /// The title to print: the spec's, else `default`, with the incompleteness notice.
    pub fn text(&self, default: &str) -> String {
        let title = self.title.unwrap_or(default);
        match self.incomplete {
            Some((recorded, total)) => {
                format!("{title} [INCOMPLETE: {recorded} of {total} cells]")
            }
            None => title.to_string(),
        }
    }
}

/// A figure's layout: title, legend entries and a grid of panels.
pub struct Layout<'a> {
    /// Figure title (top line).
    pub title: &'a str,
    /// Legend entries `(name, palette index, dashed)`, drawn once in a strip under the title.
    pub legend: &'a [(String, usize, bool)],
    /// Panels per row.
    pub columns: usize,
    /// Pixel size of one panel.
    pub panel_size: (u32, u32),
}

/// An f64 axis with ticks exactly where the caller wants them (group centres, the x values of
/// the points), or plotters' own choice when none are given.
struct Ticks {
    inner: RangedCoordf64,
    keys: Vec<f64>,
}

impl Ticks {
    fn new(range: std::ops::Range<f64>, keys: Vec<f64>) -> Self {
        Ticks {
            inner: range.into(),
            keys,
        }
    }
}

impl Ranged for Ticks {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if self.keys.is_empty() {
            self.inner.key_points(hint)
        } else {
            self.keys.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

impl ValueFormatter<f64> for Ticks {
    fn format(value: &f64) -> String {
        format!("{value}")
    }
}

/// A plotters error (the file is named by [`draw_files`]).
fn plot_err<E: std::fmt::Debug>(e: E) -> ExperimentError {
    ExperimentError::Plot {
        path: PathBuf::new(),
        message: format!("{e:?}"),
    }
}

/// Draws the title and legend strip; returns the area left for panels.
fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout<'_>,
) -> Result<DrawingArea<DB, Shift>> {
    root.fill(&WHITE).map_err(plot_err)?;
    let (width, _) = root.dim_in_pixel();
    let (head, body) = root.split_vertically(header_height(layout, width));
    head.draw(&Text::new(
        layout.title.to_string(),
        (width as i32 / 2, 8),
        TextStyle::from((FONT, 20).into_font().style(FontStyle::Bold)).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ),
        ),
    ))
    .map_err(plot_err)?;
    // Legend: centred rows of swatches, wrapped to the figure's width.
    let font = (FONT, 15).into_font();
    let rows: Vec<Vec<(&LegendEntry, i32)>> = legend_rows(layout, width)
        .into_iter()
        .map(|row| {
            row.into_iter()
                .map(|entry| {
                    let (w, _) = head
                        .estimate_text_size(&entry.0, &TextStyle::from(font.clone()))
                        .unwrap_or((80, 15));
                    (entry, w as i32 + 44)
                })
                .collect()
        })
        .collect();
    for (r, row) in rows.iter().enumerate() {
        let total: i32 = row.iter().map(|(_, w)| w).sum();
        let mut x = (width as i32 - total) / 2;
        let y = 46 + 22 * r as i32;
        for ((name, colour, dashed), w) in row {
            let colour = PALETTE[*colour % PALETTE.len()];
            if *dashed {
                head.draw(&PathElement::new(
                    vec![(x, y), (x + 8, y)],
                    colour.stroke_width(3),
                ))
                .map_err(plot_err)?;
                head.draw(&PathElement::new(
                    vec![(x + 14, y), (x + 22, y)],
                    colour.stroke_width(3),
                ))
                .map_err(plot_err)?;
            } else {
                head.draw(&Rectangle::new([(x, y - 7), (x + 22, y + 7)], colour.filled()))
                    .map_err(plot_err)?;
            }
            head.draw(&Text::new(
                name.clone(),
                (x + 28, y - 9),
                font.clone().color(&BLACK),
            ))
            .map_err(plot_err)?;
            x += w;
        }
    }
    Ok(body)
}

/// Figures are at least this wide, so that title and legend fit above a single panel.
const MIN_WIDTH: u32 = 960;

/// Title plus legend rows (a legend wider than the figure wraps; estimated at 9 px a
/// character, 44 px a swatch).
fn header_height(layout: &Layout<'_>, width: u32) -> u32 {
    let rows = legend_rows(layout, width).len() as u32;
    42 + 22 * rows.max(1)
}

/// The legend entries of each row, for a figure `width` pixels wide.
fn legend_rows<'a>(layout: &'a Layout<'_>, width: u32) -> Vec<Vec<&'a LegendEntry>> {
    let limit = width as i32 - 20;
    let mut rows: Vec<Vec<&LegendEntry>> = vec![Vec::new()];
    let mut row_width = 0;
    for entry in layout.legend {
        let w = 9 * entry.0.chars().count() as i32 + 44;
        if row_width + w > limit && row_width > 0 {
            rows.push(Vec::new());
            row_width = 0;
        }
        row_width += w;
        if let Some(row) = rows.last_mut() {
            row.push(entry);
        }
    }
    rows
}

fn figure_width(layout: &Layout<'_>, panels: usize) -> u32 {
    let (_, columns) = grid_dims(panels, layout.columns);
    (layout.panel_size.0 * columns as u32).max(MIN_WIDTH)
}

fn grid_dims(panels: usize, columns: usize) -> (usize, usize) {
    let columns = columns.clamp(1, panels.max(1));
    (panels.div_ceil(columns), columns)
}

/// Draws a panel's mesh in the figures' style: 13-point labels, pale grey grid lines only at
/// the labelled values.
fn draw_mesh<DB: DrawingBackend>(mesh: &mut MeshStyle<'_, '_, Ticks, RangedCoordf64, DB>) -> Result<()> {
    mesh.label_style((FONT, 13))
        .axis_desc_style((FONT, 13))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()
        .map_err(plot_err)
}

fn draw_bar_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &BarPanel) -> Result<()> {
    let groups = panel.groups.len().max(1);
    let series = panel.values.len().max(1);
    let key_points: Vec<f64> = (0..groups).map(|g| g as f64 + 0.5).collect();
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 17))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(48)
        .build_cartesian_2d(Ticks::new(0.0..groups as f64, key_points), 0.0..1.05f64)
        .map_err(plot_err)?;
    let labels = panel.groups.clone();
    let label = |x: &f64| {
        labels
            .get(x.floor().max(0.0) as usize)
            .cloned()
            .unwrap_or_default()
    };
    let mut mesh = chart.configure_mesh();
    mesh.disable_x_mesh()
        .x_label_formatter(&label)
        .y_desc("AUC (average precision)")
        .y_labels(6);
    draw_mesh(&mut mesh)?;
    let slot = 0.8 / series as f64;
    for (s, values) in panel.values.iter().enumerate() {
        let colour = PALETTE[s % PALETTE.len()];
        for (g, value) in values.iter().enumerate() {
            let Some(Estimate { mean, half_width }) = value else {
                continue;
            };
            if !mean.is_finite() {
                continue;
            }
            let left = g as f64 + 0.1 + slot * s as f64;
            let right = left + slot * 0.92;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(left, 0.0), (right, *mean)],
                    colour.filled(),
                )))
                .map_err(plot_err)?;
            if *half_width > 0.0 {
                let centre = (left + right) / 2.0;
                let low = (mean - half_width).max(0.0);
                // Bars are AUCs: the whisker stops at 1 (tables keep the computed interval).
                let high = (mean + half_width).min(1.0);
                let cap = slot * 0.2;
                let style = BLACK.stroke_width(1);
                for path in [
                    vec![(centre, low), (centre, high)],
                    vec![(centre - cap, low), (centre + cap, low)],
                    vec![(centre - cap, high), (centre + cap, high)],
                ] {
                    chart
                        .draw_series(std::iter::once(PathElement::new(path, style)))
                        .map_err(plot_err)?;
                }
            }
        }
    }
    Ok(())
}

/// The polygon of a series' interval band: upper edge left to right, then the lower edge back,
/// clipped to the drawn y range and to `clip` (the range of the quantity, AUC 0..1).
fn band(series: &LineSeries, (y_min, y_max): (f64, f64), clip: Option<(f64, f64)>) -> Vec<(f64, f64)> {
    let (lo, hi) = clip.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let upper = series
        .points
        .iter()
        .map(|(x, e)| (*x, (e.mean + e.half_width).min(y_max).min(hi)));
    let lower = series
        .points
        .iter()
        .rev()
        .map(|(x, e)| (*x, (e.mean - e.half_width).max(y_min).max(lo)));
    upper.chain(lower).collect()
}

fn draw_line_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &LinePanel) -> Result<()> {
    let xs: Vec<f64> = {
        let mut xs: Vec<f64> = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|(x, _)| *x))
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        xs
    };
    let (x_min, x_max) = match (xs.first(), xs.last()) {
        (Some(a), Some(b)) if a < b => (*a, *b),
        (Some(a), _) => (*a - 1.0, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let pad = (x_max - x_min) * 0.04;
    let (y_min, y_max) = panel.y_range.unwrap_or_else(|| {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &panel.series {
            for (_, e) in &s.points {
                lo = lo.min(e.mean - e.half_width);
                hi = hi.max(e.mean + e.half_width);
            }
        }
        if !lo.is_finite() || !hi.is_finite() || lo >= hi {
            (0.0, 1.0)
        } else {
            let margin = (hi - lo) * 0.05;
            // Non-negative data (regret, AUC) keeps its zero line.
            (if lo >= 0.0 { 0.0 } else { lo - margin }, hi + margin)
        }
    });
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.title, (FONT, 17))
        .margin(8)
        .x_label_area_size(42)
        .y_label_area_size(52);
    let x_range = (x_min - pad)..(x_max + pad);
    let integer_x = panel.integer_x;
    let key_points = if integer_x { xs.clone() } else { Vec::new() };
    let mut chart = builder
        .build_cartesian_2d(Ticks::new(x_range, key_points), y_min..y_max)
        .map_err(plot_err)?;
    let formatter = |x: &f64| {
        if integer_x {
            format!("{}", x.round() as i64)
        } else {
            format!("{x}")
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .x_label_formatter(&formatter);
    draw_mesh(&mut mesh)?;
    for series in &panel.series {
        let colour = PALETTE[series.colour % PALETTE.len()];
        let band = band(series, (y_min, y_max), panel.clip);
        if series.points.iter().any(|(_, e)| e.half_width > 0.0) {
            chart
                .draw_series(std::iter::once(Polygon::new(band, colour.mix(0.18).filled())))
                .map_err(plot_err)?;
        }
        let line: Vec<(f64, f64)> = series.points.iter().map(|(x, e)| (*x, e.mean)).collect();
        if series.dashed {
            chart
                .draw_series(DashedLineSeries::new(line, 8, 5, colour.stroke_width(2)))
                .map_err(plot_err)?;
        } else {
            chart
                .draw_series(plotters::series::LineSeries::new(
                    line.clone(),
                    colour.stroke_width(2),
                ))
                .map_err(plot_err)?;
            if line.len() <= 12 {
                chart
                    .draw_series(line.iter().map(|p| Circle::new(*p, 3, colour.filled())))
                    .map_err(plot_err)?;
            }
        }
    }
    Ok(())
}

fn draw_grid<DB: DrawingBackend, P>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout<'_>,
    panels: &[P],
    draw: impl Fn(&DrawingArea<DB, Shift>, &P) -> Result<()>,
) -> Result<()> {
    let body = frame(root, layout)?;
    let (rows, columns) = grid_dims(panels.len(), layout.columns);
    let areas = body.split_evenly((rows, columns));
    for (area, panel) in areas.iter().zip(panels) {
        draw(area, panel)?;
    }
    Ok(())
}

fn figure_size(layout: &Layout<'_>, panels: usize) -> (u32, u32) {
    let (rows, _) = grid_dims(panels, layout.columns);
    let width = figure_width(layout, panels);
    (
        width,
        layout.panel_size.1 * rows as u32 + header_height(layout, width),
    )
}

/// Draws `panels` with `draw` to `base.png` and `base.svg`; returns the paths written.
/// A kind of panel, drawable on any backend.
trait Panel {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>;
}

impl Panel for BarPanel {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        draw_bar_panel(area, self)
    }
}

impl Panel for LinePanel {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        draw_line_panel(area, self)
    }
}

fn draw_files<P: Panel>(base: &Path, layout: &Layout<'_>, panels: &[P]) -> Result<Vec<PathBuf>> {
    register_fonts()?;
    let size = figure_size(layout, panels.len());
    let png = base.with_extension("png");
    let svg = base.with_extension("svg");
    let named = |path: &Path| {
        let path = path.to_path_buf();
        move |e: ExperimentError| match e {
            ExperimentError::Plot { message, .. } => ExperimentError::Plot { path, message },
            other => other,
        }
    };
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_grid(&root, layout, panels, |area, panel| panel.draw(area))
            .and_then(|()| root.present().map_err(plot_err))
            .map_err(named(&png))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_grid(&root, layout, panels, |area, panel| panel.draw(area))
            .and_then(|()| root.present().map_err(plot_err))
            .map_err(named(&svg))?;
    }
    Ok(vec![png, svg])
}

/// Draws grouped-bar panels to `base.png` and `base.svg`; returns the paths written.
pub fn bars(base: &Path, layout: &Layout<'_>, panels: &[BarPanel]) -> Result<Vec<PathBuf>> {
    draw_files(base, layout, panels)
}

/// Draws line panels to `base.png` and `base.svg`; returns the paths written.
pub fn lines(base: &Path, layout: &Layout<'_>, panels: &[LinePanel]) -> Result<Vec<PathBuf>> {
    draw_files(base, layout, panels)
}

/// Colours of [`verdict_grid`]'s cells, by value: holds, partly, does not, anything else.
const VERDICT_COLOURS: [RGBColor; 4] = [
    RGBColor(76, 175, 80),
    RGBColor(255, 179, 0),
    RGBColor(229, 57, 53),
    RGBColor(210, 210, 210),
];

/// A grid of coloured cells, `cells[row][column]` (0 green, 1 amber, 2 red, else grey), with the
/// row labels on the left and the column labels slanted above, to `base.png` and `base.svg`.
pub fn verdict_grid(
    base: &Path,
    title: &str,
    rows: &[String],
    columns: &[String],
    cells: &[Vec<u8>],
) -> Result<Vec<PathBuf>> {
    register_fonts()?;
    let (cell, left, top) = (34u32, 150u32, 190u32);
    let size = (
        (left + cell * columns.len() as u32 + 40).max(640),
        top + cell * rows.len() as u32 + 20,
    );
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        rows: &[String],
        columns: &[String],
        cells: &[Vec<u8>],
        (cell, left, top): (u32, u32, u32),
    ) -> Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        root.draw(&Text::new(title.to_string(), (10, 10), (FONT, 15).into_font()))
            .map_err(plot_err)?;
        let (cell, left, top) = (cell as i32, left as i32, top as i32);
        for (j, name) in columns.iter().enumerate() {
            let x = left + cell * j as i32 + cell / 2;
            let style = TextStyle::from((FONT, 12).into_font()).transform(FontTransform::Rotate270);
            root.draw(&Text::new(name.clone(), (x - 6, top - 6), style))
                .map_err(plot_err)?;
        }
        for (i, name) in rows.iter().enumerate() {
            let y = top + cell * i as i32;
            root.draw(&Text::new(
                name.clone(),
                (10, y + cell / 3),
                (FONT, 13).into_font(),
            ))
            .map_err(plot_err)?;
            for (j, &v) in cells.get(i).map_or(&[][..], Vec::as_slice).iter().enumerate() {
                let x = left + cell * j as i32;
                let colour = VERDICT_COLOURS[(v as usize).min(3)];
                root.draw(&Rectangle::new(
                    [(x + 1, y + 1), (x + cell - 1, y + cell - 1)],
                    colour.filled(),
                ))
                .map_err(plot_err)?;
            }
        }
        Ok(())
    }
    let png = base.with_extension("png");
    let svg = base.with_extension("svg");
    let dims = (cell, left, top);
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw(&root, title, rows, columns, cells, dims).and_then(|()| root.present().map_err(plot_err))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw(&root, title, rows, columns, cells, dims).and_then(|()| root.present().map_err(plot_err))?;
    }
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_are_clipped_to_the_range_of_the_quantity() {
        let e = |mean, half_width| Estimate { mean, half_width };
        let series = LineSeries {
            points: vec![(1.0, e(0.95, 0.2)), (2.0, e(0.05, 0.1))],
            dashed: false,
            colour: 0,
        };
        // An AUC panel drawn up to 1.05: the band stops at 1 and at 0.
        let clipped = band(&series, (0.0, 1.05), Some((0.0, 1.0)));
        assert_eq!(
            clipped,
            [(1.0, 1.0), (2.0, 0.15000000000000002), (2.0, 0.0), (1.0, 0.75)]
        );
        // Without a range of its own only the drawing clips it.
        let drawn = band(&series, (-1.0, 1.05), None);
        assert_eq!(drawn[0], (1.0, 1.05));
        assert!((drawn[2].1 + 0.05).abs() < 1e-12, "{drawn:?}");
    }

    #[test]
    fn draws_both_kinds_without_system_fonts() -> std::result::Result<(), Box<dyn std::error::Error>> {
        let dir = tempfile::tempdir()?;
        let legend = [("A".to_string(), 0, false), ("B".to_string(), 1, true)];
        let layout = Layout {
            title: "test",
            legend: &legend,
            columns: 2,
            panel_size: (300, 200),
        };
        let e = |mean| {
            Some(Estimate {
                mean,
                half_width: 0.1,
            })
        };
        let bar_panel = BarPanel {
            title: "p".into(),
            groups: vec!["g1".into(), "g2".into()],
            values: vec![vec![e(0.5), None], vec![e(0.9), e(1.0)]],
        };
        let written = bars(&dir.path().join("b"), &layout, &[bar_panel])?;
        let line_panel = LinePanel {
            title: "q".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![LineSeries {
                points: vec![
                    (
                        1.0,
                        Estimate {
                            mean: 0.2,
                            half_width: 0.1,
                        },
                    ),
                    (
                        2.0,
                        Estimate {
                            mean: 0.4,
                            half_width: 0.0,
                        },
                    ),
                ],
                dashed: false,
                colour: 0,
            }],
            y_range: None,
            clip: Some((0.0, 1.0)),
            integer_x: true,
        };
        let more = lines(&dir.path().join("l"), &layout, &[line_panel])?;
        for path in written.iter().chain(&more) {
            assert!(
                std::fs::metadata(path)?.len() > 1000,
                "{} is empty",
                path.display()
            );
        }
        let svg = std::fs::read_to_string(dir.path().join("b.svg"))?;
        assert!(
            svg.lines().any(|l| l.trim() == "g1"),
            "group label missing from the SVG"
        );
        Ok(())
    }
}
