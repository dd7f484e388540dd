//! The built-in dense simplex, written for fcgrasp's LP shape.
//!
//! # Method
//!
//! A primal revised simplex on
//!
//! ```text
//!     maximise   c . x
//!     subject to a_i . x <= b_i   (i = 1..m),     x in R^n free
//! ```
//!
//! whose basis is an `n x n` matrix `M` kept as an explicit inverse. Each row of `M` is either
//! a constraint row `a_i` (the constraint is *active*: `a_i . x = b_i`) or a unit row `e_k`
//! (a *pseudo row* that pins the free variable `x_k` at its current value). The start is
//! `M = I` at a feasible point, so no artificial variables are needed when `b >= 0`
//! (`x = 0` is feasible, the ray-shooting case).
//!
//! One iteration:
//!
//! ```text
//!     y = M^-T c                                  multipliers, c = sum_p y_p M_p
//!     pick a basis position p that improves:      row p:    y_p < 0, move d = -M^-1 e_p
//!                                                 pseudo p: y_p != 0, move d = sign(y_p) M^-1 e_p
//!     (so c . d = |y_p| > 0, every other basis row stays active / pinned)
//!     ratio test: t = min over inactive rows with a_i . d > 0 of slack_i / (a_i . d)
//!     none blocks -> unbounded (d is a ray: A d <= 0, c . d > 0)
//!     x += t d, row q enters position p, M^-1 gets a rank-one (Sherman-Morrison) update
//! ```
//!
//! When no position improves, `x` is optimal and the multipliers of the active rows are the
//! optimal duals: `y >= 0`, `A^T y = c` (pseudo rows that are still in the basis have a zero
//! multiplier) and `b . y = c . x`. These are written to [`Solution::duals`].
//!
//! Pricing is steepest edge in `x` space (the largest gain `|y_p| / ||M^-1 e_p||` per unit
//! step length, cheap because `n` is small); ties in the ratio test go to the largest
//! normalised pivot `a_i . d / ||a_i||`. After [`DEGENERATE_PIVOTS_BEFORE_BLAND`] degenerate
//! pivots in a row the solver switches to Bland's rule (smallest index: the free variables
//! first, then the rows in order, both for the improving position and among ratio ties),
//! which cannot cycle, and back to steepest edge after the first non-degenerate pivot. An
//! iteration cap turns anything else into [`LpError`].
//!
//! The inverse is refactorised (Gauss-Jordan with partial pivoting on row-normalised `M`)
//! every [`REFACTOR_INTERVAL`] pivots and once more before optimality is declared, and `x`
//! and the slacks are then recomputed from the active rows, so drift does not accumulate.
//!
//! When some `b_i < 0`, a phase 1 first solves
//!
//! ```text
//!     maximise -s   subject to  a_i . x / ||a_i|| - s <= b_i / ||a_i||,   s >= 0
//! ```
//!
//! from `x = 0`, `s = max_i(-b_i / ||a_i||, 0)`: `s` is the largest distance by which a row
//! is violated. The LP is infeasible when the optimal `s` exceeds
//! [`FEASIBILITY_TOL`] times `max(max_i |b_i| / ||a_i||, ||x||)`; otherwise phase 2 starts
//! from the phase-1 point.
//!
//! # Tolerances
//!
//! All tolerances are relative to the data: a pivot `a_i . d` counts when it exceeds
//! [`PIVOT_TOL`]` ||a_i|| ||d||` (the cosine of the angle between row and direction), a
//! multiplier improves when `|y_p| ||M_p|| > `[`OPTIMALITY_TOL`]` ||c||`.
//!
//! # Memory
//!
//! [`BuiltinWorkspace`] holds every buffer; solving LPs of the same or smaller size again
//! allocates nothing.

use crate::{DenseLp, LpError, LpSolver, LpStatus, Solution};

/// A pivot `a_i . d` is usable only when `a_i . d > PIVOT_TOL * ||a_i|| * ||d||`, i.e. the
/// direction is not within `acos`-distance `PIVOT_TOL` of parallel to the row's hyperplane.
/// Rows with smaller pivots do not block the step (they are treated as parallel).
pub const PIVOT_TOL: f64 = 1e-9;

/// A basis multiplier `y_p` improves the objective only when `|y_p| * ||M_p|| >
/// OPTIMALITY_TOL * ||c||`: its share of `c` is a non-negligible fraction of `c`.
pub const OPTIMALITY_TOL: f64 = 1e-9;

/// Relative feasibility tolerance: phase 1 declares the LP infeasible when the largest
/// violation distance exceeds `FEASIBILITY_TOL * max(max_i |b_i| / ||a_i||, ||x||)`, and a
/// pivot counts as degenerate when the entering row's slack is below `FEASIBILITY_TOL *
/// (|b_q| + ||a_q|| ||x||_inf)`.
pub const FEASIBILITY_TOL: f64 = 1e-9;

/// Two ratios `r <= t_min * (1 + RATIO_TIE_TOL)` count as tied in the ratio test.
pub const RATIO_TIE_TOL: f64 = 1e-12;

/// A pivot of the row-normalised basis below this is singular during refactorisation.
pub const SINGULAR_TOL: f64 = 1e-13;

/// Degenerate pivots in a row before switching to Bland's rule.
pub const DEGENERATE_PIVOTS_BEFORE_BLAND: usize = 6;

/// Pivots between two refactorisations of the basis inverse.
pub const REFACTOR_INTERVAL: usize = 40;

/// The iteration cap is `ITERATION_LIMIT_BASE + ITERATION_LIMIT_PER_DIM * (m + n)` per phase.
pub const ITERATION_LIMIT_BASE: usize = 1000;

/// See [`ITERATION_LIMIT_BASE`].
pub const ITERATION_LIMIT_PER_DIM: usize = 50;

/// Numerically singular bases tolerated (each restarts from `M = I` at the current point)
/// before the solve fails.
const MAX_RESETS: usize = 3;

const NAME: &str = "builtin";

/// The built-in dense simplex (see the [module docs](self)).
#[derive(Debug, Clone, Copy, Default)]
pub struct Builtin;

/// Scratch memory for [`Builtin`]; reuse it across solves.
#[derive(Debug, Default)]
pub struct BuiltinWorkspace {
    core: Core,
    norms: Vec<f64>,
    p1_a: Vec<f64>,
    p1_b: Vec<f64>,
    p1_c: Vec<f64>,
    p1_norms: Vec<f64>,
    iterations: usize,
}

impl BuiltinWorkspace {
    /// Simplex iterations (pivots plus the final unbounded step, both phases) of the last
    /// solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }
}

/// The LP one simplex run works on (phase 1 or phase 2).
struct Problem<'a> {
    n: usize,
    a: &'a [f64],
    b: &'a [f64],
    c: &'a [f64],
    /// `||a_i||_2`, or 1 for a zero row.
    norms: &'a [f64],
}

impl Problem<'_> {
    fn m(&self) -> usize {
        self.b.len()
    }

    fn row(&self, i: usize) -> &[f64] {
        &self.a[i * self.n..(i + 1) * self.n]
    }
}

enum Outcome {
    Optimal,
    Unbounded,
}

/// The simplex state.
#[derive(Debug, Default)]
struct Core {
    n: usize,
    m: usize,
    /// `M^-1`, row-major `n x n`.
    minv: Vec<f64>,
    /// Scratch for refactorisation (`n x n`).
    lu: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    /// The column `M^-1 e_p` of the current pivot.
    u: Vec<f64>,
    /// Scratch row vector.
    v: Vec<f64>,
    /// Basis position -> row index (`< m`) or pseudo row `m + k` for `x_k`.
    basis: Vec<usize>,
    active: Vec<bool>,
    slack: Vec<f64>,
    /// `a_i . d` of the current iteration.
    ad: Vec<f64>,
    iterations: usize,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

fn reset_vec<T: Clone>(v: &mut Vec<T>, len: usize, value: T) {
    v.clear();
    v.resize(len, value);
}

/// Row 2-norms of the row-major `m x n` matrix `a`, 1 for zero rows.
fn row_norms(a: &[f64], n: usize, out: &mut Vec<f64>) {
    out.clear();
    out.extend(a.chunks_exact(n).map(|r| {
        let s = norm(r);
        if s > 0.0 {
            s
        } else {
            1.0
        }
    }));
}

impl Core {
    /// Sets up `M = I` (all pseudo rows) for an `n`-variable, `m`-row problem at the current
    /// `x` (which must have `n` entries).
    fn start(&mut self, p: &Problem<'_>) {
        let n = p.n;
        let m = p.m();
        self.n = n;
        self.m = m;
        self.identity_basis();
        reset_vec(&mut self.lu, n * n, 0.0);
        reset_vec(&mut self.y, n, 0.0);
        reset_vec(&mut self.u, n, 0.0);
        reset_vec(&mut self.v, n, 0.0);
        reset_vec(&mut self.slack, m, 0.0);
        reset_vec(&mut self.ad, m, 0.0);
        self.compute_slacks(p);
    }

    fn identity_basis(&mut self) {
        let (n, m) = (self.n, self.m);
        reset_vec(&mut self.minv, n * n, 0.0);
        for k in 0..n {
            self.minv[k * n + k] = 1.0;
        }
        self.basis.clear();
        self.basis.extend(m..m + n);
        reset_vec(&mut self.active, m, false);
    }

    fn compute_slacks(&mut self, p: &Problem<'_>) {
        for (i, s) in self.slack.iter_mut().enumerate() {
            *s = p.b[i] - dot(p.row(i), &self.x);
        }
    }

    /// `y = M^-T c`.
    fn compute_multipliers(&mut self, c: &[f64]) {
        let n = self.n;
        self.y.iter_mut().for_each(|v| *v = 0.0);
        for (i, &ci) in c.iter().enumerate() {
            if ci != 0.0 {
                let row = &self.minv[i * n..(i + 1) * n];
                for (yj, &mij) in self.y.iter_mut().zip(row) {
                    *yj += ci * mij;
                }
            }
        }
    }

    fn column_norm_sq(&self, j: usize) -> f64 {
        let n = self.n;
        (0..n).map(|i| self.minv[i * n + j].powi(2)).sum()
    }

    /// The improving basis position and the direction sign, or `None` at optimality.
    fn price(&self, p: &Problem<'_>, threshold: f64, bland: bool) -> Option<(usize, f64)> {
        let (n, m) = (self.n, self.m);
        let mut best: Option<(usize, f64)> = None;
        let mut best_score = 0.0;
        let mut best_index = usize::MAX;
        for pos in 0..n {
            let e = self.basis[pos];
            let y = self.y[pos];
            let (eligible, sigma, gain, index) = if e < m {
                (-y * p.norms[e] > threshold, -1.0, -y, n + e)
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
                let score = gain * gain / self.column_norm_sq(pos);
                if score > best_score {
                    best_score = score;
                    best = Some((pos, sigma));
                }
            }
        }
        best
    }

    /// Rebuilds `M^-1` from the basis rows and recomputes `x` and the slacks. Returns
    /// `false` (leaving `minv` unspecified) when the basis is numerically singular.
    fn refactor(&mut self, p: &Problem<'_>) -> bool {
        let (n, m) = (self.n, self.m);
        // lu = D M with unit rows; minv starts as I and becomes (D M)^-1 by Gauss-Jordan.
        for pos in 0..n {
            let e = self.basis[pos];
            let dst = &mut self.lu[pos * n..(pos + 1) * n];
            if e < m {
                let s = 1.0 / p.norms[e];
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
        // M^-1 = (D M)^-1 D: scale column pos by 1 / ||row||.
        for pos in 0..n {
            let e = self.basis[pos];
            if e < m {
                let s = 1.0 / p.norms[e];
                for i in 0..n {
                    self.minv[i * n + pos] *= s;
                }
            }
        }
        // x = M^-1 r, r_p = b_e for rows, the pinned value for pseudo rows.
        for pos in 0..n {
            let e = self.basis[pos];
            self.v[pos] = if e < m { p.b[e] } else { self.x[e - m] };
        }
        for i in 0..n {
            self.x[i] = dot(&self.minv[i * n..(i + 1) * n], &self.v);
        }
        self.compute_slacks(p);
        for pos in 0..n {
            let e = self.basis[pos];
            if e < m {
                self.slack[e] = 0.0;
            }
        }
        true
    }

    /// Refactorises, or restarts from `M = I` at the current point when the basis has
    /// become singular.
    fn refactor_or_reset(&mut self, p: &Problem<'_>, resets: &mut usize) -> Result<(), LpError> {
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
        self.compute_slacks(p);
        Ok(())
    }

    /// Runs the simplex from `M = I` at the current (feasible) `x`.
    fn run(&mut self, p: &Problem<'_>) -> Result<Outcome, LpError> {
        self.start(p);
        let (n, m) = (self.n, self.m);
        let threshold = OPTIMALITY_TOL * norm(p.c);
        let limit = ITERATION_LIMIT_BASE + ITERATION_LIMIT_PER_DIM * (m + n);
        let mut bland = false;
        let mut degenerate_run = 0;
        let mut since_refactor = 0;
        let mut resets = 0;
        let mut iterations = 0;
        loop {
            self.compute_multipliers(p.c);
            let Some((pos, sigma)) = self.price(p, threshold, bland) else {
                if since_refactor == 0 {
                    self.iterations += iterations;
                    return Ok(Outcome::Optimal);
                }
                self.refactor_or_reset(p, &mut resets)?;
                since_refactor = 0;
                continue;
            };
            if iterations >= limit {
                return Err(LpError::solver(
                    NAME,
                    format!("iteration limit {limit} reached (m = {m}, n = {n})"),
                ));
            }
            iterations += 1;
            for i in 0..n {
                self.u[i] = self.minv[i * n + pos];
            }
            let dnorm = norm(&self.u);

            // Ratio test, first pass: the smallest ratio.
            let mut t_min = f64::INFINITY;
            for i in 0..m {
                if self.active[i] {
                    self.ad[i] = 0.0;
                    continue;
                }
                let ad = sigma * dot(p.row(i), &self.u);
                self.ad[i] = ad;
                if ad > PIVOT_TOL * p.norms[i] * dnorm {
                    let r = self.slack[i].max(0.0) / ad;
                    if r < t_min {
                        t_min = r;
                    }
                }
            }
            if t_min == f64::INFINITY {
                self.iterations += iterations;
                return Ok(Outcome::Unbounded);
            }
            // Second pass: among the ties, the largest normalised pivot (or the first row).
            let bound = t_min * (1.0 + RATIO_TIE_TOL);
            let mut q = usize::MAX;
            let mut t = t_min;
            let mut best = f64::NEG_INFINITY;
            for i in 0..m {
                let ad = self.ad[i];
                if self.active[i] || ad <= PIVOT_TOL * p.norms[i] * dnorm {
                    continue;
                }
                let r = self.slack[i].max(0.0) / ad;
                if r <= bound {
                    let cos = ad / p.norms[i];
                    if bland {
                        q = i;
                        t = r;
                        break;
                    }
                    if cos > best {
                        best = cos;
                        q = i;
                        t = r;
                    }
                }
            }
            if q == usize::MAX {
                return Err(LpError::solver(NAME, "ratio test found no row"));
            }

            let xinf = self.x.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
            let degenerate =
                self.slack[q].max(0.0) <= FEASIBILITY_TOL * (p.b[q].abs() + p.norms[q] * xinf);
            if degenerate {
                degenerate_run += 1;
                if degenerate_run >= DEGENERATE_PIVOTS_BEFORE_BLAND {
                    bland = true;
                }
            } else {
                degenerate_run = 0;
                bland = false;
            }

            // Step.
            let step = t * sigma;
            for (xi, &ui) in self.x.iter_mut().zip(&self.u) {
                *xi += step * ui;
            }
            for i in 0..m {
                if !self.active[i] {
                    self.slack[i] -= t * self.ad[i];
                }
            }
            self.slack[q] = 0.0;
            let leaving = self.basis[pos];
            if leaving < m {
                self.active[leaving] = false;
                self.slack[leaving] = t;
            }

            // M^-1 <- M^-1 - u (a_q^T M^-1 - e_p^T) / (a_q . u).
            let alpha = sigma * self.ad[q];
            let aq = p.row(q);
            for j in 0..n {
                let mut s = 0.0;
                for (i, &a) in aq.iter().enumerate() {
                    s += a * self.minv[i * n + j];
                }
                self.v[j] = s;
            }
            for j in 0..n {
                let f = if j == pos {
                    (self.v[j] - 1.0) / alpha
                } else {
                    self.v[j] / alpha
                };
                if f != 0.0 {
                    for i in 0..n {
                        self.minv[i * n + j] -= self.u[i] * f;
                    }
                }
            }
            self.basis[pos] = q;
            self.active[q] = true;

            since_refactor += 1;
            if since_refactor >= REFACTOR_INTERVAL {
                self.refactor_or_reset(p, &mut resets)?;
                since_refactor = 0;
            }
        }
    }
}

impl LpSolver for Builtin {
    type Workspace = BuiltinWorkspace;

    fn name(&self) -> &'static str {
        NAME
    }

    fn solve(
        &self,
        lp: &DenseLp<'_>,
        ws: &mut BuiltinWorkspace,
        out: &mut Solution,
    ) -> Result<(), LpError> {
        let n = lp.num_vars();
        let m = lp.num_rows();
        out.x.clear();
        out.duals.clear();
        out.value = 0.0;
        out.status = LpStatus::Optimal;

        let BuiltinWorkspace {
            core,
            norms,
            p1_a,
            p1_b,
            p1_c,
            p1_norms,
            iterations,
        } = ws;
        core.iterations = 0;
        row_norms(lp.constraints(), n, norms);
        reset_vec(&mut core.x, n, 0.0);

        if lp.rhs().iter().any(|&b| b < 0.0) {
            // Phase 1 on (x, s): rows (a_i / |a_i|, -1) <= b_i / |a_i|, and -s <= 0.
            let n1 = n + 1;
            p1_a.clear();
            p1_b.clear();
            let mut bmax = 0.0f64;
            let mut s0 = 0.0f64;
            let rows = lp.constraints().chunks_exact(n);
            for ((row, &nrm), &b) in rows.zip(norms.iter()).zip(lp.rhs()) {
                let inv = 1.0 / nrm;
                p1_a.extend(row.iter().map(|a| a * inv));
                p1_a.push(-1.0);
                let bi = b * inv;
                p1_b.push(bi);
                bmax = bmax.max(bi.abs());
                s0 = s0.max(-bi);
            }
            p1_a.extend(std::iter::repeat_n(0.0, n));
            p1_a.push(-1.0);
            p1_b.push(0.0);
            reset_vec(p1_c, n1, 0.0);
            p1_c[n] = -1.0;
            row_norms(p1_a, n1, p1_norms);
            core.x.push(s0);
            let phase1 = Problem {
                n: n1,
                a: p1_a,
                b: p1_b,
                c: p1_c,
                norms: p1_norms,
            };
            match core.run(&phase1)? {
                Outcome::Optimal => {}
                Outcome::Unbounded => {
                    *iterations = core.iterations;
                    return Err(LpError::solver(NAME, "phase 1 is unbounded (numerical)"));
                }
            }
            let s = core.x[n];
            core.x.truncate(n);
            let scale = bmax.max(norm(&core.x));
            if s > FEASIBILITY_TOL * scale {
                *iterations = core.iterations;
                out.status = LpStatus::Infeasible;
                return Ok(());
            }
        }

        let phase2 = Problem {
            n,
            a: lp.constraints(),
            b: lp.rhs(),
            c: lp.objective(),
            norms,
        };
        let outcome = core.run(&phase2);
        *iterations = core.iterations;
        match outcome? {
            Outcome::Unbounded => {
                out.status = LpStatus::Unbounded;
            }
            Outcome::Optimal => {
                out.x.extend_from_slice(&core.x);
                out.value = dot(lp.objective(), &core.x);
                out.duals.resize(m, 0.0);
                for (pos, &e) in core.basis.iter().enumerate() {
                    if e < m {
                        out.duals[e] = core.y[pos].max(0.0);
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solve(c: &[f64], a: &[f64], b: &[f64]) -> Solution {
        let lp = DenseLp::new(c, a, b).unwrap();
        let mut ws = BuiltinWorkspace::default();
        let mut out = Solution::default();
        Builtin.solve(&lp, &mut ws, &mut out).unwrap();
        out
    }

    #[test]
    fn square() {
        // max x + y, x <= 1, y <= 2, -x <= 0, -y <= 0.
        let out = solve(
            &[1.0, 1.0],
            &[1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0],
            &[1.0, 2.0, 0.0, 0.0],
        );
        assert_eq!(out.status, LpStatus::Optimal);
        assert!((out.value - 3.0).abs() < 1e-12);
        assert!((out.x[0] - 1.0).abs() < 1e-12 && (out.x[1] - 2.0).abs() < 1e-12);
        assert_eq!(out.duals.len(), 4);
        assert!((out.duals[0] - 1.0).abs() < 1e-12 && (out.duals[1] - 1.0).abs() < 1e-12);
    }

    /// Address and capacity of every buffer: equal snapshots mean nothing was reallocated.
    fn buffers(ws: &BuiltinWorkspace, out: &Solution) -> Vec<(usize, usize)> {
        fn f(v: &[f64], cap: usize) -> (usize, usize) {
            (v.as_ptr() as usize, cap)
        }
        let c = &ws.core;
        vec![
            f(&c.minv, c.minv.capacity()),
            f(&c.lu, c.lu.capacity()),
            f(&c.x, c.x.capacity()),
            f(&c.y, c.y.capacity()),
            f(&c.u, c.u.capacity()),
            f(&c.v, c.v.capacity()),
            (c.basis.as_ptr() as usize, c.basis.capacity()),
            (c.active.as_ptr() as usize, c.active.capacity()),
            f(&c.slack, c.slack.capacity()),
            f(&c.ad, c.ad.capacity()),
            f(&ws.norms, ws.norms.capacity()),
            f(&ws.p1_a, ws.p1_a.capacity()),
            f(&ws.p1_b, ws.p1_b.capacity()),
            f(&ws.p1_c, ws.p1_c.capacity()),
            f(&ws.p1_norms, ws.p1_norms.capacity()),
            f(&out.x, out.x.capacity()),
            f(&out.duals, out.duals.capacity()),
        ]
    }

    /// After a warm-up on the largest LP (with phase 1), equal or smaller LPs reuse every
    /// buffer.
    #[test]
    fn no_reallocation_after_warm_up() {
        let lps = |m: usize, shift: f64| {
            // A box |x_k| <= 1 in R^6 plus diagonal rows, shifted so b may be negative.
            let mut a = Vec::new();
            let mut b = Vec::new();
            for i in 0..m {
                let mut row = [0.0; 6];
                row[i % 6] = if (i / 6) % 2 == 0 { 1.0 } else { -1.0 };
                row[(i + 1) % 6] = 0.1 * (i as f64).sin();
                a.extend_from_slice(&row);
                b.push(1.0 + shift * (i as f64).cos());
            }
            let c: Vec<f64> = (0..6).map(|k| 1.0 + k as f64).collect();
            (c, a, b)
        };
        let cases = [(60, 1.5), (60, 0.0), (12, 0.5), (30, 1.5), (7, 0.0)];
        let mut ws = BuiltinWorkspace::default();
        let mut out = Solution::default();
        let mut statuses = Vec::new();
        for (m, shift) in cases {
            let (c, a, b) = lps(m, shift);
            let lp = DenseLp::new(&c, &a, &b).unwrap();
            Builtin.solve(&lp, &mut ws, &mut out).unwrap();
            statuses.push(out.status);
        }
        // The warm-up went through phase 1 and ended both infeasible and optimal.
        assert!(statuses.contains(&LpStatus::Infeasible), "{statuses:?}");
        assert!(statuses.contains(&LpStatus::Optimal), "{statuses:?}");
        let before = buffers(&ws, &out);
        for (m, shift) in cases.iter().rev().chain(&cases) {
            let (c, a, b) = lps(*m, *shift);
            let lp = DenseLp::new(&c, &a, &b).unwrap();
            Builtin.solve(&lp, &mut ws, &mut out).unwrap();
            assert_eq!(buffers(&ws, &out), before, "m = {m}, shift = {shift}");
        }
    }

    #[test]
    fn phase_one() {
        // max -x s.t. -x <= -2 (x >= 2), x <= 5: x = 2.
        let out = solve(&[-1.0], &[-1.0, 1.0], &[-2.0, 5.0]);
        assert_eq!(out.status, LpStatus::Optimal);
        assert!((out.x[0] - 2.0).abs() < 1e-12);
        // x >= 2 and x <= 1.
        let out = solve(&[1.0], &[-1.0, 1.0], &[-2.0, 1.0]);
        assert_eq!(out.status, LpStatus::Infeasible);
        // x >= 2 only, maximise x.
        let out = solve(&[1.0], &[-1.0], &[-2.0]);
        assert_eq!(out.status, LpStatus::Unbounded);
    }
}
