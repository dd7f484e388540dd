//! Normals estimated from the points alone: local PCA over each point's nearest
//! neighbours, oriented consistently by propagation over a minimum spanning tree (Hoppe et
//! al. 1992), then outward as a whole.
//!
//! For point `i` with neighbours `N(i)` (its `k` nearest in the symmetrised kNN graph,
//! [`graph::knn`], and itself), the covariance `C = sum (p_j - m)(p_j - m)^T` about their
//! mean `m` has eigenvalues `l_1 >= l_2 >= l_3`; the unit eigenvector of `l_3` is the
//! normal (the direction of least spread), up to sign. The planarity `1 - 3 l_3 / (l_1 + l_2
//! + l_3)` is 1 on a plane and 0 for an isotropic blob: the estimate's confidence.
//!
//! Orientation: [`orient::reorient`] on the same graph (a minimum spanning tree on
//! `1 - |n_i . n_j|`, each component started outward at its point farthest from the
//! centroid); then, if more points face the centroid than away from it, every normal is
//! negated (a full scan's outside is outward). A single view is better oriented toward its
//! sensor (`LoadOptions::viewpoint`).

use crate::error::GeometryError;
use crate::graph;
use crate::math::{self, Vec3};
use crate::orient;

/// The default `k` of [`estimate`] (the CLI's `--normals estimate`), from the sweep in
/// `tests/estimate_sweep.rs` (`cargo test --release -p fcgrasp-geometry --test
/// estimate_sweep -- --ignored --nocapture`; 3000 points each, table in
/// docs/pointclouds.md): on a unit sphere with 2 % radial noise the angular error's median
/// and p90 were 6.69 / 12.44 degrees at k = 8, 4.43 / 8.40 at 12, 3.39 / 6.44 at 16 and
/// 2.39 / 4.49 at 24, with 1 normal flipped at k = 8 and none above; on a cube's faces
/// (points near its edges see two faces) the p90 grows with k, 27.2, 28.2, 30.6 and 32.6
/// degrees. 16 keeps the noisy sphere's error under 7 degrees at p90 for about 2 degrees
/// more at the cube's edges than 12.
pub const DEFAULT_ESTIMATE_K: usize = 16;

/// Unit normals and their planarity (module docs) for `positions`, from the `k` nearest
/// neighbours of each point, oriented consistently and outward. Errors as [`graph::knn`].
pub fn estimate(positions: &[Vec3], k: usize) -> Result<(Vec<Vec3>, Vec<f64>), GeometryError> {
    let graph = graph::knn(positions, k)?;
    let mut normals = Vec::with_capacity(positions.len());
    let mut planarity = Vec::with_capacity(positions.len());
    for i in 0..positions.len() {
        let (n, p) = pca_normal(positions, i, graph.of(i));
        normals.push(n);
        planarity.push(p);
    }
    orient::reorient(positions, &mut normals, &graph);
    let o = orient::orientation(positions, &normals, &graph);
    if o.inward > o.outward {
        normals.iter_mut().for_each(|v| *v = math::scale(*v, -1.0));
    }
    Ok((normals, planarity))
}

/// The PCA normal of point `i` and its planarity, from `i` and `neighbors`.
fn pca_normal(positions: &[Vec3], i: usize, neighbors: &[u32]) -> (Vec3, f64) {
    let pts = std::iter::once(i).chain(neighbors.iter().map(|&j| j as usize));
    let count = neighbors.len() as f64 + 1.0;
    let mut m = [0.0; 3];
    for j in pts.clone() {
        m = math::add(m, positions[j]);
    }
    m = math::scale(m, 1.0 / count);
    // The spread's scale, so the covariance neither overflows nor underflows.
    let s = pts
        .clone()
        .map(|j| math::norm_robust(math::sub(positions[j], m)))
        .fold(0.0, f64::max);
    if !(s > 0.0 && s.is_finite()) {
        return ([0.0, 0.0, 1.0], 0.0);
    }
    let mut c = [[0.0; 3]; 3];
    for j in pts {
        let d = math::scale(math::sub(positions[j], m), 1.0 / s);
        for (a, row) in c.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                *x += d[a] * d[b];
            }
        }
    }
    let (values, vectors) = symmetric_eigen(c);
    let trace = values[0] + values[1] + values[2];
    let mut least = 0;
    for a in 1..3 {
        if values[a] < values[least] {
            least = a;
        }
    }
    let n = math::normalize(vectors[least]).unwrap_or([0.0, 0.0, 1.0]);
    let planarity = if trace > 0.0 {
        (1.0 - 3.0 * values[least].max(0.0) / trace).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (n, planarity)
}

/// Eigenvalues and unit eigenvectors (`vectors[a]` for `values[a]`) of a symmetric 3 x 3
/// matrix, by cyclic Jacobi rotations (converged to rounding in a handful of sweeps).
fn symmetric_eigen(mut a: [[f64; 3]; 3]) -> ([f64; 3], [Vec3; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..JACOBI_SWEEPS {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let diag = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= f64::EPSILON * diag * 1e-3 || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A <- J^T A J with the rotation J in the (p, q) plane.
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * rp[k] - s * rq[k];
                a[q][k] = s * rp[k] + c * rq[k];
            }
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let values = [a[0][0], a[1][1], a[2][2]];
    // Column `a` of V is the eigenvector of values[a].
    let vectors = [0, 1, 2].map(|col| [v[0][col], v[1][col], v[2][col]]);
    (values, vectors)
}

/// Jacobi sweeps at most (3 x 3 matrices converge in about 4).
const JACOBI_SWEEPS: usize = 32;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::fibonacci_sphere;

    fn angle(a: Vec3, b: Vec3) -> f64 {
        math::dot(a, b).clamp(-1.0, 1.0).acos().to_degrees()
    }

    #[test]
    fn jacobi_finds_the_eigenvectors() {
        let (values, vectors) =
            symmetric_eigen([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        let mut sorted = values;
        sorted.sort_by(f64::total_cmp);
        assert!((sorted[0] - 1.0).abs() < 1e-12 && (sorted[1] - 3.0).abs() < 1e-12);
        for a in 0..3 {
            let v = vectors[a];
            let m = [[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]];
            let mv = [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2]);
            for r in 0..3 {
                assert!((mv[r] - values[a] * v[r]).abs() < 1e-12);
            }
        }
    }

    /// A sphere, a cylinder and a plane: estimated normals within 2 degrees of the true
    /// ones (5 on the cylinder's open ends), oriented outward (for the plane:
    /// consistently), planarity near 1.
    #[test]
    fn analytic_surfaces() {
        let sphere: Vec<Vec3> = fibonacci_sphere(2000)
            .into_iter()
            .map(|d| math::add(math::scale(d, 40.0), [3.0, 1.0, -2.0]))
            .collect();
        let (n, p) = estimate(&sphere, DEFAULT_ESTIMATE_K).unwrap();
        for (i, q) in sphere.iter().enumerate() {
            let truth = math::normalize(math::sub(*q, [3.0, 1.0, -2.0])).unwrap();
            assert!(
                angle(n[i], truth) < 2.0,
                "sphere point {i}: {}",
                angle(n[i], truth)
            );
            assert!(p[i] > 0.9);
        }
        let mut cylinder = Vec::new();
        for i in 0..60 {
            for j in 0..40 {
                let a = std::f64::consts::TAU * i as f64 / 60.0;
                cylinder.push([10.0 * a.cos(), 10.0 * a.sin(), j as f64 * 0.5]);
            }
        }
        let (n, _) = estimate(&cylinder, DEFAULT_ESTIMATE_K).unwrap();
        for (i, q) in cylinder.iter().enumerate() {
            let truth = math::normalize([q[0], q[1], 0.0]).unwrap();
            // Points on the open ends see neighbours on one side only.
            let rim = q[2] < 1.5 || q[2] > 18.0;
            let bound = if rim { 5.0 } else { 2.0 };
            let a = angle(n[i], truth);
            assert!(a < bound, "cylinder point {i} at z = {}: {a}", q[2]);
        }
        let plane: Vec<Vec3> = (0..400)
            .map(|i| [(i % 20) as f64, (i / 20) as f64 * 1.3, 0.0])
            .collect();
        let (n, p) = estimate(&plane, DEFAULT_ESTIMATE_K).unwrap();
        let first = n[0];
        assert!(first[2].abs() > 1.0 - 1e-9);
        assert!(
            n.iter().all(|&v| math::dot(v, first) > 1.0 - 1e-9),
            "one orientation"
        );
        assert!(p.iter().all(|&x| x > 1.0 - 1e-9));
    }
}
