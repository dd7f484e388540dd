//! The bench's Python virtual environment, shared by the Python peers and the YCB
//! meshes.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context};

/// The bench's virtual environment, relative to the workspace root.
pub(super) const VENV: &str = "target/bench-venv";

/// The Python of the bench venv ([`VENV`]), made with `python3 -m venv` when missing.
pub(super) fn venv_python(root: &Path) -> anyhow::Result<PathBuf> {
    let venv = root.join(VENV);
    let python = venv.join("bin/python");
    if !python.exists() {
        let ok = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .context("running python3 -m venv")?
            .success();
        if !ok {
            bail!("`python3 -m venv {VENV}` failed");
        }
    }
    Ok(python)
}

/// `pip install --quiet ARGS` into the bench venv (made when missing).
pub(super) fn pip_install(root: &Path, args: &[&str]) -> anyhow::Result<()> {
    venv_python(root)?;
    let ok = Command::new(root.join(VENV).join("bin/pip"))
        .args(["install", "--quiet"])
        .args(args)
        .status()
        .context("running pip")?
        .success();
    if !ok {
        bail!("`pip install {}` into {VENV} failed", args.join(" "));
    }
    Ok(())
}
