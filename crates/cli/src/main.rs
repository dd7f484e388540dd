//! `fcgrasp`: form-closure grasps on 3-D objects from the shell.
//!
//! Every subcommand lives in its own module under `cmd/`; the flags they share are in
//! [`args`]; exit codes in [`exit`]. The user's manual is `docs/cli.md`.
//!
//! Architecture invariant: only this crate knows about the terminal (progress, colours,
//! exit codes); everything it prints comes from the `fcgrasp` crate's reports.

use fcgrasp_cli::{cmd, exit};

use std::panic::{self, AssertUnwindSafe};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Complete, certified form-closure grasp synthesis on 3-D point sets.
#[derive(Debug, Parser)]
#[command(
    name = "fcgrasp",
    version,
    propagate_version = true,
    after_help = "Examples:\n  \
        fcgrasp plan builtin:revolved --json\n  \
        fcgrasp check builtin:sphere --grasp 0,100,200 --friction 0.5\n  \
        fcgrasp inspect my-part.stl --com mesh\n\n\
        Exit codes: 0 success (including no_solution), 1 internal failure, 2 bad input or \
        usage, 3 budget exhausted."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print an object's point count, neighbour degrees, closedness, centre of mass and
    /// radius (and with --points, every point).
    #[command(after_help = cmd::inspect::EXAMPLES)]
    Inspect(cmd::inspect::Args),
    /// Print a hand's fingers, joints, limits and reachable workspaces.
    #[command(after_help = cmd::inspect_hand::EXAMPLES)]
    InspectHand(cmd::inspect_hand::Args),
    /// Write one of the thesis's objects to a PLY file.
    #[command(after_help = cmd::generate::EXAMPLES)]
    Generate(cmd::generate::Args),
    /// Test whether given grasps are form-closure, with certificates.
    #[command(after_help = cmd::check::EXAMPLES)]
    Check(cmd::check::Args),
    /// Plan a form-closure grasp (the complete tree search, or the local search alone).
    #[command(after_help = cmd::plan::EXAMPLES)]
    Plan(cmd::plan::Args),
    /// Test every grasp of a small object (the baseline the tree is checked against).
    #[command(after_help = cmd::exhaustive::EXAMPLES)]
    Exhaustive(cmd::exhaustive::Args),
    /// Plan every entry of a JSON Lines manifest, resumably, into a JSON Lines file.
    #[command(after_help = cmd::batch::EXAMPLES)]
    Batch(cmd::batch::Args),
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Inspect(a) => cmd::inspect::run(&a),
        Command::InspectHand(a) => cmd::inspect_hand::run(&a),
        Command::Generate(a) => cmd::generate::run(&a),
        Command::Check(a) => cmd::check::run(&a),
        Command::Plan(a) => cmd::plan::run(&a),
        Command::Exhaustive(a) => cmd::exhaustive::run(&a),
        Command::Batch(a) => cmd::batch::run(&a),
    }
}

fn main() -> ExitCode {
    panic::set_hook(Box::new(|info| {
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        let place = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("error: internal failure (a bug in fcgrasp): {message}{place}");
    }));
    // Usage errors print clap's message and exit with code 2 here.
    let cli = Cli::parse();
    match panic::catch_unwind(AssertUnwindSafe(|| run(cli))) {
        Ok(Ok(code)) => code,
        // A closed pipe (`fcgrasp plan ... | head`) is the reader's choice, not an error:
        // stop quietly, as ripgrep and the coreutils do.
        Ok(Err(e)) if exit::is_broken_pipe(&e) => exit::ok(),
        Ok(Err(e)) => {
            eprintln!("error: {}", exit::one_line(&e));
            ExitCode::from(exit::code_of(&e))
        }
        Err(_) => ExitCode::from(exit::INTERNAL),
    }
}
