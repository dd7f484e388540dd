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
