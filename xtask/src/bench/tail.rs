//! `cargo xtask bench tail`: the distribution of the time to the first answer (a
//! form-closure grasp, or the proof that none exists) of the thesis's tree
//! (`root_probes = 0`), random sampling, restarted local search and the default portfolio,
//! per instance family, with the count of runs unanswered within [`LIMIT`]. Written into
//! `docs/performance.md` as the section [`TITLE`] (replacing it when present).
//!
//! Families (each over the four configurations of [`configs`] and seeds `0..seeds`):
//!
//! - **built-in**: the five built-in objects as generated;
//! - **YCB**: the 78 YCB meshes, as `bench ycb` loads them;
//! - **rare**: built-in objects restricted to points whose normal has `n_z` above a
//!   threshold, where form-closure grasps are rare (the table gives the measured rate);
//! - **degenerate**: prisms whose points share a few face normals (a box, a hexagonal and a
//!   triangular prism, an L-shaped bracket), points on face grids kept off the edges.
//!
//! Every run is one thread, built-in LP, `||PO||` heuristic, from a prepared wrench table.

use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Context;
use fcgrasp_closure::ClosureTester;
use fcgrasp_geometry::{graph, PointSet};
use fcgrasp_lp::Builtin;
use fcgrasp_search::{
    multi_start, AllowedSets, HeuristicKind, NoFilter, Problem, SearchOptions, Status,
};
use fcgrasp_tree::{Outcome, Portfolio, PortfolioOptions, TreeOptions, TreeProblem, TreeSearch};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::common::{object, random_grasp};
use super::provenance::{load_average, machine, source_state, today};
use super::{fmt_time, Dist, Mode, Section, Table};

mod degenerate;

pub(super) use degenerate::degenerate;

/// The section's title in docs/performance.md.
pub const TITLE: &str = "8. The planner's tail";

/// Per-run time limit: a run that has not answered by then counts as unanswered.
const LIMIT: Duration = Duration::from_secs(1);

/// The methods compared, in table order.
const METHODS: [&str; 4] = [
    "tree (--probes 0)",
    "random sampling",
    "local restarts",
    "portfolio (default)",
];

/// A contact configuration.
#[derive(Debug, Clone, Copy)]
pub(super) struct Config {
    pub(super) label: &'static str,
    pub(super) model: ContactModel,
    pub(super) fingers: usize,
}

/// The four configurations.
pub(super) fn configs() -> anyhow::Result<Vec<Config>> {
    let c = |mu, m| ContactModel::frictional(mu, m).context("contact model");
    Ok(vec![
        Config {
            label: "7 frictionless",
            model: ContactModel::Frictionless,
            fingers: 7,
        },
        Config {
            label: "3 x mu 0.2 m 20",
            model: c(0.2, 20)?,
            fingers: 3,
        },
        Config {
            label: "4 x mu 0.2 m 20",
            model: c(0.2, 20)?,
            fingers: 4,
        },
        Config {
            label: "3 x mu 0.5 m 8",
            model: c(0.5, 8)?,
            fingers: 3,
        },
    ])
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    Found,
    Proved,
    Unanswered,
}

/// One run.
#[derive(Debug, Clone, Copy)]
struct Run {
    end: End,
    /// Seconds to the answer, or to giving up.
    time: f64,
    /// Tree nodes searched (tree and portfolio).
    nodes: u64,
    tests: u64,
}

/// One object of a family, run in every configuration or only in `only` (an index into
/// [`configs`]).
pub(super) struct Instance {
    pub(super) label: String,
    pub(super) set: PointSet,
    pub(super) only: Option<usize>,
}

/// The runs of one family: `runs[method]`, plus per configuration the proofs' times of the
/// tree and the portfolio (for the proof-speed comparison).
#[derive(Default)]
struct FamilyRuns {
    runs: [Vec<Run>; 4],
    /// (config label, sampling time, portfolio time) for runs both answered.
    pairs: Vec<(&'static str, f64, f64, f64)>,
    /// (tree proof time, portfolio proof time) on instances the tree proved.
    proofs: Vec<(f64, f64)>,
    /// The slowest portfolio run: (time, instance, config, seed).
    slowest: Option<(f64, String, &'static str, u64)>,
    /// The largest overrun of the limit, as a fraction, over unanswered runs.
    overrun: f64,
    /// Points of the largest instance.
    max_points: usize,
}

fn tree_run(set: &PointSet, t: &WrenchTable, c: &Config, seed: u64) -> anyhow::Result<Run> {
    let options = TreeOptions {
        root_probes: 0,
        time_limit: Some(LIMIT),
        ..TreeOptions::default()
    };
    let mut tree = TreeSearch::new(Builtin);
    let t0 = Instant::now();
    let r = tree.run(
        &TreeProblem {
            set,
            table: t,
            fingers: c.fingers,
            filter: &NoFilter,
            heuristic: &HeuristicKind::Po,
            min_epsilon: None,
        },
        &options,
        seed,
    )?;
    Ok(Run {
        end: end_of(&r.outcome),
        time: t0.elapsed().as_secs_f64(),
        nodes: r.stats.nodes_expanded as u64,
        tests: r.stats.fc_tests as u64,
    })
}

fn end_of(o: &Outcome) -> End {
    match o {
        Outcome::FormClosure { .. } => End::Found,
        Outcome::NoSolution(_) => End::Proved,
        Outcome::BudgetExhausted(_) => End::Unanswered,
    }
}

fn sampling_run(t: &WrenchTable, c: &Config, seed: u64) -> anyhow::Result<Run> {
    let mut tester = ClosureTester::new(Builtin);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut g = Vec::with_capacity(c.fingers);
    let t0 = Instant::now();
    let mut tests = 0u64;
    loop {
        if tests.is_multiple_of(16) && t0.elapsed() >= LIMIT {
            return Ok(Run {
                end: End::Unanswered,
                time: t0.elapsed().as_secs_f64(),
                nodes: 0,
                tests,
            });
        }
        random_grasp(t.len(), c.fingers, &mut rng, &mut g);
        tests += 1;
        if tester.summary_grasp(t, &g)?.form_closure {
            return Ok(Run {
                end: End::Found,
                time: t0.elapsed().as_secs_f64(),
                nodes: 0,
                tests,
            });
        }
    }
}

fn local_run(set: &PointSet, t: &WrenchTable, c: &Config, seed: u64) -> anyhow::Result<Run> {
    let t0 = Instant::now();
    let allowed = AllowedSets::all(set.len(), c.fingers);
    let problem = Problem {
        set,
        table: t,
        allowed: &allowed,
        filter: &NoFilter,
    };
    let options = SearchOptions {
        record_trace: false,
        deadline: Some(t0 + LIMIT),
        ..SearchOptions::default()
    };
    let r = multi_start(
        &Builtin,
        &problem,
        &HeuristicKind::Po,
        &options,
        seed,
        usize::MAX,
    )?;
    Ok(Run {
        end: if r.best.status == Status::FormClosure {
            End::Found
        } else {
            End::Unanswered
        },
        time: t0.elapsed().as_secs_f64(),
        nodes: 0,
        tests: r.fc_tests as u64,
    })
}

fn portfolio_run(set: &PointSet, t: &WrenchTable, c: &Config, seed: u64) -> anyhow::Result<Run> {
    let mut options = PortfolioOptions::default();
    options.tree.time_limit = Some(LIMIT);
    options.tree.search.record_trace = false;
    let mut p = Portfolio::new(Builtin);
    let t0 = Instant::now();
    let r = p.run(
        &TreeProblem {
            set,
            table: t,
            fingers: c.fingers,
            filter: &NoFilter,
            heuristic: &HeuristicKind::Po,
            min_epsilon: None,
        },
        &options,
        seed,
    )?;
    Ok(Run {
        end: end_of(&r.outcome),
        time: t0.elapsed().as_secs_f64(),
        nodes: r.stats.tree.nodes_expanded as u64,
        tests: r.stats.fc_tests() as u64,
    })
}

/// Runs the four methods on every instance, configuration and seed. Sampling and restarts
/// cannot prove anything, so on an instance and configuration the tree proved they are not
/// run and count as unanswered.
fn run_family(instances: &[Instance], seeds: u64, family: &str) -> anyhow::Result<FamilyRuns> {
    let mut out = FamilyRuns::default();
    for inst in instances {
        out.max_points = out.max_points.max(inst.set.len());
        for (ci, c) in configs()?.into_iter().enumerate() {
            if inst.only.is_some_and(|o| o != ci) {
                continue;
            }
            let t =
                WrenchTable::new(&inst.set, c.model, TorqueScale::Auto).context("wrench table")?;
            let mut proved = false;
            for seed in 0..seeds {
                let tree = tree_run(&inst.set, &t, &c, seed)?;
                proved |= tree.end == End::Proved;
                let (sampling, local) = if proved {
                    let none = Run {
                        end: End::Unanswered,
                        time: f64::INFINITY,
                        nodes: 0,
                        tests: 0,
                    };
                    (none, none)
                } else {
                    (
                        sampling_run(&t, &c, seed)?,
                        local_run(&inst.set, &t, &c, seed)?,
                    )
                };
                let portfolio = portfolio_run(&inst.set, &t, &c, seed)?;
                if tree.end == End::Proved && portfolio.end == End::Proved {
                    out.proofs.push((tree.time, portfolio.time));
                }
                if sampling.end == End::Found && portfolio.end != End::Unanswered {
                    out.pairs
                        .push((c.label, sampling.time, portfolio.time, tree.time));
                }
                if out.slowest.as_ref().is_none_or(|s| portfolio.time > s.0) {
                    out.slowest = Some((portfolio.time, inst.label.clone(), c.label, seed));
                }
                for (k, r) in [tree, sampling, local, portfolio].into_iter().enumerate() {
                    if r.end == End::Unanswered && r.time.is_finite() {
                        out.overrun = out.overrun.max(r.time / LIMIT.as_secs_f64() - 1.0);
                    }
                    out.runs[k].push(r);
                }
            }
        }
        eprintln!("bench tail: {family}: {} done", inst.label);
    }
    Ok(out)
}

/// The `p` quantile (nearest rank) of the runs' times, unanswered runs counting as slower
/// than any answer (`None` then).
fn quantile(runs: &[Run], p: f64) -> Option<f64> {
    let mut v: Vec<f64> = runs
        .iter()
        .map(|r| {
            if r.end == End::Unanswered {
                f64::INFINITY
            } else {
                r.time
            }
        })
        .collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let i = ((v.len() - 1) as f64 * p).round() as usize;
    v.get(i).copied().filter(|t| t.is_finite())
}

fn quantile_u(mut v: Vec<u64>, p: f64) -> u64 {
    v.sort_unstable();
    let i = ((v.len().max(1) - 1) as f64 * p).round() as usize;
    v.get(i).copied().unwrap_or(0)
}

fn time_cell(t: Option<f64>) -> String {
    t.map_or_else(|| format!("> {}", fmt_time(LIMIT.as_secs_f64())), fmt_time)
}

fn median(v: Vec<f64>) -> f64 {
    Dist::of(v).map_or(f64::NAN, |d| d.median)
}

/// The rare family: built-in objects whose points are restricted to `n_z > t`, each in
/// the one configuration where a random grasp is form-closure about once in 10^4 to 10^6
/// tries (chosen from a scan of thresholds -0.3 to 0.3 over the four configurations with
/// 200 000 draws each; the table of the section gives the measured rates).
pub(super) fn rare() -> anyhow::Result<Vec<Instance>> {
    let mut out = Vec::new();
    for (name, t, config) in RARE {
        let base = object(name)?;
        let keep: Vec<usize> = (0..base.len()).filter(|&i| base.normal(i)[2] > t).collect();
        let sub = base.subset(&keep).context("subset")?;
        let g = graph::knn(sub.positions(), fcgrasp_geometry::DEFAULT_KNN).context("kNN")?;
        out.push(Instance {
            label: format!("{name}, n_z > {t}"),
            set: sub.with_neighbors(g).context("kNN")?,
            only: Some(config),
        });
    }
    Ok(out)
}

/// The rare family's objects, thresholds and configurations (indices into [`configs`]).
const RARE: [(&str, f64, usize); 4] = [
    ("revolved", -0.1, 0),
    ("revolved", -0.05, 0),
    ("revolved", 0.1, 1),
    ("airfoil", 0.05, 3),
];

/// The built-in family: the five built-in objects as generated.
pub(super) fn builtin() -> anyhow::Result<Vec<Instance>> {
    fcgrasp_geometry::generators::NAMES
        .iter()
        .map(|n| {
            Ok(Instance {
                label: (*n).to_string(),
                set: object(n)?,
                only: None,
            })
        })
        .collect()
}

/// The YCB family, as `bench ycb` loads the meshes (quick mode: a few), and a note for
/// the section when the meshes could not be had (the family is then empty).
pub(super) fn ycb(root: &Path, mode: &Mode) -> (Vec<Instance>, String) {
    match super::ycb_meshes::objects(root, mode) {
        Ok(list) => (
            list.into_iter()
                .map(|(label, set)| Instance {
                    label,
                    set,
                    only: None,
                })
                .collect(),
            String::new(),
        ),
        Err(e) => (Vec::new(), format!("The YCB family was skipped: {e:#}. ")),
    }
}

/// The fraction of `draws` seeded random grasps that are form-closure.
fn fc_rate(set: &PointSet, c: &Config, draws: u64) -> anyhow::Result<(u64, u64)> {
    let t = WrenchTable::new(set, c.model, TorqueScale::Auto).context("wrench table")?;
    let mut tester = ClosureTester::new(Builtin);
    let mut rng = ChaCha8Rng::seed_from_u64(12345);
    let mut g = Vec::new();
    let mut hits = 0;
    for _ in 0..draws {
        random_grasp(t.len(), c.fingers, &mut rng, &mut g);
        hits += u64::from(tester.summary_grasp(&t, &g)?.form_closure);
    }
    Ok((hits, draws))
}

/// Runs the families and returns the section.
pub fn tail(root: &Path, mode: &Mode) -> anyhow::Result<Section> {
    eprintln!("bench: the planner's tail");
    let started = Instant::now();
    let load_before = load_average();
    let (builtin_seeds, ycb_seeds, rare_seeds, degenerate_seeds, draws) = if mode.quick {
        (10, 2, 5, 5, 200_000)
    } else {
        (200, 3, 50, 50, 1_000_000)
    };
    let builtin = builtin()?;
    let (ycb, ycb_note) = ycb(root, mode);
    let rare = rare()?;
    let degenerate = degenerate()?;
    let mut rates = Table::new(&[
        "rare instance",
        "points",
        "configuration",
        "form-closure random grasps",
    ]);
    let configs = configs()?;
    for inst in &rare {
        for (ci, c) in configs.iter().enumerate() {
            if inst.only.is_some_and(|o| o != ci) {
                continue;
            }
            let (hits, n) = fc_rate(&inst.set, c, draws)?;
            rates.row(vec![
                inst.label.clone(),
                inst.set.len().to_string(),
                c.label.into(),
                format!("{hits} / {n} ({:.1e})", hits as f64 / n as f64),
            ]);
        }
    }
    let families: Vec<(&str, &[Instance], u64)> = vec![
        ("built-in", &builtin, builtin_seeds),
        ("YCB", &ycb, ycb_seeds),
        ("rare", &rare, rare_seeds),
        ("degenerate", &degenerate, degenerate_seeds),
    ];
    let mut tbl = Table::new(&[
        "family",
        "method",
        "runs",
        "form-closure",
        "proved none",
        "unanswered in 1 s",
        "time median",
        "p90",
        "p99",
        "max",
        "nodes median / p90 / p99 / max",
        "closure tests median",
    ]);
    let mut targets = Table::new(&["family", "target", "measured", "met"]);
    let mut notes = String::new();
    for (name, instances, seeds) in &families {
        if instances.is_empty() {
            continue;
        }
        let fr = run_family(instances, *seeds, name)?;
        for (k, method) in METHODS.iter().enumerate() {
            let runs = &fr.runs[k];
            let count = |e| runs.iter().filter(|r| r.end == e).count();
            let nodes = if k == 0 || k == 3 {
                let v: Vec<u64> = runs.iter().map(|r| r.nodes).collect();
                format!(
                    "{} / {} / {} / {}",
                    quantile_u(v.clone(), 0.5),
                    quantile_u(v.clone(), 0.9),
                    quantile_u(v.clone(), 0.99),
                    quantile_u(v, 1.0)
                )
            } else {
                "-".into()
            };
            let tests: Vec<u64> = runs
                .iter()
                .filter(|r| r.end != End::Unanswered)
                .map(|r| r.tests)
                .collect();
            tbl.row(vec![
                (*name).into(),
                (*method).into(),
                runs.len().to_string(),
                count(End::Found).to_string(),
                count(End::Proved).to_string(),
                count(End::Unanswered).to_string(),
                time_cell(quantile(runs, 0.5)),
                time_cell(quantile(runs, 0.9)),
                time_cell(quantile(runs, 0.99)),
                time_cell(quantile(runs, 1.0)),
                nodes,
                if tests.is_empty() {
                    "-".into()
                } else {
                    quantile_u(tests, 0.5).to_string()
                },
            ]);
        }
        let p = &fr.runs[3];
        let unanswered = p.iter().filter(|r| r.end == End::Unanswered).count();
        let yes = |b: bool| if b { "yes" } else { "no" }.to_string();
        targets.row(vec![
            (*name).into(),
            "0 unanswered within 1 s".into(),
            unanswered.to_string(),
            yes(unanswered == 0),
        ]);
        let p99 = quantile(p, 0.99);
        let max = quantile(p, 1.0);
        targets.row(vec![
            (*name).into(),
            format!("p99 <= 10 ms, max <= 100 ms (N <= {})", fr.max_points),
            format!("{} / {}", time_cell(p99), time_cell(max)),
            yes(p99.is_some_and(|t| t <= 0.01) && max.is_some_and(|t| t <= 0.1)),
        ]);
        if *name == "YCB" {
            for c in &configs {
                let s: Vec<f64> = fr
                    .pairs
                    .iter()
                    .filter(|x| x.0 == c.label)
                    .map(|x| x.1)
                    .collect();
                let q: Vec<f64> = fr
                    .pairs
                    .iter()
                    .filter(|x| x.0 == c.label)
                    .map(|x| x.2)
                    .collect();
                if s.is_empty() {
                    continue;
                }
                let (ms, mq) = (median(s), median(q));
                targets.row(vec![
                    (*name).into(),
                    format!("{}: median time <= sampling's", c.label),
                    format!("{} against {}", fmt_time(mq), fmt_time(ms)),
                    yes(mq <= ms),
                ]);
            }
        }
        if *name == "rare" {
            let s: Vec<f64> = fr.pairs.iter().map(|x| x.1).collect();
            let q: Vec<f64> = fr.pairs.iter().map(|x| x.2).collect();
            let samp = median(
                fr.runs[1]
                    .iter()
                    .map(|r| {
                        if r.end == End::Found {
                            r.time
                        } else {
                            f64::INFINITY
                        }
                    })
                    .collect(),
            );
            let port = quantile(p, 0.5).unwrap_or(f64::INFINITY);
            let ratio = samp / port;
            targets.row(vec![
                (*name).into(),
                "median at least 20 times faster than sampling".into(),
                format!(
                    "{} against {} ({:.1} x; over the {} runs both answered: {} against {})",
                    fmt_time(port),
                    if samp.is_finite() {
                        fmt_time(samp)
                    } else {
                        format!("> {}", fmt_time(LIMIT.as_secs_f64()))
                    },
                    ratio,
                    s.len(),
                    fmt_time(median(q)),
                    fmt_time(median(s)),
                ),
                yes(ratio >= 20.0),
            ]);
        }
        if !fr.proofs.is_empty() {
            let t = median(fr.proofs.iter().map(|x| x.0).collect());
            let q = median(fr.proofs.iter().map(|x| x.1).collect());
            let worst = fr.proofs.iter().map(|x| x.1 / x.0).fold(0.0, f64::max);
            targets.row(vec![
                (*name).into(),
                "no-solution proofs no slower than the tree".into(),
                format!(
                    "median {} against {} over {} proofs (slowest ratio {:.2})",
                    fmt_time(q),
                    fmt_time(t),
                    fr.proofs.len(),
                    worst
                ),
                yes(q <= t * 1.05),
            ]);
        }
        targets.row(vec![
            (*name).into(),
            "time limit honoured within 5 %".into(),
            format!("largest overrun {:.1} % (all methods)", 100.0 * fr.overrun),
            yes(fr.overrun <= 0.05),
        ]);
        if let Some((t, inst, c, seed)) = &fr.slowest {
            let _ = write!(
                notes,
                "{name}: the slowest portfolio run took {} ({inst}, {c}, seed {seed}). ",
                fmt_time(*t)
            );
        }
    }
    let mut s = Section::new(TITLE);
    s.para(&format!(
        "Generated by `cargo xtask bench tail` (xtask/src/bench/tail.rs). Machine: {}; {}; \
         {}; load average {} at the start and {} at the end; took {:.0} s.",
        machine(),
        today(),
        source_state(root),
        load_before,
        load_average(),
        started.elapsed().as_secs_f64()
    ));
    s.para(&format!(
        "The time to the first answer (a form-closure grasp, or the proof that none exists) \
         of four methods, each run alone on one thread from a prepared wrench table (built-in \
         LP, `||PO||` heuristic, the `auto` neighbourhood), with a limit of {} per run. Tree: \
         `TreeSearch::run` with `root_probes = 0` (the thesis's tree). Random sampling: \
         grasps of distinct uniformly random points until one is form-closure. Local \
         restarts: `multi_start` with unbounded starts until one reaches form-closure. \
         Portfolio: `Portfolio::run` with `PortfolioOptions::default()` (what `fcgrasp \
         plan` runs), sampling's head start of {} grasps, then shares 1 : 1 : 2 of the work \
         for sampling, restarts and the tree. Configurations: 7 frictionless; 3 and 4 \
         fingers with mu 0.2 and a 20-sided cone; 3 fingers with mu 0.5 and 8 sides. Seeds \
         per instance and configuration: built-in {builtin_seeds}, YCB {ycb_seeds}, rare \
         {rare_seeds}, degenerate {degenerate_seeds}. Sampling and restarts cannot prove \
         that no grasp exists: on an instance the tree proved they are not run and count \
         as unanswered. Quantiles are nearest-rank over all runs, an unanswered run counting \
         as slower than any answer (`> 1 s`). {ycb_note}",
        fmt_time(LIMIT.as_secs_f64()),
        fcgrasp_tree::HEAD_START,
    ));
    s.table(&tbl);
    s.para("Targets of the tail issue, read off the runs above:");
    s.table(&targets);
    s.para(&format!(
        "The rare family's form-closure rate, from {draws} seeded random grasps per instance \
         and configuration:"
    ));
    s.table(&rates);
    if !notes.is_empty() {
        s.para(notes.trim());
    }
    Ok(s)
}
