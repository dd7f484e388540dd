//! `cargo xtask bench scaling`: how the tree's cost grows with the number of points N,
//! on generated objects with N = 1e3 .. 1e6 points, written to `docs/complexity.md` with
//! log-log SVG plots `docs/img/scaling-*.svg` (plotters' SVG backend: text stays `<text>`,
//! so no font files are read).
//!
//! Four instance families, each at every N and several seeds (the seed draws the
//! generator's grid phase and seeds the tree):
//! - two with solutions: the `revolved` object (thesis Example 1) on a `columns x rows`
//!   grid of about N points, with 7 frictionless fingers and with 3 frictional fingers;
//! - two without: points of a generated surface whose outward normals all face upward
//!   steeply enough that every primitive contact force pushes down (`f_z < 0`), so the
//!   wrenches lie in an open half-space and no grasp is form-closure: `revolved` points
//!   with `n_z > 0.05` for 7 frictionless fingers, and `sphere` points with `n_z > 0.5`
//!   for 3 frictional fingers with `mu = 0.5`, where an edge `-n + mu t` of the cone has
//!   `f_z <= -n_z + mu sqrt(1 - n_z^2) < 0` whenever `n_z > mu / sqrt(1 + mu^2) = 0.447`.

use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use fcgrasp_geometry::generators::{revolved, sphere, Generated, RevolvedParams, SphereParams};
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::Builtin;
use fcgrasp_search::{HeuristicKind, NoFilter};
use fcgrasp_tree::{Outcome, TreeOptions, TreeProblem, TreeSearch};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use plotters::prelude::{RGBColor, SeriesLabelPosition};

use super::plot::{log_log_svg, Layout, Series};
use super::provenance::{load_average, machine, source_state, today};
use super::{fmt_time, Dist, Mode, Section, Table};

mod reading;

use reading::reading;

/// Friction coefficient of the frictional families.
pub const MU: f64 = 0.5;

/// Sides of the linearised friction cone.
pub const CONE_SIDES: usize = 8;

/// The least `n_z` of the frictionless no-solution family (as the thesis's `patch`).
pub const NZ_FRICTIONLESS: f64 = 0.05;

/// The least `n_z` of the frictional no-solution family: above `mu / sqrt(1 + mu^2)`
/// (0.447 for `mu = 0.5`), so every cone edge pushes down.
pub const NZ_FRICTIONAL: f64 = 0.5;

/// The sizes of the full run.
const FULL_SIZES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];

/// The sizes of the quick run.
const QUICK_SIZES: [usize; 2] = [1_000, 10_000];

/// Seeds per size in full mode (seeds `0..FULL_SEEDS`).
const FULL_SEEDS: u64 = 7;

/// Seeds per size in quick mode.
const QUICK_SEEDS: u64 = 2;

/// The safety time limit of every tree run; a run that reaches it is reported as
/// `budget`.
const TIME_LIMIT: Duration = Duration::from_secs(60);

/// Timed repetitions of each search (after one untimed warm-up run); the time is their
/// median.
fn repetitions(n: usize) -> usize {
    if n <= 10_000 {
        5
    } else {
        3
    }
}

/// The aspect ratio `columns / rows` of the scaled `revolved` grid (its default 90 x 57).
const REVOLVED_ASPECT: f64 = 90.0 / 57.0;

/// Where the points come from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    /// The whole `revolved` grid.
    Revolved,
    /// `revolved` points with `n_z > bound`.
    RevolvedUp(f64),
    /// `sphere` points with `n_z > bound`.
    SphereUp(f64),
}

/// An instance family.
#[derive(Debug, Clone, Copy)]
struct Family {
    /// Short name (plot legends, file-safe).
    key: &'static str,
    /// Description in the tables.
    label: &'static str,
    source: Source,
    model: ContactModel,
    fingers: usize,
    colour: RGBColor,
}

fn families() -> anyhow::Result<Vec<Family>> {
    let fr = ContactModel::frictional(MU, CONE_SIDES).context("contact model")?;
    Ok(vec![
        Family {
            key: "revolved, 7 frictionless",
            label: "revolved, 7 frictionless (has solutions)",
            source: Source::Revolved,
            model: ContactModel::Frictionless,
            fingers: 7,
            colour: RGBColor(0x1f, 0x77, 0xb4),
        },
        Family {
            key: "revolved, 3 frictional",
            label: "revolved, 3 frictional, mu 0.5, m 8 (has solutions)",
            source: Source::Revolved,
            model: fr,
            fingers: 3,
            colour: RGBColor(0x2c, 0xa0, 0x2c),
        },
        Family {
            key: "revolved n_z > 0.05, 7 frictionless",
            label: "revolved points with n_z > 0.05, 7 frictionless (no solution)",
            source: Source::RevolvedUp(NZ_FRICTIONLESS),
            model: ContactModel::Frictionless,
            fingers: 7,
            colour: RGBColor(0xd6, 0x27, 0x28),
        },
        Family {
            key: "sphere n_z > 0.5, 3 frictional",
            label: "sphere points with n_z > 0.5, 3 frictional, mu 0.5, m 8 (no solution)",
            source: Source::SphereUp(NZ_FRICTIONAL),
            model: fr,
            fingers: 3,
            colour: RGBColor(0x94, 0x67, 0xbd),
        },
    ])
}

/// A `columns x rows` grid of about `n` points with `columns / rows` near `aspect`
/// (`columns` even, at least 4; `rows` at least 2).
fn grid(n: usize, aspect: f64) -> (usize, usize) {
    let c = ((n as f64 * aspect).sqrt() / 2.0).round() as usize * 2;
    let c = c.max(4);
    let r = ((n as f64 / c as f64).round() as usize).max(2);
    (c, r)
}

fn generate(source: Source, n: usize, seed: u64) -> anyhow::Result<Generated> {
    let g = match source {
        Source::Revolved | Source::RevolvedUp(_) => {
            let (columns, rows) = grid(n, REVOLVED_ASPECT);
            revolved(
                &RevolvedParams {
                    columns,
                    rows,
                    ..RevolvedParams::default()
                },
                seed,
            )
        }
        Source::SphereUp(_) => {
            let (columns, rows) = grid(n, 2.0);
            sphere(
                &SphereParams {
                    columns,
                    rows,
                    ..SphereParams::default()
                },
                seed,
            )
        }
    };
    g.with_context(|| format!("generating {n} points"))
}

/// The instance of `family` at size about `n` (exactly `n` for the filtered sources: the
/// first `n` points, in grid order, of a grid large enough to have that many).
fn instance(family: &Family, n: usize, seed: u64) -> anyhow::Result<PointSet> {
    let bound = match family.source {
        Source::Revolved => return Ok(generate(family.source, n, seed)?.set),
        Source::RevolvedUp(b) | Source::SphereUp(b) => b,
    };
    let mut total = n;
    for _ in 0..12 {
        let set = generate(family.source, total, seed)?.set;
        let keep: Vec<usize> = (0..set.len())
            .filter(|&i| set.normal(i)[2] > bound)
            .collect();
        if keep.len() >= n {
            let keep = keep.get(..n).context("slicing the kept points")?;
            return set.subset(keep).context("subset");
        }
        let fraction = (keep.len().max(1) as f64 / set.len() as f64).max(1e-3);
        total = ((n as f64 / fraction) * 1.05).ceil() as usize + 16;
    }
    bail!("no grid gave {n} points with n_z > {bound}")
}

/// One tree run at one size and seed.
#[derive(Debug, Clone)]
struct Run {
    outcome: &'static str,
    time: f64,
    setup: f64,
    iterations: u64,
    nodes: u64,
    tests: u64,
}

/// All runs of one family at one size.
#[derive(Debug, Clone)]
struct Point {
    n: usize,
    runs: Vec<Run>,
}

fn run_one(family: &Family, n: usize, seed: u64) -> anyhow::Result<(usize, Run)> {
    let t0 = Instant::now();
    let set = instance(family, n, seed)?;
    let table = WrenchTable::new(&set, family.model, TorqueScale::Auto).context("wrench table")?;
    let setup = t0.elapsed().as_secs_f64();
    let options = TreeOptions {
        time_limit: Some(TIME_LIMIT),
        ..TreeOptions::default()
    };
    let mut tree = TreeSearch::new(Builtin);
    let mut go = || {
        let t0 = Instant::now();
        let r = tree.run(
            &TreeProblem {
                set: &set,
                table: &table,
                fingers: family.fingers,
                filter: &NoFilter,
                heuristic: &HeuristicKind::Po,
                min_epsilon: None,
            },
            &options,
            seed,
        );
        (r, t0.elapsed().as_secs_f64())
    };
    // One untimed run allocates the search's scratch; the runs are deterministic, so the
    // timed repetitions repeat the same search.
    go().0?;
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repetitions(n) {
        let (r, t) = go();
        times.push(t);
        last = Some(r?);
    }
    let r = last.context("no repetitions")?;
    let time = Dist::of(times).map_or(f64::NAN, |d| d.median);
    let outcome = match r.outcome {
        Outcome::FormClosure { .. } => "form-closure",
        Outcome::NoSolution(_) => "no solution (proved)",
        Outcome::BudgetExhausted(_) => "budget",
    };
    Ok((
        set.len(),
        Run {
            outcome,
            time,
            setup,
            iterations: r.stats.iterations as u64,
            nodes: r.stats.nodes_expanded as u64,
            tests: r.stats.fc_tests as u64,
        },
    ))
}

/// Median, min and max of integers as `f64`.
fn spread_u(v: &[u64]) -> (f64, f64, f64) {
    let mut s: Vec<u64> = v.to_vec();
    s.sort_unstable();
    let med = s.get(s.len().saturating_sub(1) / 2).copied().unwrap_or(0);
    let lo = s.first().copied().unwrap_or(0);
    let hi = s.last().copied().unwrap_or(0);
    (med as f64, lo as f64, hi as f64)
}

/// Median and p10-p90 of times.
fn spread_t(runs: &[Run], f: impl Fn(&Run) -> f64) -> (f64, f64, f64) {
    Dist::of(runs.iter().map(f).collect())
        .map_or((f64::NAN, f64::NAN, f64::NAN), |d| (d.median, d.p10, d.p90))
}

/// The least-squares slope of `log10 y` against `log10 x` over the points with `y > 0`;
/// `None` with fewer than two such points or a single x.
pub fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.log10(), y.log10()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let k = logs.len() as f64;
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / k;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / k;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Slopes below this in magnitude print as `0.00` (not `-0.00`).
const SLOPE_ZERO: f64 = 0.005;

fn fmt_slope(s: Option<f64>) -> String {
    s.map_or("-".into(), |s| {
        format!("{:.2}", if s.abs() < SLOPE_ZERO { 0.0 } else { s })
    })
}

/// `median (lo-hi)` of integers.
fn show_u((m, lo, hi): (f64, f64, f64)) -> String {
    if lo == hi {
        format!("{m:.0}")
    } else {
        format!("{m:.0} ({lo:.0}-{hi:.0})")
    }
}

/// Medians per family: `(n, time, iterations, nodes, tests, time per iteration)`.
#[derive(Debug, Clone, Copy)]
struct Medians {
    n: f64,
    time: f64,
    iterations: f64,
    nodes: f64,
    tests: f64,
    per_iteration: f64,
}

fn medians(p: &Point) -> Medians {
    let it: Vec<u64> = p.runs.iter().map(|r| r.iterations).collect();
    let per: Vec<f64> = p
        .runs
        .iter()
        .filter(|r| r.iterations > 0)
        .map(|r| r.time / r.iterations as f64)
        .collect();
    Medians {
        n: p.n as f64,
        time: spread_t(&p.runs, |r| r.time).0,
        iterations: spread_u(&it).0,
        nodes: spread_u(&p.runs.iter().map(|r| r.nodes).collect::<Vec<_>>()).0,
        tests: spread_u(&p.runs.iter().map(|r| r.tests).collect::<Vec<_>>()).0,
        per_iteration: Dist::of(per).map_or(f64::NAN, |d| d.median),
    }
}

/// Runs the topic: measures, prints, and writes `docs/complexity.md` and
/// `docs/img/scaling-*.svg` (full mode) or `target/bench/scaling-*.svg` (quick mode, no
/// doc).
pub fn run(root: &Path, mode: &Mode, command: &str) -> anyhow::Result<()> {
    eprintln!("bench: scaling");
    let started = Instant::now();
    let load_start = load_average();
    let source = source_state(root);
    let sizes: &[usize] = if mode.quick {
        &QUICK_SIZES
    } else {
        &FULL_SIZES
    };
    let seeds = if mode.quick { QUICK_SEEDS } else { FULL_SEEDS };
    let families = families()?;
    let mut data: Vec<Vec<Point>> = Vec::new();
    for family in &families {
        let mut points = Vec::new();
        for &n in sizes {
            let mut runs = Vec::new();
            let mut actual = n;
            for seed in 0..seeds {
                eprintln!("bench: scaling {} N={n} seed {seed}", family.key);
                let (len, r) = run_one(family, n, seed)?;
                actual = len;
                runs.push(r);
            }
            points.push(Point { n: actual, runs });
        }
        data.push(points);
    }
    let took = started.elapsed();

    let mut tbl = Table::new(&[
        "instance",
        "N",
        "outcomes",
        "tree time",
        "iterations",
        "nodes",
        "closure tests",
        "time per iteration",
        "setup (generate + wrench table)",
    ]);
    for (family, points) in families.iter().zip(&data) {
        for p in points {
            let mut outcomes: Vec<(&str, usize)> = Vec::new();
            for r in &p.runs {
                match outcomes.iter_mut().find(|(o, _)| *o == r.outcome) {
                    Some(e) => e.1 += 1,
                    None => outcomes.push((r.outcome, 1)),
                }
            }
            let (t, t10, t90) = spread_t(&p.runs, |r| r.time);
            let per: Vec<f64> = p
                .runs
                .iter()
                .filter(|r| r.iterations > 0)
                .map(|r| r.time / r.iterations as f64)
                .collect();
            tbl.row(vec![
                family.label.into(),
                p.n.to_string(),
                outcomes
                    .iter()
                    .map(|(o, k)| format!("{o} {k}/{}", p.runs.len()))
                    .collect::<Vec<_>>()
                    .join(", "),
                format!("{} ({}-{})", fmt_time(t), fmt_time(t10), fmt_time(t90)),
                show_u(spread_u(
                    &p.runs.iter().map(|r| r.iterations).collect::<Vec<_>>(),
                )),
                show_u(spread_u(
                    &p.runs.iter().map(|r| r.nodes).collect::<Vec<_>>(),
                )),
                show_u(spread_u(
                    &p.runs.iter().map(|r| r.tests).collect::<Vec<_>>(),
                )),
                Dist::of(per).map_or("-".into(), |d| d.show()),
                fmt_time(spread_t(&p.runs, |r| r.setup).0),
            ]);
        }
    }

    let all_medians: Vec<Vec<Medians>> = data
        .iter()
        .map(|pts| pts.iter().map(medians).collect())
        .collect();
    let mut slopes = Table::new(&[
        "instance",
        "time",
        "iterations",
        "nodes",
        "closure tests",
        "time per iteration",
    ]);
    let slope_of = |m: &[Medians], f: &dyn Fn(&Medians) -> f64| {
        log_log_slope(&m.iter().map(|x| (x.n, f(x))).collect::<Vec<_>>())
    };
    for (family, m) in families.iter().zip(&all_medians) {
        slopes.row(vec![
            family.label.into(),
            fmt_slope(slope_of(m, &|x| x.time)),
            fmt_slope(slope_of(m, &|x| x.iterations)),
            fmt_slope(slope_of(m, &|x| x.nodes)),
            fmt_slope(slope_of(m, &|x| x.tests)),
            fmt_slope(slope_of(m, &|x| x.per_iteration)),
        ]);
    }

    // Plots.
    let series = |f: &dyn Fn(&Point) -> (f64, f64, f64)| -> Vec<Series> {
        families
            .iter()
            .zip(&data)
            .map(|(fam, pts)| {
                (
                    fam.key.to_string(),
                    fam.colour,
                    pts.iter()
                        .map(|p| {
                            let (m, lo, hi) = f(p);
                            (p.n as f64, m, lo, hi)
                        })
                        .collect(),
                )
            })
            .collect()
    };
    let plots = [
        (
            "scaling-time.svg",
            log_log_svg(
                "Tree search time against N (median, p10-p90)",
                "time (s)",
                &series(&|p| spread_t(&p.runs, |r| r.time)),
                Layout {
                    legend: SeriesLabelPosition::LowerRight,
                    dodge: false,
                },
            )?,
        ),
        (
            "scaling-iterations.svg",
            log_log_svg(
                "Local-search iterations against N (median, min-max)",
                "iterations",
                &series(&|p| spread_u(&p.runs.iter().map(|r| r.iterations).collect::<Vec<_>>())),
                Layout {
                    legend: SeriesLabelPosition::UpperLeft,
                    dodge: true,
                },
            )?,
        ),
        (
            "scaling-nodes.svg",
            log_log_svg(
                "Tree nodes searched against N (median, min-max)",
                "nodes",
                &series(&|p| spread_u(&p.runs.iter().map(|r| r.nodes).collect::<Vec<_>>())),
                Layout {
                    legend: SeriesLabelPosition::UpperLeft,
                    dodge: true,
                },
            )?,
        ),
    ];
    let plot_dir = if mode.quick {
        root.join("target/bench")
    } else {
        root.join("docs/img")
    };
    std::fs::create_dir_all(&plot_dir)
        .with_context(|| format!("creating {}", plot_dir.display()))?;
    for (name, svg) in &plots {
        let path = plot_dir.join(name);
        std::fs::write(&path, svg).with_context(|| format!("writing {}", path.display()))?;
    }

    let mut s = Section::new("Scaling: cost against the number of points");
    s.para(&format!(
        "N = {} (the revolved grids are `columns x rows` with `columns / rows` about 90/57, \
         so N is within a fraction of a percent of the target; the filtered instances are \
         the first N points, in grid order, of a grid with enough points passing the \
         filter), seeds 0..{seeds} per N (the seed draws the grid's phase and seeds the \
         tree). Tree: `TreeSearch::run` with `TreeOptions::default()` (the `auto` \
         neighbourhood, which is `cell` for `||PO||`; one start per node; union pruning) and a {}-s safety time limit, `||PO||` \
         heuristic, built-in LP backend, one thread. Each search runs once untimed (scratch \
         allocation), then 5 times (N <= 1e4) or 3 times (larger N), and its time is the \
         median of those; `tree time` is the median (p10-p90) of that over seeds; counts are median (min-max). `setup` (generating the points \
         and the wrench table) is not part of the tree time. Measuring took {:.0} s; the \
         load average (1, 5, 15 min) was {load_start} at the start and {} at the end.",
        sizes
            .iter()
            .map(|n| format!("{n}"))
            .collect::<Vec<_>>()
            .join(", "),
        TIME_LIMIT.as_secs(),
        took.as_secs_f64(),
        load_average()
    ));
    s.table(&tbl);
    s.para(
        "Log-log slopes: the least-squares slope of log10(median) against log10(N) over the \
         sizes above (a slope of 1 is linear growth, 0 is none; `-` where a median is 0):",
    );
    s.table(&slopes);
    let plot_rel = if mode.quick { "../target/bench" } else { "img" };
    s.para(&format!(
        "![time against N]({plot_rel}/scaling-time.svg)\n\n\
         ![iterations against N]({plot_rel}/scaling-iterations.svg)\n\n\
         ![nodes against N]({plot_rel}/scaling-nodes.svg)"
    ));
    let reading = reading(&families, &all_medians, &data);
    s.para(&reading);
    s.print();
    if mode.quick {
        eprintln!(
            "bench: quick mode, docs/complexity.md not written; plots in {}",
            plot_dir.display()
        );
        return Ok(());
    }
    let mut doc = String::new();
    doc.push_str("# Complexity: how the cost grows with N\n\n");
    let _ = writeln!(
        doc,
        "Generated by `{command}` (xtask/src/bench/scaling.rs); every number below was \
         measured by the run described here, and the reading at the end is computed from \
         them. Rerun it to refresh this file and the plots; `cargo xtask bench scaling \
         --quick` runs N up to 1e4 and writes nothing under docs/.\n"
    );
    let _ = writeln!(doc, "- Machine: {}", machine());
    let _ = writeln!(doc, "- Date: {}", today());
    let _ = writeln!(doc, "- Source: {source}\n");
    doc.push_str(&s.markdown());
    let path = root.join("docs/complexity.md");
    std::fs::write(&path, doc).with_context(|| format!("writing {}", path.display()))?;
    eprintln!("bench: wrote docs/complexity.md and docs/img/scaling-*.svg");
    Ok(())
}

/// `C(n, k)` as a float (for orders of magnitude).
pub fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_slope(points: &[(f64, f64)], expected: Option<f64>) {
        let got = log_log_slope(points);
        match (got, expected) {
            (Some(g), Some(e)) => assert!((g - e).abs() < 1e-9, "{points:?}: {g} vs {e}"),
            _ => assert_eq!(got, expected, "{points:?}"),
        }
    }

    #[test]
    fn slopes() {
        check_slope(&[], None);
        check_slope(&[(10.0, 1.0)], None);
        check_slope(&[(10.0, 1.0), (10.0, 2.0)], None);
        check_slope(&[(1e3, 1.0), (1e4, 10.0), (1e5, 100.0)], Some(1.0));
        check_slope(&[(1e3, 4.0), (1e6, 4.0)], Some(0.0));
        check_slope(&[(1e2, 1e4), (1e4, 1.0)], Some(-2.0));
        // A zero median is left out.
        check_slope(&[(1e3, 0.0), (1e4, 2.0), (1e5, 20.0)], Some(1.0));
    }

    fn check_grid(n: usize, aspect: f64, expected: (usize, usize)) {
        assert_eq!(grid(n, aspect), expected, "{n} at {aspect}");
    }

    #[test]
    fn grids() {
        check_grid(1000, REVOLVED_ASPECT, (40, 25));
        check_grid(5130, REVOLVED_ASPECT, (90, 57));
        check_grid(1, 1.0, (4, 2));
        check_grid(800, 2.0, (40, 20));
    }

    #[test]
    fn binomials() {
        assert_eq!(binomial(5, 2), 10.0);
        assert_eq!(binomial(3, 5), 0.0);
        assert_eq!(binomial(24, 7), 346_104.0);
    }
}
