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
//! Architecture invariant: this crate knows nothing about point sets, search or rayon; it
//! sees wrenches only. It depends on the LP trait, never on a backend (backends appear in
//! dev-dependencies and features only).
#![deny(missing_docs)]

pub use fcgrasp_wrench::Wrench;
