//! Where, when and on what source a bench run measured: the machine, the date, the
//! commit with any uncommitted changes, and the load average, for the generated docs.

use std::path::Path;
use std::process::Command;

/// The machine, from `nproc` and `/proc/cpuinfo`.
pub(super) fn machine() -> String {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get().to_string())
        .unwrap_or_else(|_| "?".into());
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let rustc = Command::new("rustc")
        .arg("--version")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into());
    format!(
        "{cores} logical cores (`nproc`), {model}; {rustc}; 1-minute load average {load} \
         when the run ended (the machine is shared, so other work competes for the cores)"
    )
}

/// The date and time, UTC, from `date -u`.
pub(super) fn today() -> String {
    Command::new("date")
        .args(["-u", "+%Y-%m-%d %H:%M UTC"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown date".into())
}

/// The source measured: `commit abc1234`, plus the paths under `crates/` and `xtask/`
/// with uncommitted changes when there are any (the working tree is shared, so a run can
/// measure work in progress; the docs say so).
pub(super) fn source_state(root: &Path) -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .current_dir(root)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).to_string())
    };
    let head = git(&["rev-parse", "--short", "HEAD"])
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let dirty: Vec<String> = git(&[
        "status",
        "--porcelain",
        "--untracked-files=no",
        "--",
        "crates",
        "xtask",
        "Cargo.toml",
    ])
    .unwrap_or_default()
    .lines()
    .filter_map(|l| l.get(3..).map(str::to_string))
    .collect();
    if dirty.is_empty() {
        format!("commit {head}")
    } else {
        format!(
            "commit {head} with uncommitted changes in {}",
            dirty
                .iter()
                .map(|p| format!("`{p}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}

/// The load average (1, 5, 15 minutes) from `/proc/loadavg`.
pub(super) fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|| "?".into())
}
