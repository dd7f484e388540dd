//! `fcgrasp inspect`.

use std::fmt::Write as _;
use std::process::ExitCode;

use fcgrasp::InspectReport;

use crate::args::ObjectArgs;
use crate::exit;
use crate::output::{self, num, v3};

/// The help's examples.
pub const EXAMPLES: &str = "Examples:\n  \
    fcgrasp inspect builtin:sphere\n  \
    fcgrasp inspect part.stl --com mesh --json\n  \
    fcgrasp inspect scan.ply --neighbors knn:6 --points --json";

/// `fcgrasp inspect OBJECT`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub object: ObjectArgs,

    /// Also print every point's position (relative to the centre of mass) and normal, in
    /// index order: the list grasp indices refer to.
    #[arg(long)]
    pub points: bool,

    /// Print one JSON document instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<ExitCode> {
    let (source, loaded) = a.object.load()?;
    let report = InspectReport::new(&source.to_string(), &loaded, a.points);
    if a.json {
        output::print_json(&report)?;
    } else {
        output::print(&text(&report))?;
    }
    Ok(exit::ok())
}

fn text(r: &InspectReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "object          {}", r.object);
    let _ = writeln!(s, "format          {}", r.format.unwrap_or("built-in"));
    let _ = writeln!(s, "points          {}", r.points);
    let _ = writeln!(s, "faces           {}", r.faces);
    let _ = writeln!(
        s,
        "degree          min {}, max {}, mean {}",
        r.degree.min,
        r.degree.max,
        num(r.degree.mean)
    );
    let _ = writeln!(s, "edges           {}", r.edges);
    let _ = writeln!(s, "closed          {}", r.closed);
    let _ = writeln!(s, "center of mass  {}", v3(r.center_of_mass));
    let _ = writeln!(s, "radius          {}", num(r.radius));
    if r.merged_vertices > 0 || r.dropped_faces > 0 {
        let _ = writeln!(
            s,
            "merged          {} vertices merged, {} degenerate faces dropped",
            r.merged_vertices, r.dropped_faces
        );
    }
    if !r.views.is_empty() {
        let sizes: Vec<String> = r.views.iter().map(|n| n.to_string()).collect();
        let _ = writeln!(
            s,
            "views           {} merged ({} points)",
            r.views.len(),
            sizes.join(" + ")
        );
    }
    if let Some(c) = &r.normal_confidence {
        let _ = writeln!(
            s,
            "normals         estimated, planarity min {} median {} mean {}",
            num(c.min),
            num(c.median),
            num(c.mean)
        );
    }
    if r.winding_flipped {
        let _ = writeln!(s, "winding         inward (derived normals were negated)");
    }
    if let (Some(p), Some(n)) = (&r.positions, &r.normals) {
        let _ = writeln!(s, "# index x y z nx ny nz (relative to the centre of mass)");
        for (i, (p, n)) in p.iter().zip(n).enumerate() {
            let _ = writeln!(
                s,
                "{i} {} {} {} {} {} {}",
                p[0], p[1], p[2], n[0], n[1], n[2]
            );
        }
    }
    s
}
