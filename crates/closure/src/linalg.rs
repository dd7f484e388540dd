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

/// `a . b` in R^6.
#[inline]
pub(crate) fn dot(a: &Wrench, b: &Wrench) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// `||a||` in R^6.
#[inline]
pub(crate) fn norm(a: &Wrench) -> f64 {
    dot(a, a).sqrt()
}

/// Adds `v v^T` to the lower triangle of `g` (the upper triangle is left alone).
#[inline]
pub(crate) fn add_outer_lower(g: &mut Mat6, v: &Wrench) {
    for i in 0..6 {
        let vi = v[i];
        for j in 0..=i {
            g[i][j] += vi * v[j];
        }
    }
}

/// Copies the lower triangle of `g` into its upper triangle.
#[inline]
pub(crate) fn symmetrize_from_lower(g: &mut Mat6) {
    for i in 0..6 {
        for j in 0..i {
            g[j][i] = g[i][j];
        }
    }
}

/// The outcome of [`pivoted_ldl`] on a symmetric positive semidefinite `G`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ldl {
    /// The number of pivots that exceeded the threshold.
    pub rank: usize,
    /// The factor: `l_ij` below the diagonal of the first `rank` columns, the pivots `d_j`
    /// on the diagonal, and the remaining Schur complement in the trailing block.
    a: Mat6,
    /// `perm[j]` is the original index of the `j`-th pivot.
    perm: [usize; 6],
}

/// Diagonally pivoted `G = Pi L D L^T Pi^T` of a symmetric positive semidefinite `G`,
/// stopping at the first step whose largest remaining diagonal entry (the next pivot) is
/// at most `threshold`. With complete (diagonal) pivoting the pivots are non-increasing, and
/// each is at least the smallest eigenvalue of `G`, so `rank < r` implies
/// `lambda_min(G) <= threshold`.
pub(crate) fn pivoted_ldl(g: &Mat6, threshold: f64) -> Ldl {
    let mut a = *g;
    let mut perm = [0, 1, 2, 3, 4, 5];
    let mut rank = 0;
    while rank < 6 {
        let j = rank;
        let mut p = j;
        for i in j + 1..6 {
            if a[i][i] > a[p][p] {
                p = i;
            }
        }
        // `!(x > t)` also stops on NaN.
        if !(a[p][p] > threshold) {
            break;
        }
        if p != j {
            a.swap(p, j);
            for row in a.iter_mut() {
                row.swap(p, j);
            }
            perm.swap(p, j);
        }
        let d = a[j][j];
        let mut l = [0.0; 6];
        for i in j + 1..6 {
            l[i] = a[i][j] / d;
        }
        // Schur complement (both triangles), then store the column of L.
        for i in j + 1..6 {
            for m in j + 1..6 {
                a[i][m] -= l[i] * a[j][m];
            }
        }
        for i in j + 1..6 {
            a[i][j] = l[i];
        }
        rank += 1;
    }
    Ldl { rank, a, perm }
}

impl Ldl {
    /// A unit vector `v` (in the original coordinates) with small `v^T G v`, and that
    /// value: for `rank < 6` it is at most the threshold of [`pivoted_ldl`] (the vector is
    /// orthogonal to the numerical range of `G`); for `rank == 6` it is the direction of
    /// the last pivot, `v^T G v <= d_6`.
    ///
    /// In permuted coordinates, with `q` the trailing index of smallest Schur diagonal,
    /// `v = (-L11^{-T} l_q, e_q)`, for which `v^T G v = S_qq` and `||v|| >= 1`.
    pub(crate) fn null_direction(&self) -> (Wrench, f64) {
        // With full rank, treat the last pivot as the "remaining" one.
        let r = self.rank.min(5);
        let mut q = r;
        for i in r + 1..6 {
            if self.a[i][i] < self.a[q][q] {
                q = i;
            }
        }
        // Solve L11^T u = -l_q, L11 unit lower triangular (r x r), l_q = row q of L21.
        let mut u = [0.0; 6];
        for j in (0..r).rev() {
            let mut s = -self.a[q][j];
            for m in j + 1..r {
                s -= self.a[m][j] * u[m];
            }
            u[j] = s;
        }
        u[q] = 1.0;
        let mut v = [0.0; 6];
        let mut len2 = 0.0;
        for (j, &uj) in u.iter().enumerate() {
            v[self.perm[j]] = uj;
            len2 += uj * uj;
        }
        let len = len2.sqrt();
        let schur = self.a[q][q].max(0.0);
        (v.map(|x| x / len), schur / len2)
    }
}

/// A vector `c != 0` with `M c = 0` for a 6 x 7 matrix given by its 7 columns, by Gaussian
/// elimination with complete pivoting; `None` when a pivot is exactly zero (rank < 6).
pub(crate) fn null_vector_6x7(cols: &[Wrench; 7]) -> Option<[f64; 7]> {
    // m[r][c]: row r (coordinate), column c (wrench), columns permuted by `perm`.
    let mut m = [[0.0f64; 7]; 6];
    for (c, w) in cols.iter().enumerate() {
        for r in 0..6 {
            m[r][c] = w[r];
        }
    }
    let mut perm = [0usize, 1, 2, 3, 4, 5, 6];
    for k in 0..6 {
        let (mut pr, mut pc, mut best) = (k, k, 0.0f64);
        for (r, row) in m.iter().enumerate().skip(k) {
            for (c, &x) in row.iter().enumerate().skip(k) {
                if x.abs() > best {
                    best = x.abs();
                    pr = r;
                    pc = c;
                }
            }
        }
        if !(best > 0.0) {
            return None;
        }
        m.swap(pr, k);
        if pc != k {
            for row in m.iter_mut() {
                row.swap(pc, k);
            }
            perm.swap(pc, k);
        }
        let pivot = m[k][k];
        for r in k + 1..6 {
            let l = m[r][k] / pivot;
            if l != 0.0 {
                for c in k + 1..7 {
                    m[r][c] -= l * m[k][c];
                }
            }
            m[r][k] = 0.0;
        }
    }
    // U x = -u, x_6 = 1.
    let mut x = [0.0f64; 7];
    x[6] = 1.0;
    for r in (0..6).rev() {
        let mut s = -m[r][6];
        for c in r + 1..6 {
            s -= m[r][c] * x[c];
        }
        x[r] = s / m[r][r];
    }
    let mut out = [0.0f64; 7];
    for (j, &xj) in x.iter().enumerate() {
        out[perm[j]] = xj;
    }
    Some(out)
}

/// Solves `A x = b` for a 6 x 6 `A` by partial pivoting; `None` when a pivot is below
/// `rel_pivot` times the largest entry of `A` (numerically singular).
pub(crate) fn solve6(mut a: Mat6, mut b: Wrench, rel_pivot: f64) -> Option<Wrench> {
    let scale = a
        .iter()
        .flat_map(|r| r.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let tiny = rel_pivot * scale;
    for k in 0..6 {
        let mut p = k;
        for r in k + 1..6 {
            if a[r][k].abs() > a[p][k].abs() {
                p = r;
            }
        }
        if !(a[p][k].abs() > tiny) {
            return None;
        }
        a.swap(p, k);
        b.swap(p, k);
        let pivot = a[k][k];
        for r in k + 1..6 {
            let l = a[r][k] / pivot;
            for c in k + 1..6 {
                a[r][c] -= l * a[k][c];
            }
            b[r] -= l * b[k];
        }
    }
    let mut x = [0.0; 6];
    for r in (0..6).rev() {
        let mut s = b[r];
        for c in r + 1..6 {
            s -= a[r][c] * x[c];
        }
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
            add_outer_lower(&mut g, w);
        }
        symmetrize_from_lower(&mut g);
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
    fn null_vector_of_six_by_seven() {
        let cols: [Wrench; 7] = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            [-1.0, -2.0, -3.0, -4.0, -5.0, -6.0],
        ];
        let c = null_vector_6x7(&cols).unwrap();
        let s = c[6];
        let expect = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 1.0];
        for i in 0..7 {
            assert!((c[i] / s - expect[i]).abs() < 1e-14);
        }
        let mut deficient = cols;
        deficient[6] = [0.0; 6];
        deficient[5] = [0.0; 6];
        assert!(null_vector_6x7(&deficient).is_none());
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
