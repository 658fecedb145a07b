//! `cargo xtask reproduce`: runs protocol specs (`experiments/<fig>/<name>.toml`) with
//! `rerl-experiments`.
//!
//! `cargo xtask reproduce fig2` means `--spec experiments/fig2/paper.toml`, `--scale smoke`
//! picks `smoke.toml`; `--spec FILE` runs any spec. Records go to
//! `experiments/records/<figure>/<name>/` (both fields of the spec) or `OUT/<figure>/<name>/`
//! with `--out OUT`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use rerl_experiments::SpecFile;

pub use crate::process::repo_root;

/// The figures of the paper, then the project's own (`agent`, issue 21), in the order `all` runs
/// them.
pub const FIGURES: [&str; 7] = ["fig2", "fig7", "fig3", "fig4", "fig6", "fig5", "agent"];

/// What `reproduce` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Target {
    /// Figure 2.
    Fig2,
    /// Figure 3.
    Fig3,
    /// Figure 4.
    Fig4,
    /// Figure 5.
    Fig5,
    /// Figure 6.
    Fig6,
    /// Figure 7.
    Fig7,
    /// An agent on the inferred reward (not a figure of the paper: issue 21).
    Agent,
    /// Every figure.
    All,
    /// Every variant spec of the sensitivity sweep (`experiments/sensitivity.toml`).
    Sensitivity,
}

impl Target {
    /// The figure names.
    pub fn figures(self) -> Vec<&'static str> {
        match self {
            Target::Fig2 => vec!["fig2"],
            Target::Fig3 => vec!["fig3"],
            Target::Fig4 => vec!["fig4"],
            Target::Fig5 => vec!["fig5"],
            Target::Fig6 => vec!["fig6"],
            Target::Fig7 => vec!["fig7"],
            Target::Agent => vec!["agent"],
            Target::All => FIGURES.to_vec(),
            Target::Sensitivity => Vec::new(),
        }
    }
}

/// Which of a figure's specs a figure name stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Scale {
    /// `smoke.toml`: a few cells with short training, seconds end to end.
    Smoke,
    /// `paper.toml`: the paper's protocol.
    Paper,
}

impl Scale {
    /// "smoke" or "paper".
    pub fn as_str(self) -> &'static str {
        match self {
            Scale::Smoke => "smoke",
            Scale::Paper => "paper",
        }
    }
}

/// Which spec files a command reads: `--spec FILE`, or those a figure name stands for.
#[derive(clap::Args, Debug, Clone)]
pub struct Which {
    /// A spec file (instead of a figure name).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Which spec a figure name stands for.
    #[arg(long, value_enum, default_value_t = Scale::Paper)]
    pub scale: Scale,
}

impl Which {
    /// The spec files: `--spec`'s, else those of `target` ([`spec_paths`]).
    pub fn paths(&self, target: Option<Target>) -> Result<Vec<PathBuf>> {
        spec_paths(target, self.spec.as_deref(), self.scale)
    }
}

/// Options of `cargo xtask reproduce`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// A figure (its `paper.toml`, or `smoke.toml` with `--scale smoke`), `all`, or
    /// `sensitivity` (every variant spec of experiments/sensitivity.toml).
    #[arg(value_enum, required_unless_present = "spec", conflicts_with = "spec")]
    pub target: Option<Target>,
    #[command(flatten)]
    pub which: Which,
    /// Root folder of the records (default: experiments/records); a spec's records go to
    /// OUT/<figure>/<name>/, and with OUT given its table and plots too.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Cells run in parallel (threads).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Split the spec's cells into N shards (a property of the sweep: write it in the batch
    /// script, not from the scheduler's array size); with --shard-index, run one of them. The
    /// records folder remembers N and refuses a run with another count.
    #[arg(long, value_name = "N", requires = "shard_index", value_parser = clap::value_parser!(u64).range(1..))]
    pub shards: Option<u64>,
    /// The shard to run (0 <= I < N): the cells whose index modulo N is I. Shards write their
    /// own files into one folder; the shard that completes the folder draws the figure, once.
    #[arg(long, value_name = "I", requires = "shards")]
    pub shard_index: Option<u64>,
    /// The same as --shards N --shard-index I, in one argument (`I/N`).
    #[arg(long, value_parser = parse_shard, conflicts_with_all = ["shards", "shard_index"])]
    pub shard: Option<(usize, usize)>,
    /// Draw the sensitivity report even where a variant's records lack cells (each such figure
    /// says "INCOMPLETE: N of M cells" on its face).
    #[arg(long)]
    pub allow_missing: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl Args {
    /// The shard `(I, N)` this run is, from --shards/--shard-index or --shard.
    pub fn shard(&self) -> Result<Option<(usize, usize)>> {
        match (self.shards, self.shard_index, self.shard) {
            (Some(n), Some(i), _) => {
                if i >= n {
                    anyhow::bail!(
                        "--shard-index {i} is not below --shards {n} (shards are 0 ... {})",
                        n - 1
                    );
                }
                Ok(Some((i as usize, n as usize)))
            }
            (_, _, shard) => Ok(shard),
        }
    }
}

pub(crate) fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let (i, n) = text
        .split_once('/')
        .ok_or_else(|| format!("{text:?}: expected I/N, for example 0/4"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("{text:?}: I is not a number"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("{text:?}: N is not a number"))?;
    if n == 0 || i >= n {
        return Err(format!("{text:?}: need 0 <= I < N"));
    }
    Ok((i, n))
}

/// The spec file a figure name stands for.
pub fn figure_spec(figure: &str, scale: Scale) -> PathBuf {
    repo_root()
        .join("experiments")
        .join(figure)
        .join(format!("{}.toml", scale.as_str()))
}

/// The spec files `args` names.
pub fn spec_paths(target: Option<Target>, spec: Option<&Path>, scale: Scale) -> Result<Vec<PathBuf>> {
    Ok(match (spec, target) {
        (Some(path), _) => vec![path.to_path_buf()],
        (None, Some(Target::Sensitivity)) => {
            rerl_experiments::variants::VariantList::read(&sensitivity_list())
                .map_err(BadSpec)?
                .specs()
        }
        (None, Some(target)) => target
            .figures()
            .into_iter()
            .map(|f| figure_spec(f, scale))
            .collect(),
        (None, None) => Vec::new(),
    })
}

/// The list of the sensitivity sweep's variants.
pub fn sensitivity_list() -> PathBuf {
    repo_root().join("experiments/sensitivity.toml")
}

/// Redraws the figure of every variant that has records and writes docs/SENSITIVITY.md with
/// its summary figure (records from `root`, default experiments/records); returns the paths.
/// A variant whose records lack some of its cells is refused unless `allow_missing`.
pub fn sensitivity_report(root: Option<&Path>, allow_missing: bool) -> Result<Vec<PathBuf>> {
    let list = rerl_experiments::variants::VariantList::read(&sensitivity_list())?;
    let default_root = repo_root().join("experiments/records");
    let root = root.unwrap_or(&default_root);
    let mut written = Vec::new();
    for path in list.specs() {
        let spec = read_spec(&path)?;
        let dir = spec.spec.records_dir(root);
        let records = if dir.exists() {
            rerl_experiments::current_records(&spec.spec, rerl_experiments::store::load_records(&dir)?)?
        } else {
            Vec::new()
        };
        if records.is_empty() {
            continue;
        }
        let completeness = rerl_experiments::Completeness::of(&spec.spec, &records)?;
        if !completeness.is_complete() && !allow_missing {
            return Err(completeness.refusal(&spec.spec, &dir).into());
        }
        let (_, figures) = locations(&spec, (root != default_root).then_some(root));
        written.extend(rerl_experiments::render(&spec.spec, &records, &figures)?);
    }
    let report = if root == default_root {
        repo_root().join("docs/SENSITIVITY.md")
    } else {
        root.join("SENSITIVITY.md")
    };
    written.extend(rerl_experiments::sensitivity::report(&list, root, &report)?);
    Ok(written)
}

/// Where a spec's records and figures go: with `out`, `out/<figure>/<name>` for both; else the
/// committed records folder and the spec's `figures` folder (default: the records folder).
pub fn locations(spec: &SpecFile, out: Option<&Path>) -> (PathBuf, PathBuf) {
    let root = repo_root();
    match out {
        Some(out) => {
            let dir = spec.spec.records_dir(out);
            (dir.clone(), dir)
        }
        None => {
            let dir = spec.spec.records_dir(&root.join("experiments/records"));
            let figures = spec
                .spec
                .figures
                .as_ref()
                .map_or_else(|| dir.clone(), |f| root.join(f));
            (dir, figures)
        }
    }
}

/// A spec file (or the sensitivity list) that cannot be read: bad input, which `main` reports
/// with exit status 2.
#[derive(Debug)]
pub struct BadSpec(pub rerl_experiments::ExperimentError);

impl std::fmt::Display for BadSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for BadSpec {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

/// Reads a spec file; a bad spec is a [`BadSpec`].
pub fn read_spec(path: &Path) -> Result<SpecFile> {
    SpecFile::read(path).map_err(|e| BadSpec(e).into())
}

/// Runs `cargo xtask reproduce`.
pub fn run(args: Args) -> Result<()> {
    for outcome in reproduce(&args)? {
        println!(
            "{}: {} cells ({} already recorded, {} run) in {:.1} s",
            outcome.figure,
            outcome.summary.total,
            outcome.summary.skipped,
            outcome.summary.run,
            outcome.seconds
        );
        for path in outcome.written {
            println!("  wrote {}", path.display());
        }
    }
    Ok(())
}

/// Runs the specs of `args`; the library form of [`run`] (the tests call it).
pub fn reproduce(args: &Args) -> Result<Vec<rerl_experiments::Outcome>> {
    let shard = args.shard()?;
    let mut outcomes = Vec::new();
    // The sweep goes on past a variant that fails (its finished cells stay recorded) and names
    // every failure at the end.
    let sweep = args.target == Some(Target::Sensitivity);
    let mut failed = Vec::new();
    for path in args.which.paths(args.target)? {
        let spec = read_spec(&path)?;
        let (records, figures) = locations(&spec, args.out.as_deref());
        let outcome = rerl_experiments::reproduce(&rerl_experiments::Request {
            spec: &spec,
            records,
            figures,
            root: repo_root(),
            jobs: args.jobs,
            shard,
            quiet: args.quiet,
        })
        .with_context(|| format!("running {}", path.display()));
        match outcome {
            Ok(outcome) => outcomes.push(outcome),
            Err(e) if sweep => {
                eprintln!("error: {e:#}");
                failed.push(path.display().to_string());
            }
            Err(e) => return Err(e),
        }
    }
    if sweep && shard.is_none() {
        for path in sensitivity_report(args.out.as_deref(), args.allow_missing)? {
            println!("  wrote {}", path.display());
        }
    }
    if !failed.is_empty() {
        anyhow::bail!("{} variant(s) failed: {}", failed.len(), failed.join(", "));
    }
    Ok(outcomes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_syntax() {
        assert_eq!(parse_shard("1/4"), Ok((1, 4)));
        assert!(parse_shard("4/4").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("x").is_err());
    }

    #[test]
    fn every_figure_has_a_paper_and_a_smoke_spec() {
        for figure in FIGURES {
            for scale in [Scale::Paper, Scale::Smoke] {
                let path = figure_spec(figure, scale);
                let spec = SpecFile::read(&path).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(spec.spec.figure, figure, "{}", path.display());
                assert_eq!(spec.spec.name, scale.as_str(), "{}", path.display());
            }
        }
    }
}
