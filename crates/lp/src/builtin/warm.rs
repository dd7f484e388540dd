//! Warm starts from rows the caller names (typically the optimal basis of a neighbouring
//! LP) and, where given, a point near the optimum: the primal simplex from that point
//! when it is feasible ([`Core::primal_from`]), else the dual simplex with those rows
//! pivoted in first ([`Core::dual_run_from`]).

use super::kernels::{dim, dot, dot_n, norm, LANES};
use super::{Core, Outcome, Problem, FEASIBILITY_TOL, OPTIMALITY_TOL, PIVOT_TOL};
use crate::{LpError, WarmStart};

/// A start row joins the primal warm basis only when the sine of its angle to the span
/// of the rows already taken exceeds this (rows compared normalised), so that the basis
/// is well conditioned; nearly dependent rows are left out.
pub const WARM_INDEPENDENCE_TOL: f64 = 1e-6;

impl Core {
    /// The primal simplex from the start point: `None` when there is no point, or it is
    /// infeasible once the start rows are made active (then the caller goes on to the
    /// dual warm start or the cold path).
    ///
    /// The basis is the start rows that are independent of the earlier ones
    /// ([`WARM_INDEPENDENCE_TOL`]), completed by the pseudo rows `e_k` farthest from their
    /// span (Gram-Schmidt); the pseudo rows pin `x_k` at the point's coordinates, and
    /// `x = M^-1 r` puts the start rows exactly active. When every other row holds at
    /// `x` (within [`FEASIBILITY_TOL`]), the primal simplex runs from this basis exactly
    /// as from its cold start, with the same pricing, ratio test and optimality checks.
    #[inline(always)]
    pub(super) fn primal_from(
        &mut self,
        p: &Problem<'_>,
        start: WarmStart<'_>,
    ) -> Option<Result<Outcome, LpError>> {
        let point = start
            .point
            .filter(|x| x.len() == p.n && x.iter().all(|v| v.is_finite()))?;
        match p.n {
            6 => self.primal_from_n::<6>(p, start.rows, point),
            7 => self.primal_from_n::<7>(p, start.rows, point),
            _ => self.primal_from_n::<0>(p, start.rows, point),
        }
    }

    #[inline(always)]
    fn primal_from_n<const N: usize>(
        &mut self,
        p: &Problem<'_>,
        rows: &[usize],
        point: &[f64],
    ) -> Option<Result<Outcome, LpError>> {
        let m = p.m();
        self.x.clear();
        self.x.extend_from_slice(point);
        self.start::<N>(p);
        if !self.crash_basis(p, rows) || !self.refactor(p) {
            return None;
        }
        let xinf = self.x.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        for (i, row) in self.rows.iter().enumerate() {
            let slack = p.b[i] - dot_n::<N>(p.row(i), &self.x);
            if slack < -FEASIBILITY_TOL * (p.b[i].abs() + row.norm * xinf) {
                return None;
            }
        }
        for &e in &self.basis {
            if e < m {
                self.blocks[e / LANES].gate[e % LANES] = f64::INFINITY;
            }
        }
        self.fresh = true;
        self.pending = 0.0;
        Some(self.iterate::<N>(p))
    }

    /// Sets `basis` to the rows of `rows` (in range, each independent of those before it,
    /// at most `n`) completed by pseudo rows, by Gram-Schmidt (two passes) in the scratch
    /// `lu`; `false` if no completion exists (only with NaN).
    fn crash_basis(&mut self, p: &Problem<'_>, rows: &[usize]) -> bool {
        let (n, m) = (self.n, self.m);
        self.lu.clear();
        self.lu.resize(n * n, 0.0);
        self.basis.clear();
        let mut used = 0;
        for &e in rows {
            if used == n {
                break;
            }
            if e >= m || self.basis.contains(&e) {
                continue;
            }
            let inv = self.rows[e].inv_norm;
            for (v, &a) in self.v.iter_mut().zip(p.row(e)) {
                *v = a * inv;
            }
            if orthogonalise(&self.lu[..used * n], &mut self.v, n) {
                self.lu[used * n..(used + 1) * n].copy_from_slice(&self.v);
                self.basis.push(e);
                used += 1;
            }
        }
        while used < n {
            // The pseudo row farthest from the span: 1 - sum_j q_jk^2 largest.
            let mut best = (usize::MAX, f64::NEG_INFINITY);
            for k in 0..n {
                let inside: f64 = (0..used).map(|j| self.lu[j * n + k].powi(2)).sum();
                if 1.0 - inside > best.1 && !self.basis.contains(&(m + k)) {
                    best = (k, 1.0 - inside);
                }
            }
            let k = best.0;
            if k == usize::MAX {
                return false;
            }
            self.v.iter_mut().for_each(|v| *v = 0.0);
            self.v[k] = 1.0;
            if !orthogonalise(&self.lu[..used * n], &mut self.v, n) {
                return false;
            }
            self.lu[used * n..(used + 1) * n].copy_from_slice(&self.v);
            self.basis.push(m + k);
            used += 1;
        }
        true
    }

    /// The dual simplex with the rows `start` pivoted in first (a hint: rows out of range,
    /// repeated, or that cannot enter are skipped); `false` hands the problem to the cold
    /// methods.
    ///
    /// The *crash* starts at the cold box start (dual feasible) and makes each start row
    /// `q` in turn enter the basis by a dual pivot without a pricing pass: the leaving
    /// position is the ratio test's, `p = argmin y_p / beta_p` over `beta_p > 0`
    /// (`beta = M^-T a_q`), which keeps every multiplier `>= 0`, so the basis stays dual
    /// feasible whatever the rows are. A pivot costs `O(n^2)` (no pass over the rows); the
    /// point `x = M^-1 r` and the slacks are computed once after the crash. The dual
    /// simplex then runs as from the cold start, with the same optimality checks (no box
    /// row left in the basis and `y >= 0` on the final rows), so a warm answer is
    /// certified exactly like a cold one. With no start row entered, the start is the
    /// cold one, which is left to the cold path.
    #[inline(always)]
    pub(super) fn dual_run_from(&mut self, p: &Problem<'_>, start: WarmStart<'_>) -> bool {
        match p.n {
            6 => self.dual_start::<6>(p) && self.crash::<6>(p, start) && self.dual_iterate::<6>(p),
            _ => self.dual_start::<0>(p) && self.crash::<0>(p, start) && self.dual_iterate::<0>(p),
        }
    }

    /// The crash of [`dual_run_from`](Self::dual_run_from), after
    /// [`dual_start`](Self::dual_start) set up the rows and the box.
    #[inline(always)]
    fn crash<const N: usize>(&mut self, p: &Problem<'_>, start: WarmStart<'_>) -> bool {
        let (n, m) = (self.n, self.m);
        self.multipliers::<N>(p);
        let mut entered = 0;
        for &q in start.rows {
            if q >= m || self.basis.contains(&q) {
                continue;
            }
            let aq = p.row(q);
            let gate = PIVOT_TOL * self.rows[q].norm;
            let mut best = (usize::MAX, f64::INFINITY, f64::NEG_INFINITY);
            for (pos, col) in self.minv.chunks_exact(dim::<N>(n)).enumerate() {
                let beta = dot_n::<N>(col, aq);
                self.beta[pos] = beta;
                let dir = self.pos_sign[pos] * beta;
                let cn = dot_n::<N>(col, col).sqrt();
                if dir > gate * cn {
                    let r = (self.pos_sign[pos] * self.y[pos]).max(0.0) / dir;
                    let cos = dir / cn;
                    if r < best.1 || (r == best.1 && cos > best.2) {
                        best = (pos, r, cos);
                    }
                }
            }
            let pos = best.0;
            if pos == usize::MAX {
                continue;
            }
            self.u.copy_from_slice(&self.minv[pos * n..(pos + 1) * n]);
            self.dual_swap::<N>(pos, q);
            entered += 1;
        }
        if entered == 0 {
            return false;
        }
        let threshold = OPTIMALITY_TOL * norm(p.c);
        if self
            .y
            .iter()
            .zip(&self.pos_sign)
            .any(|(&y, &s)| (s * y).is_nan() || s * y < -threshold)
        {
            return false;
        }
        // The box rows left pin s_k R; x = M^-1 r.
        for (&e, &s) in self.basis.iter().zip(&self.pos_sign) {
            if e >= m {
                self.x[e - m] = s * self.box_r;
            }
        }
        self.basis_point(p);
        true
    }
}

/// Makes the unit vector `v` orthogonal to the orthonormal rows `q` (two passes of
/// classical Gram-Schmidt) and normalises it; `false`, leaving `v` unspecified, when what
/// is left is shorter than [`WARM_INDEPENDENCE_TOL`].
fn orthogonalise(q: &[f64], v: &mut [f64], n: usize) -> bool {
    for _ in 0..2 {
        for row in q.chunks_exact(n) {
            let d = dot(row, v);
            for (vi, &qi) in v.iter_mut().zip(row) {
                *vi -= d * qi;
            }
        }
    }
    let r = norm(v);
    if r.is_nan() || r <= WARM_INDEPENDENCE_TOL {
        return false;
    }
    v.iter_mut().for_each(|x| *x /= r);
    true
}
