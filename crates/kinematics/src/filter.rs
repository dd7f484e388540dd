//! The hand as the search's feasibility filter (thesis section 3.3).
//!
//! Finger `f` may take point `p` iff an IK solution within the joint limits puts its
//! fingertip on `r_p` ([`Finger::inverse_kinematics`](crate::Finger::inverse_kinematics)), and, when
//! [`FilterOptions::approach`] is set, that solution's approach direction `a` (last moving
//! joint to fingertip) is within the given angle of the inward normal:
//! `a . (-n_p) >= cos(angle)`. The answers are cached per finger and point: the search asks
//! the same question many times, from several threads.

use std::sync::atomic::{AtomicU8, Ordering};

use fcgrasp_geometry::math::{self, Vec3};
use fcgrasp_geometry::FeasibilityFilter;
use fcgrasp_geometry::PointSet;

use crate::error::{KinematicsErrorKind, Result};
use crate::hand::Hand;
use crate::ik::{nearest, IkOptions};
use crate::transform::Pose;

const UNKNOWN: u8 = 0;
const YES: u8 = 1;
const NO: u8 = 2;

/// Options of a [`HandFilter`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FilterOptions {
    /// The IK solvers' options.
    pub ik: IkOptions,
    /// When `Some(angle)` (radians), also require the fingertip to push into the surface:
    /// the approach direction within `angle` of `-n`. Off (`None`) by default, as in the
    /// thesis, which checks reachability only.
    pub approach: Option<f64>,
}

/// A hand and a point set: which finger can reach which point.
#[derive(Debug)]
pub struct HandFilter {
    hand: Hand,
    /// Positions in the palm frame.
    targets: Vec<Vec3>,
    /// Inward normals `-n` in the palm frame.
    inward: Vec<Vec3>,
    options: FilterOptions,
    cache: Vec<AtomicU8>,
}

impl HandFilter {
    /// The filter for `hand` on `points` (positions and normals in the object frame, in the
    /// hand's units).
    pub fn new(hand: Hand, points: &PointSet, options: FilterOptions) -> Result<HandFilter> {
        HandFilter::from_points(hand, points.positions(), points.normals(), options)
    }

    /// The filter from raw positions and outward unit normals (object frame).
    pub fn from_points(
        hand: Hand,
        positions: &[Vec3],
        normals: &[Vec3],
        options: FilterOptions,
    ) -> Result<HandFilter> {
        if positions.len() != normals.len() {
            return Err(KinematicsErrorKind::InvalidParameter {
                name: "normals",
                message: format!(
                    "{} normals for {} positions",
                    normals.len(),
                    positions.len()
                ),
            }
            .into());
        }
        if let Some(a) = options.approach {
            if !(a.is_finite() && a >= 0.0) {
                return Err(KinematicsErrorKind::InvalidParameter {
                    name: "approach",
                    message: format!("{a} is not a non-negative angle"),
                }
                .into());
            }
        }
        let to_palm: Pose = hand.palm().inverse();
        let targets = positions.iter().map(|&p| to_palm.apply(p)).collect();
        let inward = normals
            .iter()
            .map(|&n| math::scale(to_palm.apply_vector(n), -1.0))
            .collect();
        let cache = (0..positions.len() * hand.fingers().len())
            .map(|_| AtomicU8::new(UNKNOWN))
            .collect();
        Ok(HandFilter {
            hand,
            targets,
            inward,
            options,
            cache,
        })
    }

    /// The hand.
    pub fn hand(&self) -> &Hand {
        &self.hand
    }

    /// The options.
    pub fn options(&self) -> &FilterOptions {
        &self.options
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    /// True when the point set is empty.
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// The IK solutions finger `f` may use for point `p` (within limits and, if set, the
    /// approach cone); empty when the indices are out of range.
    pub fn solutions(&self, f: usize, p: usize) -> Vec<Vec<f64>> {
        let (Ok(finger), Some(&target), Some(&inward)) =
            (self.hand.finger(f), self.targets.get(p), self.inward.get(p))
        else {
            return Vec::new();
        };
        let mut all = finger.inverse_kinematics(target, &self.options.ik);
        if let Some(angle) = self.options.approach {
            let cos = angle.cos();
            all.retain(
                |q| matches!(finger.approach(q), Ok(Some(a)) if math::dot(a, inward) >= cos),
            );
        }
        all
    }

    fn decide(&self, f: usize, p: usize) -> bool {
        match (
            self.options.approach,
            self.hand.finger(f),
            self.targets.get(p),
        ) {
            (None, Ok(finger), Some(&target)) => finger.reaches(target, &self.options.ik),
            _ => !self.solutions(f, p).is_empty(),
        }
    }

    /// The cache index of finger `f` and point `p`, when both are in range.
    fn slot(&self, f: usize, p: usize) -> Option<usize> {
        (f < self.hand.fingers().len() && p < self.len()).then(|| f * self.len() + p)
    }

    /// The cached answer for finger `f` and point `p`, or `None` when not yet computed (or
    /// out of range).
    pub fn cached(&self, f: usize, p: usize) -> Option<bool> {
        let slot = self.cache.get(self.slot(f, p)?)?;
        match slot.load(Ordering::Relaxed) {
            YES => Some(true),
            NO => Some(false),
            _ => None,
        }
    }

    /// Computes every answer now (so later calls are lookups).
    pub fn precompute(&self) {
        for f in 0..self.hand.fingers().len() {
            for p in 0..self.len() {
                self.allows(f, p);
            }
        }
    }

    /// How many points each finger can take (computes what is not cached).
    pub fn reachable_counts(&self) -> Vec<usize> {
        (0..self.hand.fingers().len())
            .map(|f| (0..self.len()).filter(|&p| self.allows(f, p)).count())
            .collect()
    }

    /// The joint angles of a grasp: finger `f` at point `grasp[f]`, for `f` in
    /// `0..grasp.len()`; one vector per finger of its actuated angles in chain order (the
    /// allowed solution nearest the finger's rest configuration).
    ///
    /// Errors: more contacts than fingers, a point out of range, or a finger that cannot
    /// take its point ([`KinematicsErrorKind::Unreachable`]).
    pub fn joint_angles(&self, grasp: &[usize]) -> Result<Vec<Vec<f64>>> {
        let fingers = self.hand.fingers().len();
        if grasp.len() > fingers {
            return Err(KinematicsErrorKind::FingerOutOfRange {
                finger: grasp.len() - 1,
                fingers,
            }
            .into());
        }
        grasp
            .iter()
            .enumerate()
            .map(|(f, &p)| {
                if p >= self.len() {
                    return Err(KinematicsErrorKind::PointOutOfRange {
                        point: p,
                        points: self.len(),
                    }
                    .into());
                }
                let finger = self.hand.finger(f)?;
                nearest(self.solutions(f, p), finger.rest()).ok_or_else(|| {
                    KinematicsErrorKind::Unreachable {
                        finger: f,
                        name: finger.name().to_owned(),
                        point: self
                            .hand
                            .palm()
                            .apply(self.targets.get(p).copied().unwrap_or_default()),
                    }
                    .into()
                })
            })
            .collect()
    }
}

impl FeasibilityFilter for HandFilter {
    fn allows(&self, finger: usize, point: usize) -> bool {
        let Some(slot) = self.slot(finger, point).and_then(|i| self.cache.get(i)) else {
            return false;
        };
        match slot.load(Ordering::Relaxed) {
            YES => true,
            NO => false,
            _ => {
                let yes = self.decide(finger, point);
                slot.store(if yes { YES } else { NO }, Ordering::Relaxed);
                yes
            }
        }
    }
}
