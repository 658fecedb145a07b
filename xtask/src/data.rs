//! `cargo xtask data overcooked`: import the 2019 Overcooked-AI human-human trials.
//!
//! 1. makes a Python virtual environment (`python3 -m venv`);
//! 2. installs `overcooked-ai==1.1.0` (the PyPI package that ships the two pickles) and pandas;
//!    `--no-deps` skips the package's own dependencies (gym, pygame, ipython, ipywidgets), which
//!    reading the pickles does not need, for machines where they do not install;
//! 3. runs `xtask/scripts/extract_overcooked.py`, which writes `train_trials.jsonl` and
//!    `test_trials.jsonl` (format: `rerl_envs::overcooked::human`);
//! 4. checks the result (`rerl_envs::overcooked::crosscheck`): every recorded transition is replayed in the Rust simulator (states and
//!    events must agree), and, when a reference folder is given or `RERL_DATA` is set, each
//!    player's event string is compared with `human_events/{train,test}_events.jsonl`. The
//!    report goes to stdout and to `crosscheck.json` in the output folder.

use std::path::PathBuf;
use std::process::Command;

use anyhow::{Context, Result};

use crate::process::{repo_root, run};
use rerl_envs::overcooked::crosscheck::crosscheck;

/// Options of `cargo xtask data overcooked`.
#[derive(clap::Args)]
pub struct OvercookedArgs {
    /// Output folder for the JSON Lines files [default: experiments/data/overcooked].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Python virtual environment to create or reuse [default: target/overcooked-venv].
    #[arg(long)]
    venv: Option<PathBuf>,
    /// Python interpreter that creates the virtual environment.
    #[arg(long, default_value = "python3")]
    python: String,
    /// Install overcooked-ai without its dependencies (gym, pygame, ...); pandas is still installed.
    #[arg(long)]
    no_deps: bool,
    /// Skip the venv and the extraction; only check the files already in the output folder.
    #[arg(long)]
    check_only: bool,
    /// Folder with the reference `train_events.jsonl` and `test_events.jsonl`
    /// [default: $RERL_DATA/overcooked/human_events when RERL_DATA is set].
    #[arg(long)]
    reference: Option<PathBuf>,
}

/// Runs the command.
pub fn overcooked(args: OvercookedArgs) -> Result<()> {
    let root = repo_root();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| root.join("experiments/data/overcooked"));
    if !args.check_only {
        let venv = args
            .venv
            .clone()
            .unwrap_or_else(|| root.join("target/overcooked-venv"));
        let python = venv.join("bin/python");
        if !python.exists() {
            run(Command::new(&args.python).args(["-m", "venv"]).arg(&venv))?;
        }
        let mut pip = Command::new(&python);
        pip.args(["-m", "pip", "install", "--quiet"]);
        if args.no_deps {
            run(Command::new(&python).args(["-m", "pip", "install", "--quiet", "pandas"]))?;
            pip.arg("--no-deps");
        } else {
            pip.arg("pandas");
        }
        run(pip.arg("overcooked-ai==1.1.0"))?;
        std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
        run(Command::new(&python)
            .arg(root.join("xtask/scripts/extract_overcooked.py"))
            .arg("--out")
            .arg(&out))?;
    }
    let reference = args
        .reference
        .clone()
        .or_else(|| std::env::var_os("RERL_DATA").map(|d| PathBuf::from(d).join("overcooked/human_events")));
    if reference.is_none() {
        eprintln!("no reference folder (--reference or RERL_DATA): event strings not cross-checked");
    }
    let report = crosscheck(&out, reference.as_deref()).context("checking the imported trials")?;
    let text = serde_json::to_string_pretty(&report)?;
    std::fs::write(out.join("crosscheck.json"), format!("{text}\n"))?;
    println!("{text}");
    Ok(())
}
