//! Contact models and primitive contact wrenches.
//!
//! # Frames and conventions
//!
//! Positions `r_i` are in the object frame (origin at the centre of mass, see
//! `fcgrasp_geometry::PointSet`); `n_i` is the *outward* unit normal. A finger pushes along
//! the inward normal `v_i = -n_i`. A wrench is a 6-vector `(f, tau / rho)` with the torque
//! `tau = r x f` about the centre of mass divided by the torque scale `rho` (a length; see
//! [`TorqueScale`]).
//!
//! **Frictionless** (thesis eq. 2.1): one primitive wrench per contact,
//!
//! ```text
//!     w_i = ( v_i , (r_i x v_i) / rho )
//! ```
//!
//! **Frictional**, Coulomb friction `mu` linearised by an `m`-sided cone inscribed in the
//! true cone (eqs 2.5 to 2.9): `m` primitive wrenches per contact,
//!
//! ```text
//!     t1   = unit(v_i x e_k)      e_k the coordinate axis of smallest |v_k| (lowest k on ties)
//!     t2   = v_i x t1
//!     s_ij = v_i + mu (cos(2 pi j / m) t1 + sin(2 pi j / m) t2),   j = 0 .. m-1
//!     u_ij = ( s_ij , (r_i x s_ij) / rho )
//!     w_ij = u_ij / ||u_ij||                                      (unit length, eq. 2.9)
//! ```
//!
//! Each edge `s_ij` makes the angle `atan(mu)` with `v_i`; the polyhedral cone lies inside
//! the circular one, so a grasp that is form-closure with it is form-closure with the true
//! cone.
//!
//! Form-closure verdicts do not depend on `rho` (scaling the torque rows is an invertible
//! linear map of wrench space); the search heuristics do, and the automatic choice
//! ([`TorqueScale::Auto`], the object's radius) makes them independent of the object's units.
//! In floating point that independence holds while the torque rows stay within a factor
//! [`MAX_TORQUE_SCALE_RATIO`] of the force rows and the centre of mass near the points
//! ([`MIN_SPREAD_RATIO`]); a table outside those ranges is refused rather than built.
//!
//! # Example
//! ```
//! use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
//! let positions = [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
//! let normals = [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
//! let model = ContactModel::frictional(0.5, 8).unwrap();
//! let table = WrenchTable::from_contacts(&positions, &normals, model, TorqueScale::Auto).unwrap();
//! assert_eq!(table.per_point(), 8);
//! assert_eq!(table.point(1).len(), 8);
//! ```
//!
//! # Features
//!
//! - `point-set` (default): [`WrenchTable::new`] and [`TorqueScale::resolve`] from a
//!   `fcgrasp_geometry::PointSet`. Without it the crate depends on `fcgrasp-math` and
//!   `thiserror` only, which is how `fcgrasp-closure` uses it.
//!
//! Architecture invariant: this crate knows nothing about linear programming, search or rayon.
#![deny(missing_docs)]

mod table;

#[cfg(feature = "point-set")]
use fcgrasp_geometry::PointSet;
use fcgrasp_math::vec3::{self as math, Vec3};

/// A 6-D wrench `(f_x, f_y, f_z, tau_x / rho, tau_y / rho, tau_z / rho)`.
pub type Wrench = fcgrasp_math::vec6::Vec6;

pub use table::WrenchTable;

/// The smallest number of friction-cone sides accepted.
pub const MIN_CONE_SIDES: usize = 3;

/// The largest number of friction-cone sides accepted (a sanity bound on table size).
pub const MAX_CONE_SIDES: usize = 1024;

/// The largest friction coefficient accepted: a cone half-angle of `atan(100)`, 89.4
/// degrees. Beyond it the cone is numerically a half-space: a normalised edge
/// `(n + mu t) / |n + mu t|` keeps its normal component only to about `1 / mu`, and at
/// `mu = 1e154` that component is lost entirely (the table's rank collapses).
pub const MAX_FRICTION: f64 = 100.0;

/// The torque scale must lie within this factor of the object's radius (`rho / R` and
/// `R / rho` at most this). The closure test decides rank relative to the whole wrench
/// matrix (`Tolerances::rank` 1e-6): torque rows `R / rho` times the force rows' size are
/// then at least 1e-4 of them, two orders above that tolerance. Verdicts do not depend on
/// `rho` in exact arithmetic; outside this range they would in floating point.
pub const MAX_TORQUE_SCALE_RATIO: f64 = 1e4;

/// The points' spread about their own centroid must be at least this fraction of their
/// radius about the centre of mass (at most about 1000 object sizes away). Farther, the
/// torques are dominated by the offset (`(r - d) x f` with `|d| >> |r|`) and the object's
/// own shape survives in them only to that fraction, so verdicts would depend on rounding.
/// Points whose spread is below [`COINCIDENT_SPREAD_RATIO`] of their radius are one contact
/// location, not a shape, and pass (no grasp on them is form-closure with any margin).
pub const MIN_SPREAD_RATIO: f64 = 1e-3;

/// Points within this fraction of their radius of their centroid coincide (see
/// [`MIN_SPREAD_RATIO`]).
pub const COINCIDENT_SPREAD_RATIO: f64 = 1e-9;

/// How a finger touches the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactModel {
    /// Force along the inward normal only; 7 contacts are necessary in 3-D.
    Frictionless,
    /// Coulomb friction with coefficient `mu > 0`, linearised by a `cone_sides`-sided cone.
    Frictional {
        /// The friction coefficient.
        mu: f64,
        /// The number of cone edges `m`.
        cone_sides: usize,
    },
}

impl ContactModel {
    /// A validated frictional model: `mu` finite and `> 0`, `cone_sides` in
    /// `MIN_CONE_SIDES..=MAX_CONE_SIDES`.
    pub fn frictional(mu: f64, cone_sides: usize) -> Result<Self, WrenchError> {
        let model = ContactModel::Frictional { mu, cone_sides };
        model.validate()?;
        Ok(model)
    }

    /// Checks the model's parameters.
    pub fn validate(&self) -> Result<(), WrenchError> {
        match *self {
            ContactModel::Frictionless => Ok(()),
            ContactModel::Frictional { mu, cone_sides } => {
                if !(mu.is_finite() && mu > 0.0) {
                    return Err(WrenchError::BadFriction(mu));
                }
                if mu > MAX_FRICTION {
                    return Err(WrenchError::FrictionTooLarge(mu));
                }
                if !(MIN_CONE_SIDES..=MAX_CONE_SIDES).contains(&cone_sides) {
                    return Err(WrenchError::BadConeSides(cone_sides));
                }
                Ok(())
            }
        }
    }

    /// The number of primitive wrenches per contact: 1 or `m`.
    pub fn wrenches_per_contact(&self) -> usize {
        match *self {
            ContactModel::Frictionless => 1,
            ContactModel::Frictional { cone_sides, .. } => cone_sides,
        }
    }

    /// The fewest contacts that can possibly be form-closure in 3-D: 7 frictionless
    /// (Mishra et al.), 3 frictional (two point contacts cannot resist a torque about the
    /// line through them).
    pub fn min_contacts(&self) -> usize {
        match self {
            ContactModel::Frictionless => 7,
            ContactModel::Frictional { .. } => 3,
        }
    }

    /// True for [`ContactModel::Frictionless`].
    pub fn is_frictionless(&self) -> bool {
        matches!(self, ContactModel::Frictionless)
    }
}

/// The torque scale `rho` dividing the torque rows of every wrench.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum TorqueScale {
    /// `rho = max_i ||r_i||`, the object's radius about its centre of mass (1 when all
    /// points sit at the centre). The default: it makes the heuristics unit-free.
    #[default]
    Auto,
    /// A given `rho > 0`; `Fixed(1.0)` reproduces the thesis's wrenches verbatim.
    Fixed(f64),
}

impl TorqueScale {
    /// The value of `rho` for `set`.
    #[cfg(feature = "point-set")]
    pub fn resolve(&self, set: &PointSet) -> Result<f64, WrenchError> {
        self.resolve_for(set.positions())
    }

    /// The value of `rho` for contacts at `positions` (object frame, about the centre of
    /// mass): `Auto` is `max_i ||r_i||`.
    pub fn resolve_for(&self, positions: &[Vec3]) -> Result<f64, WrenchError> {
        match *self {
            TorqueScale::Auto => {
                let r = math::max_norm(positions);
                Ok(if r > 0.0 && r.is_finite() { r } else { 1.0 })
            }
            TorqueScale::Fixed(rho) if rho.is_finite() && rho > 0.0 => Ok(rho),
            TorqueScale::Fixed(rho) => Err(WrenchError::BadTorqueScale(rho)),
        }
    }
}

/// A wrench-model error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WrenchError {
    /// The friction coefficient is not a finite positive number.
    #[error("friction coefficient must be finite and > 0, got {0}")]
    BadFriction(f64),
    /// The friction coefficient is above [`MAX_FRICTION`].
    #[error("friction coefficient must be at most {MAX_FRICTION} (a cone half-angle of 89.4 degrees; a larger cone is numerically a half-space), got {0:e}")]
    FrictionTooLarge(f64),
    /// The cone has too few or too many sides.
    #[error("friction cone needs {MIN_CONE_SIDES} to {MAX_CONE_SIDES} sides, got {0}")]
    BadConeSides(usize),
    /// The torque scale is too far from the object's radius ([`MAX_TORQUE_SCALE_RATIO`]).
    #[error("torque scale {rho} is too far from the object's radius {radius} (at most a factor {MAX_TORQUE_SCALE_RATIO} either way, or verdicts would depend on rounding); use the automatic scale")]
    IllConditionedTorqueScale {
        /// The torque scale given.
        rho: f64,
        /// The object's radius about its centre of mass.
        radius: f64,
    },
    /// The centre of mass is too far from the points ([`MIN_SPREAD_RATIO`]).
    #[error("the centre of mass is {radius} from the points, which span only {spread} about their centroid (at most {} times their spread): verdicts would depend on rounding", 1.0 / MIN_SPREAD_RATIO)]
    FarCenterOfMass {
        /// The points' radius about the centre of mass.
        radius: f64,
        /// Their radius about their own centroid.
        spread: f64,
    },
    /// The torque scale is not a finite positive number.
    #[error("torque scale must be finite and > 0, got {0}")]
    BadTorqueScale(f64),
    /// Positions and normals differ in number.
    #[error("{positions} positions but {normals} normals")]
    LengthMismatch {
        /// The number of positions.
        positions: usize,
        /// The number of normals.
        normals: usize,
    },
    /// A position is not finite, or a normal is not finite or too short to have a
    /// direction.
    #[error("contact {index}: {what} {value:?} is not usable")]
    BadContact {
        /// The contact's index.
        index: usize,
        /// `"position"` or `"normal"`.
        what: &'static str,
        /// The value given.
        value: Vec3,
    },
    /// The table would not fit in memory.
    #[error("{points} points x {per_point} wrenches is too large a table")]
    TooLarge {
        /// The number of points.
        points: usize,
        /// Wrenches per point.
        per_point: usize,
    },
}

/// The two unit tangents `(t1, t2)` of the cone convention at inward normal `v` (unit).
///
/// `t1 = unit(v x e_k)` with `e_k` the axis of smallest `|v_k|` (lowest `k` on ties), and
/// `t2 = v x t1`, so `(t1, t2, v)` is a right-handed orthonormal frame.
pub fn tangent_frame(v: Vec3) -> (Vec3, Vec3) {
    let mut k = 0;
    for i in 1..3 {
        if v[i].abs() < v[k].abs() {
            k = i;
        }
    }
    let mut e = [0.0; 3];
    e[k] = 1.0;
    // v is unit and e_k is its smallest component's axis, so |v x e_k| >= sqrt(2/3).
    let t1 = math::normalize(math::cross(v, e)).unwrap_or([1.0, 0.0, 0.0]);
    let t2 = math::cross(v, t1);
    (t1, t2)
}

/// The `m` cone edges `s_ij` (not normalised) at inward normal `v`.
pub fn cone_edges(v: Vec3, mu: f64, m: usize) -> impl Iterator<Item = Vec3> {
    let (t1, t2) = tangent_frame(v);
    (0..m).map(move |j| {
        let (s, c) = cone_angle(j, m);
        [
            v[0] + mu * (c * t1[0] + s * t2[0]),
            v[1] + mu * (c * t1[1] + s * t2[1]),
            v[2] + mu * (c * t1[2] + s * t2[2]),
        ]
    })
}

/// `(sin, cos)` of edge `j`'s angle `2 pi j / m`.
#[inline]
fn cone_angle(j: usize, m: usize) -> (f64, f64) {
    (2.0 * std::f64::consts::PI * j as f64 / m as f64).sin_cos()
}

/// `(sin, cos)` of the `m` cone edges' angles, for [`cone_edges_at`].
pub fn cone_angles(m: usize) -> Vec<(f64, f64)> {
    (0..m).map(|j| cone_angle(j, m)).collect()
}

/// [`cone_edges`] with the angles computed once ([`cone_angles`]): the same edges, bit
/// for bit, without a sine and cosine per edge (tables of thousands of contacts build
/// them once per cone).
pub fn cone_edges_at(v: Vec3, mu: f64, angles: &[(f64, f64)]) -> impl Iterator<Item = Vec3> + '_ {
    let (t1, t2) = tangent_frame(v);
    angles.iter().map(move |&(s, c)| {
        [
            v[0] + mu * (c * t1[0] + s * t2[0]),
            v[1] + mu * (c * t1[1] + s * t2[1]),
            v[2] + mu * (c * t1[2] + s * t2[2]),
        ]
    })
}

/// The wrench `(f, (r x f) / rho)` of force `f` applied at `r`.
#[inline]
pub fn wrench_of(r: Vec3, f: Vec3, rho: f64) -> Wrench {
    let t = math::cross(r, f);
    [f[0], f[1], f[2], t[0] / rho, t[1] / rho, t[2] / rho]
}

/// Refuses a torque scale or a centre of mass for which verdicts would depend on rounding
/// ([`MAX_TORQUE_SCALE_RATIO`], [`MIN_SPREAD_RATIO`]). A single point, or points all at the
/// centre, pass.
fn check_conditioning(positions: &[Vec3], rho: f64) -> Result<(), WrenchError> {
    let radius = math::max_norm(positions);
    // A zero or non-finite radius (a NaN cannot reach here: positions are checked) passes.
    if radius.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || positions.len() < 2 {
        return Ok(());
    }
    let ratio = radius / rho;
    if !(1.0 / MAX_TORQUE_SCALE_RATIO..=MAX_TORQUE_SCALE_RATIO).contains(&ratio) {
        return Err(WrenchError::IllConditionedTorqueScale { rho, radius });
    }
    // The centroid, from positions scaled by the radius (no overflow at any scale).
    let c = math::scaled_centroid(positions, radius);
    let spread = positions
        .iter()
        .map(|&p| math::norm_robust(math::sub(math::scale(p, 1.0 / radius), c)))
        .fold(0.0, f64::max);
    if spread < MIN_SPREAD_RATIO && spread > COINCIDENT_SPREAD_RATIO {
        return Err(WrenchError::FarCenterOfMass {
            radius,
            spread: spread * radius,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::table::extremes;
    use super::*;
    use fcgrasp_geometry::Neighbors;

    fn one_point(r: Vec3, n: Vec3) -> PointSet {
        PointSet::new(vec![r], vec![n], Neighbors::empty(1).unwrap()).unwrap()
    }

    #[test]
    fn model_validation() {
        assert_eq!(
            ContactModel::frictional(0.0, 8),
            Err(WrenchError::BadFriction(0.0))
        );
        assert!(ContactModel::frictional(-1.0, 8).is_err());
        assert!(ContactModel::frictional(f64::NAN, 8).is_err());
        assert!(ContactModel::frictional(f64::INFINITY, 8).is_err());
        assert_eq!(
            ContactModel::frictional(0.5, 2),
            Err(WrenchError::BadConeSides(2))
        );
        assert!(ContactModel::frictional(0.5, 3).is_ok());
        assert!(TorqueScale::Fixed(0.0)
            .resolve(&one_point([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]))
            .is_err());
    }

    #[test]
    fn extremes_are_the_first_largest_and_smallest_per_axis() {
        let ws: Vec<Wrench> = vec![
            [1.0, 0.0, -2.0, 0.5, 0.0, 0.0],
            [3.0, -1.0, -2.0, 0.5, 0.0, 0.0],
            [-4.0, 2.0, 5.0, -0.5, 0.0, 0.0],
        ];
        assert_eq!(
            extremes(&ws),
            [1, 2, 2, 1, 2, 0, 0, 2, 0, 0, 0, 0],
            "ties keep the first index"
        );
        assert_eq!(extremes(&[]), [0; 12]);
    }

    #[test]
    fn tangent_frame_is_orthonormal_and_follows_the_tie_rule() {
        for v in [
            [1.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
            [0.6, 0.0, 0.8],
            [1.0 / 3f64.sqrt(); 3],
        ] {
            let (t1, t2) = tangent_frame(v);
            assert!((math::norm(t1) - 1.0).abs() < 1e-12);
            assert!((math::norm(t2) - 1.0).abs() < 1e-12);
            assert!(math::dot(t1, v).abs() < 1e-12 && math::dot(t2, v).abs() < 1e-12);
            assert!(math::dot(t1, t2).abs() < 1e-12);
        }
        // v = +x: |v_y| = |v_z| = 0 tie, lowest index y wins: t1 = x cross y = z.
        assert_eq!(tangent_frame([1.0, 0.0, 0.0]).0, [0.0, 0.0, 1.0]);
        // All components equal: the tie goes to x.
        let v = [1.0 / 3f64.sqrt(); 3];
        let expect = math::normalize(math::cross(v, [1.0, 0.0, 0.0])).unwrap();
        assert_eq!(tangent_frame(v).0, expect);
    }

    #[test]
    fn cone_edges_make_the_friction_angle_with_the_normal() {
        for (mu, m) in [(0.2, 20), (0.5, 8), (1.0, 3)] {
            let v = math::normalize([0.3, -0.5, 0.8]).unwrap();
            for s in cone_edges(v, mu, m) {
                let angle = (math::dot(s, v) / math::norm(s)).acos();
                assert!(
                    (angle - f64::atan(mu)).abs() < 1e-12,
                    "angle {angle} for mu {mu}"
                );
            }
        }
    }

    /// From a point set's raw positions and normals, `from_contacts` builds `new`'s table
    /// bit for bit; bad contacts are refused with their index.
    #[test]
    fn from_contacts_is_new_without_a_point_set() {
        let positions = vec![[0.1, 0.2, 0.3], [-1.0, 0.5, 2.0], [0.0, -3.0, 0.25]];
        let normals = vec![[0.0, 2.0, 0.0], [0.3, -0.4, 1.2], [-1.0, -1.0, 0.5]];
        let set = PointSet::new(
            positions.clone(),
            normals.clone(),
            Neighbors::empty(3).unwrap(),
        )
        .unwrap();
        for model in [
            ContactModel::Frictionless,
            ContactModel::frictional(0.4, 6).unwrap(),
        ] {
            for scale in [TorqueScale::Auto, TorqueScale::Fixed(0.7)] {
                let a = WrenchTable::new(&set, model, scale).unwrap();
                let b = WrenchTable::from_contacts(&positions, &normals, model, scale).unwrap();
                assert_eq!(a, b);
            }
        }
        let m = ContactModel::Frictionless;
        let auto = TorqueScale::Auto;
        assert!(matches!(
            WrenchTable::from_contacts(&positions, &normals[..2], m, auto),
            Err(WrenchError::LengthMismatch {
                positions: 3,
                normals: 2
            })
        ));
        let mut zero = normals.clone();
        zero[1] = [0.0; 3];
        assert!(matches!(
            WrenchTable::from_contacts(&positions, &zero, m, auto),
            Err(WrenchError::BadContact {
                index: 1,
                what: "normal",
                ..
            })
        ));
        let mut nan = positions.clone();
        nan[2][0] = f64::NAN;
        assert!(matches!(
            WrenchTable::from_contacts(&nan, &normals, m, auto),
            Err(WrenchError::BadContact {
                index: 2,
                what: "position",
                ..
            })
        ));
    }

    #[test]
    fn frictionless_wrench_is_inward_force_and_its_moment() {
        let set = one_point([0.0, 2.0, 0.0], [1.0, 0.0, 0.0]);
        let t =
            WrenchTable::new(&set, ContactModel::Frictionless, TorqueScale::Fixed(1.0)).unwrap();
        // f = (-1, 0, 0), r x f = (0, 2, 0) x (-1, 0, 0) = (0, 0, 2).
        assert_eq!(t.point(0), &[[-1.0, 0.0, 0.0, 0.0, 0.0, 2.0]]);
        let auto = WrenchTable::new(&set, ContactModel::Frictionless, TorqueScale::Auto).unwrap();
        assert_eq!(auto.rho(), 2.0);
        assert_eq!(auto.point(0), &[[-1.0, 0.0, 0.0, 0.0, 0.0, 1.0]]);
    }

    #[test]
    fn frictional_wrenches_are_unit_and_sums_match() {
        let set = one_point([0.1, 0.2, 0.3], [0.0, 1.0, 0.0]);
        let t = WrenchTable::new(
            &set,
            ContactModel::frictional(0.3, 7).unwrap(),
            TorqueScale::Auto,
        )
        .unwrap();
        let mut sum = [0.0; 6];
        for w in t.point(0) {
            let len = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((len - 1.0).abs() < 1e-12);
            for (s, x) in sum.iter_mut().zip(w) {
                *s += x;
            }
        }
        for (s, x) in sum.iter().zip(t.sum(0)) {
            assert!((s - x).abs() < 1e-12);
        }
        let mut out = Vec::new();
        t.gather(&[0, 0], &mut out);
        assert_eq!(out.len(), 14);
    }
}
