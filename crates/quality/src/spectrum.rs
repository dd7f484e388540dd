//! The grasp matrix's singular values: `G = [w_1 ... w_k]` (6 x k, the primitive wrenches
//! as columns), its smallest singular value `sigma_min` (of 6; 0 when `k < 6` or `G` is
//! rank-deficient) and the isotropy index `sigma_min / sigma_max`.

use fcgrasp_math::vec6::dot;
use fcgrasp_wrench::Wrench;

use crate::QualityError;

/// The extreme singular values of a grasp matrix, with their certificates.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Spectrum {
    /// `sigma_min`, the sixth singular value of `G`.
    pub min_singular_value: f64,
    /// `sigma_max`, the largest.
    pub max_singular_value: f64,
    /// `sigma_min / sigma_max` (0 for a zero matrix).
    pub isotropy: f64,
    /// A unit `u` with `||G^T u|| = sigma_min` (the upper bound on `sigma_min`).
    pub min_direction: Wrench,
    /// A unit `v` with `||G^T v|| = sigma_max` (the lower bound on `sigma_max`).
    pub max_direction: Wrench,
}

/// `||G^T u||`: the length of `(w_i . u)_i`.
fn stretch(wrenches: &[Wrench], u: &Wrench) -> f64 {
    wrenches
        .iter()
        .map(|w| dot(w, u).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The spectrum of the grasp matrix of `wrenches`, by faer's singular value decomposition
/// of `G^T` (k x 6; for `k < 6` the missing singular values are 0).
pub fn spectrum(wrenches: &[Wrench]) -> Result<Spectrum, QualityError> {
    if wrenches.is_empty() {
        return Err(QualityError::Empty);
    }
    if wrenches.iter().flatten().any(|x| !x.is_finite()) {
        return Err(QualityError::NotFinite);
    }
    let k = wrenches.len().max(6);
    // Rows past the wrenches are zero (k < 6): the same singular values, padded with 0.
    let gt = faer::Mat::<f64>::from_fn(k, 6, |i, j| wrenches.get(i).map_or(0.0, |w| w[j]));
    let svd = gt.svd().map_err(|_| QualityError::NoConvergence)?;
    let s = svd.S();
    let s = s.column_vector();
    let v = svd.V();
    let column = |c: usize| -> Wrench { std::array::from_fn(|i| v[(i, c)]) };
    let (max_direction, min_direction) = (column(0), column(5));
    // The certificate values, recomputed from the directions.
    let max_singular_value = stretch(wrenches, &max_direction).max(s[0]);
    let min_singular_value = stretch(wrenches, &min_direction).min(s[5].max(0.0));
    let isotropy = if max_singular_value > 0.0 {
        min_singular_value / max_singular_value
    } else {
        0.0
    };
    Ok(Spectrum {
        min_singular_value,
        max_singular_value,
        isotropy,
        min_direction,
        max_direction,
    })
}

/// Relative slack of [`verify_spectrum`].
pub const SPECTRUM_TOLERANCE: f64 = 1e-9;

/// Checks a [`Spectrum`] against `wrenches` without an SVD: the directions are unit and
/// attain the two values (to [`SPECTRUM_TOLERANCE`] of `sigma_max`), and the Cholesky
/// factorisations of `G G^T - (sigma_min - t)^2 I` and `(sigma_max + t)^2 I - G G^T`, with
/// `t` that slack, succeed (both are positive definite, so no singular value lies outside
/// `[sigma_min - t, sigma_max + t]`).
pub fn verify_spectrum(wrenches: &[Wrench], s: &Spectrum) -> Result<(), QualityError> {
    let t = SPECTRUM_TOLERANCE * s.max_singular_value.max(f64::MIN_POSITIVE);
    for (u, value) in [
        (&s.min_direction, s.min_singular_value),
        (&s.max_direction, s.max_singular_value),
    ] {
        if !((dot(u, u).sqrt() - 1.0).abs() <= 1e-9) {
            return Err(QualityError::Certificate(
                "a singular direction is not a unit vector",
            ));
        }
        if !((stretch(wrenches, u) - value).abs() <= t) {
            return Err(QualityError::Certificate(
                "a singular direction does not attain its value",
            ));
        }
    }
    let mut gram = [[0.0f64; 6]; 6];
    for w in wrenches {
        for i in 0..6 {
            for j in 0..6 {
                gram[i][j] += w[i] * w[j];
            }
        }
    }
    let lo = (s.min_singular_value - t).max(0.0);
    if lo > 0.0 && !positive_definite(&gram, -lo * lo) {
        return Err(QualityError::Certificate(
            "a singular value lies below the smallest one reported",
        ));
    }
    let hi = s.max_singular_value + t;
    let neg: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|j| -gram[i][j]));
    if !positive_definite(&neg, hi * hi) {
        return Err(QualityError::Certificate(
            "a singular value lies above the largest one reported",
        ));
    }
    Ok(())
}

/// Does the Cholesky factorisation of `m + shift I` succeed with positive pivots?
fn positive_definite(m: &[[f64; 6]; 6], shift: f64) -> bool {
    let mut a = *m;
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += shift;
    }
    for k in 0..6 {
        let d = a[k][k];
        if !(d > 0.0) {
            return false;
        }
        let r = d.sqrt();
        for row in a.iter_mut().skip(k) {
            row[k] /= r;
        }
        for j in k + 1..6 {
            for i in j..6 {
                a[i][j] -= a[i][k] * a[j][k];
            }
        }
    }
    true
}
