#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The sweep behind `DEFAULT_ESTIMATE_K` and the table in docs/pointclouds.md, kept so the
//! figures can be reproduced (it measures, it asserts nothing, so it is ignored):
//! `cargo test --release -p fcgrasp-geometry --test estimate_sweep -- --ignored --nocapture`.
//!
//! 3000 points on a unit sphere (Fibonacci lattice) and 3000 on a cube's faces, with uniform
//! radial (normal) noise of standard deviation 0, 0.5 and 2 %, seeded; per K the angular
//! error's median and p90 on the sphere, the p90 on the cube, and the normals flipped
//! (error above 90 degrees) over both.

use fcgrasp_geometry::estimate::estimate;
use fcgrasp_geometry::generators::fibonacci_sphere;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn angle(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

#[test]
#[ignore]
fn sweep() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // Uniform on [-1, 1] times sqrt(3) has standard deviation 1.
    let mut unit_noise = move || (rng.random::<f64>() * 2.0 - 1.0) * 3f64.sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for noise in [0.0, 0.005, 0.02] {
        let dirs = fibonacci_sphere(3000);
        let sphere: Vec<[f64; 3]> = dirs
            .iter()
            .map(|d| d.map(|x| x * (1.0 + noise * unit_noise())))
            .collect();
        let (mut cube, mut truth) = (Vec::new(), Vec::new());
        for _ in 0..3000 {
            let face = rng.random_range(0..6);
            let (axis, sign) = (face / 2, if face % 2 == 0 { 1.0 } else { -1.0 });
            let mut p: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            p[axis] = sign * (1.0 + noise * unit_noise());
            let mut n = [0.0; 3];
            n[axis] = sign;
            cube.push(p);
            truth.push(n);
        }
        for k in [8, 12, 16, 24] {
            let (n, _) = estimate(&sphere, k).unwrap();
            let mut e: Vec<f64> = n.iter().zip(&dirs).map(|(a, b)| angle(a, b)).collect();
            e.sort_by(f64::total_cmp);
            let (n, _) = estimate(&cube, k).unwrap();
            let mut c: Vec<f64> = n.iter().zip(&truth).map(|(a, b)| angle(a, b)).collect();
            c.sort_by(f64::total_cmp);
            let flipped = e.iter().chain(&c).filter(|&&x| x > 90.0).count();
            eprintln!(
                "noise {noise}, k {k}: sphere median {:.2} p90 {:.2} | cube p90 {:.2} | flipped {flipped}",
                e[1500], e[2700], c[2700]
            );
        }
    }
}
