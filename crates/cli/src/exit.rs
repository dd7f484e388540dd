//! Exit codes and error classification.
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success, including `no_solution` (an answer) and `local_minimum` |
//! | 1 | internal failure (an LP backend failed, a bug) |
//! | 2 | bad input or usage (a file, a flag, a grasp that does not fit) |
//! | 3 | `plan`: a budget (iterations, nodes, time) ran out |

use std::fmt;
use std::process::ExitCode;

/// Internal failure.
pub const INTERNAL: u8 = 1;
/// Bad input or usage (clap uses 2 for its own usage errors too).
pub const BAD_INPUT: u8 = 2;
/// The budget ran out before an answer.
pub const BUDGET_EXHAUSTED: u8 = 3;

/// An error in the user's input that the CLI itself found.
#[derive(Debug)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// A [`BadInput`] error.
pub fn bad(message: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(BadInput(message.into()))
}

/// The exit code of an error: 2 when any cause is the user's input, else 1.
pub fn code_of(e: &anyhow::Error) -> u8 {
    for cause in e.chain() {
        if cause.downcast_ref::<BadInput>().is_some() {
            return BAD_INPUT;
        }
        if let Some(e) = cause.downcast_ref::<fcgrasp::Error>() {
            return if e.is_input_error() {
                BAD_INPUT
            } else {
                INTERNAL
            };
        }
    }
    INTERNAL
}

/// True when a cause of `e` is a write to a closed pipe.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The error and its causes on one line, `: `-separated, leaving out a cause whose text
/// the line already holds (many errors print their source in their own message).
pub fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out.replace(['\n', '\r'], " ")
}

/// Success.
pub fn ok() -> ExitCode {
    ExitCode::SUCCESS
}
