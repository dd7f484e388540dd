//! `fcgrasp check`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use fcgrasp::{CheckReport, Checker};

use crate::args::{ModelArgs, ObjectArgs};
use crate::exit::{self, bad};
use crate::output::{self, num, nums};

/// The help's examples.
pub const EXAMPLES: &str = "Examples:\n  \
    fcgrasp check builtin:sphere --grasp 0,300,500 --friction 0.5 --json\n  \
    fcgrasp check part.ply --grasps grasps.csv --friction 0.3 --cone-sides 12\n\n\
    --grasps FILE: one grasp per line, point indices separated by commas; blank lines and \
    lines starting with # are skipped. The answers are JSON, one line per grasp, in order.";

/// `fcgrasp check OBJECT --grasp I,J,... | --grasps FILE`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub object: ObjectArgs,

    #[command(flatten)]
    pub model: ModelArgs,

    /// The grasp: point indices (0-based, as `inspect --points` lists them), one per
    /// finger.
    #[arg(
        long,
        value_name = "I,J,...",
        value_delimiter = ',',
        required_unless_present = "grasps",
        conflicts_with = "grasps"
    )]
    pub grasp: Vec<usize>,

    /// A file of grasps, one per line; prints one JSON object per line, in order.
    #[arg(long, value_name = "FILE")]
    pub grasps: Option<PathBuf>,

    /// Print one JSON document instead of a summary.
    #[arg(long)]
    pub json: bool,

    /// Leave out the quality (epsilons and singular values), which costs up to a few
    /// hundred microseconds a grasp.
    #[arg(long)]
    pub no_quality: bool,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<ExitCode> {
    let model = a.model.contact_model()?;
    let solver = a.model.solver()?;
    let (_, loaded) = a.object.load()?;
    let mut checker =
        Checker::new(&loaded.set, model, a.model.torque_scale, solver)?.with_quality(!a.no_quality);
    match &a.grasps {
        Some(path) => {
            let grasps = read_grasps(path)?;
            for (line, g) in &grasps {
                checker
                    .validate(g)
                    .with_context(|| format!("{} line {line}", path.display()))?;
            }
            let mut out = String::new();
            for (line, g) in &grasps {
                let report = checker
                    .check(g)
                    .with_context(|| format!("{} line {line}", path.display()))?;
                out.push_str(&output::json_line(&report)?);
                if out.len() > 1 << 16 {
                    output::print(&out)?;
                    out.clear();
                }
            }
            output::print(&out)?;
        }
        None => {
            let report = checker.check(&a.grasp)?;
            if a.json {
                output::print_json(&report)?;
            } else {
                output::print(&text(&report))?;
            }
        }
    }
    Ok(exit::ok())
}

/// The largest `--grasps` file read: 256 MiB (about ten million grasps of seven
/// fingers); an endless stream is refused once this many bytes were read.
pub const MAX_GRASPS_FILE_BYTES: u64 = 256 << 20;

/// The grasps of a file with their 1-based line numbers.
fn read_grasps(path: &Path) -> anyhow::Result<Vec<(usize, Vec<usize>)>> {
    let bytes = fcgrasp::geometry::io::read_file_bounded(path, MAX_GRASPS_FILE_BYTES)
        .map_err(|e| bad(format!("cannot read {}: {e}", path.display())))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        bad(format!(
            "cannot read {}: not UTF-8 text: {e}",
            path.display()
        ))
    })?;
    let mut grasps = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let mut g = Vec::new();
        for field in t.split(',') {
            let f = field.trim();
            let p = f.parse::<usize>().map_err(|_| {
                bad(format!(
                    "{} line {line_no}: {f:?} is not a point index (expected comma-separated whole numbers)",
                    path.display()
                ))
            })?;
            g.push(p);
        }
        grasps.push((line_no, g));
    }
    Ok(grasps)
}

fn text(r: &CheckReport) -> String {
    let v = &r.verdict;
    let mut s = String::new();
    let _ = writeln!(s, "grasp                  {}", output::grasp(&r.grasp));
    let _ = writeln!(s, "form_closure           {}", v.form_closure);
    let _ = writeln!(s, "po                     {}", num(v.po));
    let _ = writeln!(
        s,
        "pq                     {}",
        v.pq.filter(|x| x.is_finite())
            .map_or("null (unbounded)".into(), num)
    );
    let _ = writeln!(s, "rank                   {}", v.rank);
    let _ = writeln!(
        s,
        "facet                  {}",
        v.facet.map_or("null".into(), |f| format!("({})", nums(&f)))
    );
    let _ = writeln!(
        s,
        "separating_hyperplane  ({})",
        nums(&v.separating_hyperplane)
    );
    let _ = writeln!(
        s,
        "certificate            {}",
        output::certificate(&v.certificate)
    );
    if let Some(q) = &r.quality {
        let _ = writeln!(s, "quality                {}", output::quality(q));
    }
    s
}
