//! `fcgrasp inspect-hand`.

use std::process::ExitCode;

use fcgrasp::kinematics::Sampling;

use crate::args::HandOptions;
use crate::exit;
use crate::output;

/// The help's examples.
pub const EXAMPLES: &str = "Examples:\n  \
    fcgrasp inspect-hand yaskawa\n  \
    fcgrasp inspect-hand fixtures/hands/yaskawa.toml --palm-offset 80 --json\n  \
    fcgrasp inspect-hand allegro.urdf --fingertips link_3.0_tip,link_7.0_tip,link_11.0_tip,link_15.0_tip";

/// `fcgrasp inspect-hand HAND`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The hand: yaskawa (built in), a hand file (.toml) or a URDF (.urdf, with
    /// --fingertips).
    #[arg(value_name = "HAND")]
    pub hand: String,

    #[command(flatten)]
    pub options: HandOptions,

    /// Random joint configurations sampled per finger for the workspace summary.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 20_000,
        allow_negative_numbers = true
    )]
    pub samples: usize,

    /// The seed of the workspace sampling.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0,
        allow_negative_numbers = true
    )]
    pub seed: u64,

    /// Print one JSON document instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<ExitCode> {
    let hand = a.options.load(&a.hand)?;
    let summary = hand
        .summary(Sampling::Random {
            count: a.samples,
            seed: a.seed,
        })
        .map_err(fcgrasp::Error::from)?;
    if a.json {
        output::print_json(&summary)?;
    } else {
        output::print(&summary.to_string())?;
    }
    Ok(exit::ok())
}
