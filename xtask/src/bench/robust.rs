//! `cargo xtask bench robust`: what planning for quality costs. The whole default plan
//! (`fcgrasp::Planner`: the portfolio to the first form-closure grasp, then the epsilon
//! search that moves one finger at a time while the L1 epsilon rises) on the families and
//! configurations of `bench tail`, and on the ellipsoid against the first
//! form-closure grasp. Written into `docs/performance.md` as the section [`TITLE`]
//! (replacing it when present), with the picture [`PICTURE`].

use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Context;
use fcgrasp::search::polish::QualityTable;
use fcgrasp::search::Objective;
use fcgrasp::wrench::{TorqueScale, WrenchTable};
use fcgrasp::{Plan, PlanStatus, Planner};
use fcgrasp_geometry::{graph, PointSet};
use plotters::prelude::*;

use super::common::quantile;
use super::provenance::{load_average, machine, source_state, today};
use super::tail::{self, Config, Instance};
use super::{fmt_time, Mode, Section, Table};

/// The section's title in docs/performance.md.
pub const TITLE: &str = "10. Planning for quality";

/// The picture of the epsilon along the improvement path, relative to the workspace root.
pub const PICTURE: &str = "docs/img/quality_epsilon_time.svg";

/// The time limit of every plan.
const LIMIT: Duration = Duration::from_secs(1);

/// The target: p99 of the whole default plan at most this, for N up to [`TARGET_POINTS`].
const TARGET_SECONDS: f64 = 0.05;

/// The point count up to which [`TARGET_SECONDS`] is asked for.
const TARGET_POINTS: usize = 5000;

/// The L1 epsilon at which grasps held in the simulator test.
const HOLD_EPSILON: f64 = 0.03;

/// The ellipsoid's half-axes (mm) and point count.
const ELLIPSOID_AXES: [f64; 3] = [50.0, 35.0, 25.0];
const ELLIPSOID_POINTS: usize = 2000;

/// The built-in object whose improvement paths the picture shows beside the ellipsoid's.
const PICTURE_OBJECT: &str = "revolved";

/// Seeds of each series in the picture.
const PICTURE_SEEDS: u64 = 5;

/// One plan, as the tables use it.
#[derive(Debug, Clone)]
struct Run {
    status: PlanStatus,
    /// Seconds to the first form-closure grasp (`improvement.path[0].seconds`).
    first_seconds: Option<f64>,
    /// Seconds to the final grasp (the last move; the first grasp when none).
    final_seconds: Option<f64>,
    /// Seconds of the whole plan.
    seconds: f64,
    /// L1 epsilon of the first form-closure grasp and of the final one.
    first_epsilon: Option<f64>,
    final_epsilon: Option<f64>,
    moves: usize,
    /// How the epsilon search ended (`local_optimum`, `move_limit`, `time_limit`).
    improvement: Option<&'static str>,
    points: usize,
    /// `(ms, epsilon)` along the improvement path, then the plan's end.
    path: Vec<(f64, f64)>,
}

impl Run {
    fn of(plan: &Plan) -> Run {
        let imp = plan.improvement.as_ref();
        let first = imp.and_then(|i| i.path.first());
        let mut path: Vec<(f64, f64)> = imp
            .map(|i| {
                i.path
                    .iter()
                    .map(|s| (1e3 * s.seconds, s.epsilon))
                    .collect()
            })
            .unwrap_or_default();
        if let Some(&(_, e)) = path.last() {
            path.push((1e3 * plan.elapsed_seconds, e));
        }
        Run {
            status: plan.status,
            first_seconds: first.map(|s| s.seconds),
            final_seconds: imp.and_then(|i| i.path.last()).map(|s| s.seconds),
            seconds: plan.elapsed_seconds,
            first_epsilon: first.map(|s| s.epsilon),
            final_epsilon: plan.quality.as_ref().map(|q| q.epsilon_l1),
            moves: imp.map_or(0, |i| i.moves),
            improvement: imp.map(|i| i.status),
            points: plan.points,
            path,
        }
    }

    fn form_closure(&self) -> bool {
        self.status == PlanStatus::FormClosure
    }
}

/// Seconds to build what the plan builds before it searches and before it polishes: the
/// wrench table (automatic torque scale) and the quality table; the median of three builds.
fn table_seconds(set: &PointSet, c: &Config) -> anyhow::Result<f64> {
    let mut v = Vec::new();
    for _ in 0..3 {
        let t0 = Instant::now();
        let t = WrenchTable::new(set, c.model, TorqueScale::Auto).context("wrench table")?;
        let q = QualityTable::new(set, c.model, t.rho()).context("quality table")?;
        v.push(t0.elapsed().as_secs_f64());
        std::hint::black_box((t, q));
    }
    Ok(quantile(&v, 0.5))
}

/// The planner every run uses: one thread, no trace, the limit, the given objective.
fn planner(set: &PointSet, c: &Config, seed: u64, objective: Objective) -> Planner {
    Planner::new(set.clone())
        .contact_model(c.model)
        .fingers(Some(c.fingers))
        .threads(Some(1))
        .record_trace(false)
        .time_limit(Some(LIMIT))
        .objective(objective)
        .seed(seed)
}

fn plan(set: &PointSet, c: &Config, seed: u64, objective: Objective) -> anyhow::Result<Plan> {
    planner(set, c, seed, objective)
        .plan()
        .with_context(|| format!("planning (seed {seed})"))
}

/// An epsilon with four decimals, or in scientific notation below 10^-3.
fn eps(v: f64) -> String {
    if !v.is_finite() {
        "-".into()
    } else if v == 0.0 || v.abs() >= 1e-3 {
        format!("{v:.4}")
    } else {
        format!("{v:.2e}")
    }
}

fn ratio(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "-".into()
    }
}

/// The runs of one instance in one configuration.
struct Cell {
    family: &'static str,
    instance: String,
    config: &'static str,
    /// Seconds to build the wrench table and the quality table (median of three builds).
    tables: f64,
    runs: Vec<(u64, Run)>,
}

/// A row of the main table over `runs`.
fn row(family: &str, config: &str, runs: &[&Run], tables: &[f64]) -> Vec<String> {
    let whole: Vec<f64> = runs.iter().map(|r| r.seconds).collect();
    let fc: Vec<&&Run> = runs.iter().filter(|r| r.form_closure()).collect();
    let first: Vec<f64> = fc.iter().filter_map(|r| r.first_seconds).collect();
    let last: Vec<f64> = fc.iter().filter_map(|r| r.final_seconds).collect();
    let e0: Vec<f64> = fc.iter().filter_map(|r| r.first_epsilon).collect();
    let e1: Vec<f64> = fc.iter().filter_map(|r| r.final_epsilon).collect();
    let ratios: Vec<f64> = fc
        .iter()
        .filter_map(|r| Some(r.final_epsilon? / r.first_epsilon?))
        .filter(|x| x.is_finite())
        .collect();
    let moves: Vec<f64> = fc.iter().map(|r| r.moves as f64).collect();
    let no_solution = runs
        .iter()
        .filter(|r| r.status == PlanStatus::NoSolution)
        .count();
    let budget = runs
        .iter()
        .filter(|r| r.status == PlanStatus::BudgetExhausted)
        .count();
    let timed_out = fc
        .iter()
        .filter(|r| r.improvement == Some("time_limit"))
        .count();
    let over = whole.iter().filter(|&&t| t > TARGET_SECONDS).count();
    vec![
        family.into(),
        config.into(),
        runs.len().to_string(),
        format!("{no_solution} / {budget}"),
        fmt_time(quantile(tables, 0.5)),
        fmt_time(quantile(&first, 0.5)),
        fmt_time(quantile(&first, 0.99)),
        fmt_time(quantile(&last, 0.5)),
        fmt_time(quantile(&whole, 0.5)),
        fmt_time(quantile(&whole, 0.9)),
        fmt_time(quantile(&whole, 0.99)),
        fmt_time(quantile(&whole, 1.0)),
        over.to_string(),
        eps(quantile(&e0, 0.5)),
        eps(quantile(&e1, 0.5)),
        ratio(quantile(&ratios, 0.5)),
        format!("{:.0}", quantile(&moves, 0.5)),
        timed_out.to_string(),
    ]
}

const HEAD: [&str; 18] = [
    "family",
    "configuration",
    "runs",
    "no solution / budget",
    "tables",
    "first grasp p50",
    "first p99",
    "final grasp p50",
    "whole plan p50",
    "p90",
    "p99",
    "max",
    "> 50 ms",
    "epsilon first (median)",
    "epsilon final (median)",
    "final / first (median)",
    "moves (median)",
    "search ended by the time limit",
];

/// Points on the ellipsoid of half-axes `axes`: a Fibonacci sphere of `n` points mapped
/// onto it, normals `(x/a^2, y/b^2, z/c^2)` normalised, the centre of mass at its centre,
/// the kNN graph.
fn ellipsoid(n: usize, axes: [f64; 3]) -> anyhow::Result<PointSet> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut pos = Vec::with_capacity(n);
    let mut nor = Vec::with_capacity(n);
    for i in 0..n {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let t = golden * i as f64;
        let p = [axes[0] * r * t.cos(), axes[1] * r * t.sin(), axes[2] * z];
        pos.push(p);
        nor.push([
            p[0] / (axes[0] * axes[0]),
            p[1] / (axes[1] * axes[1]),
            p[2] / (axes[2] * axes[2]),
        ]);
    }
    let g = graph::knn(&pos, fcgrasp_geometry::DEFAULT_KNN).context("kNN graph")?;
    PointSet::new(pos, nor, g).context("ellipsoid point set")
}

/// Runs drawn in one colour: a legend label, the colour, each run's `(ms, epsilon)` path.
type PathGroup = (String, RGBColor, Vec<Vec<(f64, f64)>>);

/// The picture: the L1 epsilon against the time since the plan started, along the
/// improvement path of each run (a step per move, a dot per grasp, the line ending at the
/// plan's end), as SVG text.
fn picture(groups: &[PathGroup]) -> anyhow::Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("plotting: {e}");
    let pts = || groups.iter().flat_map(|g| g.2.iter().flatten());
    let (mut xlo, mut xhi, mut yhi) = (f64::INFINITY, 0.0f64, 0.0f64);
    for &(x, y) in pts() {
        if x > 0.0 {
            xlo = xlo.min(x);
            xhi = xhi.max(x);
        }
        yhi = yhi.max(y);
    }
    if !xlo.is_finite() {
        anyhow::bail!("no improvement path to draw");
    }
    let (xlo, xhi, yhi) = (xlo / 1.5, xhi * 1.5, yhi * 1.25);
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (800, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "L1 epsilon along the improvement path (default plan, 7 frictionless)",
                ("sans-serif", 18),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((xlo..xhi).log_scale(), 0.0..yhi)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("time since the plan started (ms, log scale)")
            .y_desc("L1 epsilon")
            .x_label_formatter(&|v| format!("{v}"))
            .y_label_formatter(&|v| format!("{v:.3}"))
            .max_light_lines(1)
            .draw()
            .map_err(|e| err(&e))?;
        for (label, colour, runs) in groups {
            let colour = *colour;
            for (k, run) in runs.iter().enumerate() {
                let mut steps = Vec::new();
                for (i, &(x, y)) in run.iter().enumerate() {
                    if i > 0 {
                        steps.push((x, run[i - 1].1));
                    }
                    steps.push((x, y));
                }
                let s = chart
                    .draw_series(LineSeries::new(steps, colour.stroke_width(2)))
                    .map_err(|e| err(&e))?;
                if k == 0 {
                    s.label(label.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                }
                let dots = run.len().saturating_sub(1);
                chart
                    .draw_series(
                        run.iter()
                            .take(dots)
                            .map(|&(x, y)| Circle::new((x, y), 3, colour.filled())),
                    )
                    .map_err(|e| err(&e))?;
            }
        }
        let held = RGBColor(44, 160, 44);
        chart
            .draw_series(DashedLineSeries::new(
                [(xlo, HOLD_EPSILON), (xhi, HOLD_EPSILON)],
                8,
                5,
                held.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(format!(
                "epsilon {HOLD_EPSILON} (held in the issue's simulator)"
            ))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], held.stroke_width(2))
            });
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(buf)
}

/// Runs the families and the ellipsoid and returns the section; in full mode also writes
/// [`PICTURE`].
pub fn robust(root: &Path, mode: &Mode) -> anyhow::Result<Section> {
    eprintln!("bench: planning for quality");
    let started = Instant::now();
    let load_before = load_average();
    let seeds = mode.seeds();
    // YCB: 78 meshes of 3000 points, the bulk of the run's time.
    let ycb_seeds = if mode.quick { 2 } else { seeds };
    let ellipsoid_seeds: u64 = if mode.quick { 5 } else { 20 };
    let configs = tail::configs()?;
    let builtin = tail::builtin()?;
    let (ycb, ycb_note) = tail::ycb(root, mode);
    let rare = tail::rare()?;
    let degenerate = tail::degenerate()?;
    let families: Vec<(&'static str, Vec<Instance>, u64)> = vec![
        ("built-in", builtin, seeds),
        ("YCB", ycb, ycb_seeds),
        ("rare", rare, seeds),
        ("degenerate", degenerate, seeds),
    ];
    let mut cells: Vec<Cell> = Vec::new();
    for (family, instances, n) in &families {
        for inst in instances {
            for (ci, c) in configs.iter().enumerate() {
                if inst.only.is_some_and(|o| o != ci) {
                    continue;
                }
                let tables = table_seconds(&inst.set, c)?;
                let mut runs = Vec::new();
                for seed in 0..*n {
                    let p = plan(&inst.set, c, seed, Objective::default())?;
                    runs.push((seed, Run::of(&p)));
                }
                cells.push(Cell {
                    family,
                    instance: inst.label.clone(),
                    config: c.label,
                    tables,
                    runs,
                });
            }
            eprintln!(
                "bench robust: {family}: {} done ({:.0} s)",
                inst.label,
                started.elapsed().as_secs_f64()
            );
        }
    }

    // The main table: per family and configuration, then per family.
    let mut tbl = Table::new(&HEAD);
    let mut targets = Table::new(&[
        "family",
        "configuration",
        "instances",
        "largest N",
        "runs",
        "whole plan p99",
        "max",
        "runs > 50 ms",
        "instances with p99 > 50 ms",
        "p99 <= 50 ms",
    ]);
    let mut verdicts = Vec::new();
    for (family, instances, _) in &families {
        if instances.is_empty() {
            continue;
        }
        let of = |f: &dyn Fn(&Cell) -> bool| -> (Vec<&Run>, Vec<f64>) {
            let cs: Vec<&Cell> = cells
                .iter()
                .filter(|x| x.family == *family && f(x))
                .collect();
            (
                cs.iter()
                    .flat_map(|x| x.runs.iter().map(|r| &r.1))
                    .collect(),
                cs.iter().map(|x| x.tables).collect(),
            )
        };
        for c in &configs {
            let (runs, tables) = of(&|x| x.config == c.label);
            if !runs.is_empty() {
                tbl.row(row(family, c.label, &runs, &tables));
            }
        }
        let (runs, tables) = of(&|_| true);
        tbl.row(row(family, "all", &runs, &tables));
        // The target's verdicts, per configuration and for the family: the runs on
        // instances of at most TARGET_POINTS points.
        let mut verdict = |config: Option<&'static str>| -> (bool, String) {
            let cs: Vec<&Cell> = cells
                .iter()
                .filter(|x| x.family == *family && config.is_none_or(|c| x.config == c))
                .filter(|x| x.runs.first().is_some_and(|r| r.1.points <= TARGET_POINTS))
                .collect();
            let whole: Vec<f64> = cs
                .iter()
                .flat_map(|x| x.runs.iter().map(|r| r.1.seconds))
                .collect();
            let p99 = quantile(&whole, 0.99);
            let n_max = cs
                .iter()
                .filter_map(|x| x.runs.first().map(|r| r.1.points))
                .max()
                .unwrap_or(0);
            // Per instance (over its configurations in the row).
            let mut names: Vec<&str> = cs.iter().map(|x| x.instance.as_str()).collect();
            names.sort_unstable();
            names.dedup();
            let slow_instances = names
                .iter()
                .filter(|n| {
                    let t: Vec<f64> = cs
                        .iter()
                        .filter(|x| x.instance == **n)
                        .flat_map(|x| x.runs.iter().map(|r| r.1.seconds))
                        .collect();
                    quantile(&t, 0.99) > TARGET_SECONDS
                })
                .count();
            let met = p99 <= TARGET_SECONDS;
            if !whole.is_empty() {
                targets.row(vec![
                    (*family).into(),
                    config.unwrap_or("all").into(),
                    names.len().to_string(),
                    n_max.to_string(),
                    whole.len().to_string(),
                    fmt_time(p99),
                    fmt_time(quantile(&whole, 1.0)),
                    whole
                        .iter()
                        .filter(|&&t| t > TARGET_SECONDS)
                        .count()
                        .to_string(),
                    format!("{slow_instances} / {}", names.len()),
                    if met { "yes" } else { "no" }.into(),
                ]);
            }
            (
                met,
                format!(
                    "p99 {} over {} plans, N up to {n_max}",
                    fmt_time(p99),
                    whole.len()
                ),
            )
        };
        let mut failing = Vec::new();
        for c in &configs {
            let (met, _) = verdict(Some(c.label));
            if !met
                && cells
                    .iter()
                    .any(|x| x.family == *family && x.config == c.label)
            {
                failing.push(c.label);
            }
        }
        let (met, text) = verdict(None);
        let left_out: Vec<String> = instances
            .iter()
            .filter(|i| i.set.len() > TARGET_POINTS)
            .map(|i| {
                let t: Vec<f64> = cells
                    .iter()
                    .filter(|x| x.family == *family && x.instance == i.label)
                    .flat_map(|x| x.runs.iter().map(|r| r.1.seconds))
                    .collect();
                format!(
                    "{} (N {}, p99 {}) is above N {TARGET_POINTS} and left out",
                    i.label,
                    i.set.len(),
                    fmt_time(quantile(&t, 0.99))
                )
            })
            .collect();
        verdicts.push(format!(
            "**{family}: {}** ({text}{}{}){}",
            if met { "met" } else { "not met" },
            if left_out.is_empty() { "" } else { "; " },
            left_out.join(", "),
            if failing.is_empty() {
                ", met in every configuration".to_string()
            } else {
                format!(", not met in {}", failing.join(", "))
            }
        ));
    }

    // The instances with the most points, over all their configurations and seeds.
    let mut per_instance: BTreeMap<(String, &'static str), Vec<&Run>> = BTreeMap::new();
    for x in &cells {
        per_instance
            .entry((x.instance.clone(), x.family))
            .or_default()
            .extend(x.runs.iter().map(|r| &r.1));
    }
    let mut largest: Vec<(usize, String, &'static str, Vec<&Run>)> = per_instance
        .into_iter()
        .map(|((inst, fam), runs)| (runs.first().map_or(0, |r| r.points), inst, fam, runs))
        .collect();
    // By points, then (the YCB meshes all have 3000) by p99, slowest first.
    let p99_of = |runs: &[&Run]| {
        let t: Vec<f64> = runs.iter().map(|r| r.seconds).collect();
        quantile(&t, 0.99)
    };
    largest.sort_by(|a, b| {
        b.0.cmp(&a.0)
            .then(p99_of(&b.3).total_cmp(&p99_of(&a.3)))
            .then(a.1.cmp(&b.1))
    });
    let mut big = Table::new(&[
        "instance",
        "family",
        "points",
        "runs",
        "first grasp p99",
        "whole plan p50",
        "p99",
        "max",
        "> 50 ms",
    ]);
    for (n, inst, fam, runs) in largest.iter().take(8) {
        let whole: Vec<f64> = runs.iter().map(|r| r.seconds).collect();
        let first: Vec<f64> = runs.iter().filter_map(|r| r.first_seconds).collect();
        big.row(vec![
            inst.clone(),
            (*fam).into(),
            n.to_string(),
            runs.len().to_string(),
            fmt_time(quantile(&first, 0.99)),
            fmt_time(quantile(&whole, 0.5)),
            fmt_time(quantile(&whole, 0.99)),
            fmt_time(quantile(&whole, 1.0)),
            whole
                .iter()
                .filter(|&&t| t > TARGET_SECONDS)
                .count()
                .to_string(),
        ]);
    }

    // The slowest plans.
    let mut all: Vec<(&Cell, u64, &Run)> = cells
        .iter()
        .flat_map(|x| x.runs.iter().map(move |(s, r)| (x, *s, r)))
        .collect();
    all.sort_by(|a, b| b.2.seconds.total_cmp(&a.2.seconds));
    let mut slow = Table::new(&[
        "instance",
        "family",
        "configuration",
        "seed",
        "points",
        "first grasp",
        "whole plan",
        "moves",
        "epsilon first -> final",
        "search ended",
    ]);
    let slowest = families.iter().flat_map(|(family, _, _)| {
        all.iter()
            .filter(move |(x, _, _)| x.family == *family)
            .take(3)
    });
    for (x, seed, r) in slowest {
        slow.row(vec![
            x.instance.clone(),
            x.family.into(),
            x.config.into(),
            seed.to_string(),
            r.points.to_string(),
            r.first_seconds.map_or_else(|| "-".into(), fmt_time),
            fmt_time(r.seconds),
            r.moves.to_string(),
            format!(
                "{} -> {}",
                eps(r.first_epsilon.unwrap_or(f64::NAN)),
                eps(r.final_epsilon.unwrap_or(f64::NAN))
            ),
            r.improvement
                .unwrap_or(match r.status {
                    PlanStatus::NoSolution => "no solution",
                    PlanStatus::BudgetExhausted => "budget",
                    _ => "-",
                })
                .into(),
        ]);
    }

    // The ellipsoid: the first form-closure grasp against the default plan.
    let set = ellipsoid(ELLIPSOID_POINTS, ELLIPSOID_AXES)?;
    let frictionless = configs
        .first()
        .copied()
        .context("the frictionless configuration")?;
    let mut ell = Table::new(&[
        "seed",
        "first plan: epsilon",
        "first plan: time",
        "default plan: first grasp epsilon",
        "final epsilon",
        "final / first",
        "moves",
        "time to first grasp",
        "whole plan",
        "search ended",
    ]);
    let (mut e_first, mut e_final, mut t_first_plan, mut t_default) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut same_first = 0usize;
    let mut rho = f64::NAN;
    let mut ellipsoid_paths = Vec::new();
    let mut unanswered = 0usize;
    for seed in 0..ellipsoid_seeds {
        let f = plan(&set, &frictionless, seed, Objective::First)?;
        let d = plan(&set, &frictionless, seed, Objective::default())?;
        rho = d.torque_scale;
        let r = Run::of(&d);
        let fe = f.quality.as_ref().map_or(f64::NAN, |q| q.epsilon_l1);
        if f.status != PlanStatus::FormClosure || !r.form_closure() {
            unanswered += 1;
        }
        if let (Some(g), Some(imp)) = (&f.grasp, &d.improvement) {
            if imp.path.first().is_some_and(|s| &s.grasp == g) {
                same_first += 1;
            }
        }
        let de = r.final_epsilon.unwrap_or(f64::NAN);
        ell.row(vec![
            seed.to_string(),
            eps(fe),
            fmt_time(f.elapsed_seconds),
            eps(r.first_epsilon.unwrap_or(f64::NAN)),
            eps(de),
            ratio(de / fe),
            r.moves.to_string(),
            r.first_seconds.map_or_else(|| "-".into(), fmt_time),
            fmt_time(r.seconds),
            r.improvement.unwrap_or("-").into(),
        ]);
        e_first.push(fe);
        e_final.push(de);
        t_first_plan.push(f.elapsed_seconds);
        t_default.push(r.seconds);
        if seed < PICTURE_SEEDS {
            ellipsoid_paths.push(r.path);
        }
    }
    let held = |v: &[f64]| v.iter().filter(|&&e| e >= HOLD_EPSILON).count();
    let mut ell_sum = Table::new(&[
        "plan",
        "seeds",
        "epsilon median",
        "min",
        "max",
        &format!("epsilon >= {HOLD_EPSILON}"),
        "time median",
        "max",
    ]);
    for (label, e, t) in [
        (
            "first form-closure grasp (`first`)",
            &e_first,
            &t_first_plan,
        ),
        ("default (`epsilon-l1`)", &e_final, &t_default),
    ] {
        ell_sum.row(vec![
            label.into(),
            e.len().to_string(),
            eps(quantile(e, 0.5)),
            eps(quantile(e, 0.0)),
            eps(quantile(e, 1.0)),
            format!("{} / {}", held(e), e.len()),
            fmt_time(quantile(t, 0.5)),
            fmt_time(quantile(t, 1.0)),
        ]);
    }

    // The picture's other series: the built-in object, frictionless.
    let mut object_paths = Vec::new();
    if let Some(x) = cells
        .iter()
        .find(|x| x.instance == PICTURE_OBJECT && x.config == frictionless.label)
    {
        for (seed, r) in &x.runs {
            if *seed < PICTURE_SEEDS && r.path.len() > 1 {
                object_paths.push(r.path.clone());
            }
        }
    }
    let object_points = cells
        .iter()
        .find(|x| x.instance == PICTURE_OBJECT)
        .and_then(|x| x.runs.first())
        .map_or(0, |r| r.1.points);
    let svg = picture(&[
        (
            format!("ellipsoid 50 x 35 x 25 mm, N {ELLIPSOID_POINTS} (seeds 0-4)"),
            RGBColor(31, 119, 180),
            ellipsoid_paths,
        ),
        (
            format!("{PICTURE_OBJECT}, N {object_points} (seeds 0-4)"),
            RGBColor(214, 39, 40),
            object_paths,
        ),
    ])?;
    // Quick mode leaves docs/ alone and writes the picture under target/.
    let path = if mode.quick {
        root.join("target/quality_epsilon_time.svg")
    } else {
        root.join(PICTURE)
    };
    std::fs::write(&path, svg).with_context(|| format!("writing {}", path.display()))?;

    let total_runs: usize = cells.iter().map(|x| x.runs.len()).sum();
    let mut s = Section::new(TITLE);
    s.para(&format!(
        "Generated by `cargo xtask bench robust` (xtask/src/bench/robust.rs). Machine: {}; \
         {}; {}; load average {} at the start and {} at the end; took {:.0} s.",
        machine(),
        today(),
        source_state(root),
        load_before,
        load_average(),
        started.elapsed().as_secs_f64()
    ));
    s.para(&format!(
        "What the default plan costs now that it plans for quality. Every run is \
         `fcgrasp::Planner::new(object).contact_model(..).fingers(..).threads(Some(1))\
         .record_trace(false).time_limit(Some(1 s)).seed(seed).plan()` with the default \
         objective (`epsilon-l1`): the portfolio to the first form-closure grasp, then the \
         epsilon search (`fcgrasp_search::polish`) that moves one finger at a time to the \
         candidate that most raises the L1 epsilon until no single move does. The whole \
         plan's time is its own `elapsed_seconds`: the wrench table, a one-thread pool, the \
         search, the quality table, the epsilon search and the final grasp's quality, all \
         within the 1 s limit. The time to the first grasp is `improvement.path[0].seconds` \
         (so it includes building the quality table and the first grasp's epsilon); the \
         time to the final grasp is `improvement.path.last().seconds`, when the last move \
         was made (the rest of the plan is the search finding that no single move improves, \
         and the final grasp's quality). The `tables` column is the time to build the \
         wrench table and the quality table alone (median over the row's instances of the \
         median of three builds, outside the plans): the part of the first grasp's time \
         that is not search. The families, objects and configurations are those of \
         section 8 ({}): the built-in objects, the YCB meshes resampled to 3000 points, the \
         rare family (each instance in its one configuration), the degenerate prisms; \
         {seeds} seeds per instance and configuration{}; {total_runs} plans in all. Plans without a form-closure grasp (no solution proved, or a budget ran \
         out) count in the time quantiles but not in the first-grasp, final-grasp, epsilon \
         and move columns; the epsilon search ends at a local optimum unless the time limit \
         stops it (last column). Quantiles are nearest-rank. The torque scale is the default \
         (the object's radius). {ycb_note}",
        if mode.quick {
            "quick mode: fewer objects and seeds"
        } else {
            "full mode"
        },
        if ycb_seeds == seeds {
            String::new()
        } else {
            format!(" (YCB {ycb_seeds})")
        }
    ));
    s.table(&tbl);
    s.para(&format!(
        "The target: p99 of the whole default plan at most {} for N up to {TARGET_POINTS}. \
         Per family: {}.",
        fmt_time(TARGET_SECONDS),
        verdicts.join("; ")
    ));
    s.table(&targets);
    s.para(
        "The instances with the most points (ties, such as the YCB meshes' 3000, slowest p99 \
         first), over all their configurations and seeds:",
    );
    s.table(&big);
    s.para("The three slowest plans of each family:");
    s.table(&slow);
    s.para(&format!(
        "The issue's ellipsoid: half-axes 50, 35 and 25 mm, {ELLIPSOID_POINTS} points of a \
         Fibonacci sphere mapped onto it, normals `(x/a^2, y/b^2, z/c^2)` normalised, the \
         centre of mass at its centre, the kNN graph; 7 frictionless fingers, seeds \
         0..{ellipsoid_seeds}, torque scale the default, the object's radius \
         (rho = {rho:.1} mm). Each seed plans twice with the settings above: with \
         `Objective::First` (the first form-closure grasp, the old behaviour) and with the \
         default objective. The default plan's first grasp is the `first` plan's grasp in \
         {same_first} of {ellipsoid_seeds} seeds; {unanswered} seeds had a plan without a \
         form-closure grasp. Grasps held in the issue's simulator test from epsilon \
         {HOLD_EPSILON}."
    ));
    s.table(&ell);
    s.table(&ell_sum);
    s.para(&format!(
        "![L1 epsilon against time along the improvement path](img/quality_epsilon_time.svg)\n\n\
         `{PICTURE}`: the L1 epsilon against the time since the plan started along the \
         improvement path of the default plan (a dot per grasp, a step per move, the line \
         ending where the plan ends), for seeds 0 to {} of the ellipsoid and of the \
         built-in `{PICTURE_OBJECT}`, 7 frictionless fingers, from the runs above.",
        PICTURE_SEEDS - 1
    ));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::super::common::splice_text;
    use super::*;

    #[test]
    fn ellipsoid_points_lie_on_it_with_outward_normals() -> anyhow::Result<()> {
        let set = ellipsoid(500, ELLIPSOID_AXES)?;
        assert_eq!(set.len(), 500);
        let [a, b, c] = ELLIPSOID_AXES;
        for i in 0..set.len() {
            let p = set.position(i);
            let n = set.normal(i);
            let f = (p[0] / a).powi(2) + (p[1] / b).powi(2) + (p[2] / c).powi(2);
            assert!((f - 1.0).abs() < 1e-9, "point {i} off the surface: {f}");
            assert!(
                p[0] * n[0] + p[1] * n[1] + p[2] * n[2] > 0.0,
                "normal {i} inward"
            );
        }
        Ok(())
    }

    #[test]
    fn splice_keeps_the_sections_in_order() {
        let new = format!("## {TITLE}\n\nnew\n\n");
        let doc = "# P\n\n## 8. A\n\na\n\n## 9. B\n\nb\n";
        assert_eq!(
            splice_text(doc, TITLE, &new),
            format!("# P\n\n## 8. A\n\na\n\n## 9. B\n\nb\n\n{new}")
        );
        let doc = format!("# P\n\n## 8. A\n\na\n\n## {TITLE}\n\nold\n\n## 9. B\n\nb\n");
        assert_eq!(
            splice_text(&doc, TITLE, &new),
            format!("# P\n\n## 8. A\n\na\n\n## 9. B\n\nb\n\n{new}")
        );
        let doc = "# P\n\n## 8. A\n\na\n\n## 11. C\n\nc\n";
        assert_eq!(
            splice_text(doc, TITLE, &new),
            format!("# P\n\n## 8. A\n\na\n\n{new}## 11. C\n\nc\n")
        );
    }

    #[test]
    fn quantiles_nearest_rank() {
        assert!(quantile(&[], 0.5).is_nan());
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5), 2.0);
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 1.0), 3.0);
    }
}
