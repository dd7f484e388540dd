//! Fixed-size 3-vector arithmetic and the geometric tolerance of a usable normal.
//!
//! Vectors are plain `[f64; 3]` arrays in the object frame.

/// A point or direction in the object frame.
pub type Vec3 = [f64; 3];

/// Normals whose length is at or below this are treated as zero and rejected.
///
/// Normals are normalised on construction; a normal this short carries no direction.
pub const MIN_NORMAL_LENGTH: f64 = 1e-12;

/// `a + b`.
#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `s a`.
#[inline]
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The dot product `a . b`.
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The cross product `a x b` (right-handed).
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The Euclidean norm `||a||`.
#[inline]
pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// `||a||` without overflow or underflow: the plain [`norm`] where its square is safely in
/// range (the result then agrees with it bit for bit), else the largest coordinate times
/// the norm of `a` divided by it. Finite for every finite `a` (up to `sqrt 3 * f64::MAX`,
/// which overflows only for coordinates within a factor 1.7 of `f64::MAX`).
#[inline]
pub fn norm_robust(a: Vec3) -> f64 {
    let n = norm(a);
    if n.is_finite() && n >= ROBUST_NORM_MIN {
        return n;
    }
    if !is_finite(a) {
        return n;
    }
    let m = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 {
        return 0.0;
    }
    m * norm(scale(a, 1.0 / m))
}

/// The largest [`norm_robust`] over `points` (0 for none): an object's radius about the
/// origin.
pub fn max_norm(points: &[Vec3]) -> f64 {
    points.iter().map(|&p| norm_robust(p)).fold(0.0, f64::max)
}

/// The centroid of `points` divided by `scale` (> 0), summed as `p / scale / k` so that with
/// `scale` = [`max_norm`] it neither overflows nor underflows at any finite scale;
/// `[0, 0, 0]` for no points.
pub fn scaled_centroid(points: &[Vec3], scale: f64) -> Vec3 {
    let k = points.len() as f64;
    let mut c = [0.0; 3];
    for p in points {
        for a in 0..3 {
            c[a] += p[a] / scale / k;
        }
    }
    c
}

/// Below this, [`norm_robust`] rescales: the squares of coordinates near it (1e-300) are
/// still normal numbers, and anything smaller may have lost bits to underflow.
const ROBUST_NORM_MIN: f64 = 1e-150;

/// `a / ||a||`, or `None` when a coordinate is not finite or `||a||` is at most
/// [`MIN_NORMAL_LENGTH`]. A finite vector whose norm overflows (coordinates near 1e300) is
/// first divided by its largest coordinate, so its direction is kept.
#[inline]
pub fn normalize(a: Vec3) -> Option<Vec3> {
    let n = norm(a);
    if n.is_finite() && n > MIN_NORMAL_LENGTH {
        return Some(scale(a, 1.0 / n));
    }
    if n.is_infinite() && is_finite(a) {
        let m = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let b = scale(a, 1.0 / m);
        let n = norm(b);
        return (n.is_finite() && n > 0.0).then(|| scale(b, 1.0 / n));
    }
    None
}

/// True when every coordinate is finite.
#[inline]
pub fn is_finite(a: Vec3) -> bool {
    a.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    #[test]
    fn huge_finite_vectors_keep_their_direction() {
        let n = super::normalize([3e300, 4e300, 0.0]).unwrap();
        assert!((n[0] - 0.6).abs() < 1e-15 && (n[1] - 0.8).abs() < 1e-15 && n[2] == 0.0);
        assert!(super::normalize([f64::MAX, f64::MAX, f64::MAX]).is_some());
        assert!(super::normalize([f64::INFINITY, 0.0, 0.0]).is_none());
        assert!(super::normalize([f64::NAN, 1.0, 0.0]).is_none());
        assert!(super::normalize([0.0; 3]).is_none());
    }

    use super::*;

    #[test]
    fn robust_norms_survive_any_finite_scale() {
        for s in [1e-300, 1e-200, 1e-160, 1e-3, 1.0, 1e3, 1e155, 1e300] {
            let n = norm_robust([3.0 * s, 4.0 * s, 0.0]);
            assert!((n / (5.0 * s) - 1.0).abs() < 1e-15, "scale {s}: {n}");
        }
        // In the normal range it is the plain norm, bit for bit.
        let a = [0.1, -2.7, 3.3];
        assert_eq!(norm_robust(a).to_bits(), norm(a).to_bits());
        assert_eq!(norm_robust([0.0; 3]), 0.0);
        assert!(norm_robust([f64::NAN, 0.0, 0.0]).is_nan());
    }

    #[test]
    fn centroids_at_any_scale() {
        for s in [1e-300, 1.0, 1e300] {
            let pts = [[s, 0.0, 0.0], [-s, 2.0 * s, 0.0], [0.0, s, 3.0 * s]];
            let m = max_norm(&pts);
            let c = scale(scaled_centroid(&pts, m), m);
            for (a, want) in [0.0, s, s].iter().enumerate() {
                assert!((c[a] - want).abs() <= 1e-15 * s, "scale {s}: {c:?}");
            }
        }
        assert_eq!(max_norm(&[]), 0.0);
        assert_eq!(scaled_centroid(&[], 1.0), [0.0; 3]);
    }

    #[test]
    fn cross_is_right_handed() {
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
    }

    #[test]
    fn normalize_rejects_zero_and_nan() {
        assert!(normalize([0.0, 0.0, 0.0]).is_none());
        assert!(normalize([f64::NAN, 0.0, 1.0]).is_none());
        let n = normalize([0.0, 3.0, 4.0]).unwrap();
        assert!((n[1] - 0.6).abs() < 1e-15 && (n[2] - 0.8).abs() < 1e-15);
    }
}
