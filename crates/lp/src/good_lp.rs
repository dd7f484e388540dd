//! Backends through [`good_lp`](https://docs.rs/good_lp): [`GoodLpMicrolp`],
//! [`GoodLpClarabel`] and, with the `highs` feature, `GoodLpHighs`.
//!
//! Each solve builds a good_lp model with `n` free variables and one `<=` constraint per
//! non-zero row (a zero row `0 . x <= b_i` is checked directly: infeasible when `b_i < 0`,
//! dropped otherwise; with no non-zero row left the LP is answered directly: unbounded when
//! `c != 0`, otherwise optimal at `x = 0`). good_lp allocates per solve, so the workspaces
//! hold nothing.
//!
//! Status mapping per solver:
//!
//! - **microlp** (simplex): `Err(Unbounded)` and `Err(Infeasible)` map to the statuses; an
//!   `Ok` with a non-finite objective or `x` is unbounded. No duals.
//! - **clarabel** (interior point): good_lp answers `Ok` for `DualInfeasible` and
//!   `AlmostDualInfeasible`, so the raw [`clarabel::solver::SolverStatus`] is read from
//!   [`ClarabelSolution::inner`]. A dual-infeasibility certificate (a ray `d` with
//!   `A d <= 0`, `c . d > 0`) proves unboundedness only if the LP is feasible, so a second
//!   solve with `c = 0` decides between unbounded and infeasible. Duals are clarabel's `z`
//!   (good_lp's shadow prices), accurate to the interior-point tolerance.
//! - **HiGHS**: good_lp maps HiGHS's `UnboundedOrInfeasible` to `Err(Infeasible)`, so every
//!   infeasible answer is re-checked with `c = 0`: feasible means unbounded. Duals are
//!   HiGHS's row duals. A model status HiGHS calls "unknown" (seen on nearly rank-deficient
//!   ray-shooting LPs) is retried without presolve by the primal simplex, then by HiGHS's
//!   interior-point method.

use crate::{DenseLp, LpError, LpSolver, LpStatus, Solution};
use ::good_lp::solvers::clarabel::ClarabelSolution;
#[cfg(feature = "highs")]
use ::good_lp::solvers::highs::{HighsPresolveType, HighsSolverType};
use ::good_lp::{
    constraint::ConstraintReference, variable, DualValues, Expression, ProblemVariables,
    ResolutionError, Solution as _, SolutionWithDual, Solver, SolverModel, Variable,
};
use clarabel::solver::SolverStatus;

/// microlp through good_lp (see the [module docs](self)).
#[derive(Debug, Clone, Copy, Default)]
pub struct GoodLpMicrolp;

/// clarabel through good_lp (see the [module docs](self)).
#[derive(Debug, Clone, Copy, Default)]
pub struct GoodLpClarabel;

/// HiGHS through good_lp (see the [module docs](self)).
#[cfg(feature = "highs")]
#[derive(Debug, Clone, Copy, Default)]
pub struct GoodLpHighs;

/// A built model: the variables and, per LP row, its constraint (`None` for zero rows).
struct Built<M> {
    model: M,
    vars: Vec<Variable>,
    rows: Vec<Option<ConstraintReference>>,
}

/// What remains to do after the pre-checks.
enum Pre {
    Done,
    Solve,
}

/// Resets `out` and answers the LPs good_lp need not see.
fn pre_check(lp: &DenseLp<'_>, out: &mut Solution) -> Pre {
    out.reset();
    if crate::has_infeasible_zero_row(lp) {
        out.status = LpStatus::Infeasible;
        return Pre::Done;
    }
    let any_row = lp.constraints().iter().any(|&a| a != 0.0);
    if !any_row {
        if lp.objective().iter().any(|&c| c != 0.0) {
            out.status = LpStatus::Unbounded;
        } else {
            out.x.resize(lp.num_vars(), 0.0);
            out.duals.resize(lp.num_rows(), 0.0);
        }
        return Pre::Done;
    }
    Pre::Solve
}

/// Builds `max c.x s.t. A x <= b` (or `max 0` when `feasibility_only`) for `solver`.
fn build<S: Solver>(lp: &DenseLp<'_>, solver: S, feasibility_only: bool) -> Built<S::Model> {
    let n = lp.num_vars();
    let mut problem = ProblemVariables::new();
    let vars = problem.add_vector(variable(), n);
    let mut objective = Expression::with_capacity(n);
    if !feasibility_only {
        for (&v, &c) in vars.iter().zip(lp.objective()) {
            if c != 0.0 {
                objective.add_mul(c, v);
            }
        }
    }
    let mut model = problem.maximise(objective).using(solver);
    let rows = lp
        .constraints()
        .chunks_exact(n)
        .zip(lp.rhs())
        .map(|(row, &b)| {
            if row.iter().all(|&a| a == 0.0) {
                return None;
            }
            let mut e = Expression::with_capacity(n);
            for (&v, &a) in vars.iter().zip(row) {
                if a != 0.0 {
                    e.add_mul(a, v);
                }
            }
            Some(model.add_constraint(e.leq(b)))
        })
        .collect();
    Built { model, vars, rows }
}

/// Writes an optimal solution: `x`, the value recomputed as `c . x`, and the duals when
/// `dual` gives them.
fn write_optimal(
    lp: &DenseLp<'_>,
    vars: &[Variable],
    values: impl Fn(Variable) -> f64,
    out: &mut Solution,
) {
    out.x.extend(vars.iter().map(|&v| values(v)));
    out.value = lp.objective().iter().zip(&out.x).map(|(c, x)| c * x).sum();
    if !out.value.is_finite() || out.x.iter().any(|v| !v.is_finite()) {
        // `duals` is still empty here (`write_duals` comes after).
        out.reset();
        out.status = LpStatus::Unbounded;
    }
}

fn write_duals(
    rows: &[Option<ConstraintReference>],
    dual: impl Fn(ConstraintReference) -> f64,
    out: &mut Solution,
) {
    if out.status != LpStatus::Optimal {
        return;
    }
    out.duals.extend(
        rows.iter()
            .map(|r| r.as_ref().map_or(0.0, |r| dual(r.clone()))),
    );
}

fn backend_error(backend: &'static str, e: ResolutionError) -> LpError {
    LpError::solver(backend, e.to_string())
}

/// Whether `A x <= b` has a solution, by `solver` with a zero objective.
fn feasible<S: Solver>(lp: &DenseLp<'_>, solver: S, backend: &'static str) -> Result<bool, LpError>
where
    <S::Model as SolverModel>::Error: Into<ResolutionError>,
{
    let built = build(lp, solver, true);
    match built.model.solve().map_err(Into::into) {
        Ok(_) => Ok(true),
        Err(ResolutionError::Infeasible) => Ok(false),
        Err(e) => Err(backend_error(backend, e)),
    }
}

impl LpSolver for GoodLpMicrolp {
    type Workspace = ();

    fn name(&self) -> &'static str {
        "microlp"
    }

    fn solve(&self, lp: &DenseLp<'_>, _ws: &mut (), out: &mut Solution) -> Result<(), LpError> {
        if let Pre::Done = pre_check(lp, out) {
            return Ok(());
        }
        let built = build(lp, ::good_lp::microlp, false);
        match built.model.solve() {
            Ok(sol) => write_optimal(lp, &built.vars, |v| sol.value(v), out),
            Err(ResolutionError::Infeasible) => out.status = LpStatus::Infeasible,
            Err(ResolutionError::Unbounded) => out.status = LpStatus::Unbounded,
            Err(e) => return Err(backend_error(self.name(), e)),
        }
        Ok(())
    }
}

impl LpSolver for GoodLpClarabel {
    type Workspace = ();

    fn name(&self) -> &'static str {
        "clarabel"
    }

    fn solve(&self, lp: &DenseLp<'_>, _ws: &mut (), out: &mut Solution) -> Result<(), LpError> {
        if let Pre::Done = pre_check(lp, out) {
            return Ok(());
        }
        let built = build(lp, ::good_lp::clarabel, false);
        match built.model.solve() {
            Ok(mut sol) => {
                let status = sol.inner().status;
                match status {
                    SolverStatus::Solved | SolverStatus::AlmostSolved => {
                        write_optimal(lp, &built.vars, |v| sol.value(v), out);
                        let duals: &ClarabelSolution = sol.compute_dual();
                        write_duals(&built.rows, |r| duals.dual(r), out);
                    }
                    SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                        out.status = if feasible(lp, ::good_lp::clarabel, self.name())? {
                            LpStatus::Unbounded
                        } else {
                            LpStatus::Infeasible
                        };
                    }
                    other => {
                        return Err(LpError::solver(
                            self.name(),
                            format!("unexpected clarabel status {other:?}"),
                        ))
                    }
                }
            }
            Err(ResolutionError::Infeasible) => out.status = LpStatus::Infeasible,
            Err(ResolutionError::Unbounded) => out.status = LpStatus::Unbounded,
            Err(e) => return Err(backend_error(self.name(), e)),
        }
        Ok(())
    }
}

/// HiGHS's `simplex_strategy` value for the primal simplex.
#[cfg(feature = "highs")]
const HIGHS_PRIMAL_SIMPLEX: i32 = 4;

#[cfg(feature = "highs")]
impl LpSolver for GoodLpHighs {
    type Workspace = ();

    fn name(&self) -> &'static str {
        "highs"
    }

    fn solve(&self, lp: &DenseLp<'_>, _ws: &mut (), out: &mut Solution) -> Result<(), LpError> {
        if let Pre::Done = pre_check(lp, out) {
            return Ok(());
        }
        let mut built = build(lp, ::good_lp::highs, false);
        let mut result = built.model.solve();
        // HiGHS ends some nearly rank-deficient LPs with model status "unknown" (found by the
        // closure property tests, whatever the presolve or the dual simplex's settings);
        // the same LP without presolve by the primal simplex (HiGHS's `simplex_strategy`
        // 4), or else by its interior-point method, succeeds.
        for retry in 0..2 {
            if !matches!(
                result,
                Err(ResolutionError::Other(_) | ResolutionError::Str(_))
            ) {
                break;
            }
            let model = move |p| {
                let h = ::good_lp::highs(p);
                if retry == 0 {
                    h.set_presolve(HighsPresolveType::Off)
                        .set_option("simplex_strategy", HIGHS_PRIMAL_SIMPLEX)
                } else {
                    h.set_solver(HighsSolverType::Ipm)
                }
            };
            built = build(lp, model, false);
            result = built.model.solve();
        }
        match result {
            Ok(mut sol) => {
                write_optimal(lp, &built.vars, |v| sol.value(v), out);
                let duals = sol.compute_dual();
                write_duals(&built.rows, |r| duals.dual(r), out);
            }
            Err(ResolutionError::Infeasible) => {
                out.status = if feasible(lp, ::good_lp::highs, self.name())? {
                    LpStatus::Unbounded
                } else {
                    LpStatus::Infeasible
                };
            }
            Err(ResolutionError::Unbounded) => out.status = LpStatus::Unbounded,
            Err(e) => return Err(backend_error(self.name(), e)),
        }
        Ok(())
    }
}
