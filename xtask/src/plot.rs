//! `cargo xtask plot`: redraws a spec's table and plots from its saved records (the chart code
//! is `rerl_experiments::chart`).

use std::path::PathBuf;

use anyhow::{anyhow, bail, Context, Result};
use clap::ValueEnum;

use crate::reproduce::{self, Target};

/// Options of `cargo xtask plot`: `plot FIGURE [DIR]` or `plot --spec FILE [DIR]`.
#[derive(clap::Args)]
#[command(
    override_usage = "cargo xtask plot <FIGURE> [DIR] [OPTIONS]\n       cargo xtask plot --spec <FILE> [DIR] [OPTIONS]"
)]
pub struct Args {
    /// The figure to redraw (fig2 ... fig7, agent, all, sensitivity: its `paper.toml`, or `smoke.toml` with
    /// `--scale smoke`), then the folder of the records (default: the spec's records folder).
    /// With `--spec`, the only positional argument is the records folder.
    #[arg(value_name = "FIGURE|DIR", num_args = 0..=2, required_unless_present = "spec")]
    pub positional: Vec<String>,
    #[command(flatten)]
    pub which: reproduce::Which,
    /// Root folder of the records, as `reproduce --out` takes it: the records are in
    /// OUT/<figure>/<name>/ (instead of a DIR).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where to write <fig>.{png,svg,md} (default: the spec's `figures` folder for its default
    /// records folder, else DIR).
    #[arg(long)]
    pub figures: Option<PathBuf>,
    /// Draw even when the records lack some of the spec's cells (refused otherwise): the figure
    /// and its markdown then say "INCOMPLETE: N of M cells" in their title.
    #[arg(long)]
    pub allow_missing: bool,
}

impl Args {
    /// The figure and the records folder the positional arguments name.
    fn figure_and_dir(&self) -> Result<(Option<Target>, Option<PathBuf>)> {
        let mut rest = self.positional.iter();
        let figure = if self.which.spec.is_some() {
            None
        } else {
            let name = rest.next().context("a FIGURE or --spec FILE is required")?;
            Some(Target::from_str(name, true).map_err(|_| {
                anyhow!(
                    "unknown figure {name:?} (fig2 ... fig7, agent, all, sensitivity), or give --spec FILE"
                )
            })?)
        };
        let dir = rest.next().map(PathBuf::from);
        if let Some(extra) = rest.next() {
            bail!("unexpected argument {extra:?} (one records folder at most)");
        }
        Ok((figure, dir))
    }
}

/// Runs `cargo xtask plot`.
pub fn run(args: Args) -> Result<()> {
    let (figure, dir) = args.figure_and_dir()?;
    if figure == Some(Target::Sensitivity) {
        for path in reproduce::sensitivity_report(dir.as_deref(), args.allow_missing)? {
            println!("{}", path.display());
        }
        return Ok(());
    }
    for path in args.which.paths(figure)? {
        let spec = reproduce::read_spec(&path)?;
        let (default_dir, default_figures) = reproduce::locations(&spec, None);
        let dir = match (&dir, &args.out) {
            (Some(_), Some(_)) => bail!("give the records as DIR or as --out ROOT, not both"),
            (Some(dir), None) => dir.clone(),
            (None, Some(out)) => spec.spec.records_dir(out),
            (None, None) => default_dir.clone(),
        };
        let figures = args.figures.clone().unwrap_or_else(|| {
            if dir == default_dir {
                default_figures
            } else {
                dir.clone()
            }
        });
        for path in rerl_experiments::redraw(&spec.spec, &dir, &figures, args.allow_missing)? {
            println!("{}", path.display());
        }
    }
    Ok(())
}
