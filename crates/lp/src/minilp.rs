//! The [`minilp`](https://docs.rs/minilp) crate, used directly.
//!
//! Each variable is added with bounds `(-inf, inf)` and each row as `a_i . x <= b_i` (zero
//! coefficients left out). minilp builds a fresh problem per solve, so the workspace holds
//! nothing. It does not expose duals: [`Solution::duals`] stays empty.
//!
//! Status mapping: `Err(Infeasible)` is [`LpStatus::Infeasible`], `Err(Unbounded)` is
//! [`LpStatus::Unbounded`], and an `Ok` whose objective or `x` is not finite (minilp answers
//! some unbounded problems that way) is [`LpStatus::Unbounded`] too. A row `0 . x <= b_i`
//! with `b_i < 0` is answered as infeasible before minilp is called.

use crate::{DenseLp, LpError, LpSolver, LpStatus, Solution};
use ::minilp::{ComparisonOp, Error, OptimizationDirection, Problem};

/// The minilp backend (see the [module docs](self)).
#[derive(Debug, Clone, Copy, Default)]
pub struct Minilp;

impl LpSolver for Minilp {
    type Workspace = ();

    fn name(&self) -> &'static str {
        "minilp"
    }

    fn solve(&self, lp: &DenseLp<'_>, _ws: &mut (), out: &mut Solution) -> Result<(), LpError> {
        out.reset();
        if crate::has_infeasible_zero_row(lp) {
            out.status = LpStatus::Infeasible;
            return Ok(());
        }
        let mut problem = Problem::new(OptimizationDirection::Maximize);
        let vars: Vec<_> = lp
            .objective()
            .iter()
            .map(|&c| problem.add_var(c, (f64::NEG_INFINITY, f64::INFINITY)))
            .collect();
        for (row, &b) in lp.constraints().chunks_exact(lp.num_vars()).zip(lp.rhs()) {
            if row.iter().all(|&a| a == 0.0) {
                continue;
            }
            let terms = vars
                .iter()
                .zip(row)
                .filter(|(_, &a)| a != 0.0)
                .map(|(&v, &a)| (v, a));
            problem.add_constraint(terms, ComparisonOp::Le, b);
        }
        match problem.solve() {
            Ok(solution) => {
                out.x.extend(vars.iter().map(|&v| solution[v]));
                out.value = solution.objective();
                if !out.value.is_finite() || out.x.iter().any(|v| !v.is_finite()) {
                    out.reset();
                    out.status = LpStatus::Unbounded;
                }
            }
            Err(Error::Infeasible) => out.status = LpStatus::Infeasible,
            Err(Error::Unbounded) => out.status = LpStatus::Unbounded,
        }
        Ok(())
    }
}
