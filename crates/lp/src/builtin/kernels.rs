//! The blocked row layout and the dense kernels both simplex methods run on: dot
//! products and row operations specialised for `n = N`, the block pass over all rows
//! ([`Core::block_pass`], shared by the primal ratio test and the dual violation pass),
//! and the basis operations (start, pivot, refactorisation, polish). Everything on the
//! per-pivot path is `#[inline(always)]`, so the AVX2 copy of `solve` covers it (see the
//! [parent module](super)).

use super::{Core, Problem, MAX_RESETS, NAME, SINGULAR_TOL};
use crate::LpError;

/// Rows per block of the blocked, transposed copy of `A` (see [`Block`]).
pub(super) const LANES: usize = 4;

/// Per-row state that is read one row at a time.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct RowState {
    /// `||a_i||_2`, or 1 for a zero row.
    pub(super) norm: f64,
    /// `1 / norm`.
    pub(super) inv_norm: f64,
    /// Dual simplex: `1 / max(b_i, DUAL_WEIGHT_FLOOR ||a_i|| D)`, `D` the largest row
    /// distance (see [`Core::dual_run`]).
    pub(super) dual_weight: f64,
}

/// The ratio-pass state of [`LANES`] consecutive rows `i = LANES * blk + lane`, stored lane
/// by lane so the pass over all rows is straight-line arithmetic on `[f64; LANES]` that the
/// compiler vectorises. Rows past `m` (padding) have `a_i = 0` and `gate = inf`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Block {
    /// `b_i`.
    pub(super) b: [f64; LANES],
    /// `b_i - a_i . x` (for inactive rows, up to the pending step).
    pub(super) slack: [f64; LANES],
    /// `a_i . d` of the last pass.
    pub(super) ad: [f64; LANES],
    /// `||a_i||` for an inactive row, `inf` for an active or padding row: a row can block
    /// the step only when `a_i . d > tol * gate_i`.
    pub(super) gate: [f64; LANES],
    /// `1 / ||a_i||` (0 for padding).
    pub(super) inv_norm: [f64; LANES],
    /// `max(slack_i, 0) / (a_i . d)` of the last pass for blocking rows, `inf` otherwise
    /// (primal); the violation `-slack_i * dual_scale_i` (dual).
    pub(super) ratio: [f64; LANES],
    /// Dual simplex: the row's pricing weight (`RowState::dual_weight`) for an inactive
    /// row, 0 for an active or padding row.
    pub(super) dual_scale: [f64; LANES],
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

pub(super) fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

pub(super) fn reset_vec<T: Clone>(v: &mut Vec<T>, len: usize, value: T) {
    v.clear();
    v.resize(len, value);
}

/// `||a||_2`, or 1 for a zero row.
pub(super) fn row_norm(a: &[f64]) -> f64 {
    let s = norm(a);
    if s > 0.0 {
        s
    } else {
        1.0
    }
}

/// `a . b` for slices of length `N` (unrolled, no bounds checks), or of any equal length
/// when `N == 0`.
#[inline(always)]
pub(super) fn dot_n<const N: usize>(a: &[f64], b: &[f64]) -> f64 {
    if N > 0 {
        if let (Ok(a), Ok(b)) = (<&[f64; N]>::try_from(a), <&[f64; N]>::try_from(b)) {
            let mut s = 0.0;
            for k in 0..N {
                s += a[k] * b[k];
            }
            return s;
        }
    }
    dot(a, b)
}

/// The dimension `n` as a compile-time constant in the code specialised for `n == N`
/// (`N > 0`), so slices chunked by it have a known length.
#[inline(always)]
pub(super) fn dim<const N: usize>(n: usize) -> usize {
    if N > 0 {
        debug_assert_eq!(n, N);
        N
    } else {
        n
    }
}

/// `s += M v` for the `LANES x N` block `cols` stored column by column (`cols[k]` is
/// column `k`), or any column count when `N == 0`.
#[inline(always)]
pub(super) fn mat_vec_n<const N: usize>(cols: &[[f64; LANES]], v: &[f64], s: &mut [f64; LANES]) {
    if N > 0 {
        if let (Ok(cols), Ok(v)) = (
            <&[[f64; LANES]; N]>::try_from(cols),
            <&[f64; N]>::try_from(v),
        ) {
            for k in 0..N {
                for l in 0..LANES {
                    s[l] += v[k] * cols[k][l];
                }
            }
            return;
        }
    }
    for (col, &vk) in cols.iter().zip(v) {
        for l in 0..LANES {
            s[l] += vk * col[l];
        }
    }
}

/// `b - M x` for the `LANES x N` block `cols` stored column by column (the slacks of
/// [`LANES`] rows at `x`).
#[inline(always)]
pub(super) fn residual_n<const N: usize>(
    cols: &[[f64; LANES]],
    x: &[f64],
    b: &[f64; LANES],
) -> [f64; LANES] {
    let mut ax = [0.0; LANES];
    mat_vec_n::<N>(cols, x, &mut ax);
    std::array::from_fn(|l| b[l] - ax[l])
}

/// `if c { a } else { b }` on the bits, so that it compiles to no branch (a select the
/// branch predictor cannot miss).
#[inline(always)]
pub(super) fn select(c: bool, a: f64, b: f64) -> f64 {
    let mask = (c as u64).wrapping_neg();
    f64::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}

/// `y -= f * x`.
#[inline(always)]
pub(super) fn axpy_n<const N: usize>(f: f64, x: &[f64], y: &mut [f64]) {
    if N > 0 {
        if let (Ok(x), Ok(y)) = (<&[f64; N]>::try_from(x), <&mut [f64; N]>::try_from(&mut *y)) {
            for k in 0..N {
                y[k] -= f * x[k];
            }
            return;
        }
    }
    for (yk, xk) in y.iter_mut().zip(x) {
        *yk -= f * xk;
    }
}

/// One pass over all rows, block by block, as [`Core::block_pass`] runs it: the pass
/// brings each block's slacks up to date, then hands the block to [`block`](Self::block).
/// Both methods are `#[inline(always)]` in every implementation, so that a pass is the
/// same straight-line arithmetic on `[f64; LANES]` as a hand-written loop.
pub(super) trait BlockPass {
    /// `a_i . d` for the rows of block `bl` (`cols` its columns of `A`), `d` the direction
    /// of the pending step `slack_i -= t (a_i . d)` (`t = Core::pending`; `u` is
    /// `Core::u`). Called only when the stored slacks are up to date but for that step
    /// (`Core::fresh` is false).
    fn pending_ad<const N: usize>(
        &self,
        cols: &[[f64; LANES]],
        u: &[f64],
        bl: &Block,
    ) -> [f64; LANES];

    /// The pass's own work on block `bl`, whose up-to-date slacks `slack` are already
    /// stored in `bl.slack`.
    fn block<const N: usize>(
        &mut self,
        cols: &[[f64; LANES]],
        u: &[f64],
        bl: &mut Block,
        slack: &[f64; LANES],
    );
}

impl Core {
    /// Runs `pass` over all blocks: the slacks become `b - A x` when they are stale
    /// (`fresh`), otherwise `slack_i - t (a_i . d)` with the pending step `t` and the
    /// pass's [`pending_ad`](BlockPass::pending_ad); they are stored, and the block goes to
    /// [`BlockPass::block`]. Afterwards no step is pending.
    #[inline(always)]
    pub(super) fn block_pass<const N: usize, P: BlockPass>(&mut self, pass: &mut P) {
        let n = self.n;
        let u = &self.u[..n];
        let x = &self.x[..n];
        let fresh = self.fresh;
        let t = self.pending;
        for (cols, bl) in self
            .at
            .chunks_exact(dim::<N>(n))
            .zip(self.blocks.iter_mut())
        {
            let slack: [f64; LANES] = if fresh {
                residual_n::<N>(cols, x, &bl.b)
            } else {
                let ad = pass.pending_ad::<N>(cols, u, bl);
                std::array::from_fn(|l| bl.slack[l] - t * ad[l])
            };
            bl.slack = slack;
            pass.block::<N>(cols, u, bl, &slack);
        }
        self.fresh = false;
        self.pending = 0.0;
    }

    /// Sets up the row states and `M = I` (all pseudo rows) for problem `p` at the current
    /// `x` (which must have `n` entries).
    #[inline(always)]
    pub(super) fn start<const N: usize>(&mut self, p: &Problem<'_>) {
        let n = p.n;
        let m = p.m();
        self.n = n;
        self.m = m;
        let at_origin = self.x.iter().all(|&v| v == 0.0);
        let nb = m.div_ceil(LANES);
        self.rows.clear();
        reset_vec(&mut self.at, nb * n, [0.0; LANES]);
        let pad = Block {
            gate: [f64::INFINITY; LANES],
            ..Block::default()
        };
        reset_vec(&mut self.blocks, nb, pad);
        let blocks = self
            .at
            .chunks_exact_mut(dim::<N>(n))
            .zip(self.blocks.iter_mut());
        let data = p.a.chunks(LANES * dim::<N>(n)).zip(p.b.chunks(LANES));
        for ((rows, bs), (cols, bl)) in data.zip(blocks) {
            for (lane, (row, &b)) in rows.chunks_exact(dim::<N>(n)).zip(bs).enumerate() {
                let s = dot_n::<N>(row, row).sqrt();
                let norm = if s > 0.0 { s } else { 1.0 };
                let inv_norm = 1.0 / norm;
                self.rows.push(RowState {
                    norm,
                    inv_norm,
                    dual_weight: 0.0,
                });
                bl.b[lane] = b;
                bl.slack[lane] = b;
                bl.gate[lane] = norm;
                bl.inv_norm[lane] = inv_norm;
                for (col, &v) in cols.iter_mut().zip(row) {
                    col[lane] = v;
                }
            }
        }
        self.identity_basis();
        // At x = 0 the slacks are b; otherwise the first pass computes them.
        self.fresh = !at_origin;
        reset_vec(&mut self.lu, n * n, 0.0);
        reset_vec(&mut self.y, n, 0.0);
        reset_vec(&mut self.u, n, 0.0);
        reset_vec(&mut self.v, n, 0.0);
        reset_vec(&mut self.w, n, 0.0);
        reset_vec(&mut self.beta, n, 0.0);
    }

    /// `M = I`: every basis position a pseudo row, no active row.
    #[inline(always)]
    pub(super) fn identity_basis(&mut self) {
        let (n, m) = (self.n, self.m);
        reset_vec(&mut self.minv, n * n, 0.0);
        for k in 0..n {
            self.minv[k * n + k] = 1.0;
        }
        self.basis.clear();
        self.basis.extend(m..m + n);
        for (bl, rows) in self.blocks.iter_mut().zip(self.rows.chunks(LANES)) {
            for (g, r) in bl.gate.iter_mut().zip(rows) {
                *g = r.norm;
            }
        }
        self.fresh = true;
        self.pending = 0.0;
    }

    /// `x = M^-1 r` and `y = M^-T c`, each with one step of iterative refinement against
    /// the basis rows (`r_p = b_e` for a row, the pinned `x_k` for a pseudo row), so the
    /// returned vertex and duals are accurate even when `M^-1` carries update error.
    #[inline(always)]
    pub(super) fn polish<const N: usize>(&mut self, p: &Problem<'_>) {
        let (n, m) = (self.n, self.m);
        for (vp, &e) in self.v.iter_mut().zip(&self.basis) {
            *vp = if e < m { p.b[e] } else { self.x[e - m] };
        }
        // x0 = M^-1 r.
        let mut x0 = std::mem::take(&mut self.w);
        x0.iter_mut().for_each(|v| *v = 0.0);
        for (col, &rp) in self.minv.chunks_exact(dim::<N>(n)).zip(&self.v) {
            axpy_n::<N>(-rp, col, &mut x0);
        }
        // res = r - M x0 (in v), then x = x0 + M^-1 res.
        for (vp, &e) in self.v.iter_mut().zip(&self.basis) {
            *vp -= if e < m {
                dot_n::<N>(p.row(e), &x0)
            } else {
                x0[e - m]
            };
        }
        for (col, &rp) in self.minv.chunks_exact(dim::<N>(n)).zip(&self.v) {
            axpy_n::<N>(-rp, col, &mut x0);
        }
        self.x.copy_from_slice(&x0);
        // y0 = M^-T c; rc = c - M^T y0 (in x0's buffer); y = y0 + M^-T rc.
        self.multipliers::<N>(p);
        x0.copy_from_slice(p.c);
        for (&e, &yp) in self.basis.iter().zip(&self.y) {
            if e < m {
                axpy_n::<N>(yp, p.row(e), &mut x0);
            } else {
                x0[e - m] -= yp;
            }
        }
        for (yp, col) in self.y.iter_mut().zip(self.minv.chunks_exact(dim::<N>(n))) {
            *yp += dot_n::<N>(col, &x0);
        }
        self.w = x0;
    }

    /// Rebuilds `M^-1` from the basis rows and recomputes `x` (the slacks follow in the next
    /// ratio pass). Returns `false` (leaving `minv` unspecified) when the basis is
    /// numerically singular.
    pub(super) fn refactor(&mut self, p: &Problem<'_>) -> bool {
        let (n, m) = (self.n, self.m);
        // lu = D M with unit rows; minv starts as I and becomes (D M)^-1, row-major, by
        // Gauss-Jordan with partial pivoting.
        for pos in 0..n {
            let e = self.basis[pos];
            let dst = &mut self.lu[pos * n..(pos + 1) * n];
            if e < m {
                let s = self.rows[e].inv_norm;
                for (d, &a) in dst.iter_mut().zip(p.row(e)) {
                    *d = a * s;
                }
            } else {
                dst.iter_mut().for_each(|d| *d = 0.0);
                dst[e - m] = 1.0;
            }
        }
        reset_vec(&mut self.minv, n * n, 0.0);
        for k in 0..n {
            self.minv[k * n + k] = 1.0;
        }
        for col in 0..n {
            let mut piv = col;
            let mut big = self.lu[col * n + col].abs();
            for r in col + 1..n {
                let v = self.lu[r * n + col].abs();
                if v > big {
                    big = v;
                    piv = r;
                }
            }
            if big < SINGULAR_TOL {
                return false;
            }
            if piv != col {
                for j in 0..n {
                    self.lu.swap(col * n + j, piv * n + j);
                    self.minv.swap(col * n + j, piv * n + j);
                }
            }
            let inv = 1.0 / self.lu[col * n + col];
            for j in 0..n {
                self.lu[col * n + j] *= inv;
                self.minv[col * n + j] *= inv;
            }
            for r in 0..n {
                if r == col {
                    continue;
                }
                let f = self.lu[r * n + col];
                if f != 0.0 {
                    for j in 0..n {
                        self.lu[r * n + j] -= f * self.lu[col * n + j];
                        self.minv[r * n + j] -= f * self.minv[col * n + j];
                    }
                }
            }
        }
        // M^-1 = (D M)^-1 D: scale column pos by 1 / ||row||; then transpose to the
        // column-major storage.
        for pos in 0..n {
            let e = self.basis[pos];
            if e < m {
                let s = self.rows[e].inv_norm;
                for i in 0..n {
                    self.minv[i * n + pos] *= s;
                }
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                self.minv.swap(i * n + j, j * n + i);
            }
        }
        self.basis_point(p);
        true
    }

    /// `x = M^-1 r = sum_p r_p col_p` with `r_p = b_e` for a row and the pinned value
    /// `x_k` for a pseudo row; the slacks follow in the next pass.
    pub(super) fn basis_point(&mut self, p: &Problem<'_>) {
        let (n, m) = (self.n, self.m);
        for pos in 0..n {
            let e = self.basis[pos];
            self.v[pos] = if e < m { p.b[e] } else { self.x[e - m] };
        }
        self.x.iter_mut().for_each(|v| *v = 0.0);
        for (col, &r) in self.minv.chunks_exact(n).zip(&self.v) {
            for (xi, &ci) in self.x.iter_mut().zip(col) {
                *xi += r * ci;
            }
        }
        self.fresh = true;
        self.pending = 0.0;
    }

    /// Refactorises, or restarts from `M = I` at the current point when the basis has
    /// become singular.
    pub(super) fn refactor_or_reset(
        &mut self,
        p: &Problem<'_>,
        resets: &mut usize,
    ) -> Result<(), LpError> {
        if self.refactor(p) {
            return Ok(());
        }
        *resets += 1;
        if *resets > MAX_RESETS {
            return Err(LpError::solver(
                NAME,
                "the basis became numerically singular",
            ));
        }
        self.identity_basis();
        Ok(())
    }

    /// Replaces basis row `pos` by row `q`:
    /// `M^-1 <- M^-1 - u (a_q^T M^-1 - e_p^T) / (a_q . u)` with `u` the old column `pos`,
    /// i.e. column `j != pos` loses `u (a_q . col_j) / alpha` and column `pos` becomes
    /// `u / alpha`, `alpha = a_q . u`.
    #[inline(always)]
    pub(super) fn pivot<const N: usize>(
        &mut self,
        p: &Problem<'_>,
        pos: usize,
        q: usize,
        alpha: f64,
    ) {
        let n = self.n;
        let aq = p.row(q);
        for (b, col) in self
            .beta
            .iter_mut()
            .zip(self.minv.chunks_exact(dim::<N>(n)))
        {
            *b = dot_n::<N>(aq, col);
        }
        self.update_inverse::<N>(pos, alpha);
    }

    /// [`pivot`](Self::pivot) with the `beta_j = a_q . col_j` already in `beta` (the dual
    /// simplex's ratio test computes them).
    #[inline(always)]
    pub(super) fn update_inverse<const N: usize>(&mut self, pos: usize, alpha: f64) {
        let n = self.n;
        let u = &self.u[..n];
        // Every column, `pos` included, loses `u beta_j / alpha` (no branch per column);
        // then column `pos` is overwritten.
        for (col, &bj) in self.minv.chunks_exact_mut(dim::<N>(n)).zip(&self.beta) {
            axpy_n::<N>(bj / alpha, u, col);
        }
        for (c, &uk) in self.minv[pos * n..(pos + 1) * n].iter_mut().zip(u) {
            *c = uk / alpha;
        }
    }

    /// `y = M^-T c` from scratch (`y_p` = column `p` of `M^-1` dotted with `c`).
    #[inline(always)]
    pub(super) fn multipliers<const N: usize>(&mut self, p: &Problem<'_>) {
        let n = self.n;
        for (yp, col) in self.y.iter_mut().zip(self.minv.chunks_exact(dim::<N>(n))) {
            *yp = dot_n::<N>(col, p.c);
        }
    }
}
