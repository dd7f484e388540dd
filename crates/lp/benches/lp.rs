//! The ray-shooting LP `max t.x s.t. (w_i - P).x <= 1` for `k` random unit wrenches in
//! `R^6` (`P` the centroid, `t = -P`), `k = 7` and `k = 80`, per enabled backend.
//!
//! Inputs are seeded and built outside the timed closure; each iteration solves a batch of
//! distinct LPs (cycling through them) with one reused workspace and solution.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fcgrasp_lp::{AnySolver, Backend, DenseLp, LpSolver, Solution};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct Lp {
    c: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

fn unit_vector(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    loop {
        let v: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let s = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if s > 1e-3 && s <= 1.0 {
            return v.into_iter().map(|x| x / s).collect();
        }
    }
}

fn ray_shooting(rng: &mut ChaCha8Rng, k: usize) -> Lp {
    let n = 6;
    let w: Vec<Vec<f64>> = (0..k).map(|_| unit_vector(rng, n)).collect();
    let mut p = vec![0.0; n];
    for wi in &w {
        for (pj, wj) in p.iter_mut().zip(wi) {
            *pj += wj / k as f64;
        }
    }
    Lp {
        c: p.iter().map(|v| -v).collect(),
        a: w.iter()
            .flat_map(|wi| wi.iter().zip(&p).map(|(a, b)| a - b))
            .collect(),
        b: vec![1.0; k],
    }
}

const BATCH: usize = 64;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("ray_shooting");
    for k in [7usize, 80] {
        let mut rng = ChaCha8Rng::seed_from_u64(42 + k as u64);
        let lps: Vec<Lp> = (0..BATCH).map(|_| ray_shooting(&mut rng, k)).collect();
        for &backend in Backend::available() {
            let solver = AnySolver::new(backend).unwrap();
            let mut ws = <AnySolver as LpSolver>::Workspace::default();
            let mut out = Solution::default();
            let dense: Vec<DenseLp<'_>> = lps
                .iter()
                .map(|lp| DenseLp::new(&lp.c, &lp.a, &lp.b).unwrap())
                .collect();
            let mut next = 0usize;
            group.bench_with_input(BenchmarkId::new(backend.to_string(), k), &k, |bch, _| {
                bch.iter(|| {
                    let lp = &dense[next % BATCH];
                    next += 1;
                    solver.solve(lp, &mut ws, &mut out).unwrap();
                    out.value
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
