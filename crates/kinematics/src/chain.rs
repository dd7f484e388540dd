//! Fingers as serial chains of joints, and their forward kinematics.
//!
//! A finger is a chain from its *base frame* `B` (a pose in the palm frame `H`) to a
//! fingertip point. Each joint `k` has an origin transform `O_k` (its frame in the frame of
//! the link before it) and, when it moves, a unit axis `a_k` in its own frame and an angle
//! `q_k`. With `Rot(a, q)` the right-handed rotation about `a`, forward kinematics is
//!
//! ```text
//! T_0 = B
//! T_k = T_{k-1} O_k Rot(a_k, q_k)        (Rot = I for a fixed joint)
//! tip = T_last tip_offset                 (palm frame H)
//! ```
//!
//! This is URDF's convention, so a URDF chain maps onto it joint by joint.
//!
//! Joints are *fixed*, *actuated* revolute (bounded, or unbounded for URDF's continuous
//! joints) or *mimic* revolute: `q_k = multiplier * q_source + offset` where the source is
//! an actuated joint of the same finger. A finger's configuration is the vector of its
//! actuated angles in chain order; mimic limits are folded into the source's limits (the
//! *effective* limits), so a configuration is within limits iff every actuated angle is
//! within its effective interval.

use fcgrasp_geometry::math::{self, Vec3};
use serde::Serialize;

use crate::analytic::AbductionFlexion;
use crate::collision::FingerBody;
use crate::error::{joint_err, KinematicsError, KinematicsErrorKind, Result};
use crate::joint::MovingAxis;
use crate::transform::{self, Pose};

pub use crate::joint::{Joint, JointSpec, JointSpecKind, Limits, Motion, ANGLE_TOLERANCE};

/// Axes shorter than this (before normalisation) are rejected.
pub const MIN_AXIS_LENGTH: f64 = 1e-9;

/// The most joints (fixed ones included) of one finger's chain. Real fingers have at most
/// a dozen; the cap bounds the time of the per-joint work (inverse kinematics, workspace
/// sampling) on hostile files: a 200 000-joint URDF chain ran for minutes.
pub const MAX_FINGER_JOINTS: usize = 256;

/// The frames of a finger in one configuration, all in the palm frame: for drawing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FingerFrames {
    /// The base frame `B`.
    pub base: Pose,
    /// `T_k` for every joint in chain order (the frame after the joint's motion; its origin
    /// is the joint's position).
    pub joints: Vec<Pose>,
    /// The fingertip point.
    pub tip: Vec3,
}

/// A finger: a validated serial chain from a base frame on the palm to a fingertip.
#[derive(Debug, Clone)]
pub struct Finger {
    name: String,
    base: Pose,
    joints: Vec<Joint>,
    tip: Vec3,
    actuated: Vec<usize>,
    limits: Vec<Limits>,
    rest: Vec<f64>,
    reach: f64,
    pivot: Vec3,
    analytic: Option<AbductionFlexion>,
    body: FingerBody,
}

impl PartialEq for Finger {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
            && self.base == other.base
            && self.joints == other.joints
            && self.tip == other.tip
            && self.rest == other.rest
            && self.body == other.body
    }
}

fn finger_err(finger: &str, field: &str, message: impl Into<String>) -> KinematicsError {
    KinematicsErrorKind::InvalidFinger {
        finger: finger.to_owned(),
        field: field.to_owned(),
        message: message.into(),
    }
    .into()
}

/// The interval of `q_source` for which `multiplier * q_source + offset` lies in `limits`.
fn mimic_preimage(limits: &Limits, multiplier: f64, offset: f64) -> Option<Limits> {
    if multiplier == 0.0 {
        return limits.contains(offset).then_some(Limits::UNLIMITED);
    }
    let a = (limits.lower() - offset) / multiplier;
    let b = (limits.upper() - offset) / multiplier;
    let (lo, hi) = if multiplier > 0.0 { (a, b) } else { (b, a) };
    Limits::new(lo, hi)
}

impl Finger {
    /// Validates and builds a finger.
    ///
    /// `base` is the base frame in the palm frame, `tip` the fingertip point in the frame of
    /// the last joint, `rest` the rest configuration (actuated angles in chain order; default:
    /// zero clamped into the effective limits).
    ///
    /// Errors ([`KinematicsErrorKind::InvalidJoint`] / [`KinematicsErrorKind::InvalidFinger`]
    /// naming the joint and field): non-finite or zero axis, non-finite origin, repeated
    /// joint name, mimic of an unknown or later-undefined joint, mimic cycles, mimic limits
    /// that leave the source no range, no actuated joint, a fingertip that cannot move,
    /// a rest pose of the wrong length or outside the limits.
    pub fn new(
        name: impl Into<String>,
        base: Pose,
        joints: Vec<JointSpec>,
        tip: Vec3,
        rest: Option<Vec<f64>>,
    ) -> Result<Finger> {
        let name = name.into();
        if name.is_empty() {
            return Err(finger_err(&name, "name", "is empty"));
        }
        if joints.len() > MAX_FINGER_JOINTS {
            return Err(finger_err(
                &name,
                "joints",
                format!(
                    "{} joints is more than a finger may have, {MAX_FINGER_JOINTS}",
                    joints.len()
                ),
            ));
        }
        if !base.is_finite() {
            return Err(finger_err(&name, "base", "is not finite"));
        }
        if !math::is_finite(tip) {
            return Err(finger_err(&name, "tip", format!("{tip:?} is not finite")));
        }
        // Pass 1: names, origins, axes; number the actuated joints.
        let mut actuated_of = vec![None; joints.len()];
        let mut actuated = Vec::new();
        for (k, spec) in joints.iter().enumerate() {
            if spec.name.is_empty() {
                return Err(joint_err(&name, &format!("#{k}"), "name", "is empty"));
            }
            if joints[..k].iter().any(|j| j.name == spec.name) {
                return Err(joint_err(
                    &name,
                    &spec.name,
                    "name",
                    "is used by an earlier joint",
                ));
            }
            if !spec.origin.is_finite() {
                return Err(joint_err(&name, &spec.name, "origin", "is not finite"));
            }
            if let JointSpecKind::Revolute { .. } = spec.kind {
                actuated_of[k] = Some(actuated.len());
                actuated.push(k);
            }
        }
        if actuated.is_empty() {
            return Err(finger_err(
                &name,
                "joints",
                "the finger has no actuated joint",
            ));
        }
        let mut effective: Vec<Limits> = actuated
            .iter()
            .map(|&k| match &joints[k].kind {
                JointSpecKind::Revolute { limits, .. } => *limits,
                _ => Limits::UNLIMITED,
            })
            .collect();
        // Pass 2: resolve motions (mimic chains to their actuated source).
        let resolve = |k: usize| -> Result<(usize, f64, f64)> {
            let (mut current, mut mult, mut off) = (k, 1.0, 0.0);
            for _ in 0..=joints.len() {
                match &joints[current].kind {
                    JointSpecKind::Revolute { .. } => {
                        let index = actuated_of[current].unwrap_or(0);
                        return Ok((index, mult, off));
                    }
                    JointSpecKind::Fixed => {
                        return Err(joint_err(
                            &name,
                            &joints[k].name,
                            "mimic.joint",
                            format!("follows fixed joint `{}`", joints[current].name),
                        ))
                    }
                    JointSpecKind::Mimic {
                        joint,
                        multiplier,
                        offset,
                        ..
                    } => {
                        if !multiplier.is_finite() || !offset.is_finite() {
                            return Err(joint_err(
                                &name,
                                &joints[current].name,
                                "mimic",
                                "multiplier and offset must be finite",
                            ));
                        }
                        let Some(next) = joints.iter().position(|j| &j.name == joint) else {
                            return Err(joint_err(
                                &name,
                                &joints[current].name,
                                "mimic.joint",
                                format!("`{joint}` is not a joint of this finger"),
                            ));
                        };
                        // q_current = multiplier * q_next + offset.
                        off += mult * offset;
                        mult *= multiplier;
                        current = next;
                    }
                }
            }
            Err(joint_err(
                &name,
                &joints[k].name,
                "mimic.joint",
                "mimic joints form a cycle",
            ))
        };
        let mut built = Vec::with_capacity(joints.len());
        for (k, spec) in joints.iter().enumerate() {
            let unit_axis = |axis: Vec3| -> Result<Vec3> {
                let bad = || {
                    joint_err(
                        &name,
                        &spec.name,
                        "axis",
                        format!("{axis:?} is zero or not finite"),
                    )
                };
                // The norm of a finite axis may overflow (`[0, 0, 1e308]`): `normalize`
                // then divides by the largest coordinate first, so the direction is kept
                // (it once became `[0, 0, 0]`).
                if !math::is_finite(axis) || math::norm(axis) < MIN_AXIS_LENGTH {
                    return Err(bad());
                }
                math::normalize(axis).ok_or_else(bad)
            };
            let (axis, own_limits, motion) = match &spec.kind {
                JointSpecKind::Fixed => ([0.0; 3], Limits::UNLIMITED, Motion::Fixed),
                JointSpecKind::Revolute { axis, limits } => (
                    unit_axis(*axis)?,
                    *limits,
                    Motion::Actuated {
                        index: actuated_of[k].unwrap_or(0),
                    },
                ),
                JointSpecKind::Mimic { axis, limits, .. } => {
                    let (source, multiplier, offset) = resolve(k)?;
                    let pre = mimic_preimage(limits, multiplier, offset).ok_or_else(|| {
                        joint_err(
                            &name,
                            &spec.name,
                            "limits",
                            "no angle of its source satisfies them",
                        )
                    })?;
                    let merged = effective
                        .get(source)
                        .and_then(|l| l.intersect(&pre))
                        .ok_or_else(|| {
                            joint_err(
                                &name,
                                &spec.name,
                                "limits",
                                "together with its source's limits they leave no range",
                            )
                        })?;
                    if let Some(slot) = effective.get_mut(source) {
                        *slot = merged;
                    }
                    (
                        unit_axis(*axis)?,
                        *limits,
                        Motion::Mimic {
                            source,
                            multiplier,
                            offset,
                        },
                    )
                }
            };
            built.push(Joint {
                name: spec.name.clone(),
                origin: spec.origin,
                axis,
                limits: own_limits,
                motion,
            });
        }
        let rest = match rest {
            Some(r) => {
                if r.len() != actuated.len() {
                    return Err(finger_err(
                        &name,
                        "rest",
                        format!(
                            "has {} angles but the finger has {} actuated joints",
                            r.len(),
                            actuated.len()
                        ),
                    ));
                }
                for (i, (&q, l)) in r.iter().zip(&effective).enumerate() {
                    if !l.contains(q) {
                        return Err(finger_err(
                            &name,
                            "rest",
                            format!("angle {i} = {q} is outside [{}, {}]", l.lower(), l.upper()),
                        ));
                    }
                }
                r
            }
            None => effective.iter().map(|l| l.clamp(0.0)).collect(),
        };
        // The first moving joint's origin is fixed on the palm; the tip stays within `reach`
        // of it.
        let mut t = base;
        let mut pivot = None;
        let mut reach = math::norm(tip);
        for j in &built {
            if pivot.is_some() {
                reach += math::norm(j.origin.translation);
            }
            t = t.compose(&j.origin);
            if pivot.is_none() && j.motion != Motion::Fixed {
                pivot = Some(t.translation);
            }
        }
        let pivot = pivot.unwrap_or(base.translation);
        if !(reach > 0.0 && reach.is_finite()) {
            return Err(finger_err(
                &name,
                "tip",
                "the fingertip lies on every joint axis and cannot move",
            ));
        }
        let mut finger = Finger {
            name,
            base,
            joints: built,
            tip,
            actuated,
            limits: effective,
            rest,
            reach,
            pivot,
            analytic: None,
            body: FingerBody::default(),
        };
        finger.analytic = AbductionFlexion::detect(&finger);
        Ok(finger)
    }

    /// The finger's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The base frame in the palm frame.
    pub fn base(&self) -> &Pose {
        &self.base
    }
    /// All joints in chain order (fixed and mimic ones included).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The fingertip point in the last joint's frame.
    pub fn tip(&self) -> Vec3 {
        self.tip
    }
    /// The number of actuated joints (the length of a configuration).
    pub fn dof(&self) -> usize {
        self.actuated.len()
    }
    /// The actuated joints, in configuration order.
    pub fn actuated_joints(&self) -> impl Iterator<Item = &Joint> + '_ {
        self.actuated.iter().filter_map(|&k| self.joints.get(k))
    }
    /// The effective limits of each actuated joint (own limits intersected with those its
    /// mimic joints impose).
    pub fn limits(&self) -> &[Limits] {
        &self.limits
    }
    /// The rest configuration.
    pub fn rest(&self) -> &[f64] {
        &self.rest
    }
    /// An upper bound on the distance from the first moving joint to the fingertip: the sum
    /// of the link offsets after it. Also the length scale of IK tolerances.
    pub fn reach(&self) -> f64 {
        self.reach
    }
    /// The origin of the first moving joint, palm frame: every fingertip position is within
    /// [`reach`](Self::reach) of it.
    pub fn pivot(&self) -> Vec3 {
        self.pivot
    }
    /// True when the closed-form IK of [`AbductionFlexion`] applies to this finger.
    pub fn has_analytic_ik(&self) -> bool {
        self.analytic.is_some()
    }
    pub(crate) fn analytic(&self) -> Option<&AbductionFlexion> {
        self.analytic.as_ref()
    }

    /// True when `q` has the right length and every angle is within the effective limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof() && q.iter().zip(&self.limits).all(|(&a, l)| l.contains(a))
    }

    fn check_len(&self, q: &[f64]) -> Result<()> {
        if q.len() == self.dof() {
            Ok(())
        } else {
            Err(KinematicsErrorKind::AngleCount {
                finger: self.name.clone(),
                expected: self.dof(),
                found: q.len(),
            }
            .into())
        }
    }

    /// The fingertip in the palm frame for configuration `q` (actuated angles in chain
    /// order). Angles outside the limits are not rejected here; see
    /// [`within_limits`](Self::within_limits).
    pub fn fingertip(&self, q: &[f64]) -> Result<Vec3> {
        self.check_len(q)?;
        Ok(self.fingertip_unchecked(q))
    }

    /// Every joint frame and the tip, palm frame, for drawing.
    pub fn frames(&self, q: &[f64]) -> Result<FingerFrames> {
        self.check_len(q)?;
        let mut t = self.base;
        let mut poses = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            t = t.compose(&j.origin);
            if j.motion != Motion::Fixed {
                t = t.compose(&Pose::from_axis_angle(j.axis, j.angle(q)));
            }
            poses.push(t);
        }
        Ok(FingerFrames {
            base: self.base,
            joints: poses,
            tip: t.apply(self.tip),
        })
    }

    /// The approach direction: the unit vector from the last moving joint to the fingertip
    /// (palm frame), or `None` when the tip lies on that joint.
    pub fn approach(&self, q: &[f64]) -> Result<Option<Vec3>> {
        self.check_len(q)?;
        let mut axes = Vec::new();
        let tip = self.moving_axes(q, &mut axes);
        Ok(axes
            .last()
            .and_then(|a| math::normalize(math::sub(tip, a.point))))
    }

    pub(crate) fn fingertip_unchecked(&self, q: &[f64]) -> Vec3 {
        let mut t = self.base;
        for j in &self.joints {
            t = t.compose(&j.origin);
            if j.motion != Motion::Fixed {
                t.rotation =
                    transform::mat_mul(&t.rotation, &transform::axis_angle(j.axis, j.angle(q)));
            }
        }
        t.apply(self.tip)
    }

    /// The fingertip and every moving joint's world axis (palm frame), into `axes`.
    pub(crate) fn moving_axes(&self, q: &[f64], axes: &mut Vec<MovingAxis>) -> Vec3 {
        axes.clear();
        let mut t = self.base;
        for j in &self.joints {
            t = t.compose(&j.origin);
            let (source, multiplier) = match j.motion {
                Motion::Fixed => continue,
                Motion::Actuated { index } => (index, 1.0),
                Motion::Mimic {
                    source, multiplier, ..
                } => (source, multiplier),
            };
            axes.push(MovingAxis {
                omega: t.apply_vector(j.axis),
                point: t.translation,
                source,
                multiplier,
            });
            t.rotation =
                transform::mat_mul(&t.rotation, &transform::axis_angle(j.axis, j.angle(q)));
        }
        t.apply(self.tip)
    }

    /// The fingertip and the 3 x dof positional Jacobian `d tip / d q` as columns:
    ///
    /// ```text
    /// J_i = sum over joints k driven by i of  multiplier_k * omega_k x (tip - o_k)
    /// ```
    pub(crate) fn jacobian(
        &self,
        q: &[f64],
        axes: &mut Vec<MovingAxis>,
        columns: &mut Vec<Vec3>,
    ) -> Vec3 {
        let tip = self.moving_axes(q, axes);
        columns.clear();
        columns.resize(self.dof(), [0.0; 3]);
        for a in axes.iter() {
            let c = math::scale(math::cross(a.omega, math::sub(tip, a.point)), a.multiplier);
            if let Some(col) = columns.get_mut(a.source) {
                *col = math::add(*col, c);
            }
        }
        tip
    }

    /// The same finger with every length multiplied by `factor` (a change of unit).
    pub(crate) fn scaled(&self, factor: f64) -> Finger {
        let mut f = self.clone();
        f.base = f.base.scaled(factor);
        f.tip = math::scale(f.tip, factor);
        for j in &mut f.joints {
            j.origin = j.origin.scaled(factor);
        }
        f.reach *= factor;
        f.pivot = math::scale(f.pivot, factor);
        f.analytic = AbductionFlexion::detect(&f);
        f.body = f.body.scaled(factor);
        f
    }

    /// The finger's body: link shapes and fingertip ([`crate::collision`]).
    pub fn body(&self) -> &FingerBody {
        &self.body
    }

    /// The same finger with this body. Errors when a collider names a link the finger does
    /// not have (links `0..=joints().len()`), a shape is invalid, or the fingertip radius is
    /// negative or not finite.
    pub fn with_body(mut self, body: FingerBody) -> Result<Finger> {
        if !(body.tip_radius.is_finite() && body.tip_radius >= 0.0) {
            return Err(finger_err(
                &self.name,
                "tip_radius",
                format!("{} is not a non-negative length", body.tip_radius),
            ));
        }
        crate::collision::parts(&self.name, &body.colliders, Some((&self, false)), 0.0, 0.0)?;
        self.body = body;
        Ok(self)
    }

    /// The specs this finger was built from (mimic joints refer to their resolved actuated
    /// source).
    pub fn joint_specs(&self) -> Vec<JointSpec> {
        self.joints
            .iter()
            .map(|j| JointSpec {
                name: j.name.clone(),
                origin: j.origin,
                kind: match j.motion {
                    Motion::Fixed => JointSpecKind::Fixed,
                    Motion::Actuated { .. } => JointSpecKind::Revolute {
                        axis: j.axis,
                        limits: j.limits,
                    },
                    Motion::Mimic {
                        source,
                        multiplier,
                        offset,
                    } => JointSpecKind::Mimic {
                        axis: j.axis,
                        limits: j.limits,
                        joint: self
                            .actuated_joints()
                            .nth(source)
                            .map(|s| s.name.clone())
                            .unwrap_or_default(),
                        multiplier,
                        offset,
                    },
                },
            })
            .collect()
    }
}

/// The bridge from a [`Finger`] to its closed-form solver: [`crate::analytic`] knows only
/// the geometry of the moving axes, so that module does not depend on this one.
impl AbductionFlexion {
    /// The closed-form solver for `finger`, or `None` when it is not of this type.
    pub fn detect(finger: &Finger) -> Option<AbductionFlexion> {
        if finger.dof() != 3 {
            return None;
        }
        let zero = [0.0; 3];
        let mut axes: Vec<MovingAxis> = Vec::new();
        let tip0 = finger.moving_axes(&zero, &mut axes);
        AbductionFlexion::from_zero_pose(
            &axes,
            tip0,
            finger.reach(),
            finger.limits(),
            finger.rest(),
        )
    }

    /// Every configuration within the limits that puts the fingertip within `tolerance`
    /// (absolute length) of `target` (palm frame), verified with `finger`'s forward
    /// kinematics. At most four; duplicates (closer than `distinct` radians in every
    /// joint) are merged.
    pub fn solve(
        &self,
        finger: &Finger,
        target: Vec3,
        tolerance: f64,
        distinct: f64,
    ) -> Vec<[f64; 3]> {
        self.solve_with(
            |q| finger.fingertip_unchecked(q),
            target,
            tolerance,
            distinct,
        )
    }
}
