//! Project chores, run as `cargo xtask TASK [ARGS]` (the alias lives in
//! `.cargo/config.toml`).
//!
//! Each task is one module with a `run(args)` function; add a task by adding a module and
//! a line to the `match` in [`main`].

mod bench;
mod fixtures;

use std::process::ExitCode;

const USAGE: &str = "\
usage: cargo xtask TASK [ARGS]

tasks:
  fixtures [--check]   write fixtures/objects/*.ply from the built-in generators
                       (--check: only report the ones that are out of date)
  bench [TOPIC] [--quick] [--no-peers]
                       measure closure tests, local search, the thesis examples,
                       planning against sampling, tree against exhaustive and the
                       Python peers; write docs/performance.md and docs/examples.md
                       (re-runs itself in release; --quick: about 3 minutes).
                       TOPIC: all (the default); closure (print the closure-test
                       table of every LP backend); examples (docs/examples.md)
                       ycb (planning on the 78 YCB meshes against random
                       sampling: docs/real-objects.md); scaling (time, nodes
                       and iterations against N = 1e3..1e6: docs/complexity.md
                       and docs/img/scaling-*.svg). With --quick, ycb and
                       scaling run small versions and write no docs.
";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (task, rest) = match args.split_first() {
        Some((task, rest)) => (task.as_str(), rest),
        None => {
            eprint!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    let result = match task {
        "fixtures" => fixtures::run(rest),
        "bench" => bench::run(rest),
        "bench-inner" => bench::run_inner(rest),
        "help" | "-h" | "--help" => {
            print!("{USAGE}");
            Ok(())
        }
        other => {
            eprint!("error: unknown task {other:?}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
