//! `cargo xtask plot`: redraws a spec's table and plots from its saved records (the chart code
//! is `rerl_experiments::chart`).

use std::path::PathBuf;

use anyhow::Result;

use crate::reproduce::{self, Scale, Target};

/// Options of `cargo xtask plot`.
#[derive(clap::Args)]
pub struct Args {
    /// The figure to redraw (its `paper.toml`, or `smoke.toml` with `--scale smoke`).
    #[arg(value_enum, required_unless_present = "spec", conflicts_with = "spec")]
    pub figure: Option<Target>,
    /// The spec whose figure to redraw.
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Folder of the records (default: the spec's records folder).
    pub dir: Option<PathBuf>,
    /// Which spec a figure name stands for.
    #[arg(long, value_enum, default_value_t = Scale::Paper)]
    pub scale: Scale,
    /// Where to write <fig>.{png,svg,md} (default: the spec's `figures` folder for its default
    /// records folder, else DIR).
    #[arg(long)]
    pub figures: Option<PathBuf>,
}

/// Runs `cargo xtask plot`.
pub fn run(args: Args) -> Result<()> {
    for path in reproduce::spec_paths(args.figure, args.spec.as_deref(), args.scale) {
        let spec = reproduce::read_spec(&path);
        let (default_dir, default_figures) = reproduce::locations(&spec, None);
        let dir = args.dir.clone().unwrap_or_else(|| default_dir.clone());
        let figures = args.figures.clone().unwrap_or_else(|| {
            if dir == default_dir {
                default_figures
            } else {
                dir.clone()
            }
        });
        for path in rerl_experiments::redraw(&spec.spec, &dir, &figures)? {
            println!("{}", path.display());
        }
    }
    Ok(())
}
