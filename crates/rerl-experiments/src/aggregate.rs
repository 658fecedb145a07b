//! From records to numbers: means with 95% intervals, and markdown tables.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rerl_eval::{mean_ci95, MeanCi};

use crate::chart::{self, Estimate, Layout, LinePanel, LineSeries};
use crate::model_kind::ModelKind;
use crate::{ExperimentError, Result};

/// Mean and 95% Student t interval of `values`; NaN values (an undefined AUC, for example a test
/// environment without positives) are left out, and the count says how many remained.
pub fn summarise(values: &[f64]) -> MeanCi {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    mean_ci95(&finite)
}

/// The estimate a plot draws (a single run draws no interval).
pub fn estimate(ci: &MeanCi) -> Option<Estimate> {
    ci.mean.is_finite().then(|| Estimate {
        mean: ci.mean,
        half_width: if ci.half_width.is_finite() {
            ci.half_width
        } else {
            0.0
        },
    })
}

/// `0.934 ± 0.041`, `0.500` (one run), or `–` (none).
pub fn format_ci(ci: &MeanCi) -> String {
    if !ci.mean.is_finite() {
        "–".to_string()
    } else if ci.half_width.is_finite() {
        format!("{:.3} ± {:.3}", ci.mean, ci.half_width)
    } else {
        format!("{:.3}", ci.mean)
    }
}

/// A markdown table.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column names.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Table {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        self.rows.push(cells.into_iter().map(Into::into).collect());
    }

    /// The table as GitHub markdown.
    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
        out.push_str(&line(&self.header));
        let rule: Vec<String> = self.header.iter().map(|_| "---".to_string()).collect();
        out.push_str(&line(&rule));
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out
    }
}

/// Joins a figure's markdown: a title, a paragraph on what the numbers are, then sections.
pub fn document(title: &str, about: &str, sections: &[(String, String)]) -> String {
    let mut out = format!("# {title}\n\n{about}\n");
    for (heading, body) in sections {
        let _ = write!(out, "\n## {heading}\n\n{body}");
    }
    out
}

/// Writes a figure's markdown beside its images and adds it to `written`.
pub fn write_markdown(base: &Path, text: &str, written: &mut Vec<PathBuf>) -> Result<()> {
    let path = base.with_extension("md");
    std::fs::write(&path, text).map_err(ExperimentError::io(&path))?;
    written.push(path);
    Ok(())
}

/// Draws `panels` into `base`.{png,svg} and writes `base.md` beside them: the layout's title,
/// `about`, and `table` as the results; returns the paths written.
pub fn line_figure(
    base: &Path,
    layout: &Layout<'_>,
    panels: &[LinePanel],
    about: &str,
    table: &Table,
) -> Result<Vec<PathBuf>> {
    let mut written = chart::lines(base, layout, panels)?;
    let md = document(
        layout.title,
        about,
        &[("Results".to_string(), table.to_markdown())],
    );
    write_markdown(base, &md, &mut written)?;
    Ok(written)
}

/// Values by (model, demonstration count).
pub type ByCount = BTreeMap<(ModelKind, usize), Vec<f64>>;

/// One model's curve over demonstration counts: a row of `table` per count (model, count, AP,
/// then the columns `extra` gives for the count's key, then n) and the line of its mean APs.
pub fn count_curve(
    model: ModelKind,
    ap: &ByCount,
    colour: usize,
    table: &mut Table,
    extra: impl Fn(&(ModelKind, usize)) -> Vec<String>,
) -> Option<LineSeries> {
    let mut points = Vec::new();
    for (key, values) in ap.range((model, 0)..=(model, usize::MAX)) {
        let ci = summarise(values);
        let mut row = vec![model.name().to_string(), key.1.to_string(), format_ci(&ci)];
        row.extend(extra(key));
        row.push(ci.n.to_string());
        table.row(row);
        if let Some(e) = estimate(&ci) {
            points.push((key.1 as f64, e));
        }
    }
    (!points.is_empty()).then_some(LineSeries {
        points,
        dashed: false,
        colour,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_and_formatting() {
        let ci = summarise(&[0.5, f64::NAN, 0.7]);
        assert_eq!(ci.n, 2);
        assert!((ci.mean - 0.6).abs() < 1e-12);
        assert_eq!(format_ci(&summarise(&[0.25])), "0.250");
        assert_eq!(format_ci(&summarise(&[])), "–");
        let mut table = Table::new(["a", "b"]);
        table.row(["1", "2"]);
        assert_eq!(table.to_markdown(), "| a | b |\n| --- | --- |\n| 1 | 2 |\n");
    }
}
