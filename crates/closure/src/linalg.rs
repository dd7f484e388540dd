//! Fixed-size dense kernels for wrench space (R^6): the Gram matrix, a diagonally pivoted
//! `L D L^T` factorisation that reveals the rank and a null direction, the null vector of a
//! 6 x 7 matrix by complete pivoting, a 6 x 6 solve, and a small non-negative least squares.
//!
//! Everything works on stack arrays; the only heap memory is the caller-owned scratch of
//! [`Nnls`]. The kernels are hand-written because they run on every closure test: a
//! generic dense library pays more in setup than these 6 x 6 problems cost (measured, see
//! the crate's benchmark notes).

// Index loops mirror the textbook formulas of these small dense kernels.
#![allow(clippy::needless_range_loop)]

use crate::Wrench;

/// A 6 x 6 matrix, row-major.
pub(crate) type Mat6 = [[f64; 6]; 6];

pub(crate) use fcgrasp_math::vec6::{dot, norm};

/// Adds `v v^T` to `g` (all 36 entries: the full rows vectorise better than a triangle).
#[inline]
pub(crate) fn add_outer(g: &mut Mat6, v: &Wrench) {
    for (row, &vi) in g.iter_mut().zip(v) {
        for (x, &vj) in row.iter_mut().zip(v) {
            *x += vi * vj;
        }
    }
}

/// Partial pivoting: the row `p >= k` of largest `|a[p][k]|` (the first on ties) and that
/// value.
#[inline(always)]
fn partial_pivot<const W: usize>(a: &[[f64; W]], k: usize) -> (usize, f64) {
    let mut p = k;
    let mut best = a[k][k].abs();
    for (r, row) in a.iter().enumerate().skip(k + 1) {
        let v = row[k].abs();
        if v > best {
            best = v;
            p = r;
        }
    }
    (p, best)
}

/// A Gram matrix `sum_i v_i v_i^T` accumulated on its upper triangle only (21 of the 36
/// entries, as three row blocks that vectorise: rows 0-1 over columns 0-5, rows 2-3 over
/// columns 2-5, rows 4-5 over columns 4-5).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Gram {
    r01: [[f64; 6]; 2],
    r23: [[f64; 4]; 2],
    r45: [[f64; 2]; 2],
}

impl Gram {
    /// Adds `v v^T`.
    #[inline]
    pub(crate) fn add(&mut self, v: &Wrench) {
        for (row, &vi) in self.r01.iter_mut().zip(&v[..2]) {
            for (x, &vj) in row.iter_mut().zip(v) {
                *x += vi * vj;
            }
        }
        for (row, &vi) in self.r23.iter_mut().zip(&v[2..4]) {
            for (x, &vj) in row.iter_mut().zip(&v[2..]) {
                *x += vi * vj;
            }
        }
        for (row, &vi) in self.r45.iter_mut().zip(&v[4..]) {
            for (x, &vj) in row.iter_mut().zip(&v[4..]) {
                *x += vi * vj;
            }
        }
    }

    /// The full symmetric matrix.
    #[inline]
    pub(crate) fn full(&self) -> Mat6 {
        let mut g: Mat6 = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in i..6 {
                let x = match i {
                    0 | 1 => self.r01[i][j],
                    2 | 3 => self.r23[i - 2][j - 2],
                    _ => self.r45[i - 4][j - 4],
                };
                g[i][j] = x;
                g[j][i] = x;
            }
        }
        g
    }
}

/// The outcome of [`pivoted_ldl`] on a symmetric positive semidefinite `G`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ldl {
    /// The number of pivots that exceeded the threshold.
    pub rank: usize,
    /// The Schur complement left after the last pivot, in the original index positions
    /// (meaningful on the rows and columns not yet pivoted).
    schur: Mat6,
    /// `l[j][i]`: the multiplier of original index `i` in pivot step `j` (column `j` of `L`,
    /// indexed by original position).
    l: Mat6,
    /// `order[j]` is the original index of the `j`-th pivot.
    order: [usize; 6],
    /// Which original indices have been pivoted.
    done: [bool; 6],
    /// The pivots `d_j`.
    d: [f64; 6],
    /// The threshold the factorisation stopped at.
    threshold: f64,
}

/// Diagonal entries within `threshold * PIVOT_TIE_FRACTION` of each other are tied in the
/// pivot choices of [`pivoted_ldl`] and [`ldl_rank_in_place`], and the lowest index wins.
/// That tie (about `1e-14 trace(G)` by default) is a hundred times the rounding noise of
/// the Gram matrix, so exact ties (the symmetric wrenches of a box) take the same pivots
/// whatever the object's scale, and a hundredth of the rank threshold, so no pivot that
/// counts is passed over for one that does not.
pub(crate) const PIVOT_TIE_FRACTION: f64 = 1e-2;

/// [`Ldl::null_direction`]'s tie: Schur diagonals within `threshold * NULL_TIE_FRACTION`
/// (about `1e-15 trace(G)`) of the smallest are tied, and the lowest index wins. The Schur
/// diagonals of directions that are null up to rounding are that rounding, of the order of
/// `eps trace(G)`, and differ between an object and the same object scaled; a tie any
/// narrower (`1e-20 trace(G)` was tried) let the box's tree take other branches at other
/// scales. Any of the tied directions is null to the rank threshold, so the verdict's
/// certificate holds with each (its `max_dot` can be larger, e.g. 5e-12 instead of 3e-20
/// for the sphere's rank-2 grasp in docs/cli.md).
pub(crate) const NULL_TIE_FRACTION: f64 = 1e-3;

/// Diagonally pivoted `G = Pi L D L^T Pi^T` of a symmetric positive semidefinite `G`,
/// stopping at the first step whose largest remaining diagonal entry (the next pivot) is
/// at most `threshold`. With complete (diagonal) pivoting the pivots are non-increasing (up
/// to the tie of [`PIVOT_TIE_FRACTION`]), and each is at least the smallest eigenvalue of
/// `G` less that tie, so `rank < r` implies `lambda_min(G) <= threshold (1 +
/// PIVOT_TIE_FRACTION)`. Works in the original index positions (no row swaps).
pub(crate) fn pivoted_ldl(g: &Mat6, threshold: f64) -> Ldl {
    let mut a = *g;
    let mut l: Mat6 = [[0.0; 6]; 6];
    let mut order = [0usize; 6];
    let mut done = [false; 6];
    let mut d = [0.0; 6];
    let mut rank = 0;
    let tie = threshold * PIVOT_TIE_FRACTION;
    while rank < 6 {
        let mut p = 6;
        let mut best = f64::NEG_INFINITY;
        for i in 0..6 {
            if !done[i] && (p == 6 || a[i][i] > best + tie) {
                best = a[i][i];
                p = i;
            }
        }
        // `!(x > t)` also stops on NaN.
        if p == 6 || !(best > threshold) {
            break;
        }
        order[rank] = p;
        d[rank] = best;
        let inv = 1.0 / best;
        let row_p = a[p];
        // Column of L (0 on pivoted indices, 1 at p), then the rank-one update of the whole
        // matrix: pivoted rows are left alone (their multiplier is 0), row p becomes 0.
        let mut lj = [0.0; 6];
        for i in 0..6 {
            lj[i] = if done[i] { 0.0 } else { row_p[i] * inv };
        }
        lj[p] = 1.0;
        for (row, &li) in a.iter_mut().zip(&lj) {
            for (x, &r) in row.iter_mut().zip(&row_p) {
                *x -= li * r;
            }
        }
        done[p] = true;
        l[rank] = lj;
        rank += 1;
    }
    Ldl {
        rank,
        schur: a,
        l,
        order,
        done,
        d,
        threshold,
    }
}

/// The rank of [`pivoted_ldl`] alone (the hot path: the same pivots and the same
/// arithmetic on the rows still to pivot, no factor kept), overwriting `a`.
///
/// Branch-free: every row gets the rank-one update (a pivoted row is never read again, so
/// it may hold anything), and a pivoted index's diagonal is set to `-inf` so that the pivot
/// search needs no mask. (The entries stay finite otherwise: the caller scales the wrenches
/// to magnitudes in `[1, 2)`, so `1 / pivot` is at most `1 / threshold`.)
pub(crate) fn ldl_rank_in_place(a: &mut Mat6, threshold: f64) -> usize {
    let tie = threshold * PIVOT_TIE_FRACTION;
    for rank in 0..6 {
        let mut p = 0;
        let mut best = a[0][0];
        for i in 1..6 {
            if a[i][i] > best + tie {
                best = a[i][i];
                p = i;
            }
        }
        // `!(x > t)` also stops on NaN.
        if !(best > threshold) {
            return rank;
        }
        let inv = 1.0 / best;
        let row_p = a[p];
        for (row, &rp) in a.iter_mut().zip(&row_p) {
            let l = rp * inv;
            for (x, &r) in row.iter_mut().zip(&row_p) {
                *x -= l * r;
            }
        }
        a[p][p] = f64::NEG_INFINITY;
    }
    6
}

impl Ldl {
    /// A unit vector `v` (in the original coordinates) with small `v^T G v`, and that
    /// value: for `rank < 6` it is at most the threshold of [`pivoted_ldl`] (the vector is
    /// orthogonal to the numerical range of `G`); for `rank == 6` it is the direction of
    /// the last pivot, `v^T G v <= d_6`.
    ///
    /// With `q` the unpivoted index of smallest Schur diagonal (the last pivot when the rank
    /// is 6), `v_q = 1` and the pivoted coordinates solve `L11^T u = -l_q`, for which
    /// `v^T G v = S_qq` and `||v|| >= 1`.
    pub(crate) fn null_direction(&self) -> (Wrench, f64) {
        // With full rank, treat the last pivot as the "remaining" one.
        let (r, q, schur) = if self.rank == 6 {
            (5, self.order[5], self.d[5])
        } else {
            // The smallest Schur diagonal, then the lowest index within the tie of it.
            let best = (0..6)
                .filter(|&i| !self.done[i])
                .map(|i| self.schur[i][i])
                .fold(f64::INFINITY, f64::min);
            let tie = self.threshold * NULL_TIE_FRACTION;
            let q = (0..6)
                .find(|&i| !self.done[i] && self.schur[i][i] <= best + tie)
                .unwrap_or(5);
            (self.rank, q, self.schur[q][q])
        };
        let mut v = [0.0; 6];
        v[q] = 1.0;
        // u_j = -l_j[q] - sum_{m>j} l_j[order[m]] u_m, for j = r-1 .. 0.
        for j in (0..r).rev() {
            let mut s = -self.l[j][q];
            for m in j + 1..r {
                s -= self.l[j][self.order[m]] * v[self.order[m]];
            }
            v[self.order[j]] = s;
        }
        let len2: f64 = v.iter().map(|x| x * x).sum();
        let len = len2.sqrt();
        (v.map(|x| x / len), schur.max(0.0) / len2)
    }
}

/// The LU factorisation (partial pivoting) of the 7 x 7 matrix `A = M^T`, where
/// `M = [W; 1^T]` holds seven wrenches as columns (so row `i` of `A` is `(w_i, 1)`).
/// `M^{-1} e_7` are the barycentric coordinates of `O` in the simplex of the wrenches, and
/// row `j` of `M^{-1}` is the affine function `lambda_j(w) = r_j . w + rho_j`, whose zero set
/// is the facet opposite vertex `j`.
///
/// `A` rather than `M` is factored because its rows are the wrenches as they lie in memory:
/// the copy in is contiguous, and every row operation reads whole rows that were written
/// whole (no wide load from narrow stores, which stalls store forwarding).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lu7 {
    /// `U` on and above the diagonal (rows padded to 8 so that row updates vectorise).
    u: [[f64; 8]; 7],
    /// `L` below the diagonal (unit diagonal implied).
    l: [[f64; 8]; 7],
    /// Row `i` of `L U` is row `perm[i]` of `A`.
    perm: [usize; 7],
}

impl Lu7 {
    /// Factors `A = M^T` for the wrenches `cols`; `None` when a pivot is at most
    /// `rel_pivot` times the largest entry of `A` (nearly affinely dependent wrenches, or
    /// rank < 6).
    ///
    /// `max_abs` is the largest `|w_ij|` (the caller has it); the largest entry of `A` is
    /// `max(max_abs, 1)`.
    #[inline]
    pub(crate) fn factor(cols: &[Wrench; 7], max_abs: f64, rel_pivot: f64) -> Option<Lu7> {
        let mut u = [[0.0f64; 8]; 7];
        for (row, c) in u.iter_mut().zip(cols) {
            row[..6].copy_from_slice(c);
            row[6] = 1.0;
        }
        let tiny = rel_pivot * max_abs.max(1.0);
        let mut l = [[0.0f64; 8]; 7];
        let mut perm = [0, 1, 2, 3, 4, 5, 6];
        for k in 0..7 {
            let (p, best) = partial_pivot(&u, k);
            if !(best > tiny) {
                return None;
            }
            if p != k {
                u.swap(p, k);
                l.swap(p, k);
                perm.swap(p, k);
            }
            let pivot_row = u[k];
            let inv = 1.0 / pivot_row[k];
            for r in k + 1..7 {
                let f = u[r][k] * inv;
                l[r][k] = f;
                // Whole padded rows: the entries left of k are never read again.
                for (x, &pk) in u[r].iter_mut().zip(&pivot_row) {
                    *x -= f * pk;
                }
            }
        }
        Some(Lu7 { u, l, perm })
    }

    /// `lambda` with `M lambda = e_7` (`A^T lambda = e_7`): the barycentric coordinates of
    /// `O`.
    #[inline]
    pub(crate) fn solve_e7(&self) -> [f64; 7] {
        // A^T = U^T L^T P: U^T w = e_7, then L^T v = w, then lambda = P^T v.
        let mut w = [0.0; 7];
        // U^T is lower triangular and e_7 has its one at the end: w_0..w_5 = 0.
        w[6] = 1.0 / self.u[6][6];
        let mut v = [0.0; 7];
        for i in (0..7).rev() {
            let mut s = w[i];
            for k in i + 1..7 {
                s -= self.l[k][i] * v[k];
            }
            v[i] = s;
        }
        let mut y = [0.0; 7];
        for i in 0..7 {
            y[self.perm[i]] = v[i];
        }
        y
    }

    /// Row `j` of `M^{-1}`: `y` with `M^T y = A y = e_j`.
    #[inline]
    pub(crate) fn row_of_inverse(&self, j: usize) -> [f64; 7] {
        let mut b = [0.0; 7];
        for i in 0..7 {
            let mut s = if self.perm[i] == j { 1.0 } else { 0.0 };
            for k in 0..i {
                s -= self.l[i][k] * b[k];
            }
            b[i] = s;
        }
        let mut x = [0.0; 7];
        for i in (0..7).rev() {
            let mut s = b[i];
            for k in i + 1..7 {
                s -= self.u[i][k] * x[k];
            }
            x[i] = s / self.u[i][i];
        }
        x
    }
}

/// Solves `A x = b` for a 6 x 6 `A` by partial pivoting; `None` when a pivot is below
/// `rel_pivot` times the largest entry of `A` (numerically singular).
pub(crate) fn solve6(mut a: Mat6, mut b: Wrench, rel_pivot: f64) -> Option<Wrench> {
    // Plain comparisons (not f64::max, whose NaN handling costs here): the entries are
    // finite, and a NaN pivot fails the check below.
    let mut scale = 0.0f64;
    for row in &a {
        for &x in row {
            let v = x.abs();
            if v > scale {
                scale = v;
            }
        }
    }
    let tiny = rel_pivot * scale;
    for k in 0..6 {
        let (p, best) = partial_pivot(&a, k);
        if !(best > tiny) {
            return None;
        }
        if p != k {
            a.swap(p, k);
            b.swap(p, k);
        }
        let pivot_row = a[k];
        let inv = 1.0 / pivot_row[k];
        // Whole-row updates (fixed length, so they unroll and vectorise); the entries left
        // of column k are already zero up to rounding and are never read again.
        for r in k + 1..6 {
            let l = a[r][k] * inv;
            for (x, &pk) in a[r].iter_mut().zip(&pivot_row) {
                *x -= l * pk;
            }
            b[r] -= l * b[k];
        }
    }
    let mut x = [0.0; 6];
    for r in (0..6).rev() {
        // x[c] is still 0 for c <= r, so the full dot product is the partial one.
        let s = b[r] - dot(&a[r], &x);
        x[r] = s / a[r][r];
    }
    Some(x)
}

/// Reusable scratch for [`Nnls::solve`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Nnls {
    /// The solution, one entry per column.
    pub y: Vec<f64>,
    passive: Vec<bool>,
    excluded: Vec<bool>,
    grad: Vec<f64>,
}

/// The most columns the passive set of [`Nnls::solve`] holds (the dimension of R^6).
const NNLS_MAX_PASSIVE: usize = 6;

impl Nnls {
    /// Lawson-Hanson non-negative least squares: `y >= 0` minimising
    /// `|| sum_j y_j a_j - t ||` over the columns `a_j` (`cols`), leaving `y` in `self.y`.
    /// `grad_tol` is the (absolute) stopping tolerance on the dual `a_j . (t - A y)`; the
    /// caller scales its inputs so that the columns have entries of order 1. Returns the
    /// final residual norm.
    pub(crate) fn solve(&mut self, cols: &[Wrench], t: &Wrench, grad_tol: f64) -> f64 {
        let n = cols.len();
        self.y.clear();
        self.y.resize(n, 0.0);
        self.passive.clear();
        self.passive.resize(n, false);
        self.excluded.clear();
        self.excluded.resize(n, false);
        self.grad.clear();
        self.grad.resize(n, 0.0);
        let mut idx = [0usize; NNLS_MAX_PASSIVE];
        let mut np = 0usize;
        // Lawson and Hanson bound the outer loop by 3n in practice; be generous.
        let max_outer = 3 * n + 10;
        for _ in 0..max_outer {
            let r = self.residual(cols, t);
            let mut best = None;
            let mut best_g = grad_tol;
            for j in 0..n {
                if !self.passive[j] && !self.excluded[j] {
                    let g = dot(&cols[j], &r);
                    self.grad[j] = g;
                    if g > best_g {
                        best_g = g;
                        best = Some(j);
                    }
                }
            }
            let Some(j) = best else { break };
            if np == NNLS_MAX_PASSIVE {
                break;
            }
            self.passive[j] = true;
            idx[np] = j;
            np += 1;
            // Inner loop: least squares on the passive set, stepping back to stay >= 0.
            loop {
                let Some(s) = least_squares(cols, &idx[..np], t) else {
                    // The column that just entered depends on the passive ones: drop it for
                    // good (y is unchanged) and go on with the others.
                    np -= 1;
                    self.passive[idx[np]] = false;
                    self.excluded[idx[np]] = true;
                    break;
                };
                if s[..np].iter().all(|&v| v > 0.0) {
                    for (q, &i) in idx[..np].iter().enumerate() {
                        self.y[i] = s[q];
                    }
                    break;
                }
                // Step back from y towards s until the first passive coordinate hits zero
                // (the blocking one is set to exactly zero, so each step makes progress).
                let mut alpha = f64::INFINITY;
                let mut block = 0;
                for (q, &i) in idx[..np].iter().enumerate() {
                    if s[q] <= 0.0 {
                        let yi = self.y[i];
                        let ratio = if yi > 0.0 { yi / (yi - s[q]) } else { 0.0 };
                        if ratio < alpha {
                            alpha = ratio;
                            block = q;
                        }
                    }
                }
                for (q, &i) in idx[..np].iter().enumerate() {
                    self.y[i] += alpha * (s[q] - self.y[i]);
                }
                self.y[idx[block]] = 0.0;
                // Remove the passive indices that reached zero.
                let mut keep = 0;
                for q in 0..np {
                    let i = idx[q];
                    if self.y[i] <= 0.0 {
                        self.y[i] = 0.0;
                        self.passive[i] = false;
                    } else {
                        idx[keep] = i;
                        keep += 1;
                    }
                }
                np = keep;
                if np == 0 {
                    break;
                }
            }
        }
        norm(&self.residual(cols, t))
    }

    fn residual(&self, cols: &[Wrench], t: &Wrench) -> Wrench {
        let mut r = *t;
        for (c, &y) in cols.iter().zip(&self.y) {
            if y != 0.0 {
                for k in 0..6 {
                    r[k] -= y * c[k];
                }
            }
        }
        r
    }
}

/// The relative size below which a diagonal entry of `R` in [`least_squares`] counts as
/// zero (a dependent column), against the largest column norm.
const LS_REL_PIVOT: f64 = 1e-12;

/// `argmin_s || sum_q s_q cols[idx[q]] - t ||` (at most 6 unknowns) by Householder QR, which
/// keeps the accuracy of nearly dependent columns (the normal equations would square their
/// condition number); `None` when the columns are numerically dependent.
fn least_squares(cols: &[Wrench], idx: &[usize], t: &Wrench) -> Option<[f64; 6]> {
    let n = idx.len();
    // a[j] = column j (6 entries), overwritten by the reflectors and R.
    let mut a: [Wrench; 6] = [[0.0; 6]; 6];
    for (q, &i) in idx.iter().enumerate() {
        a[q] = cols[i];
    }
    let mut b = *t;
    let max_norm = (0..n).fold(0.0f64, |m, q| m.max(norm(&a[q])));
    let mut r_diag = [0.0; 6];
    for j in 0..n {
        // Reflector for a[j][j..6].
        let alpha_norm = (j..6).map(|r| a[j][r] * a[j][r]).sum::<f64>().sqrt();
        if !(alpha_norm > LS_REL_PIVOT * max_norm) {
            return None;
        }
        let alpha = if a[j][j] > 0.0 {
            -alpha_norm
        } else {
            alpha_norm
        };
        let mut v = [0.0; 6];
        v[j..6].copy_from_slice(&a[j][j..6]);
        v[j] -= alpha;
        let vv: f64 = (j..6).map(|r| v[r] * v[r]).sum();
        r_diag[j] = alpha;
        if vv > 0.0 {
            for c in j + 1..n {
                let f = 2.0 * (j..6).map(|r| v[r] * a[c][r]).sum::<f64>() / vv;
                for r in j..6 {
                    a[c][r] -= f * v[r];
                }
            }
            let f = 2.0 * (j..6).map(|r| v[r] * b[r]).sum::<f64>() / vv;
            for r in j..6 {
                b[r] -= f * v[r];
            }
        }
    }
    // Back substitution R s = (Q^T t)[..n]; R[r][c] = a[c][r] above the diagonal.
    let mut s = [0.0; 6];
    for r in (0..n).rev() {
        let mut acc = b[r];
        for c in r + 1..n {
            acc -= a[c][r] * s[c];
        }
        s[r] = acc / r_diag[r];
    }
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gram(ws: &[Wrench]) -> Mat6 {
        let mut g = [[0.0; 6]; 6];
        for w in ws {
            add_outer(&mut g, w);
        }
        g
    }

    fn check_rank(ws: &[Wrench], expected: usize) {
        let g = gram(ws);
        let tr: f64 = (0..6).map(|i| g[i][i]).sum();
        let ldl = pivoted_ldl(&g, 1e-12 * tr);
        assert_eq!(ldl.rank, expected, "{ws:?}");
        if expected < 6 {
            let (v, s) = ldl.null_direction();
            assert!((norm(&v) - 1.0).abs() < 1e-12);
            assert!(s <= 1e-12 * tr);
            for w in ws {
                assert!(dot(&v, w).abs() < 1e-9, "{v:?} . {w:?}");
            }
        }
        assert_eq!(ldl_rank_in_place(&mut g.clone(), 1e-12 * tr), expected);
    }

    #[test]
    fn rank_and_null_direction() {
        let e = |i: usize| {
            let mut w = [0.0; 6];
            w[i] = 1.0;
            w
        };
        check_rank(&[], 0);
        check_rank(&[e(3)], 1);
        check_rank(&[e(0), e(1), e(2), e(3), e(4), e(5)], 6);
        check_rank(&[e(0), e(1), e(2), e(3), e(4)], 5);
        // Rank 4 in a rotated basis, with duplicates.
        let a = [1.0, 2.0, -1.0, 0.5, 0.0, 3.0];
        let b = [0.0, 1.0, 1.0, -2.0, 1.0, 0.0];
        let c = [2.0, -1.0, 0.0, 1.0, 1.0, 1.0];
        let d = [1.0, 1.0, 1.0, 1.0, -1.0, 0.5];
        let sum = |x: &Wrench, y: &Wrench| -> Wrench { std::array::from_fn(|i| x[i] + y[i]) };
        check_rank(&[a, b, c, d, sum(&a, &b), sum(&c, &d), a, a], 4);
    }

    #[test]
    fn barycentric_coordinates_and_facets_of_a_simplex() {
        let mut cols: [Wrench; 7] = [[0.0; 6]; 7];
        for (i, c) in cols.iter_mut().take(6).enumerate() {
            c[i] = 1.0;
        }
        cols[6] = [-1.0, -2.0, -3.0, -4.0, -5.0, -6.0];
        // O = (1 e_0 + 2 e_1 + .. + 6 e_5 + w_6) / 22.
        let lu = Lu7::factor(&cols, 6.0, 1e-12).unwrap();
        let lambda = lu.solve_e7();
        let expect = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 1.0].map(|c| c / 22.0);
        for i in 0..7 {
            assert!((lambda[i] - expect[i]).abs() < 1e-15, "{lambda:?}");
        }
        // Row j of M^-1 vanishes on every vertex but j, and is 1 there.
        for j in 0..7 {
            let row = lu.row_of_inverse(j);
            for (i, c) in cols.iter().enumerate() {
                let r6: Wrench = std::array::from_fn(|m| row[m]);
                let value = dot(&r6, c) + row[6];
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((value - want).abs() < 1e-14, "{j} {i}: {value}");
            }
        }
        // Affinely dependent: all seven on the hyperplane w_0 = 1.
        let flat: [Wrench; 7] = std::array::from_fn(|i| {
            let mut w = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            if (1..6).contains(&i) {
                w[i] = 1.0;
            } else if i == 6 {
                w[1..].iter_mut().for_each(|x| *x = -1.0);
            }
            w
        });
        assert!(Lu7::factor(&flat, 1.0, 1e-12).is_none());
    }

    #[test]
    fn solve_and_nnls() {
        let mut a = [[0.0; 6]; 6];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = if i == j {
                    4.0
                } else {
                    1.0 / (1.0 + (i + j) as f64)
                };
            }
        }
        let x = solve6(a, [1.0; 6], 1e-14).unwrap();
        for row in &a {
            let s: f64 = row.iter().zip(&x).map(|(p, q)| p * q).sum();
            assert!((s - 1.0).abs() < 1e-13);
        }
        assert!(solve6([[1.0; 6]; 6], [1.0; 6], 1e-14).is_none());

        // t = 2 e0 + 3 e1 from columns e0, e1, -e0, e0 + e1: y >= 0 with zero residual.
        let cols = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        ];
        let t = [2.0, 3.0, 0.0, 0.0, 0.0, 0.0];
        let mut nnls = Nnls::default();
        let r = nnls.solve(&cols, &t, 1e-14);
        assert!(r < 1e-12, "residual {r}");
        assert!(nnls.y.iter().all(|&y| y >= 0.0));
        // t outside the cone: the residual is the distance to the cone.
        let r = nnls.solve(&cols[..2], &[-1.0, 1.0, 0.0, 0.0, 0.0, 0.0], 1e-14);
        assert!((r - 1.0).abs() < 1e-12);
        assert_eq!(nnls.y, vec![0.0, 1.0]);
    }

    /// A Lawson-Hanson step-back that used to stall on a coordinate rounded to 1e-18
    /// instead of zero (the active rows of a ray-shooting LP optimum).
    #[test]
    fn nnls_steps_back_to_exact_zero() {
        let cols: [Wrench; 6] = [
            [
                0.008484076804425183,
                -0.055464231470659285,
                0.5507084112869737,
                0.11165114204314402,
                0.5689214299920071,
                -0.3434343974103899,
            ],
            [
                -0.5473198271779014,
                -0.22007785783341818,
                -0.26751860803064764,
                -0.34242399896868103,
                -0.2664910883850634,
                0.1966041852851888,
            ],
            [
                -0.04411927219445133,
                -0.03600950987672214,
                0.3333676605744642,
                0.007031185534917328,
                0.4087669417733625,
                0.062353055103216884,
            ],
            [
                -0.30084458613054843,
                0.31172172153130134,
                -0.02146356288276116,
                -0.2183304974398319,
                0.14589806924629445,
                -0.3884950009382599,
            ],
            [
                1.20059700272955,
                0.7470423380003366,
                -0.9075827388697404,
                0.7784679870495252,
                -1.3972617990483243,
                0.025879646351654476,
            ],
            [
                0.19937049451596509,
                -0.4341960342033195,
                0.08072577647475254,
                -0.08895026058537764,
                0.14810023301846348,
                -0.013659727083437281,
            ],
        ];
        let t = [
            -0.025710238827582364,
            0.05021599675454488,
            0.040617372690767824,
            -0.025557494153504445,
            0.07528685168869004,
            -0.05408683546953545,
        ];
        let mut nnls = Nnls::default();
        let r = nnls.solve(&cols, &t, 1e-13);
        assert!(r < 1e-12, "residual {r}, y {:?}", nnls.y);
    }
}
