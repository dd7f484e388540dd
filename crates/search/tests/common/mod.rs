//! Test objects built here, so the search's tests do not depend on the generators.
#![allow(dead_code)]

use fcgrasp_geometry::{Neighbors, PointSet};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A triaxial ellipsoid (semi-axes a, b, c) on an `nu x nv` latitude/longitude grid that
/// wraps in longitude, with 4-neighbour grid edges (degree 3 at the first and last rings).
/// `jitter` displaces each point along its normal by a seeded random fraction.
pub fn ellipsoid(nu: usize, nv: usize, axes: [f64; 3], jitter: f64, seed: u64) -> PointSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let [a, b, c] = axes;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..nv {
        let v = std::f64::consts::PI * (j as f64 + 0.5) / nv as f64;
        for i in 0..nu {
            let u = 2.0 * std::f64::consts::PI * i as f64 / nu as f64;
            let (x, y, z) = (a * v.sin() * u.cos(), b * v.sin() * u.sin(), c * v.cos());
            let n = [x / (a * a), y / (b * b), z / (c * c)];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            let d = jitter * rng.random_range(-1.0..1.0);
            positions.push([x + d * n[0] / len, y + d * n[1] / len, z + d * n[2] / len]);
            normals.push(n);
        }
    }
    let idx = |i: usize, j: usize| j * nu + i;
    let mut edges = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            edges.push((idx(i, j), idx((i + 1) % nu, j)));
            if j + 1 < nv {
                edges.push((idx(i, j), idx(i, j + 1)));
            }
        }
    }
    let g = Neighbors::from_edges(nu * nv, edges).unwrap();
    PointSet::new(positions, normals, g).unwrap()
}

/// `n` random points with random unit normals and a random sparse symmetric graph.
pub fn random_cloud(n: usize, seed: u64) -> PointSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for _ in 0..n {
        positions.push([
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ]);
        loop {
            let v = [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0f64),
            ];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.1 && l < 1.0 {
                normals.push(v);
                break;
            }
        }
    }
    let mut edges = Vec::new();
    for i in 0..n {
        for _ in 0..2 {
            let j = rng.random_range(0..n);
            if j != i {
                edges.push((i, j));
            }
        }
    }
    PointSet::new(positions, normals, Neighbors::from_edges(n, edges).unwrap()).unwrap()
}
