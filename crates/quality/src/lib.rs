//! Grasp quality, computed exactly and certified: the Ferrari-Canny epsilons and the grasp
//! matrix's singular values.
//!
//! # Convention
//!
//! A grasp of `n` contacts has primitive wrenches `w = (f, (r x f) / rho)` in `R^6`: `r` the
//! contact's position in the object frame (origin at the centre of mass), `rho` the torque
//! scale (a length; the planner's default is the object's radius), and `f` per contact
//! ([`contact_wrenches`]):
//!
//! - frictionless: `f = v`, the inward unit normal (one wrench);
//! - frictional, Coulomb friction `mu` linearised by `m` edges: `f_j = v + mu (cos(2 pi
//!   j/m) t1 + sin(2 pi j/m) t2)`, `j = 0 .. m-1`, with `(t1, t2)` the tangent frame of
//!   `fcgrasp_wrench::tangent_frame`. Each edge has normal component 1 and is **not**
//!   normalised (the closure test's table normalises its edges; verdicts do not care,
//!   qualities do).
//!
//! # Metrics
//!
//! With `W` all the grasp's primitive wrenches and `W_c` those of contact `c`:
//!
//! - **`epsilon_l1`** (Ferrari-Canny Q1): the radius of the largest ball about the origin
//!   inside `conv(W)`; 0 when the grasp is not form-closure. The grasp resists every
//!   wrench of norm `epsilon_l1` with contact forces whose normal components sum to at
//!   most 1.
//! - **`epsilon_linf`**: the same for the Minkowski sum over contacts of `conv({0} U W_c)`:
//!   every contact's normal force at most 1.
//! - **`min_singular_value`** `sigma_min` of the grasp matrix `G = [w_1 ... w_k]` (6 x k),
//!   and the **isotropy index** `sigma_min / sigma_max`.
//!
//! Both epsilons equal `max(0, min_{||u|| = 1} h(u))`, with `h` the set's support function
//! (`h(u) = max_i u.w_i` for L1, `sum_c max(0, max_{w in W_c} u.w)` for L-infinity).
//!
//! # Method
//!
//! Full hull enumeration (qhull, as GraspIt! and Dex-Net do) finds every facet of `conv(W)`
//! to keep the nearest. Here an inner polytope `Q`, whose vertices are support points of
//! the set, grows only where it matters ([`hull`]): start from a simplex of 7 support
//! points; take `Q`'s facet nearest the origin, with outward unit normal `u` and distance
//! `d`; ask the set for its support point `p` in direction `u`. If `h(u) = u.p` exceeds `d`,
//! add `p` to `Q` (beneath-beyond: the facets `p` sees are replaced by cones from `p` to
//! their horizon) and repeat; otherwise stop. Since `Q` lies in the set, `d` is a lower
//! bound on the epsilon; `h(u)` is an upper bound; they meet at the end. This is the
//! expanding-polytope scheme of Zheng (IEEE T-RO 2013) and of GJK/EPA in collision
//! detection; the support oracle is what makes the L-infinity set, whose vertices are
//! `(m + 1)^n` sums, as cheap as the L1 one. Where the origin is outside the set, the
//! search stops at the first direction whose support value is not positive (it proves 0).
//!
//! # Certificates
//!
//! Every value comes with the means to check it without the search ([`verify_l1`],
//! [`verify_linf`], [`verify_spectrum`]): a direction that attains the value (upper bound),
//! and the final polytope, whose closed boundary of supporting facets proves that the ball
//! fits (lower bound). The singular values carry their singular directions and are checked
//! by two Cholesky factorisations.
//!
//! # Example
//!
//! ```
//! use fcgrasp_quality::{contact_wrenches, quality, verify};
//! use fcgrasp_wrench::ContactModel;
//!
//! // Four contacts with friction 0.5 on a unit sphere, at the corners of a tetrahedron.
//! let s = 1.0 / 3f64.sqrt();
//! let corners = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]];
//! let model = ContactModel::frictional(0.5, 8).unwrap();
//! let contacts: Vec<_> = corners
//!     .iter()
//!     .map(|&p| contact_wrenches(p, p, model, 1.0).unwrap())
//!     .collect();
//! let q = quality(&contacts).unwrap();
//! assert!(q.epsilon_l1.value > 0.0);
//! assert!(q.epsilon_linf.value >= q.epsilon_l1.value);
//! verify(&contacts, &q).unwrap();
//! ```
//!
//! Architecture invariant: this crate sees wrenches only, as the closure test does; it
//! knows nothing about point sets, searches or LP backends.
#![deny(missing_docs)]
// `!(x <= tol)` is deliberate throughout: it is true for NaN, so a NaN fails every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod epsilon;
pub mod hull;
mod spectrum;
mod verify;
mod wrenches;

pub use epsilon::{
    epsilon_l1, epsilon_l1_below, epsilon_l1_reaching, epsilon_l1_with_planes, epsilon_linf,
    epsilon_linf_reaching, epsilon_linf_with_planes, verify_below, verify_l1, verify_linf, Below,
    Epsilon, EpsilonCertificate, Plane, Reaching, VERIFY_TOLERANCE,
};
pub use spectrum::{spectrum, verify_spectrum, Spectrum, SPECTRUM_TOLERANCE};
pub use wrenches::contact_wrenches;

use fcgrasp_wrench::Wrench;

/// Why a quality could not be computed or checked.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum QualityError {
    /// No wrenches (or no contacts).
    #[error("a grasp needs at least one contact wrench")]
    Empty,
    /// A wrench, position, normal or torque scale is not finite (or a normal is zero).
    #[error("a wrench, position, normal or torque scale is not finite")]
    NotFinite,
    /// Every wrench is zero.
    #[error("every wrench is zero")]
    Zero,
    /// More wrenches than a certificate can index.
    #[error("too many wrenches for a certificate to index")]
    TooMany,
    /// Rounding defeated the hull search twice (in its fast and its careful mode) on a
    /// nearly degenerate set: no value is given rather than a wrong one.
    #[error("the epsilon could not be resolved: rounding broke the hull search on a nearly degenerate wrench set")]
    Unresolved,
    /// The singular value decomposition did not converge.
    #[error("the singular value decomposition did not converge")]
    NoConvergence,
    /// A certificate does not prove what it claims.
    #[error("certificate rejected: {0}")]
    Certificate(&'static str),
}

/// The four qualities of a grasp, with their certificates.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Quality {
    /// [`epsilon_l1`] of all the primitive wrenches.
    pub epsilon_l1: Epsilon<u32>,
    /// [`epsilon_linf`] of the contacts.
    pub epsilon_linf: Epsilon<Vec<u16>>,
    /// The grasp matrix's [`spectrum`].
    pub spectrum: Spectrum,
}

/// All the qualities of a grasp whose contact `c` has the primitive wrenches
/// `contacts[c]` (see [`contact_wrenches`]). The L1 certificate indexes the wrenches of
/// `contacts` in order, contact by contact.
pub fn quality(contacts: &[Vec<Wrench>]) -> Result<Quality, QualityError> {
    let all: Vec<Wrench> = contacts.iter().flatten().copied().collect();
    Ok(Quality {
        epsilon_l1: epsilon_l1(&all)?,
        epsilon_linf: epsilon_linf(contacts)?,
        spectrum: spectrum(&all)?,
    })
}

/// Checks every certificate of a [`Quality`] against `contacts`.
pub fn verify(contacts: &[Vec<Wrench>], q: &Quality) -> Result<(), QualityError> {
    let all: Vec<Wrench> = contacts.iter().flatten().copied().collect();
    verify_l1(&all, &q.epsilon_l1)?;
    verify_linf(contacts, &q.epsilon_linf)?;
    verify_spectrum(&all, &q.spectrum)
}
