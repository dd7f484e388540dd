//! The certificate checks that do not trust the search: each facet's hyperplane is
//! recomputed by faer's singular value decomposition, not by the search's Householder
//! kernel.

use std::collections::HashMap;

use fcgrasp_math::vec6::dot;
use fcgrasp_wrench::Wrench;

use crate::QualityError;

/// A vertex of a certificate's polytope, as a point of wrench space.
pub(crate) type Vertex = Wrench;

/// The smallest singular value of a facet's 5 edge vectors, relative to the largest,
/// below which the facet is degenerate (its 6 points are not affinely independent).
const FACET_CONDITION: f64 = 1e-12;

/// The unit normal `a` and offset `b` of the hyperplane through 6 points, by the SVD of the
/// 5 x 6 matrix of differences `p_i - p_0` (the right singular vector of the zero singular
/// value), or `None` when they are affinely dependent.
pub(crate) fn hyperplane_svd(points: [&Wrench; 6]) -> Option<(Wrench, f64)> {
    let m = faer::Mat::<f64>::from_fn(5, 6, |i, j| points[i + 1][j] - points[0][j]);
    let svd = m.svd().ok()?;
    let s = svd.S();
    let s = s.column_vector();
    let (hi, lo) = (s[0], s[4]);
    if !(hi > 0.0 && lo > FACET_CONDITION * hi) {
        return None;
    }
    let v = svd.V();
    let a: Wrench = std::array::from_fn(|i| v[(i, 5)]);
    let b = points.iter().map(|p| dot(&a, p)).sum::<f64>() / 6.0;
    Some((a, b))
}

/// Checks that `facets` (6 indices into `points` each) form a closed polytope boundary
/// whose every facet supports all of `points` at a distance of at least `lower` from the
/// origin, to the absolute slack `tol`.
pub(crate) fn check_polytope(
    points: &[Vertex],
    facets: &[[u32; 6]],
    lower: f64,
    tol: f64,
) -> Result<(), QualityError> {
    if facets.len() < 7 {
        return Err(QualityError::Certificate(
            "a polytope needs at least 7 facets",
        ));
    }
    let mut ridges: HashMap<[u32; 5], u32> = HashMap::with_capacity(facets.len() * 3);
    for f in facets {
        let mut v = *f;
        v.sort_unstable();
        if v.windows(2).any(|p| p[0] == p[1]) {
            return Err(QualityError::Certificate("a facet repeats a vertex"));
        }
        let mut ps = [&points[0]; 6];
        for (slot, &i) in ps.iter_mut().zip(&v) {
            *slot = points.get(i as usize).ok_or(QualityError::Certificate(
                "a facet's vertex is out of range",
            ))?;
        }
        let (mut a, mut b) = hyperplane_svd(ps).ok_or(QualityError::Certificate(
            "a facet's vertices are affinely dependent",
        ))?;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in points {
            let d = dot(&a, p) - b;
            lo = lo.min(d);
            hi = hi.max(d);
        }
        if hi > -lo {
            a = a.map(|x| -x);
            b = -b;
            hi = -lo;
        }
        if !(hi <= tol) {
            return Err(QualityError::Certificate(
                "a facet does not support the polytope",
            ));
        }
        if !(b >= lower - tol) {
            return Err(QualityError::Certificate(
                "a facet is nearer the origin than the lower bound",
            ));
        }
        let _ = a;
        for skip in 0..6 {
            let mut r = [0u32; 5];
            let mut n = 0;
            for (i, &x) in v.iter().enumerate() {
                if i != skip {
                    r[n] = x;
                    n += 1;
                }
            }
            *ridges.entry(r).or_insert(0) += 1;
        }
    }
    if ridges.values().any(|&c| c != 2) {
        return Err(QualityError::Certificate(
            "the facets do not close up (a ridge is not in exactly two facets)",
        ));
    }
    Ok(())
}
