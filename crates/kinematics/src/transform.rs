//! Rotations and rigid transforms.
//!
//! A rotation is a row-major 3 x 3 matrix `m[row][col]`; a [`Pose`] maps coordinates in a
//! child frame to coordinates in its parent frame:
//!
//! ```text
//! x_parent = R x_child + t
//! ```
//!
//! Roll-pitch-yaw angles follow URDF: `R = Rz(yaw) Ry(pitch) Rx(roll)` (rotations about the
//! fixed parent axes x, then y, then z).

use fcgrasp_geometry::math::{self, Vec3};
use serde::Serialize;

/// A rotation matrix, row major: `m[row][col]`.
pub type Mat3 = [[f64; 3]; 3];

/// The 3 x 3 identity.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `m v`.
#[inline]
pub fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [math::dot(m[0], v), math::dot(m[1], v), math::dot(m[2], v)]
}

/// `a b`.
#[inline]
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, cell) in row.iter_mut().enumerate() {
            *cell = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
        }
    }
    out
}

/// `m^T` (the inverse of a rotation).
#[inline]
pub fn transpose(m: &Mat3) -> Mat3 {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

/// The right-handed rotation by `angle` radians about the unit vector `axis` (Rodrigues):
///
/// ```text
/// R = I + sin(a) [k]x + (1 - cos(a)) [k]x^2
/// ```
pub fn axis_angle(axis: Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let v = 1.0 - c;
    let [x, y, z] = axis;
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
}

/// The unit quaternion `[w, x, y, z]` (with `w >= 0`) of a rotation matrix (Shepperd's
/// method: the largest of the four squared components decides the formula).
pub fn to_quaternion(m: &Mat3) -> [f64; 4] {
    let trace = m[0][0] + m[1][1] + m[2][2];
    let q = if trace > 0.0 {
        let s = (trace + 1.0).sqrt() * 2.0;
        [
            0.25 * s,
            (m[2][1] - m[1][2]) / s,
            (m[0][2] - m[2][0]) / s,
            (m[1][0] - m[0][1]) / s,
        ]
    } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
        let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt() * 2.0;
        [
            (m[2][1] - m[1][2]) / s,
            0.25 * s,
            (m[0][1] + m[1][0]) / s,
            (m[0][2] + m[2][0]) / s,
        ]
    } else if m[1][1] > m[2][2] {
        let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt() * 2.0;
        [
            (m[0][2] - m[2][0]) / s,
            (m[0][1] + m[1][0]) / s,
            0.25 * s,
            (m[1][2] + m[2][1]) / s,
        ]
    } else {
        let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt() * 2.0;
        [
            (m[1][0] - m[0][1]) / s,
            (m[0][2] + m[2][0]) / s,
            (m[1][2] + m[2][1]) / s,
            0.25 * s,
        ]
    };
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    let sign = if q[0] < 0.0 { -1.0 } else { 1.0 };
    // `+ 0.0` turns -0.0 into 0.0.
    q.map(|x| sign * x / norm + 0.0)
}

/// The rotation matrix of a unit quaternion `[w, x, y, z]` (normalised first); `None` for
/// a zero or non-finite quaternion.
pub fn from_quaternion(q: [f64; 4]) -> Option<Mat3> {
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    let [w, x, y, z] = q.map(|c| c / norm);
    Some([
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ])
}

/// The rotation `Rz(yaw) Ry(pitch) Rx(roll)` of URDF's `rpy = "roll pitch yaw"`.
pub fn from_rpy(rpy: Vec3) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Roll, pitch and yaw of a rotation, the inverse of [`from_rpy`] with pitch in
/// `[-pi/2, pi/2]` (at pitch = +-pi/2 the roll is reported as 0).
pub fn to_rpy(m: &Mat3) -> Vec3 {
    let sp = (-m[2][0]).clamp(-1.0, 1.0);
    let pitch = sp.asin();
    let cp = (m[2][1] * m[2][1] + m[2][2] * m[2][2]).sqrt();
    let rpy = if cp > GIMBAL_LOCK_COS {
        [m[2][1].atan2(m[2][2]), pitch, m[1][0].atan2(m[0][0])]
    } else {
        // Gimbal lock: only roll - yaw (or roll + yaw) is defined; report roll = 0.
        [0.0, pitch, (-m[0][1]).atan2(m[1][1])]
    };
    // `+ 0.0` turns -0.0 into 0.0.
    rpy.map(|a| a + 0.0)
}

/// Below this `cos(pitch)`, [`to_rpy`] treats the rotation as gimbal locked.
pub const GIMBAL_LOCK_COS: f64 = 1e-12;

/// A rigid transform from a child frame to its parent frame: `x_parent = R x_child + t`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// `R`: the child's axes as columns, in parent coordinates.
    pub rotation: Mat3,
    /// `t`: the child's origin in parent coordinates.
    pub translation: Vec3,
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose {
        rotation: IDENTITY,
        translation: [0.0; 3],
    };

    /// A pure translation.
    pub fn from_translation(t: Vec3) -> Pose {
        Pose {
            rotation: IDENTITY,
            translation: t,
        }
    }

    /// URDF's `<origin xyz rpy>`.
    pub fn from_xyz_rpy(xyz: Vec3, rpy: Vec3) -> Pose {
        Pose {
            rotation: from_rpy(rpy),
            translation: xyz,
        }
    }

    /// A pure rotation about `axis` (unit) by `angle`.
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Pose {
        Pose {
            rotation: axis_angle(axis, angle),
            translation: [0.0; 3],
        }
    }

    /// `self * other`: first `other` (grandchild to child), then `self` (child to parent).
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: math::add(mat_vec(&self.rotation, other.translation), self.translation),
        }
    }

    /// Maps a point from child to parent coordinates: `R p + t`.
    #[inline]
    pub fn apply(&self, p: Vec3) -> Vec3 {
        math::add(mat_vec(&self.rotation, p), self.translation)
    }

    /// Maps a direction from child to parent coordinates: `R v`.
    #[inline]
    pub fn apply_vector(&self, v: Vec3) -> Vec3 {
        mat_vec(&self.rotation, v)
    }

    /// The inverse transform, parent to child: `x_child = R^T (x_parent - t)`.
    pub fn inverse(&self) -> Pose {
        let rt = transpose(&self.rotation);
        Pose {
            rotation: rt,
            translation: math::scale(mat_vec(&rt, self.translation), -1.0),
        }
    }

    /// Roll, pitch, yaw of the rotation (see [`to_rpy`]).
    pub fn rpy(&self) -> Vec3 {
        to_rpy(&self.rotation)
    }

    /// The same transform with its translation multiplied by `factor` (a change of length
    /// unit).
    pub fn scaled(&self, factor: f64) -> Pose {
        Pose {
            rotation: self.rotation,
            translation: math::scale(self.translation, factor),
        }
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        math::is_finite(self.translation) && self.rotation.iter().all(|r| math::is_finite(*r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12)
    }

    #[test]
    fn rpy_round_trip_and_urdf_order() {
        let rpy = [0.3, -0.7, 2.1];
        let m = from_rpy(rpy);
        let back = to_rpy(&m);
        assert!(close(rpy, back), "{back:?}");
        // Rz(yaw) Ry(pitch) Rx(roll)
        let expected = mat_mul(
            &axis_angle([0.0, 0.0, 1.0], rpy[2]),
            &mat_mul(
                &axis_angle([0.0, 1.0, 0.0], rpy[1]),
                &axis_angle([1.0, 0.0, 0.0], rpy[0]),
            ),
        );
        for r in 0..3 {
            assert!(close(m[r], expected[r]));
        }
    }

    #[test]
    fn axis_angle_is_right_handed() {
        let r = axis_angle([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
        assert!(close(mat_vec(&r, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
    }

    #[test]
    fn inverse_undoes_compose() {
        let a = Pose::from_xyz_rpy([1.0, 2.0, 3.0], [0.1, 0.2, 0.3]);
        let b = Pose::from_xyz_rpy([-1.0, 0.5, 0.0], [-0.4, 0.0, 1.3]);
        let p = [0.3, -0.2, 0.9];
        let ab = a.compose(&b);
        assert!(close(ab.apply(p), a.apply(b.apply(p))));
        assert!(close(ab.inverse().apply(ab.apply(p)), p));
    }
}
