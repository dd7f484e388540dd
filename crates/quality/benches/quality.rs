//! Criterion benches of the epsilons and the spectrum on form-closure grasps of an
//! ellipsoid (half-axes 50, 35, 25; torque scale 50): 7 frictionless contacts, 4 x 8 and
//! 4 x 20 cone edges. `cargo bench -p fcgrasp-quality`; the figures that
//! docs/performance.md reports come from `cargo xtask bench quality`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use fcgrasp_quality::{contact_wrenches, epsilon_l1, epsilon_linf, spectrum};
use fcgrasp_wrench::{ContactModel, Wrench};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Form-closure grasps (positive L1 epsilon) of `n` contacts on the ellipsoid.
fn grasps(n: usize, model: ContactModel, count: usize, seed: u64) -> Vec<Vec<Vec<Wrench>>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let half = [50.0, 35.0, 25.0];
    let mut out = Vec::new();
    while out.len() < count {
        let contacts: Vec<Vec<Wrench>> = (0..n)
            .map(|_| {
                let d: [f64; 3] = loop {
                    let d: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                    let l = d.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if l > 0.1 && l <= 1.0 {
                        break d.map(|x| x / l);
                    }
                };
                let p = [d[0] * half[0], d[1] * half[1], d[2] * half[2]];
                let nrm = [
                    p[0] / (half[0] * half[0]),
                    p[1] / (half[1] * half[1]),
                    p[2] / (half[2] * half[2]),
                ];
                contact_wrenches(p, nrm, model, 50.0).unwrap()
            })
            .collect();
        let all: Vec<Wrench> = contacts.iter().flatten().copied().collect();
        if epsilon_l1(&all).unwrap().value > 0.0 {
            out.push(contacts);
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let cases = [
        ("7 x 1", 7, ContactModel::Frictionless),
        ("4 x 8", 4, ContactModel::frictional(0.5, 8).unwrap()),
        ("4 x 20", 4, ContactModel::frictional(0.5, 20).unwrap()),
    ];
    for (name, n, model) in cases {
        let gs = grasps(n, model, 64, 1);
        let flat: Vec<Vec<Wrench>> = gs
            .iter()
            .map(|g| g.iter().flatten().copied().collect())
            .collect();
        let mut i = 0;
        c.bench_function(&format!("epsilon_l1 {name}"), |b| {
            b.iter(|| {
                i = (i + 1) % flat.len();
                black_box(epsilon_l1(black_box(&flat[i])).unwrap().value)
            })
        });
        c.bench_function(&format!("epsilon_linf {name}"), |b| {
            b.iter(|| {
                i = (i + 1) % gs.len();
                black_box(epsilon_linf(black_box(&gs[i])).unwrap().value)
            })
        });
        c.bench_function(&format!("spectrum {name}"), |b| {
            b.iter(|| {
                i = (i + 1) % flat.len();
                black_box(spectrum(black_box(&flat[i])).unwrap().min_singular_value)
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
