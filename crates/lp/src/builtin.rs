//! The built-in dense simplex, written for fcgrasp's LP shape.
//!
//! # Methods
//!
//! Two simplex methods share one basis representation:
//!
//! - When every `b_i >= 0` (the ray-shooting LP: `x = 0` is feasible) and there are at
//!   least [`DUAL_MIN_ROWS_PER_VAR`]` n` rows, [`Builtin`] first runs a **dual simplex**
//!   from a box start (`Core::dual_run`): it adds the rows
//!   `s_k x_k <= R` with `s_k = sign(c_k)` and `R = `[`DUAL_BOX`]` max_i b_i / ||a_i||`,
//!   whose basis is dual feasible, and pivots in the most violated row until `x` is
//!   feasible. Its `O(m n)` step per pivot has no division, and it needs fewer pivots than
//!   the primal from `x = 0` (on the 80-row LPs of 4 contacts x 20 cone edges: 16.7
//!   against 21 on average). A final basis that still holds a box row (the LP may be
//!   unbounded), a failed ratio test, a singular basis or the iteration cap hand the LP
//!   to the primal simplex, so the answers are the primal's whenever the dual cannot
//!   certify its own. [`BuiltinWorkspace::method`] says which one answered.
//! - Otherwise, and on a hand-over, the **primal simplex** below (with a phase 1 when some
//!   `b_i < 0`). [`BuiltinPrimal`] uses it on every LP, [`BuiltinDual`] tries the dual on
//!   every LP with `b >= 0`.
//!
//! Both end at a basis of `n` active rows whose multipliers are the duals, polished by
//! one step of iterative refinement.
//!
//! # The primal simplex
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
//! every [`REFACTOR_INTERVAL`] pivots; at optimality `x = M^-1 r` and `y = M^-T c` are
//! recomputed with one step of iterative refinement against the basis rows, so the
//! returned vertex and duals do not inherit the drift of the updates. `M^-1` is stored
//! column by column (every per-iteration operation reads columns), and the loops are
//! specialised for `n = 6` and `n = 7` (phase 1 of `n = 6`).
//!
//! The ratio test is the only `O(m n)` step per pivot. It runs on a copy of `A` transposed
//! in blocks of four rows, so `A d`, the slack update and the ratios of all rows are
//! branch-free arithmetic on `[f64; 4]` that the compiler vectorises (active rows are masked
//! out by an infinite gate, not by a branch); a second scan over the ratios, whose branch is
//! almost never taken, picks the blocking row among the near-minimal ratios.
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

/// The dual simplex starts at the vertex `x_k = s_k R` of the box `|x_k| <= R`, with
/// `R = DUAL_BOX * max_i b_i / ||a_i||` (`s_k` the sign of `c_k`). A final basis that still
/// holds a box row hands the problem to the primal simplex.
pub const DUAL_BOX: f64 = 1e6;

/// The dual simplex enters the row with the largest relative violation
/// `(a_i . x - b_i) / b_i`: the row whose hyperplane cuts the segment from the feasible
/// `x = 0` to `x` closest to 0. A row with a tiny `b_i` would dominate, so `b_i` is floored
/// at `DUAL_WEIGHT_FLOOR ||a_i|| D`, `D = max_i b_i / ||a_i||`; the floor also keeps the
/// rounding of `a_i . x` below the optimality tolerance.
pub const DUAL_WEIGHT_FLOOR: f64 = 1e-6;

/// [`Builtin`] runs the dual simplex only on LPs with at least `DUAL_MIN_ROWS_PER_VAR * n`
/// rows: below that its fixed costs (the box start, the weights, at least `n` pivots to
/// clear the box) outweigh its cheaper pivots. Measured on ray-shooting LPs of random
/// airfoil grasps with `n = 6` (LP alone, both methods compiled for AVX2): the primal was
/// faster at 7 to 50 rows (7 frictionless: 1.25 against 1.9 us; 4 x 12 and 6 x 8 cone
/// edges: 4 and 15 % faster), the dual from 54 rows on (3 x 18: 9 %, 3 x 20: 14 %,
/// 4 x 20: 28 %, 5 x 20: 20 % faster).
pub const DUAL_MIN_ROWS_PER_VAR: usize = 9;

/// Numerically singular bases tolerated (each restarts from `M = I` at the current point)
/// before the solve fails.
const MAX_RESETS: usize = 3;

const NAME: &str = "builtin";

/// The built-in dense simplex (see the [module docs](self)).
#[derive(Debug, Clone, Copy, Default)]
pub struct Builtin;

/// The built-in simplex with the dual simplex switched off: every LP is solved by the
/// primal simplex (from `x = 0`, or from phase 1). Same workspace, tolerances and answers
/// as [`Builtin`], slower on the ray-shooting LPs; for comparison and for tests of the
/// primal path, which [`Builtin`] otherwise only takes when the dual hands over.
#[derive(Debug, Clone, Copy, Default)]
pub struct BuiltinPrimal;

/// The built-in simplex with the dual simplex on every LP with `b >= 0`, whatever its
/// size ([`Builtin`] uses it from [`DUAL_MIN_ROWS_PER_VAR`]` n` rows on); for comparison and
/// for tests of the dual path on small LPs. A hand-over to the primal still happens where
/// the dual cannot certify its answer.
#[derive(Debug, Clone, Copy, Default)]
pub struct BuiltinDual;

/// Which method [`solve`] tries first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Choice {
    /// The dual simplex when `b >= 0` and `m >= DUAL_MIN_ROWS_PER_VAR n`.
    Auto,
    /// The primal simplex only.
    Primal,
    /// The dual simplex whenever `b >= 0`.
    Dual,
}

/// Which simplex produced the last answer of a [`BuiltinWorkspace`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The dual simplex from the box start (`b >= 0`, see the module docs).
    Dual,
    /// The primal simplex (phase 1 when some `b_i < 0`, a hand-over from the dual, or
    /// [`BuiltinPrimal`]).
    #[default]
    Primal,
}

/// Scratch memory for [`Builtin`] and [`BuiltinPrimal`]; reuse it across solves.
#[derive(Debug, Default)]
pub struct BuiltinWorkspace {
    core: Core,
    p1_a: Vec<f64>,
    p1_b: Vec<f64>,
    p1_c: Vec<f64>,
    iterations: usize,
    method: Method,
}

impl BuiltinWorkspace {
    /// Simplex iterations (pivots plus the final unbounded step, both phases, and those
    /// of a dual run that handed over) of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// The simplex that produced the last answer.
    pub fn method(&self) -> Method {
        self.method
    }
}

/// The LP one simplex run works on (phase 1 or phase 2).
struct Problem<'a> {
    n: usize,
    a: &'a [f64],
    b: &'a [f64],
    c: &'a [f64],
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

/// Rows per block of the blocked, transposed copy of `A` (see [`Block`]).
const LANES: usize = 4;

/// Per-row state that is read one row at a time.
#[derive(Debug, Clone, Copy, Default)]
struct RowState {
    /// `||a_i||_2`, or 1 for a zero row.
    norm: f64,
    /// `1 / norm`.
    inv_norm: f64,
    /// Dual simplex: `1 / max(b_i, DUAL_WEIGHT_FLOOR ||a_i|| D)`, `D` the largest row
    /// distance (see [`Core::dual_run`]).
    dual_weight: f64,
}

/// The ratio-pass state of [`LANES`] consecutive rows `i = LANES * blk + lane`, stored lane
/// by lane so the pass over all rows is straight-line arithmetic on `[f64; LANES]` that the
/// compiler vectorises. Rows past `m` (padding) have `a_i = 0` and `gate = inf`.
#[derive(Debug, Clone, Copy, Default)]
struct Block {
    /// `b_i`.
    b: [f64; LANES],
    /// `b_i - a_i . x` (for inactive rows, up to the pending step).
    slack: [f64; LANES],
    /// `a_i . d` of the last pass.
    ad: [f64; LANES],
    /// `||a_i||` for an inactive row, `inf` for an active or padding row: a row can block
    /// the step only when `a_i . d > tol * gate_i`.
    gate: [f64; LANES],
    /// `1 / ||a_i||` (0 for padding).
    inv_norm: [f64; LANES],
    /// `max(slack_i, 0) / (a_i . d)` of the last pass for blocking rows, `inf` otherwise
    /// (primal); the violation `-slack_i * dual_scale_i` (dual).
    ratio: [f64; LANES],
    /// Dual simplex: the row's pricing weight (`RowState::dual_weight`) for an inactive
    /// row, 0 for an active or padding row.
    dual_scale: [f64; LANES],
}

/// The simplex state.
#[derive(Debug, Default)]
struct Core {
    n: usize,
    m: usize,
    /// `M^-1`, column-major `n x n` (column `p` is `M^-1 e_p`, contiguous).
    minv: Vec<f64>,
    /// Scratch for refactorisation (`n x n`).
    lu: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    /// The column `M^-1 e_p` of the current pivot.
    u: Vec<f64>,
    /// Scratch vectors.
    v: Vec<f64>,
    w: Vec<f64>,
    /// Basis position -> row index (`< m`) or pseudo row `m + k` for `x_k`.
    basis: Vec<usize>,
    rows: Vec<RowState>,
    /// `A` transposed in blocks of [`LANES`] rows: entry `blk * n + k` holds `a_{i, k}` for
    /// the rows `i` of block `blk`.
    at: Vec<[f64; LANES]>,
    /// The ratio-pass state, one [`Block`] per [`LANES`] rows.
    blocks: Vec<Block>,
    /// The slacks of the inactive rows must be recomputed as `b - A x` in the next pass.
    fresh: bool,
    /// The step `t` of the last pivot, not yet applied to the slacks of the inactive rows
    /// (the next ratio pass applies `slack_i -= t * ad_i` as it goes).
    pending: f64,
    /// Dual simplex: per basis position, 1 for a constraint row, `s_k` for the box row of
    /// `x_k`.
    pos_sign: Vec<f64>,
    /// Dual simplex: the largest row distance `D = max_i b_i / ||a_i||` of the problem (1
    /// when every `b_i` is 0).
    row_dist: f64,
    /// Dual simplex: per basis position, the ratio `y_p / beta_p` of the ratio test (`inf`
    /// when the position cannot leave) and the pivot's cosine `beta_p / ||M^-1 e_p||`.
    dual_ratio: Vec<f64>,
    dual_cos: Vec<f64>,
    /// Per basis position, `beta_p = a_q . M^-1 e_p` of the entering row `q`.
    beta: Vec<f64>,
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

/// `||a||_2`, or 1 for a zero row.
fn row_norm(a: &[f64]) -> f64 {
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
fn dot_n<const N: usize>(a: &[f64], b: &[f64]) -> f64 {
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
fn dim<const N: usize>(n: usize) -> usize {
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
fn mat_vec_n<const N: usize>(cols: &[[f64; LANES]], v: &[f64], s: &mut [f64; LANES]) {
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
fn residual_n<const N: usize>(cols: &[[f64; LANES]], x: &[f64], b: &[f64; LANES]) -> [f64; LANES] {
    let mut ax = [0.0; LANES];
    mat_vec_n::<N>(cols, x, &mut ax);
    std::array::from_fn(|l| b[l] - ax[l])
}

/// `if c { a } else { b }` on the bits, so that it compiles to no branch (a select the
/// branch predictor cannot miss).
#[inline(always)]
fn select(c: bool, a: f64, b: f64) -> f64 {
    let mask = (c as u64).wrapping_neg();
    f64::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}

/// `y -= f * x`.
#[inline(always)]
fn axpy_n<const N: usize>(f: f64, x: &[f64], y: &mut [f64]) {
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

impl Core {
    /// Sets up the row states and `M = I` (all pseudo rows) for problem `p` at the current
    /// `x` (which must have `n` entries).
    #[inline(always)]
    fn start<const N: usize>(&mut self, p: &Problem<'_>) {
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
    fn identity_basis(&mut self) {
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

    /// `x = M^-1 r` and `y = M^-T c`, each with one step of iterative refinement against
    /// the basis rows (`r_p = b_e` for a row, the pinned `x_k` for a pseudo row), so the
    /// returned vertex and duals are accurate even when `M^-1` carries update error.
    #[inline(always)]
    fn polish<const N: usize>(&mut self, p: &Problem<'_>) {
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
    fn refactor(&mut self, p: &Problem<'_>) -> bool {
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
        // x = M^-1 r = sum_p r_p col_p, r_p = b_e for rows, the pinned value for pseudo rows.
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
        Ok(())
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
        let n = self.n;
        let u = &self.u[..n];
        let x = &self.x[..n];
        let fresh = self.fresh;
        let t_prev = self.pending;
        let mut rmin = [f64::INFINITY; LANES];
        for (cols, bl) in self
            .at
            .chunks_exact(dim::<N>(n))
            .zip(self.blocks.iter_mut())
        {
            let mut s = [0.0; LANES];
            mat_vec_n::<N>(cols, u, &mut s);
            let slack: [f64; LANES] = if fresh {
                residual_n::<N>(cols, x, &bl.b)
            } else {
                std::array::from_fn(|l| bl.slack[l] - t_prev * bl.ad[l])
            };
            for l in 0..LANES {
                let ad = sigma * s[l];
                let r = slack[l].max(0.0) / ad;
                let blocks = ad > pivot_tol * bl.gate[l];
                let r = if blocks { r } else { f64::INFINITY };
                bl.slack[l] = slack[l];
                bl.ad[l] = ad;
                bl.ratio[l] = r;
                rmin[l] = if r < rmin[l] { r } else { rmin[l] };
            }
        }
        self.fresh = false;
        self.pending = 0.0;
        let rmin = rmin.iter().fold(f64::INFINITY, |a, &r| a.min(r));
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

    /// Replaces basis row `pos` by row `q`:
    /// `M^-1 <- M^-1 - u (a_q^T M^-1 - e_p^T) / (a_q . u)` with `u` the old column `pos`,
    /// i.e. column `j != pos` loses `u (a_q . col_j) / alpha` and column `pos` becomes
    /// `u / alpha`, `alpha = a_q . u`.
    #[inline(always)]
    fn pivot<const N: usize>(&mut self, p: &Problem<'_>, pos: usize, q: usize, alpha: f64) {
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
    fn update_inverse<const N: usize>(&mut self, pos: usize, alpha: f64) {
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

    /// Runs the simplex from `M = I` at the current (feasible) `x`.
    #[inline(always)]
    fn run(&mut self, p: &Problem<'_>) -> Result<Outcome, LpError> {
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
    fn iterate<const N: usize>(&mut self, p: &Problem<'_>) -> Result<Outcome, LpError> {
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
    fn dual_run(&mut self, p: &Problem<'_>) -> bool {
        match p.n {
            6 => self.dual_start::<6>(p) && self.dual_iterate::<6>(p),
            _ => self.dual_start::<0>(p) && self.dual_iterate::<0>(p),
        }
    }

    /// The start of [`dual_run`](Self::dual_run): the row states, `M = I` and `x = R s`.
    #[inline(always)]
    fn dual_start<const N: usize>(&mut self, p: &Problem<'_>) -> bool {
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
        reset_vec(&mut self.dual_cos, n, 0.0);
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
        let n = self.n;
        let u = &self.u[..n];
        let x = &self.x[..n];
        let fresh = self.fresh;
        let tau = self.pending;
        let mut vmax = [f64::NEG_INFINITY; LANES];
        for (cols, bl) in self
            .at
            .chunks_exact(dim::<N>(n))
            .zip(self.blocks.iter_mut())
        {
            let slack: [f64; LANES] = if fresh {
                residual_n::<N>(cols, x, &bl.b)
            } else {
                let mut ad = [0.0; LANES];
                mat_vec_n::<N>(cols, u, &mut ad);
                std::array::from_fn(|l| bl.slack[l] - tau * ad[l])
            };
            for l in 0..LANES {
                bl.slack[l] = slack[l];
                // Active and padding rows have a zero scale: a violation of 0 never
                // counts (the caller's tolerance is positive).
                let v = -slack[l] * bl.dual_scale[l];
                bl.ratio[l] = v;
                vmax[l] = if v > vmax[l] { v } else { vmax[l] };
            }
        }
        self.fresh = false;
        self.pending = 0.0;
        let vmax = vmax.iter().fold(f64::NEG_INFINITY, |a, &v| a.max(v));
        // The first row that attains the maximum (one branch per block).
        let row = self
            .blocks
            .iter()
            .position(|bl| bl.ratio.iter().fold(false, |hit, &v| hit | (v == vmax)))
            .and_then(|blk| {
                let bl = &self.blocks[blk];
                (0..LANES)
                    .find(|&l| bl.ratio[l] == vmax)
                    .map(|l| blk * LANES + l)
            })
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

    /// `y = M^-T c` from scratch (`y_p` = column `p` of `M^-1` dotted with `c`).
    #[inline(always)]
    fn multipliers<const N: usize>(&mut self, p: &Problem<'_>) {
        let n = self.n;
        for (yp, col) in self.y.iter_mut().zip(self.minv.chunks_exact(dim::<N>(n))) {
            *yp = dot_n::<N>(col, p.c);
        }
    }

    /// The dual simplex loop of [`dual_run`](Self::dual_run), specialised for `n == N`.
    #[inline(always)]
    fn dual_iterate<const N: usize>(&mut self, p: &Problem<'_>) -> bool {
        let (n, m) = (self.n, self.m);
        let threshold = OPTIMALITY_TOL * norm(p.c);
        let limit = ITERATION_LIMIT_BASE + ITERATION_LIMIT_PER_DIM * (m + n);
        let mut box_rows = n;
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
                .zip(self.dual_ratio.iter_mut().zip(self.dual_cos.iter_mut()));
            for ((((col, &sgn), &y), (ratio, cos)), beta) in cols.zip(self.beta.iter_mut()) {
                // A box row s_k x_k <= R is the pseudo row e_k with multiplier s_k y_p.
                let mult = sgn * y;
                *beta = dot_n::<N>(col, aq);
                let dir = sgn * *beta;
                let cn = dot_n::<N>(col, col).sqrt();
                let r = mult.max(0.0) / dir;
                *ratio = select(dir > gate * cn, r, f64::INFINITY);
                *cos = dir / cn;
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
                // The cosines of the tied positions (-inf elsewhere), then their argmax.
                for (c, &r) in self.dual_cos.iter_mut().zip(&self.dual_ratio) {
                    *c = select(r <= lim, *c, f64::NEG_INFINITY);
                }
                let mut best_cos = f64::NEG_INFINITY;
                for (k, &c) in self.dual_cos.iter().enumerate() {
                    let better = c > best_cos;
                    best_cos = best_cos.max(c);
                    pos = if better { k } else { pos };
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
            if e < m {
                let bl = &mut self.blocks[e / LANES];
                bl.gate[e % LANES] = self.rows[e].norm;
                bl.dual_scale[e % LANES] = self.rows[e].dual_weight;
            } else {
                box_rows -= 1;
            }
            // M^-1 with the betas (a_q . col_j) of the ratio test; then the multipliers:
            // c = sum_j y_j M_j and a_q = sum_j beta_j M_j give y_pos' = y_pos / beta_pos
            // and y_j' = y_j - y_pos' beta_j.
            self.update_inverse::<N>(pos, beta);
            let theta = self.y[pos] / beta;
            for (yj, &bj) in self.y.iter_mut().zip(&self.beta) {
                *yj -= theta * bj;
            }
            self.y[pos] = theta;
            self.basis[pos] = q;
            self.pos_sign[pos] = 1.0;
            let bl = &mut self.blocks[qb];
            bl.gate[ql] = f64::INFINITY;
            bl.dual_scale[ql] = 0.0;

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

/// `impl LpSolver` for a built-in solver value that runs [`solve`] with a [`Choice`].
macro_rules! builtin_solver {
    ($solver:ty, $name:expr, $choice:expr) => {
        impl LpSolver for $solver {
            type Workspace = BuiltinWorkspace;

            fn name(&self) -> &'static str {
                $name
            }

            fn solve(
                &self,
                lp: &DenseLp<'_>,
                ws: &mut BuiltinWorkspace,
                out: &mut Solution,
            ) -> Result<(), LpError> {
                solve(lp, ws, out, $choice)
            }
        }
    };
}

builtin_solver!(Builtin, NAME, Choice::Auto);
builtin_solver!(BuiltinDual, "builtin-dual", Choice::Dual);
builtin_solver!(BuiltinPrimal, "builtin-primal", Choice::Primal);

/// Both phases, the dual simplex first where `choice` says so. With the `simd`
/// feature the whole solve is compiled twice, for the baseline target and with AVX2
/// enabled (`pulp`'s x86-v3), and the CPU picks one at run time: the blocks of
/// [`LANES`] rows become one 256-bit register instead of two 128-bit ones. Both copies
/// run the same operations in the same order (Rust never fuses a multiply and an add),
/// so their answers agree bit for bit; a unit test checks that.
fn solve(
    lp: &DenseLp<'_>,
    ws: &mut BuiltinWorkspace,
    out: &mut Solution,
    choice: Choice,
) -> Result<(), LpError> {
    #[cfg(feature = "simd")]
    {
        solve_on(pulp::Arch::new(), lp, ws, out, choice)
    }
    #[cfg(not(feature = "simd"))]
    solve_inner(lp, ws, out, choice)
}

/// [`solve`] on the given instruction set.
#[cfg(feature = "simd")]
fn solve_on(
    arch: pulp::Arch,
    lp: &DenseLp<'_>,
    ws: &mut BuiltinWorkspace,
    out: &mut Solution,
    choice: Choice,
) -> Result<(), LpError> {
    struct Op<'a, 'b> {
        lp: &'a DenseLp<'b>,
        ws: &'a mut BuiltinWorkspace,
        out: &'a mut Solution,
        choice: Choice,
    }
    impl pulp::WithSimd for Op<'_, '_> {
        type Output = Result<(), LpError>;
        // Inlined into pulp's function with the target features, and everything
        // `solve_inner` calls is `#[inline(always)]` (but the rare refactorisation), so
        // all of it is compiled with them.
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
            solve_inner(self.lp, self.ws, self.out, self.choice)
        }
    }
    arch.dispatch(Op {
        lp,
        ws,
        out,
        choice,
    })
}

#[inline(always)]
fn solve_inner(
    lp: &DenseLp<'_>,
    ws: &mut BuiltinWorkspace,
    out: &mut Solution,
    choice: Choice,
) -> Result<(), LpError> {
    let n = lp.num_vars();
    let m = lp.num_rows();
    out.x.clear();
    out.duals.clear();
    out.value = 0.0;
    out.status = LpStatus::Optimal;

    let BuiltinWorkspace {
        core,
        p1_a,
        p1_b,
        p1_c,
        iterations,
        method,
    } = ws;
    *method = Method::Primal;
    core.iterations = 0;
    reset_vec(&mut core.x, n, 0.0);

    let phase1 = lp.rhs().iter().any(|&b| b < 0.0);
    if phase1 {
        // Phase 1 on (x, s): rows (a_i / |a_i|, -1) <= b_i / |a_i|, and -s <= 0.
        let n1 = n + 1;
        p1_a.clear();
        p1_b.clear();
        let mut bmax = 0.0f64;
        let mut s0 = 0.0f64;
        for (row, &b) in lp.constraints().chunks_exact(n).zip(lp.rhs()) {
            let inv = 1.0 / row_norm(row);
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
        core.x.push(s0);
        let phase1 = Problem {
            n: n1,
            a: p1_a,
            b: p1_b,
            c: p1_c,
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
    };
    let dual = match choice {
        Choice::Auto => m >= DUAL_MIN_ROWS_PER_VAR * n,
        Choice::Primal => false,
        Choice::Dual => true,
    };
    let outcome = if !phase1 && dual && core.dual_run(&phase2) {
        *method = Method::Dual;
        Ok(Outcome::Optimal)
    } else {
        // The primal from the phase-1 point, or from x = 0.
        if !phase1 {
            core.x.iter_mut().for_each(|v| *v = 0.0);
        }
        core.run(&phase2)
    };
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
            f(&c.w, c.w.capacity()),
            (c.basis.as_ptr() as usize, c.basis.capacity()),
            (c.rows.as_ptr() as usize, c.rows.capacity()),
            (c.at.as_ptr() as usize, c.at.capacity()),
            (c.blocks.as_ptr() as usize, c.blocks.capacity()),
            f(&ws.p1_a, ws.p1_a.capacity()),
            f(&ws.p1_b, ws.p1_b.capacity()),
            f(&ws.p1_c, ws.p1_c.capacity()),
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

    /// The AVX2 copy of the solver (where the CPU has it) and the baseline copy give the
    /// same bits on random LPs of both phases and both methods.
    #[cfg(feature = "simd")]
    #[test]
    fn simd_and_baseline_agree_bit_for_bit() {
        let mut seed = 0x5eed_u64;
        let mut next = move || {
            // xorshift64*: enough for test data, no dependency.
            seed ^= seed >> 12;
            seed ^= seed << 25;
            seed ^= seed >> 27;
            (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut ws = [BuiltinWorkspace::default(), BuiltinWorkspace::default()];
        let mut out = [Solution::default(), Solution::default()];
        for case in 0..200 {
            let n = 1 + case % 7;
            let m = 1 + (case * 7) % 90;
            let c: Vec<f64> = (0..n).map(|_| next() - 0.5).collect();
            let a: Vec<f64> = (0..m * n).map(|_| next() - 0.5).collect();
            let shift = if case % 3 == 0 { 0.3 } else { 0.0 };
            let b: Vec<f64> = (0..m).map(|_| next() + 0.01 - shift).collect();
            let lp = DenseLp::new(&c, &a, &b).unwrap();
            for choice in [Choice::Auto, Choice::Primal, Choice::Dual] {
                let archs = [pulp::Arch::new(), pulp::Arch::Scalar];
                for ((arch, ws), out) in archs.into_iter().zip(&mut ws).zip(&mut out) {
                    solve_on(arch, &lp, ws, out, choice).unwrap();
                }
                let bits = |s: &Solution| {
                    let v: Vec<u64> = s.x.iter().chain(&s.duals).map(|v| v.to_bits()).collect();
                    (s.status, s.value.to_bits(), v)
                };
                assert_eq!(bits(&out[0]), bits(&out[1]), "case {case}, {choice:?}");
                assert_eq!(ws[0].iterations(), ws[1].iterations());
            }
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
