//! The primal simplex (see *The primal simplex* in the [parent module](super)): pricing,
//! the ratio test and the iteration loop.

use super::kernels::{dim, dot_n, mat_vec_n, norm, Block, BlockPass, LANES};
use super::{
    Core, Outcome, Problem, DEGENERATE_PIVOTS_BEFORE_BLAND, FEASIBILITY_TOL, ITERATION_LIMIT_BASE,
    ITERATION_LIMIT_PER_DIM, NAME, OPTIMALITY_TOL, PIVOT_TOL, RATIO_TIE_TOL, REFACTOR_INTERVAL,
};
use crate::LpError;

/// The block pass of [`Core::ratio_pass`]: `a_i . d` for `d = sigma u`, and the ratio of
/// every row that can block.
struct Ratios {
    sigma: f64,
    pivot_tol: f64,
    /// Per lane, the smallest ratio so far.
    rmin: [f64; LANES],
}

impl BlockPass for Ratios {
    /// The pending step went along the last pass's direction, whose `a_i . d` the blocks
    /// hold.
    #[inline(always)]
    fn pending_ad<const N: usize>(
        &self,
        _cols: &[[f64; LANES]],
        _u: &[f64],
        bl: &Block,
    ) -> [f64; LANES] {
        bl.ad
    }

    #[inline(always)]
    fn block<const N: usize>(
        &mut self,
        cols: &[[f64; LANES]],
        u: &[f64],
        bl: &mut Block,
        slack: &[f64; LANES],
    ) {
        let mut s = [0.0; LANES];
        mat_vec_n::<N>(cols, u, &mut s);
        let rmin = &mut self.rmin;
        for l in 0..LANES {
            let ad = self.sigma * s[l];
            let r = slack[l].max(0.0) / ad;
            let blocks = ad > self.pivot_tol * bl.gate[l];
            let r = if blocks { r } else { f64::INFINITY };
            bl.ad[l] = ad;
            bl.ratio[l] = r;
            rmin[l] = if r < rmin[l] { r } else { rmin[l] };
        }
    }
}

impl Core {
    /// Computes the multipliers `y = M^-T c` (`y_p` = column `p` of `M^-1` dotted with `c`)
    /// and returns the improving basis position and the direction sign, or `None` at
    /// optimality.
    #[inline(always)]
    fn price<const N: usize>(
        &mut self,
        p: &Problem<'_>,
        threshold: f64,
        bland: bool,
    ) -> Option<(usize, f64)> {
        let (n, m) = (self.n, self.m);
        let mut best: Option<(usize, f64)> = None;
        let mut best_score = 0.0;
        let mut best_index = usize::MAX;
        let cols = self
            .minv
            .chunks_exact(dim::<N>(n))
            .zip(&self.basis)
            .zip(&mut self.y);
        for (pos, ((col, &e), yp)) in cols.enumerate() {
            let y = dot_n::<N>(col, p.c);
            *yp = y;
            let (eligible, sigma, gain, index) = if e < m {
                (-y * self.rows[e].norm > threshold, -1.0, -y, n + e)
            } else {
                (y.abs() > threshold, y.signum(), y.abs(), e - m)
            };
            if !eligible {
                continue;
            }
            if bland {
                if index < best_index {
                    best_index = index;
                    best = Some((pos, sigma));
                }
            } else {
                // Steepest edge: gain per unit length of d = +-M^-1 e_p.
                let score = gain * gain / dot_n::<N>(col, col);
                if score > best_score {
                    best_score = score;
                    best = Some((pos, sigma));
                }
            }
        }
        best
    }

    /// One pass over all rows, block by block: applies the pending step to the slacks (or
    /// recomputes them as `b - A x`), stores `a_i . d` for `d = sigma u`, and the ratio
    /// `max(slack_i, 0) / (a_i . d)` of every row that can block (inactive, `a_i . d >
    /// pivot_tol ||a_i||`). This part is branch-free arithmetic on `[f64; LANES]`.
    ///
    /// A second, cheap scan picks among the ratios within a relative [`RATIO_TIE_TOL`] of
    /// the smallest the one with the largest `a_i . d / ||a_i||` (Bland: the first row).
    /// `None`: no row blocks.
    #[inline(always)]
    fn ratio_pass<const N: usize>(
        &mut self,
        sigma: f64,
        pivot_tol: f64,
        bland: bool,
    ) -> Option<(usize, f64)> {
        let mut pass = Ratios {
            sigma,
            pivot_tol,
            rmin: [f64::INFINITY; LANES],
        };
        self.block_pass::<N, _>(&mut pass);
        let rmin = pass.rmin.iter().fold(f64::INFINITY, |a, &r| a.min(r));
        if rmin == f64::INFINITY {
            return None;
        }
        let lim = rmin * (1.0 + RATIO_TIE_TOL);
        let mut best = None;
        let mut best_cos = f64::NEG_INFINITY;
        for (blk, bl) in self.blocks.iter().enumerate() {
            for l in 0..LANES {
                if bl.ratio[l] <= lim {
                    let cos = bl.ad[l] * bl.inv_norm[l];
                    if cos > best_cos {
                        best = Some((blk * LANES + l, bl.ratio[l]));
                        if bland {
                            return best;
                        }
                        best_cos = cos;
                    }
                }
            }
        }
        best
    }

    /// Runs the simplex from `M = I` at the current (feasible) `x`.
    #[inline(always)]
    pub(super) fn run(&mut self, p: &Problem<'_>) -> Result<Outcome, LpError> {
        match p.n {
            6 => {
                self.start::<6>(p);
                self.iterate::<6>(p)
            }
            7 => {
                self.start::<7>(p);
                self.iterate::<7>(p)
            }
            _ => {
                self.start::<0>(p);
                self.iterate::<0>(p)
            }
        }
    }

    /// The simplex loop, specialised for `n == N` (or any `n` when `N == 0`).
    #[inline(always)]
    pub(super) fn iterate<const N: usize>(&mut self, p: &Problem<'_>) -> Result<Outcome, LpError> {
        let (n, m) = (self.n, self.m);
        let threshold = OPTIMALITY_TOL * norm(p.c);
        let limit = ITERATION_LIMIT_BASE + ITERATION_LIMIT_PER_DIM * (m + n);
        let mut bland = false;
        let mut degenerate_run = 0;
        let mut since_refactor = 0;
        let mut resets = 0;
        let mut iterations = 0;
        loop {
            let Some((pos, sigma)) = self.price::<N>(p, threshold, bland) else {
                self.polish::<N>(p);
                self.iterations += iterations;
                return Ok(Outcome::Optimal);
            };
            if iterations >= limit {
                return Err(LpError::solver(
                    NAME,
                    format!("iteration limit {limit} reached (m = {m}, n = {n})"),
                ));
            }
            iterations += 1;
            self.u.copy_from_slice(&self.minv[pos * n..(pos + 1) * n]);
            let dnorm = dot_n::<N>(&self.u, &self.u).sqrt();
            let Some((q, t)) = self.ratio_pass::<N>(sigma, PIVOT_TOL * dnorm, bland) else {
                self.iterations += iterations;
                return Ok(Outcome::Unbounded);
            };

            let entering = self.rows[q];
            let (qb, ql) = (q / LANES, q % LANES);
            let (q_slack, q_ad) = (self.blocks[qb].slack[ql], self.blocks[qb].ad[ql]);
            let xinf = self.x.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
            let degenerate =
                q_slack.max(0.0) <= FEASIBILITY_TOL * (p.b[q].abs() + entering.norm * xinf);
            if degenerate {
                degenerate_run += 1;
                if degenerate_run >= DEGENERATE_PIVOTS_BEFORE_BLAND {
                    bland = true;
                }
            } else {
                degenerate_run = 0;
                bland = false;
            }

            // Step; the slacks are updated by the next ratio pass. The leaving row's slack
            // becomes 0 - t * (a . d) = t with a . d = sigma = -1; the entering row's stays 0.
            let step = t * sigma;
            for (xi, &ui) in self.x.iter_mut().zip(&self.u) {
                *xi += step * ui;
            }
            self.pending = t;
            let leaving = self.basis[pos];
            if leaving < m {
                let bl = &mut self.blocks[leaving / LANES];
                let l = leaving % LANES;
                bl.slack[l] = 0.0;
                bl.ad[l] = sigma;
                bl.gate[l] = self.rows[leaving].norm;
            }

            self.pivot::<N>(p, pos, q, sigma * q_ad);
            self.basis[pos] = q;
            let bl = &mut self.blocks[qb];
            bl.slack[ql] = 0.0;
            bl.ad[ql] = 0.0;
            bl.gate[ql] = f64::INFINITY;

            since_refactor += 1;
            if since_refactor >= REFACTOR_INTERVAL {
                self.refactor_or_reset(p, &mut resets)?;
                since_refactor = 0;
            }
        }
    }
}
