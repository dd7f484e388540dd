//! The qualitative form-closure test of Liu (thesis section 3.1), with certificates.
//!
//! # The test
//!
//! For a grasp's primitive wrenches `w_1 .. w_k` in R^6:
//!
//! ```text
//!     P = (1/k) sum_i w_i                          centroid, eq. 3.1 (interior if rank 6)
//!     t = O - P = -P                               direction of the ray P -> O
//!     z = max t.x  s.t. (w_i - P).x <= 1, i=1..k   ray shooting as an LP, eqs 3.2, 3.3
//!     E : e.(w - P) = 1, e the optimal x           the facet hit by the ray, eq. 3.4
//!     ||PQ|| = ||PO|| / z                          Q = the ray's exit point from the hull
//!     form-closure  <=>  rank W = 6  and  ||PQ|| > ||PO||  <=>  rank W = 6 and z < 1
//! ```
//!
//! (Theorem 1.) Theorem 1 needs `P` interior, which holds exactly when the wrenches span
//! R^6, so a rank-deficient set is "not form-closure" whatever the LP says.
//!
//! # Certificates
//!
//! Every [`Verdict`] carries a witness that [`verify`] checks without any LP:
//! - form-closure: `rank W = 6` and coefficients `alpha_i > 0` with `W alpha = 0`. From the
//!   LP dual `y >= 0` (`sum_i y_i (w_i - P) = t`, `sum_i y_i = z`),
//!   `alpha_i = y_i + (1 - z) / k > 0`;
//! - not form-closure: a unit direction `e` with `e.w_i <= tol` for every `i`, i.e. every
//!   wrench lies in the closed half-space `e.w <= 0` (up to `tol`), so no positive
//!   combination reaches `-e`. From the facet: `e = x / ||x||`, since
//!   `e.w_i <= (1 - z)/||x|| <= 0`; for rank-deficient sets, any unit `e` orthogonal to the
//!   span.
//!
//! The separating hyperplane of eq. 4.1 (through `O`, parallel to `E`) is
//! `{w : e.w = 0}` with this same `e`: the tree refines its cells by it.
//!
//! # Numerics
//!
//! - **Scale.** The wrenches are first multiplied by a power of two `s` (exact) that brings
//!   their largest entry into `[1, 2)`. The verdict, `z`, `alpha` and every direction are
//!   invariant under this; `||PO||`, `||PQ||`, the facet, the residual and `max_dot` are
//!   reported back in the caller's units. Every tolerance in [`Tolerances`] is relative
//!   (to `1`, or to `||W||_F = sqrt(sum_i ||w_i||^2)`), so a grasp scaled by `1e-6` or `1e6`
//!   gets the same verdict.
//! - **Rank.** `rank W` is the number of pivots of the diagonally pivoted `L D L^T`
//!   factorisation of the Gram matrix `G = W W^T` (6 x 6) that exceed
//!   `tolerances.rank^2 * trace(G)`, i.e. the pivoted-QR diagonal `|r_jj|` of `W^T` against
//!   `tolerances.rank * ||W||_F`. Pivots are non-increasing and each bounds the smallest
//!   eigenvalue from above, so `rank < 6` implies `sigma_6(W) <= tolerances.rank * ||W||_F`.
//!   The same factorisation gives the unit direction orthogonal to the span of a
//!   rank-deficient set (`||W^T e|| <= tolerances.rank * ||W||_F`).
//! - **Duals.** The form-closure certificate uses [`fcgrasp_lp::Solution::duals`] when the
//!   backend fills them; otherwise `y` is recovered by non-negative least squares on the
//!   rows active at the LP optimum (`(w_i - P).x >= 1 - tolerances.active`). Any `y >= 0`
//!   with `sum_i y_i (w_i - P) = -P` and `sum_i y_i < 1` gives a certificate
//!   `alpha_i = y_i + (1 - sum_i y_i) / k`, `sum_i alpha_i = 1`.
//!
//! # Degenerate cases
//!
//! - `P = O` (the wrenches sum to zero; exactly, after scaling): the ray is undefined and no
//!   LP is solved. The grasp is form-closure iff `rank W = 6`, with `alpha_i = 1/k`;
//!   `facet` is `None`; `pq` is `Some(+inf)` when rank is 6 and `None` otherwise.
//! - LP unbounded (only possible when the wrenches lie in an affine hyperplane that misses
//!   `O`, so `P` is not interior): not form-closure, `pq = None`, and the separating
//!   direction is the unit normal `e` of that hyperplane with `e.w_i = e.P < 0`
//!   (for `rank W < 6`, the direction orthogonal to the span, as for every rank-deficient
//!   set).
//! - `O` on the boundary (`z` within `tolerances.boundary` of 1): not form-closure.
//! - Duplicated wrenches change nothing but `P` (they weight the centroid).
//! - Form-closure is only ever reported with a certificate. When the LP's `z` is below
//!   `1 - boundary` but no certificate verifies (an interior-point backend's optimum is
//!   accurate to about `1e-8`, so for `O` within that of the boundary its `z` may land on
//!   either side), the verdict is "not form-closure" with the facet's direction as the
//!   separating certificate, provided that one verifies; otherwise the test fails with
//!   [`ClosureError::Uncertified`]. [`ClosureTester::summary`] builds no certificate, so in
//!   that band it follows the LP's `z`.
//!
//! # Fast path
//!
//! For exactly 7 wrenches with `rank W = 6` ([`ClosureOptions::fast_path`]), the hull is a
//! simplex and the test needs no LP. The null vector `c` of `W` (complete-pivoting
//! elimination) gives the barycentric coordinates `lambda = c / sum_i c_i` of `O`; the ray
//! from `P` (all coordinates `1/7`) through `O` leaves the simplex where the smallest
//! coordinate reaches zero, so
//!
//! ```text
//!     j = argmin_i lambda_i,      z = 1 - 7 lambda_j,      form-closure <=> lambda_j > 0
//! ```
//!
//! and the facet opposite vertex `j` is the LP optimum: the solution `e` of the 6 x 6
//! system `(w_i - P).e = 1`, `i != j`. The form-closure certificate is `alpha = lambda`.
//! Whenever the fast path is numerically doubtful (`|sum_i c_i|` tiny: `O` nearly off the
//! affine hull; a singular facet system; a facet inconsistent with `z`) it falls back to the
//! LP.
//!
//! # Example
//!
//! ```
//! use fcgrasp_closure::{Certificate, ClosureTester};
//! use fcgrasp_lp::builtin::Builtin;
//!
//! // The 12 signed unit vectors +-e_k positively span R^6: form-closure.
//! let mut wrenches = Vec::new();
//! for k in 0..6 {
//!     for sign in [1.0, -1.0] {
//!         let mut w = [0.0; 6];
//!         w[k] = sign;
//!         wrenches.push(w);
//!     }
//! }
//! // Shift the centroid off the origin so the ray is defined.
//! wrenches.push([0.5, 0.0, 0.0, 0.0, 0.0, 0.0]);
//! let mut tester = ClosureTester::new(Builtin);
//! let verdict = tester.test(&wrenches).unwrap();
//! assert!(verdict.form_closure);
//! assert_eq!(verdict.rank, 6);
//! assert!(verdict.pq.unwrap() > verdict.po);
//! assert!(matches!(verdict.certificate, Certificate::FormClosure { .. }));
//! fcgrasp_closure::verify(&wrenches, &verdict, &tester.options().tolerances).unwrap();
//!
//! // Drop every wrench with a negative first coordinate: e = -e_1 separates.
//! wrenches.retain(|w| w[0] >= 0.0);
//! let verdict = tester.test(&wrenches).unwrap();
//! assert!(!verdict.form_closure);
//! fcgrasp_closure::verify(&wrenches, &verdict, &tester.options().tolerances).unwrap();
//! ```
//!
//! Architecture invariant: this crate knows nothing about point sets, search or rayon; it
//! sees wrenches only. It depends on the LP trait, never on a backend (backends appear in
//! dev-dependencies and features only).
#![deny(missing_docs)]
// Checks are written `!(x <= limit)` on purpose: a NaN fails them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod linalg;
mod prepare;
pub mod screen;
mod tester;
mod verify;

pub use fcgrasp_wrench::Wrench;
pub use tester::{ClosureTester, LpStart};
pub use verify::{verify, VerifyError};

/// The numerical rank of the wrenches' span, exactly as the test computes it: the number
/// of pivots of the diagonally pivoted `L D L^T` of the Gram matrix `W W^T` that exceed
/// `tolerances.rank^2 trace(W W^T)` (after scaling the wrenches by a power of two, which is
/// exact). Form-closure needs rank 6.
///
/// ```
/// let e = |i: usize| {
///     let mut w = [0.0; 6];
///     w[i] = 1.0;
///     w
/// };
/// let ws = [e(0), e(1), e(2), e(3), e(4), [1.0, 1.0, 1.0, 1.0, 1.0, 0.0]];
/// assert_eq!(fcgrasp_closure::rank(&ws, &Default::default())?, 5);
/// # Ok::<(), fcgrasp_closure::ClosureError>(())
/// ```
pub fn rank(wrenches: &[Wrench], tolerances: &Tolerances) -> Result<usize, ClosureError> {
    Ok(tester::prepare(wrenches, tolerances)?.rank())
}

/// Default [`Tolerances::rank`]: a pivot counts when `|r_jj| > 1e-6 ||W||_F`. The Gram
/// matrix resolves `|r_jj| / ||W||_F` down to about `sqrt(k eps) ~ 1e-7` for `k ~ 100`, so
/// exactly rank-deficient sets (normals through one axis, torques that cancel to rounding)
/// stay rank-deficient with a margin of about 100 in the pivot.
pub const DEFAULT_RANK_TOLERANCE: f64 = 1e-6;

/// Default [`Tolerances::boundary`]: form-closure needs `z < 1 - 1e-9`, i.e. `O` at least
/// a relative `1e-9` of `||PQ||` inside the hull.
pub const DEFAULT_BOUNDARY_TOLERANCE: f64 = 1e-9;

/// Default [`Tolerances::separation`]: a separating direction must have
/// `e.w_i <= 1e-6 ||W||_F`. It equals [`DEFAULT_RANK_TOLERANCE`] because the direction
/// orthogonal to a numerically rank-deficient set is only that orthogonal.
pub const DEFAULT_SEPARATION_TOLERANCE: f64 = 1e-6;

/// Default [`Tolerances::certificate`]: a form-closure certificate must have
/// `||W alpha|| <= 1e-9 ||W||_F` (with `sum_i alpha_i = 1`).
pub const DEFAULT_CERTIFICATE_TOLERANCE: f64 = 1e-9;

/// Default [`Tolerances::active`]: a row is active at the LP optimum `x` when
/// `(w_i - P).x >= 1 - 1e-6` (used only when the backend returns no duals).
pub const DEFAULT_ACTIVE_TOLERANCE: f64 = 1e-6;

/// Default [`Tolerances::recompute`]: quantities that [`verify`] recomputes by the same
/// formula as the tester (`||PO||`, `||PQ|| = ||PO|| / z`, `||e|| = 1`) agree to rounding,
/// within a relative `1e-9`.
pub const DEFAULT_RECOMPUTE_TOLERANCE: f64 = 1e-9;

/// Every tolerance of the test, all relative (see the crate docs, *Numerics*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Rank: a pivot of `W W^T` counts when it exceeds `rank^2 trace(W W^T)`.
    /// Default [`DEFAULT_RANK_TOLERANCE`].
    pub rank: f64,
    /// Boundary: form-closure iff `rank W = 6` and `z < 1 - boundary` (strictly inside).
    /// Default [`DEFAULT_BOUNDARY_TOLERANCE`].
    pub boundary: f64,
    /// Separation: a not-form-closure certificate `e` needs `e.w_i <= separation ||W||_F`
    /// for every `i`. Default [`DEFAULT_SEPARATION_TOLERANCE`].
    pub separation: f64,
    /// Certificate: a form-closure certificate needs `||W alpha|| <= certificate ||W||_F`
    /// and `|sum_i alpha_i - 1| <= certificate`. Default [`DEFAULT_CERTIFICATE_TOLERANCE`].
    pub certificate: f64,
    /// Active set: without LP duals, the rows with `(w_i - P).x >= 1 - active` carry the
    /// dual `y` (widened up to a thousandfold when that fails). Also the relative slack
    /// [`verify`] allows in the facet's feasibility,
    /// `(w_i - P).e <= 1 + active max(1, ||w_i - P|| ||e||)`.
    /// Default [`DEFAULT_ACTIVE_TOLERANCE`].
    pub active: f64,
    /// Recomputation: [`verify`] accepts a reported `||PO||`, `||PQ||` or unit direction
    /// that its own recomputation matches within this (relative; absolute for unit
    /// lengths). Default [`DEFAULT_RECOMPUTE_TOLERANCE`].
    pub recompute: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rank: DEFAULT_RANK_TOLERANCE,
            boundary: DEFAULT_BOUNDARY_TOLERANCE,
            separation: DEFAULT_SEPARATION_TOLERANCE,
            certificate: DEFAULT_CERTIFICATE_TOLERANCE,
            active: DEFAULT_ACTIVE_TOLERANCE,
            recompute: DEFAULT_RECOMPUTE_TOLERANCE,
        }
    }
}

/// Options of a [`ClosureTester`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureOptions {
    /// The tolerances.
    pub tolerances: Tolerances,
    /// Decide exactly 7 wrenches of rank 6 without an LP (crate docs, *Fast path*).
    /// Default `true`.
    pub fast_path: bool,
}

impl Default for ClosureOptions {
    fn default() -> Self {
        ClosureOptions {
            tolerances: Tolerances::default(),
            fast_path: true,
        }
    }
}

/// A witness for a [`Verdict`] that [`verify`] checks without any LP.
///
/// With the `serde` feature it (de)serialises as `{"kind": "form_closure", "alpha": [...],
/// "residual": r}` or `{"kind": "not_form_closure", "direction": [6 numbers], "max_dot":
/// d}`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(tag = "kind", rename_all = "snake_case")
)]
pub enum Certificate {
    /// `rank W = 6` and `alpha_i > 0` with `W alpha = 0` (up to `residual`): `O` is a
    /// strictly positive combination of the wrenches, so they positively span R^6.
    FormClosure {
        /// One coefficient per wrench, all `> 0`, `sum_i alpha_i = 1`.
        alpha: Vec<f64>,
        /// `||W alpha||`, in the caller's units.
        residual: f64,
    },
    /// A unit `e` with `e.w_i <= max_dot` for every wrench: all wrenches lie in the closed
    /// half-space `e.w <= max_dot`, so `-e` is (up to `max_dot`) not a positive combination.
    NotFormClosure {
        /// The unit direction `e` (the separating hyperplane's normal).
        direction: Wrench,
        /// `max_i e.w_i`, in the caller's units (`<= 0` up to the separation tolerance).
        max_dot: f64,
    },
}

/// The full result of a closure test: the verdict, its by-products and a certificate.
///
/// Frames: every vector is in wrench space R^6 in the caller's units
/// (`(f, tau / rho)` for `fcgrasp_wrench` wrenches).
///
/// With the `serde` feature it (de)serialises field by field; JSON has no infinity, so a
/// `pq` of `+inf` (`P = O` with rank 6) is written as `null` and reads back as `None`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Verdict {
    /// Whether the wrenches positively span R^6 (`O` strictly inside their hull).
    pub form_closure: bool,
    /// `||PO|| = ||P||`, the distance from the centroid to the origin.
    pub po: f64,
    /// `||PQ|| = ||PO|| / z`, the distance from `P` to the hull's boundary along the ray
    /// towards `O`. `None` when the ray never leaves (unbounded LP), or when `P = O` and the
    /// rank is below 6; `Some(+inf)` when `P = O` with rank 6 (crate docs, *Degenerate
    /// cases*).
    pub pq: Option<f64>,
    /// The numerical rank of `W` (crate docs, *Numerics*).
    pub rank: usize,
    /// The LP optimum `e` of eq. 3.4: the facet `E = {w : e.(w - P) = 1}` hit by the ray,
    /// with `e.(w_i - P) <= 1` for every wrench. `None` when the LP is unbounded or
    /// `P = O`.
    pub facet: Option<Wrench>,
    /// The unit normal `e` of the separating hyperplane `{w : e.w = 0}` of eq. 4.1 (through
    /// `O`, parallel to `E`). When not form-closure it is the certificate's direction, so
    /// every wrench has `e.w_i <= Tolerances::separation * ||W||_F`; for rank < 6 it is
    /// orthogonal to the span. When form-closure it is the facet's unit normal (the first
    /// coordinate axis when `P = O`, where there is no facet).
    pub separating_hyperplane: Wrench,
    /// The witness.
    pub certificate: Certificate,
}

/// `||PO|| - ||PQ||`, smaller is closer to form-closure: negative exactly for form-closure
/// (given the boundary tolerance); `pq = None` counts as `||PQ|| = 0` (the index is then
/// `||PO||`, as in the search crate's heuristic).
fn po_minus_pq(po: f64, pq: Option<f64>) -> f64 {
    po - pq.unwrap_or(0.0)
}

impl Verdict {
    /// `||PO|| - ||PQ||`, the search heuristic: smaller is closer to form-closure, negative
    /// for form-closure grasps, `-inf` for `P = O` with rank 6. When `pq` is `None` (the
    /// ray never leaves the hull's affine span, or `P = O` with rank < 6) `||PQ||` counts
    /// as 0 and the value is `||PO|| >= 0`.
    pub fn po_minus_pq(&self) -> f64 {
        po_minus_pq(self.po, self.pq)
    }

    /// The cheap part of the verdict.
    pub fn summary(&self) -> Summary {
        Summary {
            form_closure: self.form_closure,
            po: self.po,
            pq: self.pq,
            rank: self.rank,
        }
    }
}

/// The verdict without certificate or facet: what [`ClosureTester::summary`] computes, with
/// no allocation once the tester is warm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// As [`Verdict::form_closure`].
    pub form_closure: bool,
    /// As [`Verdict::po`].
    pub po: f64,
    /// As [`Verdict::pq`].
    pub pq: Option<f64>,
    /// As [`Verdict::rank`].
    pub rank: usize,
}

impl Summary {
    /// As [`Verdict::po_minus_pq`].
    pub fn po_minus_pq(&self) -> f64 {
        po_minus_pq(self.po, self.pq)
    }
}

/// A closure test that could not produce a verdict.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClosureError {
    /// No wrenches were given.
    #[error("the grasp has no wrenches")]
    Empty,
    /// Wrench `index` has a NaN or infinite entry.
    #[error("wrench {index} has a non-finite entry")]
    NonFinite {
        /// The index into the wrench slice (for a grasp: into its gathered wrenches).
        index: usize,
    },
    /// A grasp names a point that the wrench table does not have.
    #[error("grasp point {index} is out of range for a table of {len} points")]
    PointOutOfRange {
        /// The offending point index.
        index: usize,
        /// The table's number of points.
        len: usize,
    },
    /// The LP backend failed.
    #[error(transparent)]
    Lp(#[from] fcgrasp_lp::LpError),
    /// The LP backend answered something the ray-shooting LP cannot have (infeasible,
    /// though `x = 0` is feasible; or an optimum worse than `x = 0`).
    #[error("LP backend {backend} gave an impossible answer: {what}")]
    LpInconsistent {
        /// The backend's name.
        backend: &'static str,
        /// What was wrong.
        what: &'static str,
    },
    /// The verdict's certificate could not be made to verify (the LP answer was too
    /// inaccurate for these tolerances).
    #[error("could not certify the verdict: {0}")]
    Uncertified(#[from] VerifyError),
}

impl ClosureError {
    /// True when the caller's input is at fault (no wrenches, a non-finite one, a point the
    /// table does not have); false for failures of the LP backend or of the certificate.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            ClosureError::Empty
                | ClosureError::NonFinite { .. }
                | ClosureError::PointOutOfRange { .. }
        )
    }
}
