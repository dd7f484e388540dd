//! Palm poses as a variable: sampled approach poses around the object.
//!
//! The thesis fixes the palm; a real hand chooses where to put it. A sampled pose puts the
//! palm on a ray through the object's centre of mass (the object frame's origin):
//!
//! - the **approach direction** `a` (object frame, from the palm toward the object) is
//!   uniform on the unit sphere;
//! - the palm's own approach axis `a_H` ([`approach_axis`]: from the palm origin toward the
//!   mean of the fingertips at rest, palm frame) is turned onto `a` by the smallest
//!   rotation, then **rolled** about `a` by an angle uniform in `[0, 2 pi)`;
//! - the palm origin sits at `-d a`, at the **stand-off**
//!   `d = max(STANDOFF_FRACTION L, h + GAP_FRACTION L)`: `L` is the fingers' mean length
//!   along the approach axis (the first moving joint's height plus the reach beyond it,
//!   [`finger_length`]) and `h = max_i p_i . (-a)` how far the object extends toward the
//!   palm, so that the fingertips meet the object near the middle of their reach and the
//!   palm keeps a gap from a long object.
//!
//! Draws are seeded (ChaCha8), so the same seed gives the same poses.

use fcgrasp_geometry::math::{self, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::hand::Hand;
use crate::transform::{self, Pose};

/// The palm's distance from the centre of mass as a fraction of the fingers' length: 0.48,
/// which puts the Yaskawa hand (finger length 167.35 mm) 80.3 mm from it, the documented
/// default palm under the bulb (80 mm), found there by measurement.
pub const STANDOFF_FRACTION: f64 = 0.48;

/// The least gap between the object's extent toward the palm and the palm, as a fraction of
/// the fingers' length.
pub const GAP_FRACTION: f64 = 0.1;

/// A finger's length along the palm's approach axis `axis`: the height of its first
/// moving joint over the palm plus its reach beyond that joint.
pub fn finger_length(finger: &crate::Finger, axis: Vec3) -> f64 {
    math::dot(finger.pivot(), axis).max(0.0) + finger.reach()
}

/// The palm's approach axis in the palm frame: the unit vector from the palm origin to the
/// mean fingertip at rest (`+z` when that mean is at the origin).
pub fn approach_axis(hand: &Hand) -> Vec3 {
    let tips: Vec<Vec3> = hand
        .fingers()
        .iter()
        .filter_map(|f| f.fingertip(f.rest()).ok())
        .collect();
    let sum = tips.iter().fold([0.0; 3], |a, &b| math::add(a, b));
    math::normalize(sum).unwrap_or([0.0, 0.0, 1.0])
}

/// The rotation taking unit vector `from` onto unit vector `to` by the smallest angle
/// (a half turn about an axis perpendicular to `from` when they are opposite).
fn rotation_between(from: Vec3, to: Vec3) -> transform::Mat3 {
    let axis = math::cross(from, to);
    let (s, c) = (math::norm(axis), math::dot(from, to));
    match math::normalize(axis) {
        Some(k) => transform::axis_angle(k, s.atan2(c)),
        None if c > 0.0 => transform::IDENTITY,
        None => {
            let helper = if from[0].abs() < 0.9 {
                [1.0, 0.0, 0.0]
            } else {
                [0.0, 1.0, 0.0]
            };
            let k = math::normalize(math::cross(from, helper)).unwrap_or([0.0, 0.0, 1.0]);
            transform::axis_angle(k, std::f64::consts::PI)
        }
    }
}

/// The palm pose approaching along `direction` (object frame, toward the object), rolled
/// by `roll` radians, at the stand-off from `positions` (object frame).
pub fn approach_pose(hand: &Hand, positions: &[Vec3], direction: Vec3, roll: f64) -> Pose {
    let a = math::normalize(direction).unwrap_or([0.0, 0.0, 1.0]);
    let axis = approach_axis(hand);
    let turn = rotation_between(axis, a);
    let rotation = transform::mat_mul(&transform::axis_angle(a, roll), &turn);
    let back = math::scale(a, -1.0);
    let extent = positions
        .iter()
        .map(|&p| math::dot(p, back))
        .fold(0.0_f64, f64::max);
    let length = hand
        .fingers()
        .iter()
        .map(|f| finger_length(f, axis))
        .sum::<f64>()
        / hand.fingers().len().max(1) as f64;
    let d = (STANDOFF_FRACTION * length).max(extent + GAP_FRACTION * length);
    Pose {
        rotation,
        translation: math::scale(back, d),
    }
}

/// `count` seeded approach poses around the object `positions` (see the module docs).
pub fn sample_poses(hand: &Hand, positions: &[Vec3], count: usize, seed: u64) -> Vec<Pose> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7061_6c6d_706f_7365);
    (0..count)
        .map(|_| {
            // Uniform on the sphere: z uniform in [-1, 1], azimuth uniform.
            let z: f64 = rng.random_range(-1.0..=1.0);
            let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let r = (1.0 - z * z).max(0.0).sqrt();
            let roll: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            approach_pose(hand, positions, [r * phi.cos(), r * phi.sin(), z], roll)
        })
        .collect()
}
