//! What every test and [`verify`](crate::verify) compute first from the wrenches alone:
//! the power-of-two scale, the centroid, the Gram matrix's rank. Shared by the tester and
//! the verifier (each depends on it, neither on the other for it).

use crate::linalg::{self, Mat6};
use crate::{ClosureError, Tolerances, Wrench};

/// What [`prepare`] computes from the wrenches alone.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Prepared {
    /// The number of wrenches.
    pub k: usize,
    /// The power of two the wrenches are multiplied by.
    pub s: f64,
    /// The scaled centroid `s P`.
    pub p: Wrench,
    /// `||s W||_F`.
    pub frob: f64,
    /// `max_ij |s w_ij|`, in `[1, 2)` unless every entry is 0 (then 0).
    pub max_abs: f64,
    /// The pivot threshold `rank^2 trace(G)` of the rank.
    pub threshold: f64,
    /// The numerical rank.
    pub rank: usize,
}

impl Prepared {
    /// The numerical rank.
    pub fn rank(&self) -> usize {
        self.rank
    }
}

/// The sign bit of an f64.
const SIGN_BIT: u64 = 1 << 63;

/// `2^e` for `e` in `-1022..=1023`.
fn pow2(e: i32) -> f64 {
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// The power of two `s` with `s * max_abs` in `[1, 2)` (1 for zero), clamped to the normal
/// range so that it is exact.
pub(crate) fn scale_for(max_abs: f64) -> f64 {
    if !(max_abs > 0.0) {
        return 1.0;
    }
    // The unbiased binary exponent; subnormals read as -1023 (then clamped).
    let e = ((max_abs.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    pow2((-e).clamp(-1022, 1023))
}

/// Validates the wrenches and computes the scale, centroid, Gram matrix and rank.
pub(crate) fn prepare(wrenches: &[Wrench], tol: &Tolerances) -> Result<Prepared, ClosureError> {
    if wrenches.is_empty() {
        return Err(ClosureError::Empty);
    }
    // The largest |x| as IEEE bits without the sign (integer order = magnitude order; NaN
    // and infinity have all exponent bits set, so they compare above every finite value).
    let mut max_bits = 0u64;
    for w in wrenches {
        for &x in w {
            max_bits = max_bits.max(x.to_bits() & !SIGN_BIT);
        }
    }
    if max_bits >= f64::INFINITY.to_bits() {
        let index = wrenches
            .iter()
            .position(|w| w.iter().any(|x| !x.is_finite()))
            .unwrap_or(0);
        return Err(ClosureError::NonFinite { index });
    }
    let max_abs = f64::from_bits(max_bits);
    let s = scale_for(max_abs);
    let k = wrenches.len();
    let mut p = [0.0; 6];
    let mut g = scaled_gram(wrenches, s, &mut p);
    let inv_k = 1.0 / k as f64;
    let p = p.map(|x| x * inv_k);
    let trace: f64 = (0..6).map(|i| g[i][i]).sum();
    let threshold = tol.rank * tol.rank * trace;
    // The Gram matrix is not kept (the rare rank-deficient paths rebuild it): a 288-byte
    // copy costs a tenth of a 7-wrench test.
    let rank = linalg::ldl_rank_in_place(&mut g, threshold);
    Ok(Prepared {
        k,
        s,
        p,
        frob: trace.sqrt(),
        max_abs: max_abs * s,
        threshold,
        rank,
    })
}

/// The Gram matrix `(s W)(s W)^T`, adding `sum_i s w_i` to `sum`.
#[inline]
pub(crate) fn scaled_gram(wrenches: &[Wrench], s: f64, sum: &mut Wrench) -> Mat6 {
    let mut g = linalg::Gram::default();
    for w in wrenches {
        let ws = w.map(|x| x * s);
        for j in 0..6 {
            sum[j] += ws[j];
        }
        g.add(&ws);
    }
    g.full()
}
