//! Palm poses as a variable: sampled approach poses around the object.
//!
//! The thesis fixes the palm; a real hand chooses where to put it. A sampled pose puts the
//! centre of the hand's reachable workspace on the object's centre of mass (the object
//! frame's origin), approaching from a random direction:
//!
//! - the hand's **workspace centre** `c` (palm frame, [`workspace_centre`]) is the mean of
//!   every finger's fingertip over a grid of its joint angles ([`WORKSPACE_GRID`] per
//!   joint); the palm's **approach axis** is `c / |c|` (`+z` when `c` is at the origin);
//! - the **approach direction** `a` (object frame, from the palm toward the object) is
//!   uniform on the unit sphere; the approach axis is turned onto `a` by the smallest
//!   rotation, then **rolled** about `a` by an angle uniform in `[0, 2 pi)`: rotation `R`;
//! - the palm origin is at `-R c`, so `c` lands on the centre of mass, moved back along
//!   `-a` when needed so that it stays `GAP_FRACTION L` beyond the object's extent toward
//!   the palm, `h = max_i p_i . (-a)` (`L` the fingers' mean reach).
//!
//! Draws are seeded (ChaCha8), so the same seed gives the same poses. The Yaskawa hand's
//! workspace centre ([`workspace_centre`]) is 94.4 mm above its palm
//! (the test below prints it); the thesis's palm, placed by measurement, is 80 mm below the
//! bulb's centre of mass.

use fcgrasp_geometry::math::{self, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::hand::Hand;
use crate::transform::{self, Pose};
use crate::workspace::Sampling;

/// Joint angles per joint in the workspace grid of [`workspace_centre`].
pub const WORKSPACE_GRID: usize = 5;

/// The least gap between the object's extent toward the palm and the palm, as a fraction of
/// the fingers' mean reach.
pub const GAP_FRACTION: f64 = 0.1;

/// The mean fingertip position over every finger's workspace grid, palm frame: the centre of
/// what the hand reaches. Fingers whose grid cannot be sampled are left out; the origin when
/// none can be.
pub fn workspace_centre(hand: &Hand) -> Vec3 {
    let means: Vec<Vec3> = hand
        .fingers()
        .iter()
        .filter_map(|f| {
            let points = f
                .workspace(Sampling::Grid {
                    per_joint: WORKSPACE_GRID,
                })
                .ok()?;
            let n = points.len();
            (n > 0).then(|| {
                math::scale(
                    points.iter().fold([0.0; 3], |a, &b| math::add(a, b)),
                    1.0 / n as f64,
                )
            })
        })
        .collect();
    if means.is_empty() {
        return [0.0; 3];
    }
    math::scale(
        means.iter().fold([0.0; 3], |a, &b| math::add(a, b)),
        1.0 / means.len() as f64,
    )
}

/// The rotation taking unit vector `from` onto unit vector `to` by the smallest angle
/// (a half turn about an axis perpendicular to `from` when they are opposite).
fn rotation_between(from: Vec3, to: Vec3) -> transform::Mat3 {
    let axis = math::cross(from, to);
    let (s, c) = (math::norm(axis), math::dot(from, to));
    match math::normalize(axis) {
        Some(k) if s > 1e-12 => transform::axis_angle(k, s.atan2(c)),
        _ if c > 0.0 => transform::IDENTITY,
        _ => {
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
/// by `roll` radians, with the workspace centre `centre` (palm frame,
/// [`workspace_centre`]) on the centre of mass of `positions` (object frame).
pub fn approach_pose(
    hand: &Hand,
    centre: Vec3,
    positions: &[Vec3],
    direction: Vec3,
    roll: f64,
) -> Pose {
    let a = math::normalize(direction).unwrap_or([0.0, 0.0, 1.0]);
    let axis = math::normalize(centre).unwrap_or([0.0, 0.0, 1.0]);
    let rotation = transform::mat_mul(&transform::axis_angle(a, roll), &rotation_between(axis, a));
    let mut translation = math::scale(transform::mat_vec(&rotation, centre), -1.0);
    let back = math::scale(a, -1.0);
    let extent = positions
        .iter()
        .map(|&p| math::dot(p, back))
        .fold(0.0_f64, f64::max);
    let reach =
        hand.fingers().iter().map(|f| f.reach()).sum::<f64>() / hand.fingers().len().max(1) as f64;
    let behind = math::dot(translation, back);
    let need = extent + GAP_FRACTION * reach;
    if behind < need {
        translation = math::add(translation, math::scale(back, need - behind));
    }
    Pose {
        rotation,
        translation,
    }
}

/// `count` seeded approach poses around the object `positions` (see the module docs).
pub fn sample_poses(hand: &Hand, positions: &[Vec3], count: usize, seed: u64) -> Vec<Pose> {
    let centre = workspace_centre(hand);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7061_6c6d_706f_7365);
    (0..count)
        .map(|_| {
            // Uniform on the sphere: z uniform in [-1, 1], azimuth uniform.
            let z: f64 = rng.random_range(-1.0..=1.0);
            let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let r = (1.0 - z * z).max(0.0).sqrt();
            let roll: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            approach_pose(
                hand,
                centre,
                positions,
                [r * phi.cos(), r * phi.sin(), z],
                roll,
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_put_the_workspace_centre_on_the_centre_of_mass() {
        let hand = Hand::yaskawa();
        let c = workspace_centre(&hand);
        // The Yaskawa hand is symmetric about its palm's z axis.
        assert!(
            c[0].abs() < 1e-9 && c[1].abs() < 1e-9 && c[2] > 50.0,
            "{c:?}"
        );
        eprintln!("Yaskawa workspace centre: {c:?}");
        // A small object: nothing pushes the palm back.
        let object = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
        for (i, pose) in sample_poses(&hand, &object, 20, 3).iter().enumerate() {
            let at = pose.apply(c);
            assert!(
                math::norm(at) < 1e-9,
                "pose {i}: the centre lands at {at:?}"
            );
            let r = &pose.rotation;
            let det = math::dot(
                [r[0][0], r[1][0], r[2][0]],
                math::cross([r[0][1], r[1][1], r[2][1]], [r[0][2], r[1][2], r[2][2]]),
            );
            assert!((det - 1.0).abs() < 1e-9);
        }
        assert_eq!(
            sample_poses(&hand, &object, 5, 7),
            sample_poses(&hand, &object, 5, 7)
        );
        // From below along +z with no roll: the palm straight under the object, and a long
        // object pushes it back to keep the gap.
        let pose = approach_pose(&hand, c, &object, [0.0, 0.0, 1.0], 0.0);
        assert!(math::norm(math::sub(pose.translation, [0.0, 0.0, -c[2]])) < 1e-9);
        let long = [[0.0, 0.0, -500.0]];
        let pose = approach_pose(&hand, c, &long, [0.0, 0.0, 1.0], 0.0);
        let reach = hand.fingers()[0].reach();
        assert!((pose.translation[2] + 500.0 + GAP_FRACTION * reach).abs() < 1e-9);
    }
}
