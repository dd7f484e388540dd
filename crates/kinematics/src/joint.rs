//! The joints of a finger's chain: their specs, validated joints, limits and motions.
//!
//! See [`crate::chain`] for the chain convention; [`Finger::new`](crate::chain::Finger::new)
//! validates [`JointSpec`]s into [`Joint`]s. Everything public here is re-exported from
//! [`crate::chain`] (and the crate root), its public home.

use fcgrasp_geometry::math::Vec3;
use serde::Serialize;

use crate::transform::Pose;

/// Joint angles this close outside a limit (radians) count as on the limit; solvers clamp
/// them onto it, so every angle they report is within the limits exactly.
pub const ANGLE_TOLERANCE: f64 = 1e-12;

/// The closed interval `[lower, upper]` of a revolute joint, in radians. Either end may be
/// infinite (an unlimited or continuous joint).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Limits {
    lower: f64,
    upper: f64,
}

impl Limits {
    /// No limits: `(-inf, inf)`.
    pub const UNLIMITED: Limits = Limits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
    };

    /// `[lower, upper]`, or `None` when either is NaN, `lower > upper`, or the interval is
    /// empty at infinity (`lower = +inf` or `upper = -inf`).
    pub fn new(lower: f64, upper: f64) -> Option<Limits> {
        let ok = !lower.is_nan()
            && !upper.is_nan()
            && lower <= upper
            && lower < f64::INFINITY
            && upper > f64::NEG_INFINITY;
        ok.then_some(Limits { lower, upper })
    }

    /// The lower bound (radians, possibly `-inf`).
    pub fn lower(&self) -> f64 {
        self.lower
    }

    /// The upper bound (radians, possibly `+inf`).
    pub fn upper(&self) -> f64 {
        self.upper
    }

    /// True when both bounds are finite.
    pub fn is_bounded(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }

    /// `lower <= q <= upper`.
    pub fn contains(&self, q: f64) -> bool {
        self.lower <= q && q <= self.upper
    }

    /// `q` moved into the interval.
    pub fn clamp(&self, q: f64) -> f64 {
        q.max(self.lower).min(self.upper)
    }

    /// The intersection, or `None` when empty.
    pub fn intersect(&self, other: &Limits) -> Option<Limits> {
        Limits::new(self.lower.max(other.lower), self.upper.min(other.upper))
    }

    /// `q` when it is within the interval widened by [`ANGLE_TOLERANCE`], clamped onto the
    /// interval; `None` otherwise. A `q` outside by a whole number of turns is brought in
    /// when that fits: the candidate `q + 2 pi k` nearest the interval's centre (or `q`'s
    /// own turn, for unlimited joints) is tried.
    pub fn admit(&self, q: f64) -> Option<f64> {
        if !q.is_finite() {
            return None;
        }
        let tau = std::f64::consts::TAU;
        let centre = if self.is_bounded() {
            0.5 * (self.lower + self.upper)
        } else if self.lower.is_finite() {
            self.lower + std::f64::consts::PI
        } else if self.upper.is_finite() {
            self.upper - std::f64::consts::PI
        } else {
            0.0
        };
        let k = ((centre - q) / tau).round();
        for candidate in [q + k * tau, q + (k - 1.0) * tau, q + (k + 1.0) * tau] {
            if self.lower - ANGLE_TOLERANCE <= candidate
                && candidate <= self.upper + ANGLE_TOLERANCE
            {
                return Some(self.clamp(candidate));
            }
        }
        None
    }
}

/// What a joint does, as given to [`Finger::new`](crate::chain::Finger::new).
#[derive(Debug, Clone, PartialEq)]
pub enum JointSpecKind {
    /// A rigid connection.
    Fixed,
    /// An actuated revolute joint about `axis` (its own frame; normalised on construction)
    /// with `limits` (use [`Limits::UNLIMITED`] for a continuous joint).
    Revolute {
        /// The rotation axis in the joint frame.
        axis: Vec3,
        /// The joint's interval.
        limits: Limits,
    },
    /// A revolute joint driven by another: `q = multiplier * q_joint + offset`.
    Mimic {
        /// The rotation axis in the joint frame.
        axis: Vec3,
        /// The mimic joint's own interval (folded into the source's effective limits).
        limits: Limits,
        /// The name of the joint it follows (actuated or itself a mimic, in the same
        /// finger).
        joint: String,
        /// The multiplier.
        multiplier: f64,
        /// The offset (radians).
        offset: f64,
    },
}

/// One joint of a finger, as given to [`Finger::new`](crate::chain::Finger::new).
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// A name unique within the finger.
    pub name: String,
    /// The joint frame in the frame of the previous link (`O_k`).
    pub origin: Pose,
    /// What the joint does.
    pub kind: JointSpecKind,
}

/// How a validated joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Motion {
    /// It does not.
    Fixed,
    /// It is actuated joint number `index` (in chain order) of the finger.
    Actuated {
        /// Its position in the finger's configuration vector.
        index: usize,
    },
    /// It follows actuated joint `source`: `q = multiplier * q_source + offset` (mimic
    /// chains are resolved to an actuated source).
    Mimic {
        /// The actuated joint it follows.
        source: usize,
        /// The multiplier.
        multiplier: f64,
        /// The offset (radians).
        offset: f64,
    },
}

/// A validated joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub(crate) name: String,
    pub(crate) origin: Pose,
    pub(crate) axis: Vec3,
    pub(crate) limits: Limits,
    pub(crate) motion: Motion,
}

impl Joint {
    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Its frame in the previous link's frame.
    pub fn origin(&self) -> &Pose {
        &self.origin
    }
    /// Its unit axis in its own frame (meaningless for fixed joints: `[0, 0, 0]`).
    pub fn axis(&self) -> Vec3 {
        self.axis
    }
    /// Its own interval (for a mimic joint, before folding into the source).
    pub fn limits(&self) -> Limits {
        self.limits
    }
    /// How it moves.
    pub fn motion(&self) -> Motion {
        self.motion
    }
    /// The angle of this joint in configuration `q` (0 for fixed joints).
    #[inline]
    pub(crate) fn angle(&self, q: &[f64]) -> f64 {
        match self.motion {
            Motion::Fixed => 0.0,
            Motion::Actuated { index } => q.get(index).copied().unwrap_or(0.0),
            Motion::Mimic {
                source,
                multiplier,
                offset,
            } => multiplier * q.get(source).copied().unwrap_or(0.0) + offset,
        }
    }
}

/// One moving joint in the current configuration, palm frame: what the Jacobian needs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MovingAxis {
    /// The world (palm-frame) unit axis.
    pub omega: Vec3,
    /// A point on the axis (the joint origin).
    pub point: Vec3,
    /// The actuated joint whose angle drives it.
    pub source: usize,
    /// d q_joint / d q_source.
    pub multiplier: f64,
}
