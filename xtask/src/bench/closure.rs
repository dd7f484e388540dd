//! Section 1 of the bench, and `cargo xtask bench closure`: the certified closure test per
//! LP backend on seeded pools of random grasps.

use std::hint::black_box;

use fcgrasp_closure::{ClosureOptions, ClosureTester, LpStart, Tolerances, Wrench};
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::{AnySolver, Backend, Builtin, BuiltinDual, BuiltinPrimal, LpSolver};
use fcgrasp_wrench::{ContactModel, WrenchTable};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::common::{frictional, met, object, random_grasp, table, CONE_EDGES, FIXTURE_SEED};
use super::{fmt_ratio, fmt_time, per_call, Dist, Mode, Section, Table};

/// Grasps per closure-test pool.
const POOL: usize = 256;

/// Friction of the frictional closure-test pools (the issue names none; the closure
/// crate's criterion bench uses the same).
const POOL_MU: f64 = 0.5;

/// Issue 3's target for the built-in backend's speed-up over minilp.
const SPEEDUP_TARGET: f64 = 20.0;

/// One closure-test pool: a label, its contact count and model, and the wrench sets.
#[derive(Debug, Clone)]
pub struct Pool {
    /// Short label, e.g. `a: 7 x 1`.
    pub label: String,
    /// The wrench sets.
    pub grasps: Vec<Vec<Wrench>>,
    /// The built-in backend's certified verdicts.
    pub ours: Vec<bool>,
    /// The built-in backend's median time per test, in seconds.
    pub builtin_median: f64,
}

/// The closure section and the pools it measured (the Python peers reuse them).
#[derive(Debug, Clone)]
pub struct ClosureOut {
    /// The report.
    pub section: Section,
    /// The pools.
    pub pools: Vec<Pool>,
}

fn pool(label: &str, table: &WrenchTable, fingers: usize, rng: &mut ChaCha8Rng) -> Pool {
    let mut g = Vec::new();
    let grasps = (0..POOL)
        .map(|_| {
            random_grasp(table.len(), fingers, rng, &mut g);
            let mut ws = Vec::new();
            table.gather(&g, &mut ws);
            ws
        })
        .collect();
    Pool {
        label: label.into(),
        grasps,
        ours: Vec::new(),
        builtin_median: f64::NAN,
    }
}

/// A timed solver: an enabled backend, or one of the built-in solver's two methods alone.
#[derive(Debug, Clone, Copy)]
enum Solver {
    Any(Backend),
    Primal,
    Dual,
}

/// Times `ClosureTester::test` with `solver` on the pool: the time per test, the
/// form-closure verdicts, the errors and the verdicts that differ from the built-in ones.
fn measure<S: LpSolver>(
    mode: &Mode,
    p: &Pool,
    solver: S,
    options: ClosureOptions,
) -> (Dist, usize, usize, usize) {
    let mut tester = ClosureTester::with_options(solver, options);
    let mut fc = 0;
    let mut errors = 0;
    let mut differ = 0;
    for (g, &ours) in p.grasps.iter().zip(&p.ours) {
        match tester.test(g) {
            Ok(v) => {
                fc += usize::from(v.form_closure);
                differ += usize::from(v.form_closure != ours);
            }
            Err(_) => errors += 1,
        }
    }
    let mut i = 0;
    let grasps = &p.grasps;
    let d = per_call(mode, || {
        i = (i + 1) % grasps.len();
        if let Some(g) = grasps.get(i) {
            let _ = black_box(tester.test(black_box(g)).map(|v| v.form_closure));
        }
    });
    (d, fc, errors, differ)
}

/// 1. The certified closure test ([`ClosureTester::test`]) per enabled backend.
pub fn closure(mode: &Mode) -> anyhow::Result<ClosureOut> {
    eprintln!("bench: closure tests");
    let set = object("airfoil")?;
    let mut rng = ChaCha8Rng::seed_from_u64(0x00c1_05e5);
    let t1 = table(&set, ContactModel::Frictionless)?;
    let tf = table(&set, frictional(POOL_MU)?)?;
    let mut pools = vec![
        pool("a: 7 x 1 (frictionless)", &t1, 7, &mut rng),
        pool("b: 4 x 20", &tf, 4, &mut rng),
        pool("c: 5 x 20", &tf, 5, &mut rng),
    ];
    let mut tbl = Table::new(&[
        "case",
        "backend",
        "time per test",
        "ratio to minilp",
        "form-closure",
        "errors",
        "verdicts differing from builtin",
    ]);
    let mut targets = Vec::new();
    for p in &mut pools {
        let mut tester = ClosureTester::new(Builtin);
        p.ours = p
            .grasps
            .iter()
            .map(|g| tester.test(g).map(|v| v.form_closure).unwrap_or(false))
            .collect();
        let seven = p.label.starts_with('a');
        // (name, solver, fast path): with 7 frictionless wrenches the default options
        // decide without an LP whatever the backend, so there the built-in default row is
        // the fast path and every backend's own LP is timed with the fast path off. The
        // built-in solver's primal simplex alone (`BuiltinPrimal`) follows the built-in rows.
        let mut variants: Vec<(String, Solver, bool)> = Vec::new();
        if seven {
            variants.push((
                "builtin (default: 7-wrench fast path, no LP)".into(),
                Solver::Any(Backend::Builtin),
                true,
            ));
        }
        for &b in Backend::available() {
            let name = if seven {
                format!("{} LP (fast path off)", b.name())
            } else {
                format!("{} LP", b.name())
            };
            variants.push((name, Solver::Any(b), !seven));
            if b == Backend::Builtin {
                let off = if seven { ", fast path off" } else { "" };
                variants.push((
                    format!("builtin, primal simplex only (BuiltinPrimal{off})"),
                    Solver::Primal,
                    !seven,
                ));
                variants.push((
                    format!("builtin, dual simplex only (BuiltinDual{off})"),
                    Solver::Dual,
                    !seven,
                ));
            }
        }
        let mut rows: Vec<(String, Dist, usize, usize, usize)> = Vec::new();
        let mut minilp = None;
        for (name, solver, fast_path) in variants {
            let options = ClosureOptions {
                fast_path,
                ..ClosureOptions::default()
            };
            let (d, fc, errors, differ) = match solver {
                Solver::Any(b) => measure(mode, p, AnySolver::new(b)?, options),
                Solver::Primal => measure(mode, p, BuiltinPrimal, options),
                Solver::Dual => measure(mode, p, BuiltinDual, options),
            };
            if let Solver::Any(b) = solver {
                if fast_path && b == Backend::Builtin {
                    p.builtin_median = d.median;
                }
                // minilp's own LP: fast path off on (a), the default elsewhere.
                if b == Backend::Minilp && fast_path != seven {
                    minilp = Some(d.median);
                }
            }
            rows.push((name, d, fc, errors, differ));
        }
        let target = if seven {
            Some(1e-6)
        } else if p.label.starts_with('b') {
            Some(10e-6)
        } else {
            None
        };
        if let (Some(target), Some(m)) = (target, minilp) {
            let speedup = m / p.builtin_median;
            targets.push(format!(
                "{}: builtin {} against a target of at most {} ({}), {} times faster than \
                 minilp's LP against a target of at least 20 ({})",
                p.label,
                fmt_time(p.builtin_median),
                fmt_time(target),
                met(p.builtin_median <= target),
                fmt_ratio(m, p.builtin_median),
                met(speedup >= SPEEDUP_TARGET),
            ));
        }
        for (name, d, fc, errors, differ) in rows {
            tbl.row(vec![
                p.label.clone(),
                name,
                d.show(),
                minilp.map_or("-".into(), |m| fmt_ratio(d.median, m)),
                format!("{fc}/{}", p.grasps.len()),
                errors.to_string(),
                differ.to_string(),
            ]);
        }
    }
    let mut s = Section::new("1. Closure test per LP backend");
    s.para(&format!(
        "The certified test (`ClosureTester::test`: verdict, `||PO||`, `||PQ||`, facet, \
         separating hyperplane and a checked certificate) on pools of {POOL} seeded random \
         grasps of distinct points of `airfoil` (seed {FIXTURE_SEED}); frictional pools use \
         mu = {POOL_MU}, m = {CONE_EDGES}. Each batch cycles through the pool. With the \
         default options the 7-wrench fast path (one LU factorisation, no LP) decides (a) \
         whatever the backend, so (a) shows it once, and every backend's ray-shooting LP \
         with the fast path off. The built-in solver, compiled for AVX2 where the CPU has \
         it (feature `simd`), answers these LPs (all have `b = 1 >= 0`) with its dual \
         simplex from a box start when they have at least {} rows per variable (b and c), \
         and with its primal simplex otherwise (a); the `BuiltinPrimal` and `BuiltinDual` \
         rows force one method. `ratio to minilp` is this row's median over minilp's LP \
         (below 1 is faster). Errors are tests the backend could not certify \
         (`ClosureError`).",
        fcgrasp_lp::builtin::DUAL_MIN_ROWS_PER_VAR
    ));
    s.table(&tbl);
    if !targets.is_empty() {
        s.para(&format!("Targets of issue 3: {}.", targets.join("; ")));
    }
    let (warm_table, warm_note) = neighbour_tests(mode, &set, &tf)?;
    s.table(&warm_table);
    s.para(&warm_note);
    s.table(&rank_kernels(mode, &pools));
    s.para(
        "The rank decides form-closure before any LP (rank 6 is necessary), so it runs on \
         every test. `fcgrasp_closure::rank` is the hand-written diagonally pivoted \
         `L D L^T` of the 6 x 6 Gram matrix on stack arrays; the faer rows compute the same \
         decision with faer 0.24 (sequential): the eigenvalues of the Gram matrix against \
         `rank_tol^2 trace`, and the singular values of the 6 x k matrix `W` against \
         `rank_tol ||W||_F`, building the faer matrix inside the timed call as a caller \
         would. `disagreements` counts grasps whose rank differs from ours.",
    );
    Ok(ClosureOut { section: s, pools })
}

/// A neighbour pair: the moved grasp's wrenches, and the first grasp's LP start without
/// the moved finger's rows (rows only, and rows with the facet).
type Neighbour = (Vec<Wrench>, LpStart, LpStart);

/// `POOL` neighbour pairs of `fingers`-contact grasps: a random grasp, then one finger
/// moved to a random point (`graph: false`) or to a neighbour of its point in the graph
/// (`graph: true`, a candidate of a graph-neighbourhood step).
fn neighbour_pairs(
    set: &PointSet,
    table: &WrenchTable,
    fingers: usize,
    graph: bool,
    rng: &mut ChaCha8Rng,
) -> anyhow::Result<Vec<Neighbour>> {
    let mut tester = ClosureTester::new(Builtin);
    let mut g = Vec::new();
    let mut out = Vec::with_capacity(POOL);
    while out.len() < POOL {
        random_grasp(table.len(), fingers, rng, &mut g);
        let mut ws = Vec::new();
        table.gather(&g, &mut ws);
        tester.summary(&ws)?;
        let f = rng.random_range(0..fingers);
        let to = if graph {
            let near = set.neighbors().of(g[f]);
            if near.is_empty() {
                continue;
            }
            near[rng.random_range(0..near.len())] as usize
        } else {
            rng.random_range(0..table.len())
        };
        if g.contains(&to) {
            continue;
        }
        g[f] = to;
        let mut facet = tester.lp_start();
        facet.rows.retain(|&e| e / CONE_EDGES != f);
        let rows = LpStart::from_rows(facet.rows.clone());
        table.gather(&g, &mut ws);
        out.push((ws, rows, facet));
    }
    Ok(out)
}

/// Section 1's warm-start table: `ClosureTester::summary` against `summary_from` on
/// neighbour pairs.
fn neighbour_tests(
    mode: &Mode,
    set: &PointSet,
    table: &WrenchTable,
) -> anyhow::Result<(Table, String)> {
    let mut rng = ChaCha8Rng::seed_from_u64(0x0000_5eed_0a27);
    let mut ratios = Vec::new();
    let mut tbl = Table::new(&[
        "case",
        "neighbour",
        "start",
        "time per test",
        "ratio to cold",
        "verdicts differing from cold",
    ]);
    for (label, fingers) in [("b: 4 x 20", 4), ("c: 5 x 20", 5)] {
        for graph in [true, false] {
            let pairs = neighbour_pairs(set, table, fingers, graph, &mut rng)?;
            let mut tester = ClosureTester::new(Builtin);
            let cold: Vec<bool> = pairs
                .iter()
                .map(|(ws, _, _)| tester.summary(ws).map(|s| s.form_closure))
                .collect::<Result<_, _>>()?;
            let mut cold_median = f64::NAN;
            for (which, name) in [
                (0, "none (cold)"),
                (1, "basis rows"),
                (2, "basis rows and facet"),
            ] {
                let start = |p: &Neighbour| -> LpStart {
                    match which {
                        0 => LpStart::default(),
                        1 => p.1.clone(),
                        _ => p.2.clone(),
                    }
                };
                let starts: Vec<LpStart> = pairs.iter().map(start).collect();
                let mut differ = 0;
                for ((p, st), &c) in pairs.iter().zip(&starts).zip(&cold) {
                    differ += usize::from(tester.summary_from(&p.0, st)?.form_closure != c);
                }
                let mut i = 0;
                let d = per_call(mode, || {
                    i = (i + 1) % pairs.len();
                    if let (Some(p), Some(st)) = (pairs.get(i), starts.get(i)) {
                        let _ = black_box(
                            tester
                                .summary_from(black_box(&p.0), st)
                                .map(|s| s.form_closure),
                        );
                    }
                });
                if which == 0 {
                    cold_median = d.median;
                } else {
                    ratios.push(d.median / cold_median);
                }
                tbl.row(vec![
                    label.to_string(),
                    if graph {
                        "graph neighbour"
                    } else {
                        "random point"
                    }
                    .to_string(),
                    name.to_string(),
                    d.show(),
                    fmt_ratio(d.median, cold_median),
                    differ.to_string(),
                ]);
            }
        }
    }
    let note = format!(
        "Warm starts (`ClosureTester::summary_from`, issue 20): {POOL} seeded neighbour pairs \
         per row on `airfoil` (mu = {POOL_MU}, m = {CONE_EDGES}): a random grasp, then one \
         finger moved to a neighbour of its point in the point graph (a candidate of a \
         graph-neighbourhood step) or to a random point (a cell step's). The second grasp's \
         `summary` (verdict, `||PO||`, `||PQ||`, rank; no certificate) is timed cold, from \
         the first grasp's optimal basis without the moved finger's rows (`basis rows`: the \
         dual simplex with those rows pivoted in first), and from the basis with the first \
         optimal facet mapped into the new LP (`basis rows and facet`: the primal simplex \
         from that point when it is feasible, else as `basis rows`). A start changes where \
         the simplex begins, never what it certifies: the dual simplex's crash keeps every \
         multiplier >= 0 (its leaving row is the ratio test's), the primal one starts only \
         from a feasible point, and both end under the cold solve's checks (no box row left, \
         every row satisfied, `y >= 0`), so the LP's duals are an optimality certificate \
         exactly as after a cold start; property tests compare warm and cold on random and \
         degenerate neighbour pairs (crates/lp/tests/backends.rs, \
         crates/closure/tests/properties.rs). {}",
        warm_summary(&ratios)
    );
    Ok((tbl, note))
}

/// What the warm-start rows show, from their ratios to the cold test.
fn warm_summary(ratios: &[f64]) -> String {
    let lo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if hi < 0.95 {
        format!(
            "Every warm start was faster than the cold one in this run (ratios {lo:.2} to \
             {hi:.2})."
        )
    } else {
        format!(
            "In this run the warm starts took {lo:.2} to {hi:.2} times the cold test: not \
             faster in every case, so the searches keep cold starts for now (issue 20's \
             target of 1.5 us for a warm-started 4 x 20 neighbour test is not met)."
        )
    }
}

/// The rank decision by the hand-written kernel and by faer, per pool.
fn rank_kernels(mode: &Mode, pools: &[Pool]) -> Table {
    faer::set_global_parallelism(faer::Par::Seq);
    let tol = Tolerances::default();
    let mut tbl = Table::new(&[
        "case",
        "rank kernel",
        "time per rank",
        "ratio to ours",
        "disagreements",
    ]);
    type Kernel = fn(&[Wrench], &Tolerances) -> Option<usize>;
    let kernels: [(&str, Kernel); 3] = [
        (
            "fcgrasp_closure::rank (hand-written pivoted LDL of W W^T)",
            |w, t| fcgrasp_closure::rank(w, t).ok(),
        ),
        ("faer self_adjoint_eigenvalues of W W^T", faer_eig_rank),
        ("faer singular_values of W", faer_svd_rank),
    ];
    for p in pools {
        let ours: Vec<Option<usize>> = p
            .grasps
            .iter()
            .map(|g| fcgrasp_closure::rank(g, &tol).ok())
            .collect();
        let mut base = f64::NAN;
        for (name, kernel) in kernels {
            let differ = p
                .grasps
                .iter()
                .zip(&ours)
                .filter(|(g, o)| kernel(g, &tol) != **o)
                .count();
            let mut i = 0;
            let grasps = &p.grasps;
            let d = per_call(mode, || {
                i = (i + 1) % grasps.len();
                if let Some(g) = grasps.get(i) {
                    let _ = black_box(kernel(black_box(g), &tol));
                }
            });
            if base.is_nan() {
                base = d.median;
            }
            tbl.row(vec![
                p.label.clone(),
                name.to_string(),
                d.show(),
                fmt_ratio(d.median, base),
                differ.to_string(),
            ]);
        }
    }
    tbl
}

/// Rank by faer's eigenvalues of the Gram matrix: `#{lambda > tol^2 trace}`.
fn faer_eig_rank(w: &[Wrench], tol: &Tolerances) -> Option<usize> {
    let g = faer::Mat::<f64>::from_fn(6, 6, |i, j| w.iter().map(|v| v[i] * v[j]).sum());
    let trace: f64 = (0..6).map(|i| g[(i, i)]).sum();
    let eig = g.self_adjoint_eigenvalues(faer::Side::Lower).ok()?;
    Some(
        eig.iter()
            .filter(|&&l| l > tol.rank * tol.rank * trace)
            .count(),
    )
}

/// Rank by faer's singular values of `W` (6 x k): `#{sigma > tol ||W||_F}`.
fn faer_svd_rank(w: &[Wrench], tol: &Tolerances) -> Option<usize> {
    let m = faer::Mat::<f64>::from_fn(6, w.len(), |i, j| w[j][i]);
    let frob = w.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    let sv = m.singular_values().ok()?;
    Some(sv.iter().filter(|&&x| x > tol.rank * frob).count())
}
