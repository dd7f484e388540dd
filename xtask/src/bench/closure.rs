//! Section 1 of the bench, and `cargo xtask bench closure`: the certified closure test per
//! LP backend on seeded pools of random grasps.

use std::hint::black_box;

use fcgrasp_closure::{ClosureOptions, ClosureTester, Tolerances, Wrench};
use fcgrasp_lp::{AnySolver, Backend, Builtin, BuiltinDual, BuiltinPrimal, LpSolver};
use fcgrasp_wrench::{ContactModel, WrenchTable};
use rand::SeedableRng;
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
