//! Independent oracles for the form-closure test, written without the crate's kernels:
//!
//! 1. [`exact_seven`]: exact for 7 wrenches. Every f64 is decoded exactly as an integer
//!    times a power of two, the 7 signed 6 x 6 minors `c_i = (-1)^i det(W without column i)`
//!    are computed exactly by fraction-free (Bareiss) elimination on big integers, and
//!    `W c = 0`. Form-closure iff `c` is nonzero and strictly one-signed. `lambda = c / sum c`
//!    are the barycentric coordinates of `O`, so `1 - z = 7 lambda_min` for the ray-shooting
//!    `z` (the margin reported).
//! 2. [`lp_margin`]: for any set, by a two-phase dense simplex with Bland's rule (a different
//!    formulation from ray shooting):
//!    `s* = max s  s.t.  W alpha = 0,  sum_i alpha_i = 1,  alpha_i >= s`.
//!    The wrenches positively span R^6 iff `rank W = 6` and `s* > 0` (then `alpha / s*` is
//!    an `alpha >= 1` with `W alpha = 0`); `1 - z >= k s*` for the ray-shooting `z`.
//! 3. [`sigma_ratio`]: `sigma_6(W) / ||W||_F` by one-sided Jacobi SVD (accurate to rounding
//!    relative to `sigma_1`, unlike the Gram matrix), for the rank.
#![allow(dead_code, clippy::needless_range_loop)]

use fcgrasp_closure::Wrench;
use num_bigint::BigInt;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// `x = m 2^e` exactly; `(0, 0)` for zero.
fn decode(x: f64) -> (i64, i32) {
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i64;
    match exp {
        0 if frac == 0 => (0, 0),
        0 => (sign * frac, -1074),
        _ => (sign * (frac | (1i64 << 52)), exp - 1075),
    }
}

/// The determinant of a square big-integer matrix by Bareiss elimination (exact division).
fn det_bareiss(mut a: Vec<Vec<BigInt>>) -> BigInt {
    let n = a.len();
    let mut sign = BigInt::one();
    let mut prev = BigInt::one();
    for k in 0..n.saturating_sub(1) {
        if a[k][k].is_zero() {
            match (k + 1..n).find(|&r| !a[r][k].is_zero()) {
                Some(r) => {
                    a.swap(k, r);
                    sign = -sign;
                }
                None => return BigInt::zero(),
            }
        }
        for i in k + 1..n {
            for j in k + 1..n {
                let v = (&a[i][j] * &a[k][k] - &a[i][k] * &a[k][j]) / &prev;
                a[i][j] = v;
            }
        }
        prev = a[k][k].clone();
    }
    sign * &a[n - 1][n - 1]
}

/// `a / b` as f64 for big integers of any size (`b != 0`).
fn ratio(a: &BigInt, b: &BigInt) -> f64 {
    let bits = a.bits().max(b.bits());
    let shift = bits.saturating_sub(60);
    let a = (a >> shift).to_f64().unwrap_or(0.0);
    let b = (b >> shift).to_f64().unwrap_or(0.0);
    a / b
}

/// The exact oracle's answer for 7 wrenches.
#[derive(Debug, Clone, PartialEq)]
pub struct Exact {
    /// `c` nonzero and strictly one-signed.
    pub form_closure: bool,
    /// Some `c_i` is exactly zero while the others share a sign: `O` exactly on the
    /// boundary (or `c = 0`: rank < 6).
    pub on_boundary: bool,
    /// `7 |lambda_min|` (`|1 - z|` of ray shooting), or `+inf` when `sum c = 0` with
    /// `c != 0` (`O` exactly off the affine hull).
    pub margin: f64,
}

/// The exact oracle for 7 wrenches.
pub fn exact_seven(ws: &[Wrench; 7]) -> Exact {
    let decoded: Vec<Vec<(i64, i32)>> = ws
        .iter()
        .map(|w| w.iter().map(|&x| decode(x)).collect())
        .collect();
    let e_min = decoded
        .iter()
        .flatten()
        .filter(|(m, _)| *m != 0)
        .map(|&(_, e)| e)
        .min()
        .unwrap_or(0);
    // ints[i][r]: wrench i, coordinate r, as m 2^(e - e_min).
    let ints: Vec<Vec<BigInt>> = decoded
        .iter()
        .map(|w| {
            w.iter()
                .map(|&(m, e)| BigInt::from(m) << ((e - e_min) as usize))
                .collect()
        })
        .collect();
    let c: Vec<BigInt> = (0..7)
        .map(|skip| {
            // Rows = coordinates, columns = the other six wrenches.
            let m: Vec<Vec<BigInt>> = (0..6)
                .map(|r| {
                    (0..7)
                        .filter(|&i| i != skip)
                        .map(|i| ints[i][r].clone())
                        .collect()
                })
                .collect();
            let d = det_bareiss(m);
            if skip % 2 == 0 {
                d
            } else {
                -d
            }
        })
        .collect();
    let pos = c.iter().filter(|x| x.is_positive()).count();
    let neg = c.iter().filter(|x| x.is_negative()).count();
    let zero = 7 - pos - neg;
    let form_closure = zero == 0 && (pos == 7 || neg == 7);
    let on_boundary = zero > 0 && (pos == 0 || neg == 0);
    let sum: BigInt = c.iter().sum();
    let margin = if zero == 7 {
        0.0
    } else if sum.is_zero() {
        f64::INFINITY
    } else {
        let lambda_min = c
            .iter()
            .map(|ci| ratio(ci, &sum))
            .fold(f64::INFINITY, f64::min);
        7.0 * lambda_min.abs()
    };
    Exact {
        form_closure,
        on_boundary,
        margin,
    }
}

/// `sigma_6(W) / ||W||_F` (0 for fewer than 6 wrenches or a zero set) by one-sided Jacobi
/// on the 6 columns of `W^T`.
pub fn sigma_ratio(ws: &[Wrench]) -> f64 {
    let k = ws.len();
    let frob = ws.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    if k < 6 || frob == 0.0 {
        return 0.0;
    }
    // cols[j][i] = ws[i][j] / frob.
    let mut cols: Vec<Vec<f64>> = (0..6)
        .map(|j| ws.iter().map(|w| w[j] / frob).collect())
        .collect();
    for _sweep in 0..60 {
        let mut rotated = false;
        for p in 0..6 {
            for q in p + 1..6 {
                let (mut a, mut b, mut g) = (0.0, 0.0, 0.0);
                for i in 0..k {
                    a += cols[p][i] * cols[p][i];
                    b += cols[q][i] * cols[q][i];
                    g += cols[p][i] * cols[q][i];
                }
                if g.abs() <= 1e-300 || g.abs() <= f64::EPSILON * (a * b).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (b - a) / (2.0 * g);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let t = if zeta == 0.0 { 1.0 } else { t };
                let cs = 1.0 / (1.0 + t * t).sqrt();
                let sn = cs * t;
                for i in 0..k {
                    let (x, y) = (cols[p][i], cols[q][i]);
                    cols[p][i] = cs * x - sn * y;
                    cols[q][i] = sn * x + cs * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    cols.iter()
        .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(f64::INFINITY, f64::min)
}

/// Pivot and reduced-cost threshold of the test simplex (the data is scaled to entries of
/// order 1 first).
const SIMPLEX_EPS: f64 = 1e-11;

/// A dense tableau `T x = b`, `x >= 0`, in canonical form for `basis`.
struct Tableau {
    rows: Vec<Vec<f64>>,
    rhs: Vec<f64>,
    basis: Vec<usize>,
}

impl Tableau {
    fn pivot(&mut self, r: usize, c: usize) {
        let p = self.rows[r][c];
        for v in self.rows[r].iter_mut() {
            *v /= p;
        }
        self.rhs[r] /= p;
        for i in 0..self.rows.len() {
            if i != r {
                let f = self.rows[i][c];
                if f != 0.0 {
                    for j in 0..self.rows[i].len() {
                        self.rows[i][j] -= f * self.rows[r][j];
                    }
                    self.rhs[i] -= f * self.rhs[r];
                }
            }
        }
        self.basis[r] = c;
    }

    /// Maximises `cost . x` over the columns `allowed` by Bland's rule. Returns false when
    /// unbounded.
    fn maximise(&mut self, cost: &[f64], allowed: &dyn Fn(usize) -> bool) -> bool {
        let n = cost.len();
        for _ in 0..100_000 {
            let mut entering = None;
            for j in (0..n).filter(|&j| allowed(j)) {
                let mut r = cost[j];
                for (i, &b) in self.basis.iter().enumerate() {
                    r -= cost[b] * self.rows[i][j];
                }
                if r > SIMPLEX_EPS {
                    entering = Some(j);
                    break;
                }
            }
            let Some(c) = entering else { return true };
            let mut leave: Option<(usize, f64)> = None;
            for i in 0..self.rows.len() {
                let a = self.rows[i][c];
                if a > SIMPLEX_EPS {
                    let t = self.rhs[i].max(0.0) / a;
                    let better = match leave {
                        None => true,
                        Some((l, best)) => {
                            t < best - 1e-14 || (t <= best + 1e-14 && self.basis[i] < self.basis[l])
                        }
                    };
                    if better {
                        leave = Some((i, t));
                    }
                }
            }
            let Some((r, _)) = leave else { return false };
            self.pivot(r, c);
        }
        panic!("test simplex did not terminate");
    }
}

/// `s* = max s s.t. W alpha = 0, sum alpha = 1, alpha_i >= s`, or `None` when infeasible
/// (`O` off the affine hull of the wrenches).
pub fn lp_margin(ws: &[Wrench]) -> Option<f64> {
    let k = ws.len();
    let scale = ws.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let scale = if scale > 0.0 { scale } else { 1.0 };
    // Columns: beta_0..beta_{k-1}, s+, s-, artificials a_0..a_6.
    let n = k + 2 + 7;
    let mut rows = vec![vec![0.0; n]; 7];
    for (i, w) in ws.iter().enumerate() {
        for r in 0..6 {
            rows[r][i] = w[r] / scale;
        }
        rows[6][i] = 1.0;
    }
    for r in 0..6 {
        let sum: f64 = ws.iter().map(|w| w[r] / scale).sum();
        rows[r][k] = sum;
        rows[r][k + 1] = -sum;
    }
    rows[6][k] = k as f64;
    rows[6][k + 1] = -(k as f64);
    let mut rhs = vec![0.0; 7];
    rhs[6] = 1.0;
    for (r, row) in rows.iter_mut().enumerate() {
        row[k + 2 + r] = 1.0;
    }
    let mut t = Tableau {
        rows,
        rhs,
        basis: (k + 2..k + 9).collect(),
    };
    // Phase 1: maximise -sum a.
    let mut cost1 = vec![0.0; n];
    for c in cost1.iter_mut().skip(k + 2) {
        *c = -1.0;
    }
    assert!(t.maximise(&cost1, &|_| true), "phase 1 cannot be unbounded");
    let infeasibility: f64 = t
        .basis
        .iter()
        .zip(&t.rhs)
        .filter(|(&b, _)| b >= k + 2)
        .map(|(_, &v)| v)
        .sum();
    if infeasibility > 1e-9 {
        return None;
    }
    // Drive basic artificials (at zero) out where possible.
    for r in 0..7 {
        if t.basis[r] >= k + 2 {
            if let Some(c) = (0..k + 2).find(|&c| t.rows[r][c].abs() > 1e-9) {
                t.pivot(r, c);
            }
        }
    }
    let mut cost2 = vec![0.0; n];
    cost2[k] = 1.0;
    cost2[k + 1] = -1.0;
    assert!(t.maximise(&cost2, &|j| j < k + 2), "s is bounded by 1/k");
    let mut x = vec![0.0; n];
    for (r, &b) in t.basis.iter().enumerate() {
        x[b] = t.rhs[r];
    }
    Some(x[k] - x[k + 1])
}
