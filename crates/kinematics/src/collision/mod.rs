//! Collision-aware reachability: link, fingertip and palm geometry, the object as a solid,
//! and the checks that make a finger configuration feasible (see `docs/kinematics.md`).
//!
//! A configuration of finger `f` for surface point `p` (normal `n`) is feasible when
//!
//! 1. its fingertip point reaches `c = p + r n` (`r` the fingertip radius,
//!    [`FingerBody::tip_radius`]) within the joint limits;
//! 2. the fingertip ball `B(c, r)` sinks into the object by at most
//!    [`TIP_TOLERANCE`]` r`;
//! 3. every link shape outside the contact patch ([`FingerBody`]) keeps at least the
//!    clearance ([`CollisionOptions::clearance`]) from the [`Solid`] and is not inside it;
//! 4. no link shape beyond the first moving joint meets the palm's shapes.
//!
//! Finger-finger contact is a whole-grasp constraint: the filter checks it pairwise on the
//! configurations it chose per finger and point (`HandFilter`'s grasp filter).
//!
//! Geometry queries are parry3d's (distance, intersection, point projection and the
//! pseudo-normal point-in-solid test); nothing here is hand-written geometry beyond placing
//! frames.

mod placement;
mod shape;
mod solid;

pub(crate) use placement::{
    apart, ball, clear_of_object, clear_of_palm, parts, place, tip_touches,
};
pub use placement::{inscribed_radius, TIP_TOLERANCE};
pub(crate) use placement::{Part, Placed};
pub use shape::{Collider, FingerBody, Geometry};
pub use solid::{Solid, SolidKind, BALL_SPACING_FACTOR};

use crate::hand::LengthUnit;

/// The default clearance: 1 mm, in the hand's unit.
pub fn default_clearance(units: LengthUnit) -> f64 {
    0.001 / units.metres()
}

/// How the filter checks collisions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionOptions {
    /// The least distance between a link and the object (outside the contact patch), in
    /// the hand's units after conversion; `None` for [`default_clearance`] (1 mm).
    pub clearance: Option<f64>,
    /// Check finger against finger on whole grasps (default true).
    pub fingers: bool,
}

impl Default for CollisionOptions {
    fn default() -> Self {
        CollisionOptions {
            clearance: None,
            fingers: true,
        }
    }
}
