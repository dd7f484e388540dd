//! `cargo xtask bench [TOPIC] [--quick] [--no-peers]`: one seeded run of every
//! performance measurement (or of one topic: `closure`, `examples`), printed as tables and
//! written to `docs/performance.md` and `docs/examples.md`.
//!
//! The measurements run in-process, so they must be optimised: when the xtask itself was
//! built without optimisations (`cargo xtask` builds it in debug), `bench` re-executes
//! itself as `cargo run --release -p xtask --features minilp,good_lp -- bench-inner ARGS`.
//!
//! Timing: every figure is a distribution over batches. A batch runs the measured call
//! in a loop (the count calibrated once so a batch takes about [`Mode::batch_target`]) and
//! records the mean time per call; the tables give the median and the 10th-90th
//! percentile range over batches.

mod cases;
mod closure;
mod common;
mod hands;
mod hard;
mod peers;
mod plot;
mod pointclouds;
mod provenance;
mod quality;
mod robust;
mod scaling;
mod tail;
mod venv;
mod ycb;
mod ycb_meshes;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};

use provenance::{machine, today};

/// The command line this module documents in the generated docs.
const COMMAND_FULL: &str = "cargo xtask bench";
/// The quick variant.
const COMMAND_QUICK: &str = "cargo xtask bench --quick";

/// How much to measure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// `--quick`: fewer batches, seeds and sizes (about 3 minutes on 2 cores).
    pub quick: bool,
    /// Run the Python peers.
    pub peers: bool,
}

impl Mode {
    /// Batches per distribution.
    pub fn batches(&self) -> usize {
        if self.quick {
            7
        } else {
            21
        }
    }

    /// The wall time one batch aims at.
    pub fn batch_target(&self) -> Duration {
        if self.quick {
            Duration::from_millis(15)
        } else {
            Duration::from_millis(60)
        }
    }

    /// Seeds for experiments over seeds.
    pub fn seeds(&self) -> u64 {
        if self.quick {
            5
        } else {
            15
        }
    }
}

/// A distribution of per-call times, in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dist {
    /// The median.
    pub median: f64,
    /// The 10th percentile.
    pub p10: f64,
    /// The 90th percentile.
    pub p90: f64,
}

impl Dist {
    /// The quantiles of `samples` (nearest rank); `None` when empty.
    pub fn of(mut samples: Vec<f64>) -> Option<Dist> {
        if samples.is_empty() {
            return None;
        }
        samples.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let i = ((samples.len() - 1) as f64 * p).round() as usize;
            samples.get(i).copied().unwrap_or(f64::NAN)
        };
        Some(Dist {
            median: q(0.5),
            p10: q(0.1),
            p90: q(0.9),
        })
    }

    /// `median (p10-p90)` with units.
    pub fn show(&self) -> String {
        format!(
            "{} ({}-{})",
            fmt_time(self.median),
            fmt_time(self.p10),
            fmt_time(self.p90)
        )
    }
}

/// The median of integers (the lower middle for even counts).
pub fn median_u(mut v: Vec<u64>) -> Option<u64> {
    v.sort_unstable();
    v.get(v.len().saturating_sub(1) / 2).copied()
}

/// Times `f` per call: one calibration loop of about `mode.batch_target()`, then
/// `mode.batches()` loops of the calibrated count.
pub fn per_call(mode: &Mode, mut f: impl FnMut()) -> Dist {
    let target = mode.batch_target();
    let t = Instant::now();
    let mut n = 0u64;
    while t.elapsed() < target {
        f();
        n += 1;
    }
    let n = n.max(1);
    let samples = (0..mode.batches())
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() / n as f64
        })
        .collect();
    Dist::of(samples).unwrap_or(Dist {
        median: f64::NAN,
        p10: f64::NAN,
        p90: f64::NAN,
    })
}

/// Seconds with a unit chosen for 3 significant figures.
pub fn fmt_time(s: f64) -> String {
    if !s.is_finite() {
        return "-".into();
    }
    let (v, u) = if s < 1e-6 {
        (s * 1e9, "ns")
    } else if s < 1e-3 {
        (s * 1e6, "µs")
    } else if s < 1.0 {
        (s * 1e3, "ms")
    } else {
        (s, "s")
    };
    if v < 10.0 {
        format!("{v:.2} {u}")
    } else if v < 100.0 {
        format!("{v:.1} {u}")
    } else {
        format!("{v:.0} {u}")
    }
}

/// A ratio `a / b` as `x.xx`.
pub fn fmt_ratio(a: f64, b: f64) -> String {
    let r = a / b;
    if !r.is_finite() {
        "-".into()
    } else if r < 10.0 {
        format!("{r:.2}")
    } else {
        format!("{r:.0}")
    }
}

/// A markdown table (also what the terminal shows).
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column headers.
    pub head: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these headers.
    pub fn new(head: &[&str]) -> Self {
        Table {
            head: head.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// Markdown with padded columns (`|` inside a cell is escaped).
    pub fn markdown(&self) -> String {
        let esc =
            |r: &[String]| -> Vec<String> { r.iter().map(|c| c.replace('|', "\\|")).collect() };
        let head = esc(&self.head);
        let rows: Vec<Vec<String>> = self.rows.iter().map(|r| esc(r)).collect();
        let cols = head.len();
        let mut w: Vec<usize> = head.iter().map(|h| h.chars().count()).collect();
        for r in &rows {
            for (i, c) in r.iter().enumerate().take(cols) {
                w[i] = w[i].max(c.chars().count());
            }
        }
        let line = |cells: &[String]| {
            let mut s = String::from("|");
            for (i, width) in w.iter().enumerate() {
                let c = cells.get(i).map(String::as_str).unwrap_or("");
                let pad = width.saturating_sub(c.chars().count());
                let _ = write!(s, " {c}{} |", " ".repeat(pad));
            }
            s.push('\n');
            s
        };
        let mut out = line(&head);
        out.push('|');
        for width in &w {
            let _ = write!(out, "{}|", "-".repeat(width + 2));
        }
        out.push('\n');
        for r in &rows {
            out.push_str(&line(r));
        }
        out
    }
}

/// One section of the report: a heading, prose and tables, in order.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// Heading.
    pub title: String,
    /// Markdown body.
    pub body: String,
}

impl Section {
    /// A section with this heading.
    pub fn new(title: &str) -> Self {
        Section {
            title: title.into(),
            body: String::new(),
        }
    }

    /// Appends a paragraph.
    pub fn para(&mut self, text: &str) {
        self.body.push_str(text.trim());
        self.body.push_str("\n\n");
    }

    /// Appends a table.
    pub fn table(&mut self, t: &Table) {
        self.body.push_str(&t.markdown());
        self.body.push('\n');
    }

    /// Prints the section to stdout.
    pub fn print(&self) {
        println!("## {}\n\n{}", self.title, self.body);
    }

    fn markdown(&self) -> String {
        format!("## {}\n\n{}", self.title, self.body)
    }

    /// The section as markdown, heading included.
    pub fn markdown_text(&self) -> String {
        self.markdown()
    }
}

/// The workspace root (xtask's parent).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// `cargo xtask bench ARGS`: re-executes in release when this build is unoptimised.
pub fn run(args: &[String]) -> anyhow::Result<()> {
    if cfg!(debug_assertions) {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        eprintln!("bench: building the xtask in release (the measurements run in-process)");
        let status = Command::new(cargo)
            .current_dir(workspace_root())
            .args([
                "run",
                "--release",
                "--package",
                "xtask",
                "--features",
                "minilp,good_lp",
                "--",
                "bench-inner",
            ])
            .args(args)
            .status()
            .context("running cargo")?;
        if !status.success() {
            bail!("the release bench run failed ({status})");
        }
        return Ok(());
    }
    run_inner(args)
}

/// What a `bench` run measures: everything, or one topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topic {
    /// Every section; writes every generated doc.
    All,
    /// `bench closure`: the closure-test table (section 1) only, printed.
    Closure,
    /// `bench search`: the local-search step times, sequential against rayon (section 2
    /// of `docs/performance.md`, spliced in with its own provenance; quick: printed only).
    Search,
    /// `bench examples` (or `--examples`): the thesis examples; writes `docs/examples.md`.
    Examples,
    /// `bench ycb`: the YCB objects; writes `docs/real-objects.md` (quick: prints only).
    Ycb,
    /// `bench scaling`: cost against N; writes `docs/complexity.md` and
    /// `docs/img/scaling-*.svg` (quick: prints only).
    Scaling,
    /// `bench hard`: the tree's hard instances (section 7 of `docs/performance.md`),
    /// printed only.
    Hard,
    /// `bench tail`: the planner's time distributions per family (section 8 of
    /// `docs/performance.md`, spliced in; quick: printed only).
    Tail,
    /// `bench quality`: our epsilons against scipy's hull and Dex-Net's
    /// `ferrari_canny_L1`, time and values (section 9 of `docs/performance.md`, spliced
    /// in; quick: printed only).
    Quality,
    /// `bench robust`: the whole default plan (first grasp, then the epsilon search) per
    /// family, and the ellipsoid's epsilons (section 10 of `docs/performance.md` and
    /// `docs/img/quality_epsilon_time.svg`, spliced in; quick: printed only).
    Robust,
    /// `bench pointclouds`: depth views ray-cast from YCB meshes, their estimated normals,
    /// grasps checked on the true surface, the estimator's time (section 11 of
    /// `docs/performance.md` and the tables of `docs/pointclouds.md`, spliced in; quick:
    /// printed only).
    PointClouds,
    /// `bench hands`: hand plans with collision checks on and off, checked independently
    /// (section 12 of `docs/performance.md`, spliced in; quick: printed only).
    Hands,
}

impl Topic {
    fn parse(word: &str) -> Option<Topic> {
        match word {
            "all" => Some(Topic::All),
            "closure" => Some(Topic::Closure),
            "search" => Some(Topic::Search),
            "examples" | "--examples" => Some(Topic::Examples),
            "ycb" => Some(Topic::Ycb),
            "scaling" => Some(Topic::Scaling),
            "hard" => Some(Topic::Hard),
            "tail" => Some(Topic::Tail),
            "quality" => Some(Topic::Quality),
            "robust" => Some(Topic::Robust),
            "pointclouds" => Some(Topic::PointClouds),
            "hands" => Some(Topic::Hands),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Topic::All => "",
            Topic::Closure => " closure",
            Topic::Search => " search",
            Topic::Examples => " examples",
            Topic::Ycb => " ycb",
            Topic::Scaling => " scaling",
            Topic::Hard => " hard",
            Topic::Tail => " tail",
            Topic::Quality => " quality",
            Topic::Robust => " robust",
            Topic::PointClouds => " pointclouds",
            Topic::Hands => " hands",
        }
    }
}

/// `cargo xtask bench TOPIC` for a section of docs/performance.md regenerated alone: the
/// section from `make`, with a provenance line, printed and (full mode) spliced in.
fn splice_alone(
    root: &std::path::Path,
    mode: &Mode,
    topic: &str,
    what: &str,
    make: impl FnOnce() -> anyhow::Result<Section>,
) -> anyhow::Result<()> {
    let started = std::time::Instant::now();
    let load_before = provenance::load_average();
    let mut s = make()?;
    s.para(&format!(
        "This section alone was regenerated by `cargo xtask bench {topic}`. Machine: {}; {}; \
         {}; load average {load_before} at the start and {} at the end; took {:.0} s.",
        provenance::machine(),
        provenance::today(),
        provenance::source_state(root),
        provenance::load_average(),
        started.elapsed().as_secs_f64()
    ));
    print_and_splice(root, mode, &s, what)
}

/// Prints the section and, in full mode, writes it into docs/performance.md.
fn print_and_splice(
    root: &std::path::Path,
    mode: &Mode,
    s: &Section,
    what: &str,
) -> anyhow::Result<()> {
    s.print();
    if !mode.quick {
        common::splice(root, s)?;
        eprintln!("bench: wrote the {what} section into docs/performance.md");
    }
    Ok(())
}

/// `bench-inner [TOPIC] ARGS`: the measurements themselves.
pub fn run_inner(args: &[String]) -> anyhow::Result<()> {
    let mut mode = Mode {
        quick: false,
        peers: true,
    };
    let mut topic = Topic::All;
    for a in args {
        if let Some(t) = Topic::parse(a) {
            topic = t;
            continue;
        }
        match a.as_str() {
            "--quick" => mode.quick = true,
            "--no-peers" => mode.peers = false,
            other => bail!(
                "unknown bench option {other:?} (expected a topic: all, closure, examples, ycb, scaling, hard, tail, quality, robust, pointclouds, hands; \
                 or --quick, --no-peers)"
            ),
        }
    }
    let started = Instant::now();
    let root = workspace_root();
    let command = format!(
        "{COMMAND_FULL}{}{}",
        topic.name(),
        if mode.quick { " --quick" } else { "" }
    );
    match topic {
        Topic::Closure => {
            return splice_alone(&root, &mode, "closure", "closure-test", || {
                Ok(closure::closure(&mode)?.section)
            });
        }
        Topic::Search => {
            return splice_alone(&root, &mode, "search", "local-search", || {
                cases::local_search(&mode)
            });
        }
        Topic::Examples => {
            // docs/examples.md, and section 3 of docs/performance.md.
            return splice_alone(&root, &mode, "examples", "thesis-examples", || {
                let examples = cases::examples(&mode)?;
                write_examples_doc(&root, &command, &examples)?;
                Ok(examples)
            });
        }
        Topic::Hard => {
            hard::hard_instances(&mode)?.print();
            return Ok(());
        }
        Topic::Tail => {
            return print_and_splice(&root, &mode, &tail::tail(&root, &mode)?, "tail");
        }
        Topic::Quality => {
            return print_and_splice(
                &root,
                &mode,
                &quality::quality(&root, &mode)?,
                "grasp-quality",
            );
        }
        Topic::Robust => {
            let s = robust::robust(&root, &mode)?;
            s.print();
            if !mode.quick {
                common::splice(&root, &s)?;
                eprintln!(
                    "bench: wrote the planning-for-quality section into docs/performance.md and {}",
                    robust::PICTURE
                );
            }
            return Ok(());
        }
        Topic::PointClouds => {
            let s = pointclouds::pointclouds(&root, &mode)?;
            s.print();
            if !mode.quick {
                common::splice(&root, &s)?;
                pointclouds::write_doc(&root, &s)?;
                eprintln!(
                    "bench: wrote the point-cloud section into docs/performance.md and docs/pointclouds.md"
                );
            }
            return Ok(());
        }
        Topic::Hands => {
            return print_and_splice(&root, &mode, &hands::hands(&root, &mode)?, "hands");
        }
        Topic::All => {}
        Topic::Ycb => return ycb::run(&root, &mode, &command),
        Topic::Scaling => return scaling::run(&root, &mode, &command),
    }
    let examples = cases::examples(&mode)?;
    examples.print();
    write_examples_doc(&root, &command, &examples)?;
    let mut sections = Vec::new();
    let closure = closure::closure(&mode)?;
    closure.section.print();
    sections.push(closure.section.clone());
    let local = cases::local_search(&mode)?;
    local.print();
    sections.push(local);
    sections.push(examples);
    let sampling = cases::sampling(&mode)?;
    sampling.print();
    sections.push(sampling);
    let exhaustive = cases::tree_vs_exhaustive(&mode)?;
    exhaustive.print();
    sections.push(exhaustive);
    // Quick mode runs the peers only when the rest left time in its 3-minute budget.
    let peer_budget = Duration::from_secs(150);
    let peers = if !mode.peers {
        peers::skipped("skipped (`--no-peers`)")
    } else if mode.quick && started.elapsed() > peer_budget {
        peers::skipped("skipped: quick mode had no time left after the Rust measurements")
    } else {
        peers::run(&root, &mode, &closure.pools)
    };
    peers.print();
    sections.push(peers);
    let hard = hard::hard_instances(&mode)?;
    hard.print();
    sections.push(hard);
    let tail = tail::tail(&root, &mode)?;
    tail.print();
    sections.push(tail);
    let quality = quality::quality(&root, &mode)?;
    quality.print();
    sections.push(quality);
    let robust = robust::robust(&root, &mode)?;
    robust.print();
    sections.push(robust);
    let clouds = pointclouds::pointclouds(&root, &mode)?;
    clouds.print();
    if !mode.quick {
        pointclouds::write_doc(&root, &clouds)?;
    }
    sections.push(clouds);
    let hands = hands::hands(&root, &mode)?;
    hands.print();
    sections.push(hands);
    write_performance_doc(&root, &command, &mode, &sections, started.elapsed())?;
    // Real objects and scaling: full mode writes docs/real-objects.md, docs/complexity.md
    // and the plots; quick mode runs tiny versions that print only, and skips them when
    // the rest used up its 3 minutes.
    if mode.quick && started.elapsed() > Duration::from_secs(160) {
        eprintln!("bench: quick mode had no time left for the ycb and scaling topics");
    } else {
        ycb::run(&root, &mode, &command)?;
        scaling::run(&root, &mode, &command)?;
    }
    eprintln!(
        "bench: done in {:.0} s; wrote docs/performance.md and docs/examples.md",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

fn write_performance_doc(
    root: &Path,
    command: &str,
    mode: &Mode,
    sections: &[Section],
    took: Duration,
) -> anyhow::Result<()> {
    let mut s = String::new();
    s.push_str("# Performance\n\n");
    s.push_str(
        "Generated by `cargo xtask bench` (xtask/src/bench.rs); every number below was \
         measured by the run described here, none typed by hand. Rerun it to refresh this \
         file.\n\n",
    );
    let _ = writeln!(s, "- Machine: {}", machine());
    let _ = writeln!(s, "- Date: {}", today());
    let _ = writeln!(
        s,
        "- Command: `{command}` ({} mode, {} batches per distribution, {} seeds; took {:.0} s). \
         The full run is `{COMMAND_FULL}`; `{COMMAND_QUICK}` is the quick one.",
        if mode.quick { "quick" } else { "full" },
        mode.batches(),
        mode.seeds(),
        took.as_secs_f64()
    );
    s.push_str(
        "- Times are medians with the 10th-90th percentile range over batches in \
         parentheses; a batch is the mean over a calibrated loop of calls.\n\
         - The bench builds the xtask in release with the `minilp` and `good_lp` backends \
         (`cargo run --release -p xtask --features minilp,good_lp -- bench-inner`).\n\n",
    );
    for sec in sections {
        s.push_str(&sec.markdown());
    }
    let path = root.join("docs/performance.md");
    std::fs::write(&path, s).with_context(|| format!("writing {}", path.display()))
}

fn write_examples_doc(root: &Path, command: &str, sec: &Section) -> anyhow::Result<()> {
    let mut s = String::new();
    s.push_str("# The thesis's examples\n\n");
    let _ = writeln!(
        s,
        "Generated by `{command}` (also part of `{COMMAND_FULL}`); machine: {}; {}.\n",
        machine(),
        today()
    );
    s.push_str(include_str!("bench/examples_intro.md"));
    s.push_str(&sec.markdown());
    let path = root.join("docs/examples.md");
    std::fs::write(&path, s).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_dist(samples: &[f64], expected: Option<(f64, f64, f64)>) {
        let d = Dist::of(samples.to_vec()).map(|d| (d.median, d.p10, d.p90));
        assert_eq!(d, expected, "{samples:?}");
    }

    #[test]
    fn quantiles() {
        check_dist(&[], None);
        check_dist(&[3.0], Some((3.0, 3.0, 3.0)));
        check_dist(&[5.0, 1.0, 3.0], Some((3.0, 1.0, 5.0)));
        let ten: Vec<f64> = (0..11).rev().map(f64::from).collect();
        check_dist(&ten, Some((5.0, 1.0, 9.0)));
    }

    fn check_time(s: f64, expected: &str) {
        assert_eq!(fmt_time(s), expected, "{s}");
    }

    #[test]
    fn time_units() {
        check_time(2.5e-9, "2.50 ns");
        check_time(3.8e-5, "38.0 µs");
        check_time(0.482, "482 ms");
        check_time(1.57, "1.57 s");
        check_time(f64::NAN, "-");
    }

    #[test]
    fn table_pads_columns() {
        let mut t = Table::new(&["a", "bb"]);
        t.row(vec!["xyz".into(), "1".into()]);
        t.row(vec!["|x|".into(), String::new()]);
        assert_eq!(
            t.markdown(),
            "| a     | bb |\n|-------|----|\n| xyz   | 1  |\n| \\|x\\| |    |\n"
        );
    }

    #[test]
    fn integer_median() {
        assert_eq!(median_u(vec![]), None);
        assert_eq!(median_u(vec![9, 1, 5]), Some(5));
        assert_eq!(median_u(vec![4, 1, 3, 2]), Some(2));
    }
}
