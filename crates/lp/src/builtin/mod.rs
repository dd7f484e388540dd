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
//! # Warm starts
//!
//! [`LpSolver::solve_from`] takes rows expected in the optimal basis and, optionally, a
//! point near the optimum ([`WarmStart`]), typically from a neighbouring LP (the closure
//! crate maps one grasp's optimal basis and facet to a grasp with one finger moved). With
//! a point, and once the start rows are made active there, if every row holds, the primal
//! simplex runs from that basis (`Core::primal_from`). Otherwise, when `b >= 0` (not in
//! [`BuiltinPrimal`]), the dual simplex starts from its box start with the start rows pivoted in first, each leaving
//! position chosen by the dual ratio test so that every multiplier stays `>= 0`
//! (`Core::dual_run_from`). Either run ends under the same checks as a cold one, and
//! anything a warm run cannot certify goes to the cold path, so a warm answer is a cold
//! answer up to rounding: the same status, the same value, duals that certify it.
//! [`BuiltinWorkspace::warm_started`] says whether the warm run answered.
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

mod dual;
mod kernels;
mod primal;
mod warm;

pub use warm::WARM_INDEPENDENCE_TOL;

use crate::{DenseLp, LpError, LpSolver, LpStatus, Solution, WarmStart};
use kernels::{dot, norm, reset_vec, row_norm, Block, RowState, LANES};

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
    warm: bool,
}

impl BuiltinWorkspace {
    /// Whether the last answer came from a warm start of [`LpSolver::solve_from`] (the
    /// primal simplex from the start point, or the dual from the start rows, which
    /// [`BuiltinPrimal`] does not try); `false` after a cold solve, and when the start
    /// could not be used (no usable point or rows, some `b_i < 0`, or a warm run that
    /// handed over to the cold methods).
    pub fn warm_started(&self) -> bool {
        self.warm
    }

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
    /// when the position cannot leave) and the squared column norm `||M^-1 e_p||^2` (the
    /// cosine `beta_p / ||M^-1 e_p||` breaks ratio ties).
    dual_ratio: Vec<f64>,
    dual_norm2: Vec<f64>,
    /// Per basis position, `beta_p = a_q . M^-1 e_p` of the entering row `q`.
    beta: Vec<f64>,
    /// Dual simplex: the box half-width `R` of the last start.
    box_r: f64,
    iterations: usize,
}

/// `impl LpSolver` for a built-in solver value that runs [`solve`] with a [`Choice`].
macro_rules! builtin_solver {
    ($solver:ty, $name:expr, $choice:expr) => {
        impl LpSolver for $solver {
            type Workspace = BuiltinWorkspace;

            fn name(&self) -> &'static str {
                $name
            }

            fn warm_starts(&self) -> bool {
                true
            }

            fn solve(
                &self,
                lp: &DenseLp<'_>,
                ws: &mut BuiltinWorkspace,
                out: &mut Solution,
            ) -> Result<(), LpError> {
                solve(lp, WarmStart::NONE, ws, out, $choice)
            }

            fn solve_from(
                &self,
                lp: &DenseLp<'_>,
                start: WarmStart<'_>,
                ws: &mut BuiltinWorkspace,
                out: &mut Solution,
            ) -> Result<(), LpError> {
                solve(lp, start, ws, out, $choice)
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
    start: WarmStart<'_>,
    ws: &mut BuiltinWorkspace,
    out: &mut Solution,
    choice: Choice,
) -> Result<(), LpError> {
    #[cfg(feature = "simd")]
    {
        solve_on(pulp::Arch::new(), lp, start, ws, out, choice)
    }
    #[cfg(not(feature = "simd"))]
    solve_inner(lp, start, ws, out, choice)
}

/// [`solve`] on the given instruction set.
#[cfg(feature = "simd")]
fn solve_on(
    arch: pulp::Arch,
    lp: &DenseLp<'_>,
    start: WarmStart<'_>,
    ws: &mut BuiltinWorkspace,
    out: &mut Solution,
    choice: Choice,
) -> Result<(), LpError> {
    struct Op<'a, 'b> {
        lp: &'a DenseLp<'b>,
        start: WarmStart<'a>,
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
            solve_inner(self.lp, self.start, self.ws, self.out, self.choice)
        }
    }
    arch.dispatch(Op {
        lp,
        start,
        ws,
        out,
        choice,
    })
}

#[inline(always)]
fn solve_inner(
    lp: &DenseLp<'_>,
    start: WarmStart<'_>,
    ws: &mut BuiltinWorkspace,
    out: &mut Solution,
    choice: Choice,
) -> Result<(), LpError> {
    let n = lp.num_vars();
    let m = lp.num_rows();
    out.reset();

    let BuiltinWorkspace {
        core,
        p1_a,
        p1_b,
        p1_c,
        iterations,
        method,
        warm,
    } = ws;
    *method = Method::Primal;
    *warm = false;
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
    let warm_primal = if phase1 {
        None
    } else {
        core.primal_from(&phase2, start)
    };
    let outcome = if let Some(outcome) = warm_primal {
        *warm = true;
        outcome
    } else if !phase1
        && choice != Choice::Primal
        && !start.rows.is_empty()
        && core.dual_run_from(&phase2, start)
    {
        *method = Method::Dual;
        *warm = true;
        Ok(Outcome::Optimal)
    } else if !phase1 && dual && core.dual_run(&phase2) {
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
                    out.basis.push(e);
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
                    solve_on(arch, &lp, WarmStart::NONE, ws, out, choice).unwrap();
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
