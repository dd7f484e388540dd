//! `fcgrasp generate`.

use std::path::PathBuf;
use std::process::ExitCode;

use fcgrasp::geometry::{generators, write_ply};
use serde::Serialize;

use crate::exit;
use crate::output;

/// The help's examples.
pub const EXAMPLES: &str = "Examples:\n  \
    fcgrasp generate revolved --out revolved.ply\n  \
    fcgrasp generate sphere --out sphere.ply --seed 3";

/// `fcgrasp generate NAME --out FILE.ply`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The object.
    #[arg(value_name = "NAME", value_parser = clap::builder::PossibleValuesParser::new(generators::NAMES))]
    pub name: String,

    /// The PLY file to write (ASCII; positions, normals and the faces whose edges are the
    /// neighbour graph).
    #[arg(long, value_name = "FILE.ply")]
    pub out: PathBuf,

    /// The seed of the object's grid phase (the airfoil ignores it).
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

#[derive(Serialize)]
struct Report<'a> {
    object: &'a str,
    out: String,
    points: usize,
    faces: usize,
    seed: u64,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<ExitCode> {
    let g = generators::by_name(&a.name, a.seed).map_err(fcgrasp::Error::from)?;
    write_ply(&a.out, &g.set, &g.faces).map_err(fcgrasp::Error::from)?;
    let report = Report {
        object: &a.name,
        out: a.out.display().to_string(),
        points: g.set.len(),
        faces: g.faces.len(),
        seed: a.seed,
    };
    if a.json {
        output::print_json(&report)?;
    } else {
        output::print(&format!(
            "wrote {} ({} points, {} faces) to {}\n",
            report.object, report.points, report.faces, report.out
        ))?;
    }
    Ok(exit::ok())
}
