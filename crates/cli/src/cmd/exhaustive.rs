//! `fcgrasp exhaustive`.

use std::fmt::Write as _;
use std::process::ExitCode;

use fcgrasp::{ExhaustiveReport, ExhaustiveSettings};

use crate::args::{HandArgs, ModelArgs, ObjectArgs, RunArgs};
use crate::exit::{self, bad};
use crate::output::{self, num, v3, Spinner};

/// The help's examples.
pub const EXAMPLES: &str = "Examples:\n  \
    fcgrasp exhaustive small.ply --friction 0.5 --json\n  \
    fcgrasp exhaustive small.ply --fingers 7 --count-all\n\n\
    It refuses to start when the object has more grasps than --max-grasps: C(800, 7) is \
    about 4e16.";

/// `fcgrasp exhaustive OBJECT`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub object: ObjectArgs,

    #[command(flatten)]
    pub model: ModelArgs,

    /// Fingers (default: 7 frictionless, 3 with friction; with a hand, its finger count).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub fingers: Option<usize>,

    /// Count every form-closure grasp instead of stopping at the first.
    #[arg(long)]
    pub count_all: bool,

    /// Refuse to start when the search space is larger than this.
    #[arg(long, value_name = "N", default_value_t = fcgrasp::DEFAULT_MAX_GRASPS, allow_negative_numbers = true)]
    pub max_grasps: u64,

    #[command(flatten)]
    pub hand: HandArgs,

    #[command(flatten)]
    pub run: RunArgs,

    /// Print one JSON document instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<ExitCode> {
    let (source, loaded) = a.object.load()?;
    let solid = super::plan::collision_solid(&a.hand, &source, &loaded, a.object.seed)?;
    let mut planner = a
        .model
        .planner(loaded.set)?
        .fingers(a.fingers)
        .threads(a.run.threads());
    if let Some(mut hand) = a.hand.load()? {
        match a.hand.palm_placement()? {
            fcgrasp::PalmPlacement::Hand => {}
            fcgrasp::PalmPlacement::Pose(pose) => hand = hand.with_palm(pose)?,
            fcgrasp::PalmPlacement::Sample(_) => {
                return Err(bad(
                    "--palm-poses: exhaustive tests one palm pose; give it with --palm-pose",
                ))
            }
        }
        planner = planner
            .hand_with(hand, a.hand.filter_options()?)
            .collision_solid(solid);
    }
    let settings = ExhaustiveSettings {
        count_all: a.count_all,
        max_grasps: a.max_grasps,
    };
    let spinner = Spinner::start("testing every grasp", a.run.quiet);
    let report = planner.exhaustive(&settings);
    spinner.finish();
    let report = report?;
    if a.json {
        output::print_json(&report)?;
    } else {
        output::print(&text(&report))?;
    }
    Ok(exit::ok())
}

fn text(r: &ExhaustiveReport) -> String {
    let mut s = String::new();
    let status = serde_json::to_value(r.status)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default();
    let _ = writeln!(s, "status          {status}");
    let _ = writeln!(
        s,
        "search space    {} grasps of {} fingers on {} points",
        r.search_space, r.fingers, r.points
    );
    if let Some(g) = &r.grasp {
        let _ = writeln!(s, "grasp           {}", output::grasp(g));
        for (f, c) in r.contacts.iter().enumerate() {
            let _ = writeln!(
                s,
                "  finger {f}: point {} at {} normal {}",
                c.index,
                v3(c.position),
                v3(c.normal)
            );
        }
    }
    let _ = writeln!(s, "grasps tested   {}", r.grasps_tested);
    if let Some(n) = r.form_closure_count {
        let _ = writeln!(s, "form-closure    {n} grasps");
    }
    if let Some(c) = &r.certificate {
        let _ = writeln!(s, "certificate     {}", output::certificate(c));
    }
    let _ = writeln!(s, "elapsed         {} s", num(r.elapsed_seconds));
    s
}
