//! Dense linear programs behind one small trait.
//!
//! Every LP fcgrasp solves has the shape
//!
//! ```text
//!     maximise   c . x
//!     subject to A x <= b,      x in R^n free (no sign constraints)
//! ```
//!
//! with a dense row-major `A` (`m x n`). The ray-shooting test of the closure crate has
//! `n = 6`, `m` from 7 to a few hundred, and `b > 0` (so `x = 0` is feasible), but nothing in
//! this crate assumes that; backends must handle any finite input.
//!
//! The trait [`LpSolver`] has two required methods ([`LpSolver::name`] and
//! [`LpSolver::solve`]) and one optional capability, warm starts
//! ([`LpSolver::solve_from`] from a [`WarmStart`], and [`Solution::basis`]; backends
//! without it solve cold). The solver writes into a caller-owned [`Solution`] using a
//! caller-owned [`LpSolver::Workspace`], so a hot loop that reuses both allocates nothing
//! after warm-up. "Unbounded" and "infeasible" are answers ([`LpStatus`]), not errors;
//! [`LpError`] is for malformed input and solver failure.
//!
//! Architecture invariant: this crate knows nothing about grasps or wrenches.
#![deny(missing_docs)]

use std::fmt;

mod any;
#[cfg(feature = "builtin")]
pub mod builtin;
#[cfg(feature = "good_lp")]
pub mod good_lp;
#[cfg(feature = "minilp")]
pub mod minilp;

pub use any::{default_backend, AnySolver, AnyWorkspace, Backend, BackendError};
#[cfg(feature = "builtin")]
pub use builtin::{Builtin, BuiltinDual, BuiltinPrimal, BuiltinWorkspace};
#[cfg(feature = "highs")]
pub use good_lp::GoodLpHighs;
#[cfg(feature = "good_lp")]
pub use good_lp::{GoodLpClarabel, GoodLpMicrolp};
#[cfg(feature = "minilp")]
pub use minilp::Minilp;

/// A dense LP `max c.x s.t. A x <= b`, `x` free, borrowing its data.
#[derive(Clone, Copy)]
pub struct DenseLp<'a> {
    num_vars: usize,
    objective: &'a [f64],
    constraints: &'a [f64],
    rhs: &'a [f64],
}

impl fmt::Debug for DenseLp<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DenseLp")
            .field("num_vars", &self.num_vars)
            .field("num_rows", &self.num_rows())
            .finish()
    }
}

/// Whether every entry is finite: `x * 0` is `+-0` for finite `x` and NaN for an infinity
/// or NaN, and a sum of `+-0` is `+-0`. Four independent partial sums, so the loop
/// vectorises without a branch per entry (this check runs on every LP a closure test
/// builds).
fn all_finite(s: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let chunks = s.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, &x) in acc.iter_mut().zip(c) {
            *a += x * 0.0;
        }
    }
    for (a, &x) in acc.iter_mut().zip(rest) {
        *a += x * 0.0;
    }
    acc.iter().sum::<f64>() == 0.0
}

impl<'a> DenseLp<'a> {
    /// Checks the dimensions (`objective.len() == n`, `constraints.len() == m n`,
    /// `rhs.len() == m`) and that every number is finite.
    pub fn new(
        objective: &'a [f64],
        constraints: &'a [f64],
        rhs: &'a [f64],
    ) -> Result<Self, LpError> {
        let n = objective.len();
        if n == 0 {
            return Err(LpError::invalid("the LP has no variables"));
        }
        if constraints.len() != rhs.len() * n {
            return Err(LpError::invalid(format!(
                "A has {} entries, expected {} rows x {} variables = {}",
                constraints.len(),
                rhs.len(),
                n,
                rhs.len() * n
            )));
        }
        if !all_finite(objective) || !all_finite(constraints) || !all_finite(rhs) {
            return Err(LpError::invalid("the LP has a non-finite coefficient"));
        }
        Ok(DenseLp {
            num_vars: n,
            objective,
            constraints,
            rhs,
        })
    }

    /// The number of variables `n`.
    #[inline]
    pub fn num_vars(&self) -> usize {
        self.num_vars
    }

    /// The number of constraint rows `m`.
    #[inline]
    pub fn num_rows(&self) -> usize {
        self.rhs.len()
    }

    /// The objective `c`.
    #[inline]
    pub fn objective(&self) -> &'a [f64] {
        self.objective
    }

    /// Row `i` of `A`.
    #[inline]
    pub fn row(&self, i: usize) -> &'a [f64] {
        &self.constraints[i * self.num_vars..(i + 1) * self.num_vars]
    }

    /// `A` in row-major order.
    #[inline]
    pub fn constraints(&self) -> &'a [f64] {
        self.constraints
    }

    /// The right-hand side `b`.
    #[inline]
    pub fn rhs(&self) -> &'a [f64] {
        self.rhs
    }
}

/// How an LP ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LpStatus {
    /// An optimal `x` was found; [`Solution::x`] and [`Solution::value`] hold it.
    #[default]
    Optimal,
    /// The objective is unbounded above on the feasible set.
    Unbounded,
    /// No `x` satisfies `A x <= b`.
    Infeasible,
}

/// The result of a solve, owned by the caller and reused across solves.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Solution {
    /// The outcome.
    pub status: LpStatus,
    /// `c . x` at the optimum (meaningful only when `status` is `Optimal`).
    pub value: f64,
    /// The optimal point, `n` entries (meaningful only when `status` is `Optimal`).
    pub x: Vec<f64>,
    /// Optimal dual values `y >= 0`, one per row, with `A^T y = c` and `b . y = value`, when
    /// the backend provides them; empty otherwise.
    pub duals: Vec<f64>,
    /// The constraint rows of the optimal basis (at most `n` row indices, active at `x`),
    /// when the backend reports its basis ([`LpSolver::warm_starts`]); empty otherwise.
    /// Mapped to a neighbouring LP's rows, it is the `start` of
    /// [`LpSolver::solve_from`].
    pub basis: Vec<usize>,
}

impl Solution {
    /// Clears the solution for reuse: afterwards it equals [`Solution::default()`]
    /// (`status` [`LpStatus::Optimal`], `value = 0`, `x`, `duals` and `basis` empty), but
    /// the vectors keep their capacity, so a solution reused across solves of LPs no larger
    /// than before allocates nothing. Every backend calls it first thing in
    /// [`LpSolver::solve`], then writes what it found.
    #[inline]
    pub fn reset(&mut self) {
        self.status = LpStatus::Optimal;
        self.value = 0.0;
        self.x.clear();
        self.duals.clear();
        self.basis.clear();
    }
}

/// A backend that solves [`DenseLp`]s.
///
/// Required: [`name`](Self::name) and [`solve`](Self::solve). Implementations are cheap to
/// clone and share between threads; per-thread scratch memory lives in the
/// [`Workspace`](Self::Workspace).
pub trait LpSolver: Send + Sync {
    /// Reusable scratch memory. `Default` gives an empty one that grows on first use.
    type Workspace: Default + Send;

    /// A short, stable name such as `"builtin"` or `"minilp"`.
    fn name(&self) -> &'static str;

    /// Solves `lp`, writing the outcome into `out` (overwriting all of it).
    ///
    /// Returns an error only for solver failure (numerical breakdown, iteration limit,
    /// a backend error); unbounded and infeasible LPs are `Ok` with that [`LpStatus`].
    fn solve(
        &self,
        lp: &DenseLp<'_>,
        ws: &mut Self::Workspace,
        out: &mut Solution,
    ) -> Result<(), LpError>;

    /// Whether [`solve_from`](Self::solve_from) uses its start and [`Solution::basis`] is
    /// filled: an optional capability, `false` unless the backend overrides it (the
    /// built-in simplex does).
    fn warm_starts(&self) -> bool {
        false
    }

    /// Solves `lp` like [`solve`](Self::solve), starting where it can from `start`
    /// (see [`WarmStart`]). The start is a hint only: the answer obeys the same contract
    /// as `solve`'s, its optimality certified by the same checks whatever the start.
    /// Backends without warm starts ignore `start`: this default calls `solve`.
    fn solve_from(
        &self,
        lp: &DenseLp<'_>,
        start: WarmStart<'_>,
        ws: &mut Self::Workspace,
        out: &mut Solution,
    ) -> Result<(), LpError> {
        let _ = start;
        self.solve(lp, ws, out)
    }
}

/// Where [`LpSolver::solve_from`] starts: rows expected in the optimal basis, and a point
/// near the optimum, typically from a neighbouring LP that shares most rows with this one.
///
/// Both are hints: rows out of range, repeated, or that cannot enter the basis are
/// skipped, and a point of the wrong length or with a non-finite entry is ignored.
#[derive(Debug, Clone, Copy, Default)]
pub struct WarmStart<'a> {
    /// Row indices of `lp`, typically a neighbour's [`Solution::basis`] mapped to this
    /// LP's rows (those with no counterpart left out).
    pub rows: &'a [usize],
    /// A point near the optimum (`n` entries), such as the neighbour's optimum in this
    /// LP's coordinates; `None` for none.
    pub point: Option<&'a [f64]>,
}

impl<'a> WarmStart<'a> {
    /// No hint: [`LpSolver::solve_from`] is [`LpSolver::solve`].
    pub const NONE: WarmStart<'static> = WarmStart {
        rows: &[],
        point: None,
    };

    /// The rows only.
    pub fn rows(rows: &'a [usize]) -> Self {
        WarmStart { rows, point: None }
    }
}

/// An LP failure: malformed input or a solver that could not finish.
#[derive(Debug, thiserror::Error)]
#[error("{kind}")]
pub struct LpError {
    kind: LpErrorKind,
}

impl LpError {
    /// What went wrong.
    pub fn kind(&self) -> &LpErrorKind {
        &self.kind
    }

    /// A malformed-input error.
    pub fn invalid(message: impl Into<String>) -> Self {
        LpError {
            kind: LpErrorKind::InvalidInput(message.into()),
        }
    }

    /// A solver failure reported by backend `backend`.
    pub fn solver(backend: &'static str, message: impl Into<String>) -> Self {
        LpError {
            kind: LpErrorKind::Solver {
                backend,
                message: message.into(),
            },
        }
    }
}

/// The kinds of [`LpError`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LpErrorKind {
    /// Dimensions do not match or a coefficient is not finite.
    #[error("invalid LP: {0}")]
    InvalidInput(String),
    /// The backend failed (numerical trouble, iteration limit, internal error).
    #[error("LP backend {backend} failed: {message}")]
    Solver {
        /// The backend's [`LpSolver::name`].
        backend: &'static str,
        /// Its message.
        message: String,
    },
}

/// Whether some row is `0 . x <= b_i` with `b_i < 0` (no `x` satisfies it).
#[cfg_attr(not(any(feature = "minilp", feature = "good_lp")), allow(dead_code))]
pub(crate) fn has_infeasible_zero_row(lp: &DenseLp<'_>) -> bool {
    lp.constraints()
        .chunks_exact(lp.num_vars())
        .zip(lp.rhs())
        .any(|(row, &b)| b < 0.0 && row.iter().all(|&a| a == 0.0))
}

#[cfg(test)]
mod tests {
    use super::all_finite;

    #[test]
    fn all_finite_finds_every_non_finite_entry() {
        let check = |v: &[f64], expected: bool| assert_eq!(all_finite(v), expected, "{v:?}");
        check(&[], true);
        check(
            &[1.0, -2.0, 0.0, -0.0, 1e308, -1e308, f64::MIN_POSITIVE],
            true,
        );
        // Every position: inside the chunks of four and in the remainder.
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            for len in 1..10 {
                for at in 0..len {
                    let mut v = vec![1.0; len];
                    v[at] = bad;
                    check(&v, false);
                }
            }
        }
    }
}
