//! Closed-form position IK for abduction-flexion fingers (the Yaskawa-type 3-DOF finger).
//!
//! A finger qualifies when it has exactly three actuated joints and no mimic joint, and at
//! the zero configuration the axis of joint 1 is perpendicular to the axis of joint 2 and
//! the axes of joints 2 and 3 are parallel (within [`AXIS_TOLERANCE`]). Joint 1 (abduction)
//! then turns the plane in which joints 2 and 3 (flexion) move. Offsets are allowed: the
//! axes need not intersect, and the fingertip may sit off the flexion plane.
//!
//! # Math
//!
//! With `omega_k`, `p_k` the axis and a point on it at `q = 0` (palm frame) and `t_0` the
//! fingertip at `q = 0`, the product-of-exponentials form of forward kinematics is
//!
//! ```text
//! tip(q) = Rot(p_1, omega_1, q_1) Rot(p_2, omega_2, q_2) Rot(p_3, omega_3, q_3) t_0
//! ```
//!
//! Take a local frame with origin `O = p_1`, `z' = omega_1`, `y' = omega_2`,
//! `x' = y' x z'`. Rotations about axes parallel to `y'` keep the `y'` coordinate
//! `e = y'.(t_0 - O)` and act on `c = z + i x` as multiplication by `e^{i angle}` about the
//! axis's point, so before joint 1 the fingertip is
//!
//! ```text
//! c_Q = c_2 + e^{i q_2} (v_3 + e^{i s_3 q_3} v_4),   v_3 = c_3 - c_2,   v_4 = c_t0 - c_3,
//! s_3 = sign(omega_3 . y')
//! ```
//!
//! For a target `P = (p_x, p_y, p_z)` (local), joint 1 must satisfy
//! `-p_x sin q_1 + p_y cos q_1 = e`: with `rho = hypot(p_x, p_y)`, `phi = atan2(p_y, p_x)`,
//! `q_1 = phi - asin(e / rho)` or `phi - pi + asin(e / rho)`, and then
//! `x_Q = p_x cos q_1 + p_y sin q_1`, `z_Q = p_z`. With `u = c_Q - c_2`,
//!
//! ```text
//! |u|^2 = |v_3|^2 + |v_4|^2 + 2 |v_3| |v_4| cos(s_3 q_3 + arg v_4 - arg v_3)
//! q_2   = arg u - arg(v_3 + e^{i s_3 q_3} v_4)
//! ```
//!
//! which gives up to two `q_3` per `q_1`: at most four candidates, each brought into the
//! joint limits by whole turns when possible ([`Limits::admit`]) and kept only if forward
//! kinematics puts the fingertip within the tolerance of the target. Degenerate targets on
//! the axis of joint 1 (`rho = 0`, every `q_1` solves) or on the axis of joint 2 (`u = 0`)
//! take the rest angle for the free joint.

use fcgrasp_geometry::math::{self, Vec3};

use crate::joint::{Limits, MovingAxis};

/// `|omega_1 . omega_2|` and `|omega_2 x omega_3|` at most this count as perpendicular and
/// parallel.
pub const AXIS_TOLERANCE: f64 = 1e-9;

/// Link offsets shorter than this fraction of the finger's reach count as zero (such a
/// finger is not of the abduction-flexion type).
pub const MIN_LINK_FRACTION: f64 = 1e-9;

/// A complex number `z + i x` in the flexion plane.
#[derive(Debug, Clone, Copy, PartialEq)]
struct C {
    re: f64,
    im: f64,
}

impl C {
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }
    fn sub(self, o: C) -> C {
        C {
            re: self.re - o.re,
            im: self.im - o.im,
        }
    }
    fn add(self, o: C) -> C {
        C {
            re: self.re + o.re,
            im: self.im + o.im,
        }
    }
    fn rotate(self, angle: f64) -> C {
        let (s, c) = angle.sin_cos();
        C {
            re: self.re * c - self.im * s,
            im: self.re * s + self.im * c,
        }
    }
}

/// The precomputed geometry of an abduction-flexion finger (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct AbductionFlexion {
    origin: Vec3,
    axes: [Vec3; 3],
    e: f64,
    c2: C,
    v3: C,
    v4: C,
    s3: f64,
    limits: [Limits; 3],
    rest: [f64; 3],
    scale: f64,
}

impl AbductionFlexion {
    /// The closed-form solver for a finger whose moving joints at the zero configuration
    /// are `axes` (palm frame) with the fingertip at `tip0`, of reach `scale`, effective
    /// `limits` and `rest` configuration; `None` when it is not of this type.
    /// [`AbductionFlexion::detect`] reads these off a [`Finger`](crate::chain::Finger).
    pub(crate) fn from_zero_pose(
        axes: &[MovingAxis],
        tip0: Vec3,
        scale: f64,
        limits: &[Limits],
        rest: &[f64],
    ) -> Option<AbductionFlexion> {
        let [a1, a2, a3] = axes else {
            return None;
        };
        if a1.multiplier != 1.0 || a2.multiplier != 1.0 || a3.multiplier != 1.0 {
            return None;
        }
        if (a1.source, a2.source, a3.source) != (0, 1, 2) {
            return None;
        }
        let z = a1.omega;
        if math::dot(z, a2.omega).abs() > AXIS_TOLERANCE
            || math::norm(math::cross(a2.omega, a3.omega)) > AXIS_TOLERANCE
        {
            return None;
        }
        let y = math::normalize(math::sub(a2.omega, math::scale(z, math::dot(a2.omega, z))))?;
        let x = math::cross(y, z);
        let origin = a1.point;
        let local = |p: Vec3| {
            let d = math::sub(p, origin);
            (math::dot(x, d), math::dot(y, d), math::dot(z, d))
        };
        let plane = |p: Vec3| {
            let (lx, _, lz) = local(p);
            C { re: lz, im: lx }
        };
        let c2 = plane(a2.point);
        let c3 = plane(a3.point);
        let ct = plane(tip0);
        let v3 = c3.sub(c2);
        let v4 = ct.sub(c3);
        let min_len = MIN_LINK_FRACTION * scale;
        if v3.abs() <= min_len || v4.abs() <= min_len {
            return None;
        }
        let limits = [*limits.first()?, *limits.get(1)?, *limits.get(2)?];
        let rest = [*rest.first()?, *rest.get(1)?, *rest.get(2)?];
        Some(AbductionFlexion {
            origin,
            axes: [x, y, z],
            e: local(tip0).1,
            c2,
            v3,
            v4,
            s3: if math::dot(a3.omega, y) >= 0.0 {
                1.0
            } else {
                -1.0
            },
            limits,
            rest,
            scale,
        })
    }

    /// [`AbductionFlexion::solve`] with the forward kinematics `fingertip` (configuration
    /// to fingertip, palm frame) that verifies each candidate.
    pub(crate) fn solve_with(
        &self,
        fingertip: impl Fn(&[f64; 3]) -> Vec3,
        target: Vec3,
        tolerance: f64,
        distinct: f64,
    ) -> Vec<[f64; 3]> {
        let d = math::sub(target, self.origin);
        let [x, y, z] = self.axes;
        let (px, py, pz) = (math::dot(x, d), math::dot(y, d), math::dot(z, d));
        let rho = px.hypot(py);
        // Joint 1 candidates with the in-plane coordinate x_Q they give.
        let mut first: Vec<(f64, f64)> = Vec::with_capacity(2);
        if rho <= tolerance {
            if (self.e.abs() - rho).abs() <= tolerance || self.e.abs() <= tolerance {
                first.push((self.rest[0], 0.0));
            }
        } else {
            let slack = tolerance / rho;
            let s = self.e / rho;
            if s.abs() <= 1.0 + slack {
                let alpha = s.clamp(-1.0, 1.0).asin();
                let phi = py.atan2(px);
                let r = rho * alpha.cos();
                first.push((phi - alpha, r));
                first.push((phi - std::f64::consts::PI + alpha, -r));
            }
        }
        let (l3, l4) = (self.v3.abs(), self.v4.abs());
        let delta = self.v4.arg() - self.v3.arg();
        let mut out: Vec<[f64; 3]> = Vec::with_capacity(4);
        for (q1, xq) in first {
            let Some(q1) = self.limits[0].admit(q1) else {
                continue;
            };
            let u = C { re: pz, im: xq }.sub(self.c2);
            let un = u.abs();
            let cos_beta = (un * un - l3 * l3 - l4 * l4) / (2.0 * l3 * l4);
            let slack = (un + tolerance) * tolerance / (l3 * l4);
            if cos_beta.abs() > 1.0 + slack {
                continue;
            }
            let beta = cos_beta.clamp(-1.0, 1.0).acos();
            for b in [beta, -beta] {
                let psi = b - delta;
                let q3 = self.s3 * psi;
                let w = self.v3.add(self.v4.rotate(psi));
                let q2 = if un <= tolerance {
                    self.rest[1]
                } else {
                    u.arg() - w.arg()
                };
                let (Some(q2), Some(q3)) = (self.limits[1].admit(q2), self.limits[2].admit(q3))
                else {
                    continue;
                };
                let q = [q1, q2, q3];
                let tip = fingertip(&q);
                if math::norm(math::sub(tip, target)) > tolerance {
                    continue;
                }
                let duplicate = out
                    .iter()
                    .any(|s| s.iter().zip(&q).all(|(a, b)| (a - b).abs() <= distinct));
                if !duplicate {
                    out.push(q);
                }
            }
        }
        out
    }

    /// The finger's reach (the length scale of tolerances).
    pub fn scale(&self) -> f64 {
        self.scale
    }
}
