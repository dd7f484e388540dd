#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The examples of docs/cli.md are run: every ```console block by trycmd (in a sandbox
//! copy of docs/cli.in/, with `[..]` for what varies between runs, such as elapsed times),
//! so the page cannot drift from the binary. `TRYCMD=overwrite cargo test -p fcgrasp-cli
//! --test docs` rewrites the page's outputs after an intended change.

use std::path::{Path, PathBuf};
use std::process::Command;

fn docs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs")
}

#[test]
fn cli_md_console_blocks() {
    trycmd::TestCases::new()
        .register_bin("fcgrasp", PathBuf::from(env!("CARGO_BIN_EXE_fcgrasp")))
        .case(docs().join("cli.md"));
}

/// The batch section's `results.jsonl` excerpt (a text block: trycmd runs only the binary)
/// is what the batch writes.
#[test]
fn cli_md_batch_results_excerpt() {
    let page = std::fs::read_to_string(docs().join("cli.md")).unwrap();
    let marker = "The first 110 characters of each line of `results.jsonl`";
    let start = page.find(marker).expect("the excerpt's heading");
    let block = &page[start..];
    let body = block
        .split("```text\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("the excerpt's block");
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        docs().join("cli.in/manifest.jsonl"),
        dir.path().join("manifest.jsonl"),
    )
    .unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_fcgrasp"))
        .current_dir(dir.path())
        .args([
            "batch",
            "manifest.jsonl",
            "--out",
            "results.jsonl",
            "--quiet",
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let results = std::fs::read_to_string(dir.path().join("results.jsonl")).unwrap();
    let cut: Vec<String> = results
        .lines()
        .map(|l| l.chars().take(110).collect())
        .collect();
    assert_eq!(body.trim_end().lines().collect::<Vec<_>>(), cut);
}
