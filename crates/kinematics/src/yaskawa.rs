//! The thesis's Yaskawa hand (section 5.3): five 3-DOF fingers.
//!
//! The thesis gives the link lengths and joint limits only. The layout below is this crate's
//! assumption (see `docs/kinematics.md` for the reasoning):
//!
//! - Finger base frames lie on a circle of radius [`BASE_RADIUS`] about the palm's z axis,
//!   at azimuths `72 f` degrees (`f = 0..5`), each with `z_B = +z` (toward the object) and
//!   `x_B` pointing to the palm centre.
//! - `l1` is the height of joint 1 above the base, `l2` the link from joint 1 to joint 2,
//!   `l3` from joint 2 to joint 3, `l4` from joint 3 to the fingertip; at `q = 0` the finger
//!   points straight up (+z).
//! - Joint 1 (`theta1`, abduction) turns about `z_B`; joints 2 and 3 (`theta2`, `theta3`,
//!   flexion) turn about `-y_B` (as turned by joint 1), so negative angles bend the finger
//!   toward the palm centre, and `theta3 in [-5 pi / 6, 0]` curls the distal link inward.
//! - The palm frame has the object frame's orientation, translated by
//!   `-`[`PALM_OFFSET`] along z.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use crate::chain::Finger;
use crate::collision::{Collider, FingerBody, Geometry};
use crate::hand::{Hand, LengthUnit};
use crate::joint::{JointSpec, JointSpecKind, Limits};
use crate::transform::Pose;

/// Height of joint 1 above the finger base (mm).
pub const L1: f64 = 22.75;
/// Joint 1 to joint 2 (mm).
pub const L2: f64 = 43.00;
/// Joint 2 to joint 3 (mm).
pub const L3: f64 = 51.25;
/// Joint 3 to the fingertip (mm).
pub const L4: f64 = 50.35;

/// `theta1 in [-pi/4, pi/4]`.
pub const THETA1: (f64, f64) = (-FRAC_PI_4, FRAC_PI_4);
/// `theta2 in [-pi/2, pi/2]`.
pub const THETA2: (f64, f64) = (-FRAC_PI_2, FRAC_PI_2);
/// `theta3 in [-5 pi/6, 0]`.
pub const THETA3: (f64, f64) = (-5.0 * PI / 6.0, 0.0);

/// Radius of the circle of finger bases on the palm (mm). An assumption.
pub const BASE_RADIUS: f64 = 35.0;

/// The default palm offset: the palm frame sits this far below the object's centre of mass
/// (mm). An assumption, chosen by measurement on `bulb` (see `docs/kinematics.md`).
pub const PALM_OFFSET: f64 = 80.0;

/// The radius of every link's capsule (mm). An assumption: the thesis gives no thickness.
pub const LINK_RADIUS: f64 = 5.0;

/// The fingertip's radius (mm): the distal capsule's rounded end. An assumption.
pub const TIP_RADIUS: f64 = 5.0;

/// The palm: a disc of this radius (mm) under the finger bases. An assumption.
pub const PALM_RADIUS: f64 = BASE_RADIUS + 10.0;

/// The palm disc's thickness (mm), below the plane of the finger bases. An assumption.
pub const PALM_THICKNESS: f64 = 10.0;

/// The number of fingers.
pub const FINGERS: usize = 5;

/// The finger names, in grasp order.
pub const FINGER_NAMES: [&str; FINGERS] = ["f0", "f1", "f2", "f3", "f4"];

/// The Yaskawa finger number `f` (`0..5`) with its base on the palm circle.
pub fn finger(f: usize) -> Option<Finger> {
    let name = FINGER_NAMES.get(f)?;
    let azimuth = 2.0 * PI * f as f64 / FINGERS as f64;
    // Base: on the circle, x_B toward the centre, z_B = +z.
    let base = Pose {
        rotation: crate::transform::axis_angle([0.0, 0.0, 1.0], azimuth + PI),
        translation: [
            BASE_RADIUS * azimuth.cos(),
            BASE_RADIUS * azimuth.sin(),
            0.0,
        ],
    };
    let flex = [0.0, -1.0, 0.0];
    let revolute = |name: &str, z: f64, axis, (lo, hi): (f64, f64)| JointSpec {
        name: name.to_owned(),
        origin: Pose::from_translation([0.0, 0.0, z]),
        kind: JointSpecKind::Revolute {
            axis,
            limits: Limits::new(lo, hi).unwrap_or(Limits::UNLIMITED),
        },
    };
    let joints = vec![
        revolute("theta1", L1, [0.0, 0.0, 1.0], THETA1),
        revolute("theta2", L2, flex, THETA2),
        revolute("theta3", L3, flex, THETA3),
    ];
    let finger = Finger::new(*name, base, joints, [0.0, 0.0, L4], None).ok()?;
    let body = FingerBody::chain(&finger, |_| LINK_RADIUS, TIP_RADIUS);
    finger.with_body(body).ok()
}

/// The palm's shape: a disc of [`PALM_RADIUS`] and [`PALM_THICKNESS`] whose top face is
/// the plane of the finger bases (`z = 0` of the palm frame).
pub fn palm_body() -> Vec<Collider> {
    vec![Collider {
        link: 0,
        pose: Pose::from_translation([0.0, 0.0, -PALM_THICKNESS / 2.0]),
        geometry: Geometry::Cylinder {
            radius: PALM_RADIUS,
            length: PALM_THICKNESS,
        },
    }]
}

impl Hand {
    /// The thesis's Yaskawa hand with this crate's layout ([`crate::yaskawa`]), in
    /// millimetres, palm at `z = -`[`PALM_OFFSET`]. The same hand as
    /// `fixtures/hands/yaskawa.toml`.
    pub fn yaskawa() -> Hand {
        let fingers: Vec<Finger> = (0..FINGERS).filter_map(finger).collect();
        Hand::new(
            "yaskawa",
            LengthUnit::Millimetre,
            Pose::from_translation([0.0, 0.0, -PALM_OFFSET]),
            fingers,
        )
        .and_then(|h| h.with_palm_body(palm_body()))
        .unwrap_or_else(|_| unreachable!("the built-in Yaskawa hand is valid (tested)"))
    }
}
