//! `cargo xtask test`: every test of the repository, Rust and Python.
//!
//! 1. `cargo test --workspace` (with `--locked`, `--offline` or `--frozen` forwarded);
//! 2. a Python virtual environment (`target/py-venv`, or `$CARGO_TARGET_DIR/py-venv`; made with
//!    `python3 -m venv` when missing, reused otherwise), into which the README's
//!    `pip install ./crates/rerl-py` installs the package afresh (maturin, fetched from PyPI,
//!    builds it), with pytest, hypothesis, gymnasium, numpy and mypy (pinned: a new mypy release
//!    can find new errors, and CI must not fail on a release day); the build uses cargo's `dev`
//!    profile (`MATURIN_PEP517_ARGS=--profile dev`), so that it reuses what `cargo test` just
//!    compiled instead of compiling every dependency again for release (minutes on a cold
//!    machine; the README's plain install is a release build);
//! 3. `mypy --strict` (the `[tool.mypy]` table of `crates/rerl-py/pyproject.toml`) on the
//!    package, its examples and its tests, from `crates/rerl-py`: the source folder with the
//!    stubs `rerl/_rerl.pyi` standing for the extension module (its cache in the target folder);
//! 4. pytest on `crates/rerl-py/tests`, from the repository root so that `import rerl` finds the
//!    installed package and not its source folder.

use std::path::PathBuf;
use std::process::Command;

use anyhow::{Context, Result};

use crate::process::{repo_root, run};

/// Options of `cargo xtask test`.
#[derive(clap::Args)]
pub struct Args {
    /// Forwarded to `cargo test`.
    #[arg(long)]
    locked: bool,
    /// Forwarded to `cargo test`.
    #[arg(long)]
    offline: bool,
    /// Forwarded to `cargo test`.
    #[arg(long)]
    frozen: bool,
    /// Skip `cargo test --workspace` (the Python half only).
    #[arg(long)]
    python_only: bool,
    /// Python virtual environment to create or reuse [default: target/py-venv].
    #[arg(long)]
    venv: Option<PathBuf>,
    /// Python interpreter that creates the virtual environment.
    #[arg(long, default_value = "python3")]
    python: String,
    /// Arguments for pytest (after `--`).
    #[arg(last = true)]
    pytest_args: Vec<String>,
}

/// The packages the tests need beside `rerl`.
const TEST_PACKAGES: [&str; 5] = ["pytest", "hypothesis", "gymnasium", "numpy", MYPY];

/// The type checker, pinned.
const MYPY: &str = "mypy==2.4.1";

/// Runs `cargo xtask test`.
pub fn run_tests(args: Args) -> Result<()> {
    let root = repo_root();
    if !args.python_only {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(&root).args(["test", "--workspace"]);
        for (on, flag) in [
            (args.locked, "--locked"),
            (args.offline, "--offline"),
            (args.frozen, "--frozen"),
        ] {
            if on {
                cmd.arg(flag);
            }
        }
        run(&mut cmd)?;
    }

    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let venv = args.venv.unwrap_or_else(|| target.join("py-venv"));
    let python = venv.join("bin").join("python");
    if python.exists() {
        // Reused: take the old build out so that the install below is of this checkout.
        run(Command::new(&python).args(["-m", "pip", "uninstall", "--yes", "--quiet", "rerl"]))?;
    } else {
        run(Command::new(&args.python).arg("-m").arg("venv").arg(&venv))
            .context("creating the Python virtual environment (is python3 with venv installed?)")?;
    }
    run(Command::new(&python)
        .current_dir(&root)
        .env("MATURIN_PEP517_ARGS", "--profile dev")
        .args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "./crates/rerl-py",
        ])
        .args(TEST_PACKAGES))?;
    run(Command::new(&python)
        .current_dir(root.join("crates/rerl-py"))
        .args(["-m", "mypy", "--strict", "--cache-dir"])
        .arg(target.join("mypy-cache")))
    .context("mypy --strict on crates/rerl-py (its [tool.mypy] files)")?;
    run(Command::new(&python)
        .current_dir(&root)
        .args(["-m", "pytest", "crates/rerl-py/tests"])
        .args(&args.pytest_args))
}
