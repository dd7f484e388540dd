//! [`ClosureTester`]: the ray-shooting test with its scratch memory.

use std::fmt;

use fcgrasp_lp::{DenseLp, LpSolver, LpStatus, Solution, WarmStart};
use fcgrasp_wrench::WrenchTable;

use crate::linalg::{self, dot, norm, Lu7, Mat6, Nnls};
pub(crate) use crate::prepare::{prepare, Prepared};
use crate::prepare::{scale_for, scaled_gram};
use crate::verify::VerifyError;
use crate::{Certificate, ClosureError, ClosureOptions, Summary, Tolerances, Verdict, Wrench};

/// Fast path: fall back to the LP when a pivot of the LU factorisation of `[W; 1^T]` is
/// at most this fraction of its largest entry (the 7 wrenches are nearly affinely
/// dependent: `O` is nearly off their affine hull, and `z` is huge or undefined).
const FAST_LU_PIVOT: f64 = 1e-9;

/// Barycentric coordinates within this of the smallest are tied, and the fast path's
/// facet is the one opposite the lowest-indexed of them. The ray from `P` through `O` then
/// leaves the simplex through a lower-dimensional face, every tied facet is exact, and a
/// choice by rounding noise would give an object scaled by 1e3 another separating
/// hyperplane (and the tree other children) than the same object at x 1. The coordinates
/// sum to 1 whatever the scale, so the tolerance is absolute; it is far above the
/// factorisation's noise and below any difference that moves `z` by more than the facet
/// checks allow.
const LAMBDA_TIE_TOL: f64 = 1e-10;

/// [`seven_outside`] rejects only where the smallest barycentric coordinate is below minus
/// this (form-closure needs it above `boundary / 7`, about +1.4e-10 by default).
const SCREEN_LAMBDA_MARGIN: f64 = 1e-9;

/// The 6 x 6 systems of the duals on 6 active rows count as singular when a pivot falls
/// below this fraction of their largest entry.
const DUAL_PIVOT_TOL: f64 = 1e-12;

/// Fast path: fall back to the LP when the facet's `z' = -P.e` and the barycentric
/// `z = 1 - 7 lambda_min` differ by more than this, relative to `max(z, 1)`.
const FAST_CONSISTENCY_TOL: f64 = 1e-7;

/// Fast path: fall back to the LP when the facet `e` misses one of its equations
/// `(w_i - P).e = 1` by more than this, relative to `max(1, R ||e||)` with
/// `R = 2 sqrt(6) max_ij |w_ij|`, a bound on every `||w_i - P||` (one bound for all rows
/// spares six square roots).
const FAST_FACET_TOL: f64 = 1e-9;

/// An LP optimum `z = t.x` below `-Z_NEGATIVE_TOL` is worse than the feasible `x = 0`: the
/// backend's answer is rejected. (`z` is a ratio of lengths, so this is relative.)
const Z_NEGATIVE_TOL: f64 = 1e-9;

/// Without LP duals, the active-set tolerance is widened by these factors in turn until
/// the non-negative least squares certificate verifies.
const ACTIVE_WIDENING: [f64; 4] = [1.0, 10.0, 100.0, 1000.0];

/// The non-negative least squares stops when no column has `a_j . r > NNLS_GRAD_TOL`; the
/// columns have entries of order 1 after scaling, so this is relative.
const NNLS_GRAD_TOL: f64 = 1e-13;

/// The form-closure test of the crate docs, generic over the LP backend `S`.
///
/// It owns the solver, the solver's workspace, the LP buffers and the scratch of the
/// certificate computations, so testing grasps of the same or smaller size again allocates
/// nothing (except the [`Verdict`]'s own `alpha` vector). Use one tester per thread.
pub struct ClosureTester<S: LpSolver> {
    solver: S,
    options: ClosureOptions,
    ws: S::Workspace,
    sol: Solution,
    rows: Vec<f64>,
    rhs: Vec<f64>,
    gathered: Vec<Wrench>,
    nnls: Nnls,
    active: Vec<Wrench>,
    active_idx: Vec<usize>,
    y: Vec<f64>,
    /// The scale `s` and scaled centroid `s P` of the last LP, for [`ClosureTester::lp_start`].
    last_frame: (f64, Wrench),
    /// The unit normal of the last LP's optimal facet ([`ClosureTester::facet_normal`]).
    facet_normal: Option<Wrench>,
}

/// Where a grasp's ray-shooting LP ended, to start a neighbouring grasp's LP from
/// ([`ClosureTester::summary_from`]): the optimal basis and the optimal facet.
///
/// The facet is kept as the hyperplane `h . w = g` in the wrenches' own units, which does
/// not depend on the centroid or the scale of the LP it came from; the next LP maps it to
/// its own coordinates (`x = h / (s' (g - P' . h))` for its scale `s'` and scaled centroid
/// `s' P'`, when `P'` lies strictly on the inner side). A start is a hint: it changes
/// where the simplex begins, never what it certifies.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LpStart {
    /// Indices into the tested wrenches of the optimal basis's rows (at most 6); a caller
    /// whose neighbour moved fingers drops (or renumbers) those fingers' rows here.
    pub rows: Vec<usize>,
    /// `(h, g)`, when the LP was optimal with `1 + P . x > 0`.
    facet: Option<(Wrench, f64)>,
}

impl LpStart {
    /// A start from rows only.
    pub fn from_rows(rows: Vec<usize>) -> Self {
        LpStart { rows, facet: None }
    }
}

impl<S: LpSolver> fmt::Debug for ClosureTester<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ClosureTester")
            .field("solver", &self.solver.name())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl<S: LpSolver + Clone> Clone for ClosureTester<S> {
    /// A tester with the same solver and options and fresh scratch memory.
    fn clone(&self) -> Self {
        ClosureTester::with_options(self.solver.clone(), self.options)
    }
}

/// The unit direction orthogonal to the span of a rank-deficient set, with the sign that
/// makes `max_i e.w_i` smaller. Where both signs do equally well (within
/// [`SIGN_TIE_TOL`]: every wrench on the hyperplane, as when the set spans less than the
/// direction's complement), the sign that makes the first clearly non-zero component
/// positive, so that rounding noise picks neither (the tree's children depend on it).
pub(crate) fn orthogonal_direction(wrenches: &[Wrench], prep: &Prepared) -> Wrench {
    let gram = scaled_gram(wrenches, prep.s, &mut [0.0; 6]);
    let (v, _) = linalg::pivoted_ldl(&gram, prep.threshold).null_direction();
    let (mut hi, mut lo) = (f64::NEG_INFINITY, f64::INFINITY);
    for w in wrenches {
        let d = dot(&v, &w.map(|x| x * prep.s));
        hi = hi.max(d);
        lo = lo.min(d);
    }
    let keep = if (hi + lo).abs() <= SIGN_TIE_TOL {
        v.iter()
            .find(|x| x.abs() > SIGN_COMPONENT_MIN)
            .is_none_or(|&x| x > 0.0)
    } else {
        hi < -lo
    };
    if keep {
        v
    } else {
        v.map(|x| -x)
    }
}

/// [`orthogonal_direction`]: `max_i e.w_i` and `max_i -e.w_i` (of the wrenches scaled to
/// magnitudes in `[1, 2)`) closer than this are tied.
const SIGN_TIE_TOL: f64 = 1e-12;

/// [`orthogonal_direction`]: the tie's sign is set by the first component of the unit
/// direction above this in magnitude (rounding leaves about `1e-16` in components that
/// are zero).
const SIGN_COMPONENT_MIN: f64 = 1e-6;

/// `max_i e.(s w_i)`, in scaled units.
fn max_dot_scaled(wrenches: &[Wrench], s: f64, e: &Wrench) -> f64 {
    wrenches
        .iter()
        .map(|w| dot(e, &w.map(|x| x * s)))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// `||sum_i alpha_i s w_i||`, in scaled units.
fn residual_scaled(wrenches: &[Wrench], s: f64, alpha: &[f64]) -> f64 {
    let mut r = [0.0; 6];
    for (w, &a) in wrenches.iter().zip(alpha) {
        for j in 0..6 {
            r[j] += a * (w[j] * s);
        }
    }
    norm(&r)
}

fn unit(v: &Wrench) -> Option<Wrench> {
    let n = norm(v);
    (n > 0.0 && n.is_finite()).then(|| v.map(|x| x / n))
}

/// The first coordinate axis, the separating normal reported when there is no facet.
const AXIS_0: Wrench = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];

/// The ray-shooting LP's outcome in scaled units.
#[derive(Debug, Clone, Copy)]
enum Ray {
    /// `P = O`: no ray, no LP.
    AtOrigin,
    /// The optimum `z` (the optimal `x` is in the tester's `sol.x`, or in `facet` for the
    /// fast path).
    Optimal { z: f64 },
    /// The ray never leaves.
    Unbounded,
}

fn is_form_closure(rank: usize, ray: Ray, tol: &Tolerances) -> bool {
    rank == 6
        && match ray {
            Ray::AtOrigin => true,
            Ray::Optimal { z } => z < 1.0 - tol.boundary,
            Ray::Unbounded => false,
        }
}

fn summary_of(prep: &Prepared, ray: Ray, tol: &Tolerances) -> Summary {
    let rank = prep.rank();
    let po = norm(&prep.p) / prep.s;
    let pq = match ray {
        Ray::Optimal { z } if z > 0.0 => Some(po / z),
        Ray::AtOrigin | Ray::Optimal { .. } => (rank == 6).then_some(f64::INFINITY),
        Ray::Unbounded => None,
    };
    Summary {
        form_closure: is_form_closure(rank, ray, tol),
        po,
        pq,
        rank,
    }
}

/// The fast path's factorisation and barycentric coordinates of `O`:
/// `(lu, lambda, j, z = 1 - 7 lambda_j)`, with `j` the lowest index whose `lambda_j` is
/// within [`LAMBDA_TIE_TOL`] of the smallest.
#[inline]
fn fast_lambda(cols: &[Wrench; 7], max_abs: f64) -> Option<(Lu7, [f64; 7], usize, f64)> {
    let lu = Lu7::factor(cols, max_abs, FAST_LU_PIVOT)?;
    let lambda = lu.solve_e7();
    let min = lambda.iter().fold(f64::INFINITY, |m, &l| m.min(l));
    let j = lambda
        .iter()
        .position(|&l| l <= min + LAMBDA_TIE_TOL)
        .unwrap_or(0);
    let z = (1.0 - 7.0 * lambda[j]).max(0.0);
    Some((lu, lambda, j, z))
}

/// True when 7 wrenches are plainly not form-closure by the fast path's own factorisation:
/// the barycentric coordinates `lambda` of the origin in the 7-wrench simplex (`sum lambda =
/// 1`, `sum lambda_i w_i = 0`) have a negative entry below `-SCREEN_LAMBDA_MARGIN`, so the
/// origin lies outside the simplex, which is then not positively spanning. It factors the
/// same scaled columns with the same pivot rule as [`ClosureTester::summary`]'s fast path,
/// without the Gram matrix and rank that `prepare` computes first; a singular or
/// ill-conditioned factorisation proves nothing (false).
pub(crate) fn seven_outside(wrenches: &[Wrench]) -> bool {
    let Ok(w) = <&[Wrench; 7]>::try_from(wrenches) else {
        return false;
    };
    let max_abs = w
        .iter()
        .flat_map(|v| v.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    if !max_abs.is_finite() {
        return false;
    }
    let s = scale_for(max_abs);
    let cols = w.map(|v| v.map(|x| x * s));
    match fast_lambda(&cols, max_abs * s) {
        Some((_, lambda, j, _)) => lambda[j] < -SCREEN_LAMBDA_MARGIN,
        None => false,
    }
}

#[inline]
fn scaled_cols(wrenches: &[Wrench], s: f64) -> Option<[Wrench; 7]> {
    let w: &[Wrench; 7] = wrenches.try_into().ok()?;
    Some(w.map(|v| v.map(|x| x * s)))
}

impl<S: LpSolver> ClosureTester<S> {
    /// A tester with the default [`ClosureOptions`].
    pub fn new(solver: S) -> Self {
        Self::with_options(solver, ClosureOptions::default())
    }

    /// A tester with the given options.
    pub fn with_options(solver: S, options: ClosureOptions) -> Self {
        ClosureTester {
            solver,
            options,
            ws: S::Workspace::default(),
            sol: Solution::default(),
            rows: Vec::new(),
            rhs: Vec::new(),
            gathered: Vec::new(),
            nnls: Nnls::default(),
            active: Vec::new(),
            active_idx: Vec::new(),
            y: Vec::new(),
            last_frame: (1.0, [0.0; 6]),
            facet_normal: None,
        }
    }

    /// The options.
    pub fn options(&self) -> &ClosureOptions {
        &self.options
    }

    /// The LP backend.
    pub fn solver(&self) -> &S {
        &self.solver
    }

    /// Tests the wrenches `w_1 .. w_k` and returns the certified [`Verdict`].
    pub fn test(&mut self, wrenches: &[Wrench]) -> Result<Verdict, ClosureError> {
        self.sol.basis.clear();
        self.facet_normal = None;
        let tol = self.options.tolerances;
        let prep = prepare(wrenches, &tol)?;
        if prep.p == [0.0; 6] {
            return Ok(verdict_at_origin(wrenches, &prep, &tol));
        }
        if self.options.fast_path && prep.k == 7 && prep.rank() == 6 {
            if let Some(v) = fast_verdict(wrenches, &prep, &tol) {
                return Ok(v);
            }
        }
        let ray = self.shoot(wrenches, &prep, &LpStart::default())?;
        self.lp_verdict(wrenches, &prep, ray)
    }

    /// Tests the wrenches without building a certificate or facet: the verdict, `||PO||`,
    /// `||PQ||` and the rank, allocation-free once warm. It agrees with
    /// [`test`](Self::test) except where `test` finds no certificate for a form-closure
    /// claim (crate docs, *Degenerate cases*).
    pub fn summary(&mut self, wrenches: &[Wrench]) -> Result<Summary, ClosureError> {
        self.summary_from(wrenches, &LpStart::default())
    }

    /// [`summary`](Self::summary) with the LP warm-started from `start`, typically the
    /// [`lp_start`](Self::lp_start) of a neighbouring grasp's test with the rows of the
    /// fingers that moved left out. The start changes where the simplex begins, not what
    /// it certifies: the answer is `summary`'s up to the LP's tolerances, whatever the
    /// start (backends without warm starts ignore it).
    pub fn summary_from(
        &mut self,
        wrenches: &[Wrench],
        start: &LpStart,
    ) -> Result<Summary, ClosureError> {
        self.sol.basis.clear();
        self.facet_normal = None;
        let tol = self.options.tolerances;
        let prep = prepare(wrenches, &tol)?;
        if prep.p == [0.0; 6] {
            return Ok(summary_of(&prep, Ray::AtOrigin, &tol));
        }
        if self.options.fast_path && prep.k == 7 && prep.rank() == 6 {
            if let Some((_, _, _, z)) =
                scaled_cols(wrenches, prep.s).and_then(|c| fast_lambda(&c, prep.max_abs))
            {
                return Ok(summary_of(&prep, Ray::Optimal { z }, &tol));
            }
        }
        let ray = self.shoot(wrenches, &prep, start)?;
        Ok(summary_of(&prep, ray, &tol))
    }

    /// The wrenches (indices into the last tested set) of the last LP's optimal basis:
    /// its active rows, at most 6. Empty when the last test answered without an LP (the
    /// 7-wrench fast path, `P = O`), the LP was unbounded, or the backend reports no basis
    /// ([`LpSolver::warm_starts`]).
    pub fn basis(&self) -> &[usize] {
        &self.sol.basis
    }

    /// The unit normal `e = x / ||x||` of the facet through which the last test's ray left
    /// the hull, `x` the ray-shooting LP's optimum (in the wrenches' own units too: the
    /// scale is a positive factor). Every wrench then has `e.(w_i - P) <= 1 / ||x||`, with
    /// equality on the facet. `None` when the last test ([`test`](Self::test),
    /// [`summary`](Self::summary) and their variants) solved no LP (the 7-wrench fast path,
    /// `P = O`, an input error) or the LP was unbounded.
    ///
    /// A search uses it as a direction in which to bound the `||PQ||` of similar grasps
    /// without a test (`fcgrasp-search`, module `bound`).
    pub fn facet_normal(&self) -> Option<Wrench> {
        self.facet_normal
    }

    /// Where the last LP ended, as a start for a neighbour's ([`summary_from`](Self::summary_from)):
    /// its [`basis`](Self::basis) and, when it was optimal, its facet.
    pub fn lp_start(&self) -> LpStart {
        let (s, p) = self.last_frame;
        let facet = match (self.sol.status, <&Wrench>::try_from(self.sol.x.as_slice())) {
            (LpStatus::Optimal, Ok(x)) if !self.sol.basis.is_empty() => {
                let g = 1.0 + dot(&p, x);
                (g > 0.0 && g.is_finite()).then(|| (x.map(|v| v * s), g))
            }
            _ => None,
        };
        LpStart {
            rows: self.sol.basis.clone(),
            facet,
        }
    }

    /// [`summary`](Self::summary), and where it says form-closure also the certified
    /// [`Verdict`] that [`test`](Self::test) returns, built from the same LP solve. For a
    /// search that tests many grasps and needs the certificate only of the one that closes,
    /// this saves `test`'s second solve. The summary is `summary`'s; the verdict is `test`'s
    /// (its `form_closure` is false where `test` finds no certificate for the claim).
    pub fn summary_and_verdict(
        &mut self,
        wrenches: &[Wrench],
    ) -> Result<(Summary, Option<Verdict>), ClosureError> {
        self.sol.basis.clear();
        self.facet_normal = None;
        let tol = self.options.tolerances;
        let prep = prepare(wrenches, &tol)?;
        if prep.p == [0.0; 6] {
            let sum = summary_of(&prep, Ray::AtOrigin, &tol);
            let verdict = sum
                .form_closure
                .then(|| verdict_at_origin(wrenches, &prep, &tol));
            return Ok((sum, verdict));
        }
        let mut fast = None;
        if self.options.fast_path && prep.k == 7 && prep.rank() == 6 {
            if let Some((_, _, _, z)) =
                scaled_cols(wrenches, prep.s).and_then(|c| fast_lambda(&c, prep.max_abs))
            {
                let sum = summary_of(&prep, Ray::Optimal { z }, &tol);
                if !sum.form_closure {
                    return Ok((sum, None));
                }
                if let Some(v) = fast_verdict(wrenches, &prep, &tol) {
                    return Ok((sum, Some(v)));
                }
                fast = Some(sum);
            }
        }
        let ray = self.shoot(wrenches, &prep, &LpStart::default())?;
        let sum = fast.unwrap_or_else(|| summary_of(&prep, ray, &tol));
        if !sum.form_closure {
            return Ok((sum, None));
        }
        let verdict = self.lp_verdict(wrenches, &prep, ray)?;
        Ok((sum, Some(verdict)))
    }

    /// [`test`](Self::test) on the primitive wrenches of the grasp's points (duplicates
    /// allowed), gathered from `table`.
    pub fn test_grasp(
        &mut self,
        table: &WrenchTable,
        grasp: &[usize],
    ) -> Result<Verdict, ClosureError> {
        let mut gathered = self.gather(table, grasp)?;
        let out = self.test(&gathered);
        std::mem::swap(&mut self.gathered, &mut gathered);
        out
    }

    /// [`summary`](Self::summary) on the primitive wrenches of the grasp's points.
    pub fn summary_grasp(
        &mut self,
        table: &WrenchTable,
        grasp: &[usize],
    ) -> Result<Summary, ClosureError> {
        let mut gathered = self.gather(table, grasp)?;
        let out = self.summary(&gathered);
        std::mem::swap(&mut self.gathered, &mut gathered);
        out
    }

    fn gather(
        &mut self,
        table: &WrenchTable,
        grasp: &[usize],
    ) -> Result<Vec<Wrench>, ClosureError> {
        if let Some(&index) = grasp.iter().find(|&&i| i >= table.len()) {
            return Err(ClosureError::PointOutOfRange {
                index,
                len: table.len(),
            });
        }
        let mut gathered = std::mem::take(&mut self.gathered);
        table.gather(grasp, &mut gathered);
        Ok(gathered)
    }

    /// Builds and solves the ray-shooting LP in scaled units:
    /// `max -P.x s.t. (w_i - P).x <= 1`.
    fn shoot(
        &mut self,
        wrenches: &[Wrench],
        prep: &Prepared,
        start: &LpStart,
    ) -> Result<Ray, ClosureError> {
        self.last_frame = (prep.s, prep.p);
        // The start's facet in this LP's coordinates: x = h / (s (g - P.h / s)).
        let point: Option<Wrench> = start.facet.and_then(|(h, g)| {
            let d = prep.s * g - dot(&prep.p, &h);
            let x = h.map(|v| v / d);
            (d > 0.0 && x.iter().all(|v| v.is_finite())).then_some(x)
        });
        let warm = WarmStart {
            rows: &start.rows,
            point: point.as_ref().map(|x| &x[..]),
        };
        let backend = self.solver.name();
        self.rows.clear();
        for w in wrenches {
            self.rows
                .extend(w.iter().zip(&prep.p).map(|(&x, &p)| x * prep.s - p));
        }
        self.rhs.clear();
        self.rhs.resize(prep.k, 1.0);
        let t = prep.p.map(|x| -x);
        let lp = DenseLp::new(&t, &self.rows, &self.rhs)?;
        self.solver
            .solve_from(&lp, warm, &mut self.ws, &mut self.sol)?;
        match self.sol.status {
            LpStatus::Optimal => {
                let x: &Wrench =
                    self.sol
                        .x
                        .as_slice()
                        .try_into()
                        .map_err(|_| ClosureError::LpInconsistent {
                            backend,
                            what: "the optimum does not have 6 entries",
                        })?;
                let z = dot(&t, x);
                self.facet_normal = unit(x);
                if !(z >= -Z_NEGATIVE_TOL) {
                    return Err(ClosureError::LpInconsistent {
                        backend,
                        what: "the optimum is worse than x = 0",
                    });
                }
                Ok(Ray::Optimal { z: z.max(0.0) })
            }
            LpStatus::Unbounded => Ok(Ray::Unbounded),
            LpStatus::Infeasible => Err(ClosureError::LpInconsistent {
                backend,
                what: "infeasible, though x = 0 is feasible",
            }),
        }
    }

    /// The verdict from the LP outcome (`shoot` left the rows and the solution).
    fn lp_verdict(
        &mut self,
        wrenches: &[Wrench],
        prep: &Prepared,
        ray: Ray,
    ) -> Result<Verdict, ClosureError> {
        let tol = self.options.tolerances;
        let sum = summary_of(prep, ray, &tol);
        let s = prep.s;
        let x: Option<Wrench> = match ray {
            Ray::Optimal { z } if z > 0.0 => self.sol.x.as_slice().try_into().ok(),
            _ => None,
        };
        let facet = x.map(|x| x.map(|v| v * s));
        let mut uncertified = None;
        if sum.form_closure {
            match self.fc_certificate(wrenches, prep, x.as_ref()) {
                Ok((alpha, residual)) => {
                    let separating = x.as_ref().and_then(unit).unwrap_or(AXIS_0);
                    return Ok(Verdict {
                        form_closure: true,
                        po: sum.po,
                        pq: sum.pq,
                        rank: sum.rank,
                        facet,
                        separating_hyperplane: separating,
                        certificate: Certificate::FormClosure {
                            alpha,
                            residual: residual / s,
                        },
                    });
                }
                // The LP's z is below 1 - boundary, but not by more than the backend's
                // accuracy: O is (numerically) on the boundary. Try the facet's direction
                // as a separating certificate below.
                Err(e) => uncertified = Some(e),
            }
        }
        let direction = if prep.rank() < 6 {
            orthogonal_direction(wrenches, prep)
        } else {
            match (ray, x.as_ref().and_then(unit)) {
                (Ray::Optimal { .. }, Some(e)) => e,
                _ => self.affine_normal(prep),
            }
        };
        let max_dot = max_dot_scaled(wrenches, s, &direction);
        let limit = tol.separation * prep.frob;
        if !(max_dot <= limit) {
            return Err(uncertified.unwrap_or_else(|| {
                VerifyError::Separation {
                    index: None,
                    dot: max_dot / s,
                    limit: limit / s,
                }
                .into()
            }));
        }
        Ok(Verdict {
            form_closure: false,
            po: sum.po,
            pq: sum.pq,
            rank: sum.rank,
            facet,
            separating_hyperplane: direction,
            certificate: Certificate::NotFormClosure {
                direction,
                max_dot: max_dot / s,
            },
        })
    }

    /// For an unbounded LP with full rank: the unit normal `e` of the affine hyperplane
    /// holding the wrenches (the null direction of the centred Gram matrix), signed so that
    /// `e.P < 0`.
    fn affine_normal(&self, prep: &Prepared) -> Wrench {
        let mut g: Mat6 = [[0.0; 6]; 6];
        for r in self.rows.chunks_exact(6) {
            let r: Wrench = std::array::from_fn(|j| r[j]);
            linalg::add_outer(&mut g, &r);
        }
        let trace: f64 = (0..6).map(|i| g[i][i]).sum();
        let tol = self.options.tolerances.rank;
        let (v, _) = linalg::pivoted_ldl(&g, tol * tol * trace).null_direction();
        if dot(&v, &prep.p) <= 0.0 {
            v
        } else {
            v.map(|x| -x)
        }
    }

    /// `alpha > 0` with `W alpha ~ 0` from the duals, or from non-negative least squares on
    /// the active rows. Returns `alpha` and the scaled residual.
    fn fc_certificate(
        &mut self,
        wrenches: &[Wrench],
        prep: &Prepared,
        x: Option<&Wrench>,
    ) -> Result<(Vec<f64>, f64), ClosureError> {
        let tol = self.options.tolerances;
        let k = prep.k;
        let limit = tol.certificate * prep.frob;
        let mut last = None;
        if self.sol.duals.len() == k {
            self.y.clear();
            self.y.extend(self.sol.duals.iter().map(|&d| d.max(0.0)));
            match alpha_from_y(wrenches, prep, &self.y, limit) {
                Ok(a) => return Ok(a),
                Err(e) => last = Some(e),
            }
        }
        let Some(x) = x else {
            // z = 0: no active rows are needed, y = 0.
            self.y.clear();
            self.y.resize(k, 0.0);
            return alpha_from_y(wrenches, prep, &self.y, limit).map_err(Into::into);
        };
        let t = prep.p.map(|v| -v);
        for widen in ACTIVE_WIDENING {
            let threshold = 1.0 - tol.active * widen;
            self.active.clear();
            self.active_idx.clear();
            for (i, r) in self.rows.chunks_exact(6).enumerate() {
                let r: Wrench = std::array::from_fn(|j| r[j]);
                if dot(&r, x) >= threshold {
                    self.active.push(r);
                    self.active_idx.push(i);
                }
            }
            // A non-degenerate vertex has exactly 6 active rows: y solves the 6 x 6 system
            // sum_i y_i a_i = t directly (accurate where the least squares below, which
            // stops on a small gradient, may stall for an ill-conditioned basis).
            if let Ok(act) = <&[Wrench; 6]>::try_from(self.active.as_slice()) {
                let m: Mat6 = std::array::from_fn(|r| std::array::from_fn(|i| act[i][r]));
                if let Some(y6) = linalg::solve6(m, t, DUAL_PIVOT_TOL) {
                    self.y.clear();
                    self.y.resize(k, 0.0);
                    for (&i, &yi) in self.active_idx.iter().zip(&y6) {
                        self.y[i] = yi.max(0.0);
                    }
                    // On failure the least squares below gets its chance.
                    if let Ok(a) = alpha_from_y(wrenches, prep, &self.y, limit) {
                        return Ok(a);
                    }
                }
            }
            self.nnls.solve(&self.active, &t, NNLS_GRAD_TOL);
            self.y.clear();
            self.y.resize(k, 0.0);
            for (&i, &yi) in self.active_idx.iter().zip(&self.nnls.y) {
                self.y[i] = yi;
            }
            match alpha_from_y(wrenches, prep, &self.y, limit) {
                Ok(a) => return Ok(a),
                Err(e) => last = Some(e),
            }
        }
        Err(last
            .unwrap_or(VerifyError::Residual {
                residual: f64::INFINITY,
                limit,
            })
            .into())
    }
}

/// `alpha_i = y_i + (1 - sum y) / k`, checked: every `alpha_i > 0` and the scaled residual
/// at most `limit`.
fn alpha_from_y(
    wrenches: &[Wrench],
    prep: &Prepared,
    y: &[f64],
    limit: f64,
) -> Result<(Vec<f64>, f64), VerifyError> {
    let k = prep.k as f64;
    let sum: f64 = y.iter().sum();
    let share = (1.0 - sum) / k;
    let alpha: Vec<f64> = y.iter().map(|&v| v + share).collect();
    if let Some((index, &value)) = alpha.iter().enumerate().find(|(_, &a)| !(a > 0.0)) {
        return Err(VerifyError::AlphaNotPositive { index, value });
    }
    let residual = residual_scaled(wrenches, prep.s, &alpha);
    if !(residual <= limit) {
        return Err(VerifyError::Residual {
            residual: residual / prep.s,
            limit: limit / prep.s,
        });
    }
    Ok((alpha, residual))
}

/// `P = O`: form-closure iff rank 6, with `alpha = 1/k`.
fn verdict_at_origin(wrenches: &[Wrench], prep: &Prepared, tol: &Tolerances) -> Verdict {
    let sum = summary_of(prep, Ray::AtOrigin, tol);
    let (separating, certificate) = if sum.form_closure {
        let alpha = vec![1.0 / prep.k as f64; prep.k];
        let residual = residual_scaled(wrenches, prep.s, &alpha) / prep.s;
        (AXIS_0, Certificate::FormClosure { alpha, residual })
    } else {
        let e = orthogonal_direction(wrenches, prep);
        let max_dot = max_dot_scaled(wrenches, prep.s, &e) / prep.s;
        (
            e,
            Certificate::NotFormClosure {
                direction: e,
                max_dot,
            },
        )
    };
    Verdict {
        form_closure: sum.form_closure,
        po: sum.po,
        pq: sum.pq,
        rank: sum.rank,
        facet: None,
        separating_hyperplane: separating,
        certificate,
    }
}

/// The 7-wrench fast path; `None` sends the caller to the LP.
#[inline]
fn fast_verdict(wrenches: &[Wrench], prep: &Prepared, tol: &Tolerances) -> Option<Verdict> {
    let cols = scaled_cols(wrenches, prep.s)?;
    let (lu, lambda, j, z) = fast_lambda(&cols, prep.max_abs)?;
    // lambda_j(w) = r_j . w + rho_j is 1/7 at P and 0 on the facet: e = -7 r_j.
    let row = lu.row_of_inverse(j);
    let e: Wrench = std::array::from_fn(|m| -7.0 * row[m]);
    let e_norm = norm(&e);
    let facet_limit = FAST_FACET_TOL * (2.0 * 6f64.sqrt() * prep.max_abs * e_norm).max(1.0);
    for (i, c) in cols.iter().enumerate() {
        if i != j {
            let r: Wrench = std::array::from_fn(|m| c[m] - prep.p[m]);
            let miss = (dot(&r, &e) - 1.0).abs();
            if !(miss <= facet_limit) {
                return None;
            }
        }
    }
    let z_facet = -dot(&prep.p, &e);
    if !((z_facet - z).abs() <= FAST_CONSISTENCY_TOL * z.max(1.0)) {
        return None;
    }
    // Report the facet's own z (so that `verify` finds pq = po / z exactly), unless the two
    // values fall on different sides of the boundary.
    let z = z_facet.max(0.0);
    let sum = summary_of(prep, Ray::Optimal { z }, tol);
    if sum.form_closure
        != is_form_closure(
            6,
            Ray::Optimal {
                z: 1.0 - 7.0 * lambda[j],
            },
            tol,
        )
    {
        return None;
    }
    let s = prep.s;
    if !(e_norm > 0.0 && e_norm.is_finite()) {
        return None;
    }
    let dir: Wrench = e.map(|v| v / e_norm);
    let certificate = if sum.form_closure {
        let residual = residual_scaled(wrenches, s, &lambda);
        if !(residual <= tol.certificate * prep.frob) || lambda.iter().any(|&l| !(l > 0.0)) {
            return None;
        }
        Certificate::FormClosure {
            alpha: lambda.to_vec(),
            residual: residual / s,
        }
    } else {
        // The columns are the scaled wrenches.
        let max_dot = cols
            .iter()
            .map(|c| dot(&dir, c))
            .fold(f64::NEG_INFINITY, f64::max);
        if !(max_dot <= tol.separation * prep.frob) {
            return None;
        }
        Certificate::NotFormClosure {
            direction: dir,
            max_dot: max_dot / s,
        }
    };
    Some(Verdict {
        form_closure: sum.form_closure,
        po: sum.po,
        pq: sum.pq,
        rank: sum.rank,
        facet: (z > 0.0).then(|| e.map(|v| v * s)),
        separating_hyperplane: dir,
        certificate,
    })
}
