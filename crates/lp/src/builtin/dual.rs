//! The dual simplex from the box start (see *Methods* in the [parent module](super), and
//! [`Core::dual_run`] for the method).

use super::kernels::{
    axpy_n, dim, dot_n, mat_vec_n, norm, reset_vec, select, Block, BlockPass, LANES,
};
use super::{
    Core, Problem, DEGENERATE_PIVOTS_BEFORE_BLAND, DUAL_BOX, DUAL_WEIGHT_FLOOR, FEASIBILITY_TOL,
    ITERATION_LIMIT_BASE, ITERATION_LIMIT_PER_DIM, OPTIMALITY_TOL, PIVOT_TOL, RATIO_TIE_TOL,
    REFACTOR_INTERVAL,
};

/// The block pass of [`Core::violation_pass`]: the weighted violation of every row.
struct Violations {
    /// Per lane, the largest violation so far.
    vmax: [f64; LANES],
    /// Per lane, the first block where it was attained.
    at: [usize; LANES],
    /// The block being visited.
    blk: usize,
}

impl BlockPass for Violations {
    /// The pending step went along `u`, the column of the last pivot.
    #[inline(always)]
    fn pending_ad<const N: usize>(
        &self,
        cols: &[[f64; LANES]],
        u: &[f64],
        _bl: &Block,
    ) -> [f64; LANES] {
        let mut ad = [0.0; LANES];
        mat_vec_n::<N>(cols, u, &mut ad);
        ad
    }

    #[inline(always)]
    fn block<const N: usize>(
        &mut self,
        _cols: &[[f64; LANES]],
        _u: &[f64],
        bl: &mut Block,
        slack: &[f64; LANES],
    ) {
        let (vmax, at, blk) = (&mut self.vmax, &mut self.at, self.blk);
        for l in 0..LANES {
            // Active and padding rows have a zero scale: a violation of 0 never
            // counts (the caller's tolerance is positive).
            let v = -slack[l] * bl.dual_scale[l];
            bl.ratio[l] = v;
            let better = v > vmax[l];
            vmax[l] = if better { v } else { vmax[l] };
            at[l] = if better { blk } else { at[l] };
        }
        self.blk += 1;
    }
}

impl Core {
    /// The dual simplex for `b >= 0`; `false` hands the problem to the primal simplex
    /// (nothing it computed is kept).
    ///
    /// It adds the box rows `s_k x_k <= R` (`s_k = sign(c_k)`, see [`DUAL_BOX`]) and starts
    /// from the basis of all box rows: `M = I`, `x = R s`, multipliers `|c_k| >= 0`, so the
    /// start is dual feasible. The box rows are the pseudo rows of the primal, pinning
    /// `x_k` at `s_k R`. One iteration:
    ///
    /// ```text
    ///     q = the most violated row, by relative violation (a_q . x - b_q) / b_q
    ///         ([`DUAL_WEIGHT_FLOOR`]; none above the tolerance: x is optimal for the
    ///         boxed LP)
    ///     beta = M^-T a_q                  a_q in the basis rows' coordinates
    ///     leaving p = argmin y_p / beta_p over beta_p > 0 (box rows: s_k y_p / s_k beta_p),
    ///         which keeps every multiplier >= 0 (dual feasibility); ties go to the
    ///         largest beta_p / ||M^-1 e_p||
    ///     x += tau d with d = M^-1 e_p, tau = (b_q - a_q . x) / beta_p  (row q becomes
    ///         active, row p inactive, every other basis row stays active)
    /// ```
    ///
    /// The one `O(m n)` step is the violation pass: `A d` for the slack update, fused with
    /// the search for the most violated row, with no division (the primal's ratio test
    /// divides on every row). On the ray-shooting LPs of 80 rows it needs about a quarter
    /// fewer pivots than the primal simplex from `x = 0`.
    ///
    /// Optimal for the boxed LP with no box row left in the basis means optimal for the
    /// LP: the active rows' multipliers are `y >= 0` with `A^T y = c`. A box row left in the
    /// basis (the LP may be unbounded, or `R` too small), no row that can leave (the LP
    /// looks infeasible, impossible for `b >= 0` but for rounding), a singular basis or the
    /// iteration cap all return `false`. After [`DEGENERATE_PIVOTS_BEFORE_BLAND`] pivots
    /// in a row with a zero step of the dual objective it switches to Bland's rule (the
    /// first violated row, the smallest basis index among ratio ties), which cannot
    /// cycle, until the next non-degenerate pivot.
    #[inline(always)]
    pub(super) fn dual_run(&mut self, p: &Problem<'_>) -> bool {
        match p.n {
            6 => self.dual_start::<6>(p) && self.dual_iterate::<6>(p),
            _ => self.dual_start::<0>(p) && self.dual_iterate::<0>(p),
        }
    }

    /// The start of [`dual_run`](Self::dual_run): the row states, `M = I` and `x = R s`.
    #[inline(always)]
    pub(super) fn dual_start<const N: usize>(&mut self, p: &Problem<'_>) -> bool {
        let n = p.n;
        reset_vec(&mut self.x, n, 0.0);
        self.start::<N>(p);
        let dist = self
            .rows
            .iter()
            .zip(p.b)
            .fold(0.0f64, |acc, (r, &b)| acc.max(b * r.inv_norm));
        let r = if dist > 0.0 {
            DUAL_BOX * dist
        } else {
            DUAL_BOX
        };
        if !r.is_finite() {
            return false;
        }
        self.box_r = r;
        let base = if dist > 0.0 { dist } else { 1.0 };
        self.row_dist = base;
        for (row, &b) in self.rows.iter_mut().zip(p.b) {
            // Finite even when the floor underflows, so that 0 * weight stays 0.
            row.dual_weight = (1.0 / b.max(DUAL_WEIGHT_FLOOR * row.norm * base)).min(f64::MAX);
        }
        // Basis position k holds the box row s_k x_k <= R.
        self.pos_sign.clear();
        self.pos_sign
            .extend(p.c.iter().map(|&c| if c < 0.0 { -1.0 } else { 1.0 }));
        for (x, &s) in self.x.iter_mut().zip(&self.pos_sign) {
            *x = s * r;
        }
        self.fresh = true;
        self.pending = 0.0;
        for (bl, rows) in self.blocks.iter_mut().zip(self.rows.chunks(LANES)) {
            for (w, r) in bl.dual_scale.iter_mut().zip(rows) {
                *w = r.dual_weight;
            }
        }
        reset_vec(&mut self.dual_ratio, n, f64::INFINITY);
        reset_vec(&mut self.dual_norm2, n, 0.0);
        true
    }

    /// One pass over all rows: applies the pending step (`slack_i -= tau (a_i . d)` with
    /// `d` in `u`) or recomputes the slacks as `b - A x`, and finds the inactive row with the
    /// largest weighted violation `-slack_i w_i` (`RowState::dual_weight`), branch-free per
    /// block. Returns that violation (at most 0 when no inactive row is violated) and its
    /// row. The slacks stay finite because every step `tau` is (the caller checks), so no
    /// violation is NaN.
    #[inline(always)]
    fn violation_pass<const N: usize>(&mut self) -> (f64, usize) {
        let mut pass = Violations {
            vmax: [f64::NEG_INFINITY; LANES],
            at: [usize::MAX; LANES],
            blk: 0,
        };
        self.block_pass::<N, _>(&mut pass);
        let vmax = pass.vmax.iter().fold(f64::NEG_INFINITY, |a, &v| a.max(v));
        // The first row that attains the maximum: each lane kept its first block.
        let row = (0..LANES)
            .filter(|&l| pass.vmax[l] == vmax && pass.at[l] != usize::MAX)
            .map(|l| pass.at[l] * LANES + l)
            .min()
            .unwrap_or(usize::MAX);
        (vmax, row)
    }

    /// Bland's entering row: the first inactive row violated by more than `tol` (the
    /// slacks are those of the last [`violation_pass`](Self::violation_pass)).
    #[inline(always)]
    fn first_violated(&self, tol: f64) -> Option<usize> {
        self.blocks.iter().enumerate().find_map(|(blk, bl)| {
            (0..LANES)
                .find(|&l| -bl.slack[l] * bl.dual_scale[l] > tol)
                .map(|l| blk * LANES + l)
        })
    }

    /// The basis change of a dual pivot: row `q` enters at position `pos`, whose column of
    /// `M^-1` is in `u` and whose `beta_j = a_q . col_j` are in `beta`. `M^-1` is
    /// updated, then the multipliers: `c = sum_j y_j M_j` and `a_q = sum_j beta_j M_j`
    /// give `y_pos' = y_pos / beta_pos` and `y_j' = y_j - y_pos' beta_j`; the leaving
    /// row's gates reopen and row `q`'s close. Returns the leaving row (`>= m`: a box row).
    #[inline(always)]
    pub(super) fn dual_swap<const N: usize>(&mut self, pos: usize, q: usize) -> usize {
        let m = self.m;
        let e = self.basis[pos];
        let beta = self.beta[pos];
        if e < m {
            let bl = &mut self.blocks[e / LANES];
            bl.gate[e % LANES] = self.rows[e].norm;
            bl.dual_scale[e % LANES] = self.rows[e].dual_weight;
        }
        self.update_inverse::<N>(pos, beta);
        let theta = self.y[pos] / beta;
        for (yj, &bj) in self.y.iter_mut().zip(&self.beta) {
            *yj -= theta * bj;
        }
        self.y[pos] = theta;
        self.basis[pos] = q;
        self.pos_sign[pos] = 1.0;
        let bl = &mut self.blocks[q / LANES];
        bl.gate[q % LANES] = f64::INFINITY;
        bl.dual_scale[q % LANES] = 0.0;
        e
    }

    /// The dual simplex loop of [`dual_run`](Self::dual_run), specialised for `n == N`.
    #[inline(always)]
    pub(super) fn dual_iterate<const N: usize>(&mut self, p: &Problem<'_>) -> bool {
        let (n, m) = (self.n, self.m);
        let threshold = OPTIMALITY_TOL * norm(p.c);
        let limit = ITERATION_LIMIT_BASE + ITERATION_LIMIT_PER_DIM * (m + n);
        // Every position of the cold start; those the warm start's crash left.
        let mut box_rows = self.basis.iter().filter(|&&e| e >= m).count();
        let mut bland = false;
        let mut degenerate_run = 0;
        let mut since_refactor = 0;
        let mut iterations = 0;
        self.multipliers::<N>(p);
        let solved = loop {
            let xinf = self.x.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
            let tol = FEASIBILITY_TOL * (1.0 + xinf / self.row_dist);
            let (vmax, worst) = self.violation_pass::<N>();
            if vmax <= tol {
                // Optimal for the boxed LP; for the LP when no box row is left and the
                // multipliers are (still) dual feasible.
                if box_rows > 0 || self.y.iter().any(|&y| y.is_nan() || y < -threshold) {
                    break false;
                }
                self.polish::<N>(p);
                break true;
            }
            let q = if bland {
                self.first_violated(tol).unwrap_or(worst)
            } else {
                worst
            };
            if iterations >= limit {
                break false;
            }
            iterations += 1;

            // The ratio test over the basis positions.
            let aq = p.row(q);
            let gate = PIVOT_TOL * self.rows[q].norm;
            let mut rmin = f64::INFINITY;
            let cols = self
                .minv
                .chunks_exact(dim::<N>(n))
                .zip(&self.pos_sign)
                .zip(&self.y)
                .zip(self.dual_ratio.iter_mut().zip(self.dual_norm2.iter_mut()));
            for ((((col, &sgn), &y), (ratio, norm2)), beta) in cols.zip(self.beta.iter_mut()) {
                // A box row s_k x_k <= R is the pseudo row e_k with multiplier s_k y_p.
                let mult = sgn * y;
                *beta = dot_n::<N>(col, aq);
                let dir = sgn * *beta;
                // The position can leave when dir > gate ||col||, tested squared (gate >= 0):
                // no square root on the per-pivot path.
                *norm2 = dot_n::<N>(col, col);
                let r = mult.max(0.0) / dir;
                *ratio = select(
                    dir > 0.0 && dir * dir > gate * gate * *norm2,
                    r,
                    f64::INFINITY,
                );
                rmin = rmin.min(*ratio);
            }
            if rmin == f64::INFINITY {
                break false;
            }
            let lim = rmin * (1.0 + RATIO_TIE_TOL);
            let mut pos = usize::MAX;
            if bland {
                let mut best_index = usize::MAX;
                for (k, &r) in self.dual_ratio.iter().enumerate() {
                    if r <= lim && self.basis[k] < best_index {
                        best_index = self.basis[k];
                        pos = k;
                    }
                }
            } else {
                // The largest cosine beta_p / ||M^-1 e_p|| among the tied positions (usually
                // one), the first on ties.
                let mut best_cos = f64::NEG_INFINITY;
                for k in 0..n {
                    if self.dual_ratio[k] <= lim {
                        let c = self.pos_sign[k] * self.beta[k] / self.dual_norm2[k].sqrt();
                        if c > best_cos {
                            best_cos = c;
                            pos = k;
                        }
                    }
                }
            }
            if pos >= n {
                break false;
            }
            let e = self.basis[pos];
            if self.pos_sign[pos] * self.y[pos] <= threshold {
                degenerate_run += 1;
                if degenerate_run >= DEGENERATE_PIVOTS_BEFORE_BLAND {
                    bland = true;
                }
            } else {
                degenerate_run = 0;
                bland = false;
            }

            // The step: row q becomes active, the row at `pos` leaves; the slacks follow
            // in the next pass (the entering row's to 0, the leaving row's to -tau).
            self.u.copy_from_slice(&self.minv[pos * n..(pos + 1) * n]);
            let beta = self.beta[pos];
            let (qb, ql) = (q / LANES, q % LANES);
            let tau = self.blocks[qb].slack[ql] / beta;
            if !tau.is_finite() {
                break false;
            }
            axpy_n::<N>(-tau, &self.u, &mut self.x);
            self.pending = tau;
            if self.dual_swap::<N>(pos, q) >= m {
                box_rows -= 1;
            }

            since_refactor += 1;
            if since_refactor >= REFACTOR_INTERVAL {
                if !self.refactor(p) {
                    break false;
                }
                self.multipliers::<N>(p);
                since_refactor = 0;
            } else if box_rows == 0 && e >= m {
                // The last box row has left: x = M^-1 b and y = M^-T c drop the rounding
                // of the steps of size R and of the updates, and the next pass recomputes
                // the slacks from x.
                self.x.iter_mut().for_each(|v| *v = 0.0);
                for (col, &e) in self.minv.chunks_exact(dim::<N>(n)).zip(&self.basis) {
                    axpy_n::<N>(-p.b[e], col, &mut self.x);
                }
                self.multipliers::<N>(p);
                self.fresh = true;
                self.pending = 0.0;
            }
        };
        self.iterations += iterations;
        solved
    }
}
