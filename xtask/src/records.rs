//! `cargo xtask records migrate`: rewrites committed records of the earlier shape into the
//! current one (see `rerl_experiments::migrate`), never recomputing a cell; `cargo xtask records
//! unlock DIR`: breaks a records folder's locks on purpose.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result};
use rerl_experiments::lock::Judgement;
use rerl_experiments::migrate::migrate_dir;
use rerl_experiments::Spec;

use crate::reproduce::{read_spec, repo_root};

/// `cargo xtask records ...`.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Migrate records folders to the current record shape.
    Migrate(MigrateArgs),
    /// Break the locks of a records folder on purpose (after a writer died on another node):
    /// removes every records*.jsonl.lock in DIR, naming each holder.
    Unlock(UnlockArgs),
}

/// Options of `cargo xtask records unlock`.
#[derive(clap::Args)]
pub struct UnlockArgs {
    /// The records folder (for example runs/fig2/paper).
    pub dir: PathBuf,
    /// Also break a lock whose holder is alive on this host (two writers would then append to
    /// one file: only when you know that process is not writing).
    #[arg(long)]
    pub force: bool,
}

/// Runs `cargo xtask records unlock`.
fn unlock(args: UnlockArgs) -> Result<()> {
    let broken = rerl_experiments::store::unlock(&args.dir, args.force)
        .with_context(|| format!("unlocking {}", args.dir.display()))?;
    if broken.is_empty() {
        println!("{}: no locks", args.dir.display());
    }
    for lock in broken {
        let holder = lock
            .holder
            .map_or_else(|| "an unreadable holder".to_string(), |h| h.to_string());
        let judged = match lock.judgement {
            Some(Judgement::Alive) => " (alive on this host: forced)",
            Some(Judgement::Stale) => " (no longer running)",
            Some(Judgement::Elsewhere) => " (on another host: not judged)",
            None => "",
        };
        println!("removed {} held by {holder}{judged}", lock.path.display());
    }
    Ok(())
}

/// Options of `cargo xtask records migrate`.
#[derive(clap::Args)]
pub struct MigrateArgs {
    /// The specs whose cells the records are (default: every experiments/*/*.toml); records of
    /// one folder are matched against every spec writing into it.
    #[arg(long)]
    pub spec: Vec<PathBuf>,
    /// Root folder of the records (default: experiments/records).
    #[arg(long)]
    pub records: Option<PathBuf>,
}

/// Every `experiments/*/*.toml`, sorted.
fn all_specs() -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let root = repo_root().join("experiments");
    for entry in std::fs::read_dir(&root).with_context(|| format!("reading {}", root.display()))? {
        let dir = entry?.path();
        if !dir.is_dir() {
            continue;
        }
        for file in std::fs::read_dir(&dir)? {
            let path = file?.path();
            if path.extension().is_some_and(|e| e == "toml") {
                out.push(path);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Runs `cargo xtask records`.
pub fn run(command: Command) -> Result<()> {
    let args = match command {
        Command::Migrate(args) => args,
        Command::Unlock(args) => return unlock(args),
    };
    let paths = if args.spec.is_empty() {
        all_specs()?
    } else {
        args.spec
    };
    let root = args
        .records
        .unwrap_or_else(|| repo_root().join("experiments/records"));
    let mut by_dir: BTreeMap<PathBuf, Vec<Spec>> = BTreeMap::new();
    for path in &paths {
        let spec = read_spec(path)?.spec;
        by_dir.entry(spec.records_dir(&root)).or_default().push(spec);
    }
    for (dir, specs) in by_dir {
        if !dir.exists() {
            continue;
        }
        let report = migrate_dir(&dir, &specs).with_context(|| format!("migrating {}", dir.display()))?;
        println!(
            "{}: {} records migrated, {} already current",
            dir.display(),
            report.migrated,
            report.current
        );
    }
    Ok(())
}
