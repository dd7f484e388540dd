//! Time per closure test for every enabled LP backend on three grasp shapes:
//!
//! - (a) 7 frictionless contacts,
//! - (b) 4 contacts x 20 cone edges (80 wrenches),
//! - (c) 5 contacts x 20 cone edges (100 wrenches),
//!
//! each a pool of seeded random grasps on an ellipsoid (so the branch predictor does not
//! learn one case; about half of them form-closure), cycled through by the timed closure.
//! Wrench tables and testers are built outside it. Both the full certified
//! [`ClosureTester::test`] and the cheap [`ClosureTester::summary`] are timed. The 7-wrench
//! fast path needs no LP, so on (a) every backend is timed with it off (`test/minilp` is
//! minilp's ray shooting) and the built-in backend also with it on (`test/builtin+fast`,
//! the default configuration).
//!
//! `cargo bench -p fcgrasp-closure --features minilp,good_lp` runs every backend; the
//! ratios to minilp are computed from the reported medians.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fcgrasp_closure::{ClosureOptions, ClosureTester, Wrench};
use fcgrasp_lp::LpSolver;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Grasps per pool.
const POOL: usize = 256;

/// Points on the ellipsoid `x^2/a^2 + y^2/b^2 + z^2/c^2 = 1`, with outward normals.
fn ellipsoid(n: usize, rng: &mut ChaCha8Rng) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let (a, b, c) = (1.0, 0.7, 0.5);
    let mut positions = Vec::with_capacity(n);
    let mut normals = Vec::with_capacity(n);
    for _ in 0..n {
        let u: f64 = rng.random_range(-1.0..1.0);
        let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let s = (1.0 - u * u).sqrt();
        let (x, y, z) = (a * s * phi.cos(), b * s * phi.sin(), c * u);
        positions.push([x, y, z]);
        normals.push([x / (a * a), y / (b * b), z / (c * c)]);
    }
    (positions, normals)
}

/// `POOL` grasps of `fingers` distinct random points, gathered into wrench lists.
fn pool(table: &WrenchTable, fingers: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<Wrench>> {
    (0..POOL)
        .map(|_| {
            let mut grasp: Vec<usize> = Vec::with_capacity(fingers);
            while grasp.len() < fingers {
                let i = rng.random_range(0..table.len());
                if !grasp.contains(&i) {
                    grasp.push(i);
                }
            }
            let mut ws = Vec::new();
            table.gather(&grasp, &mut ws);
            ws
        })
        .collect()
}

fn cases() -> Vec<(&'static str, Vec<Vec<Wrench>>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(0x00c1_05e5);
    let (positions, normals) = ellipsoid(400, &mut rng);
    let table =
        |model| WrenchTable::from_contacts(&positions, &normals, model, TorqueScale::Auto).unwrap();
    let frictionless = table(ContactModel::Frictionless);
    let frictional = table(ContactModel::frictional(0.5, 20).unwrap());
    vec![
        ("a_7x1", pool(&frictionless, 7, &mut rng)),
        ("b_4x20", pool(&frictional, 4, &mut rng)),
        ("c_5x20", pool(&frictional, 5, &mut rng)),
    ]
}

fn bench_backend<S: LpSolver + Clone>(c: &mut Criterion, name: &str, solver: S) {
    let cases = cases();
    for (label, grasps) in &cases {
        let fc = {
            let mut t = ClosureTester::new(solver.clone());
            grasps
                .iter()
                .filter(|g| t.summary(g).unwrap().form_closure)
                .count()
        };
        eprintln!("{label}: {fc} of {} grasps form-closure", grasps.len());
        let mut group = c.benchmark_group(format!("closure/{label}"));
        // The fast path needs no LP, so on (a) every backend is timed without it (the LP
        // ray shooting), and the built-in backend also with it (what callers get).
        let mut variants = vec![(String::from(name), false)];
        if name == "builtin" && label.starts_with('a') {
            variants.insert(0, (String::from("builtin+fast"), true));
        }
        for (id, fast_path) in variants {
            for full in [true, false] {
                let options = ClosureOptions {
                    fast_path,
                    ..ClosureOptions::default()
                };
                let mut tester = ClosureTester::with_options(solver.clone(), options);
                let what = if full { "test" } else { "summary" };
                group.bench_function(BenchmarkId::new(what, &id), |b| {
                    let mut i = 0;
                    b.iter(|| {
                        i = (i + 1) % grasps.len();
                        let ws = black_box(&grasps[i]);
                        if full {
                            black_box(tester.test(ws).unwrap().form_closure)
                        } else {
                            black_box(tester.summary(ws).unwrap().form_closure)
                        }
                    })
                });
            }
        }
        group.finish();
    }
}

fn all_backends(c: &mut Criterion) {
    bench_backend(c, "builtin", fcgrasp_lp::Builtin);
    #[cfg(feature = "minilp")]
    bench_backend(c, "minilp", fcgrasp_lp::Minilp);
    #[cfg(feature = "good_lp")]
    bench_backend(c, "microlp", fcgrasp_lp::GoodLpMicrolp);
    #[cfg(feature = "good_lp")]
    bench_backend(c, "clarabel", fcgrasp_lp::GoodLpClarabel);
    #[cfg(feature = "highs")]
    bench_backend(c, "highs", fcgrasp_lp::GoodLpHighs);
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));
    targets = all_backends
}
criterion_main!(benches);
