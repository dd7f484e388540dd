//! The `fcgrasp` command line's subcommands and flags, as a library: the binary in
//! `main.rs` and the Python package (`python/`) share them, so that a Python call takes the
//! same settings, gives the same answers and fails with the same messages as the command.
//!
//! This is not a stable API for Rust users, whose entry point is the `fcgrasp` crate: it
//! changes with the command line.
//!
//! Every subcommand lives in its own module under `cmd/`; the flags they share are in
//! [`args`]; exit codes in [`exit`]. The user's manual is `docs/cli.md`.

pub mod args;
pub mod cmd;
pub mod exit;
mod output;
mod render;
