//! The hand as the search's feasibility filter (thesis section 3.3), collision-aware.
//!
//! Finger `f` may take point `p` iff an IK solution within the joint limits puts its
//! fingertip point on `c = r_p + r n_p` (`r` the fingertip radius, 0 for a point tip;
//! [`Finger::inverse_kinematics`](crate::Finger::inverse_kinematics)), and
//!
//! - when [`FilterOptions::approach`] is set, that solution's approach direction `a` (last
//!   moving joint to fingertip) is within the given angle of the inward normal:
//!   `a . (-n_p) >= cos(angle)`;
//! - when [`FilterOptions::collision`] is set (the default), the solution is collision-free
//!   ([`crate::collision`]): the fingertip touches without sinking in, the links keep the
//!   clearance from the object and miss the palm, and the palm itself keeps the clearance.
//!
//! Among the solutions the filter takes the feasible one nearest the finger's rest
//! configuration, and reports it ([`HandFilter::joint_angles`]). Finger-finger collisions
//! are checked between those chosen configurations, pairwise, as the whole-grasp filter.
//! The answers are cached per finger and point (and per pair for the grasp filter): the
//! search asks the same question many times, from several threads.

use std::sync::atomic::{AtomicU64, AtomicU8, Ordering};
use std::sync::{Arc, OnceLock};

use fcgrasp_geometry::math::{self, Vec3};
use fcgrasp_geometry::PointSet;
use fcgrasp_geometry::{FeasibilityFilter, GraspFilter};

use crate::collision::{self, CollisionOptions, Part, Placed, Solid};
use crate::error::{KinematicsErrorKind, Result};
use crate::hand::Hand;
use crate::ik::{nearest, IkOptions};
use crate::transform::Pose;

const UNKNOWN: u8 = 0;
const YES: u8 = 1;
const NO: u8 = 2;

/// Options of a [`HandFilter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterOptions {
    /// The IK solvers' options.
    pub ik: IkOptions,
    /// When `Some(angle)` (radians), also require the fingertip to push into the surface:
    /// the approach direction within `angle` of `-n`. Off (`None`) by default, as in the
    /// thesis, which checks reachability only.
    pub approach: Option<f64>,
    /// Collision checks ([`crate::collision`]); on by default. `None` is the thesis's
    /// filter: the fingertip point reaches the contact, nothing else is checked.
    pub collision: Option<CollisionOptions>,
}

impl Default for FilterOptions {
    fn default() -> Self {
        FilterOptions {
            ik: IkOptions::default(),
            approach: None,
            collision: Some(CollisionOptions::default()),
        }
    }
}

/// A finger's shapes, ready to place.
struct Body {
    /// Checked against the object: distal segments cut back by the contact patch.
    object: Vec<Part>,
    /// Checked against the palm and the other fingers: the whole finger.
    full: Vec<Part>,
    tip_radius: f64,
}

/// The configuration the filter chose for a finger and point, and its shapes.
struct Choice {
    q: Vec<f64>,
    placed: Vec<Placed>,
}

/// Collision state of a filter.
struct Collisions {
    solid: Arc<Solid>,
    clearance: f64,
    fingers: bool,
    bodies: Vec<Body>,
    palm: Vec<Placed>,
    palm_clear: bool,
    chosen: Vec<OnceLock<Option<Choice>>>,
    /// Direct-mapped cache of pair answers: `(key << 1 | answer) + 1`, 0 when empty.
    pairs: Vec<AtomicU64>,
}

/// Slots of the pair cache.
const PAIR_SLOTS: usize = 1 << 16;

/// A hand and a point set: which finger can reach which point.
pub struct HandFilter {
    hand: Hand,
    /// Positions in the palm frame.
    targets: Vec<Vec3>,
    /// Inward normals `-n` in the palm frame.
    inward: Vec<Vec3>,
    options: FilterOptions,
    cache: Vec<AtomicU8>,
    collisions: Option<Collisions>,
}

impl std::fmt::Debug for HandFilter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HandFilter")
            .field("hand", &self.hand.name())
            .field("points", &self.targets.len())
            .field("options", &self.options)
            .finish()
    }
}

impl HandFilter {
    /// The filter for `hand` on `points` (positions and normals in the object frame, in the
    /// hand's units). With collisions on, the object is the union of balls about the points
    /// ([`Solid::from_points`]); [`HandFilter::with_solid`] takes a mesh.
    pub fn new(hand: Hand, points: &PointSet, options: FilterOptions) -> Result<HandFilter> {
        HandFilter::from_points(hand, points.positions(), points.normals(), options)
    }

    /// The filter with `solid` as the object for collision checks (object frame).
    pub fn with_solid(
        hand: Hand,
        points: &PointSet,
        solid: Arc<Solid>,
        options: FilterOptions,
    ) -> Result<HandFilter> {
        HandFilter::build(
            hand,
            points.positions(),
            points.normals(),
            Some(solid),
            options,
        )
    }

    /// The filter from raw positions and outward unit normals (object frame).
    pub fn from_points(
        hand: Hand,
        positions: &[Vec3],
        normals: &[Vec3],
        options: FilterOptions,
    ) -> Result<HandFilter> {
        HandFilter::build(hand, positions, normals, None, options)
    }

    fn build(
        hand: Hand,
        positions: &[Vec3],
        normals: &[Vec3],
        solid: Option<Arc<Solid>>,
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
        let slots = positions.len() * hand.fingers().len();
        let cache = (0..slots).map(|_| AtomicU8::new(UNKNOWN)).collect();
        let collisions = match options.collision {
            None => None,
            Some(c) => Some(Collisions::new(&hand, positions, solid, c, slots)?),
        };
        Ok(HandFilter {
            hand,
            targets,
            inward,
            options,
            cache,
            collisions,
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

    /// The fingertip radius of finger `f` when collisions are checked (the IK target is
    /// then `r_p + radius n_p`), else 0.
    fn tip_radius(&self, f: usize) -> f64 {
        self.collisions
            .as_ref()
            .and_then(|c| c.bodies.get(f))
            .map_or(0.0, |b| b.tip_radius)
    }

    /// Finger `f`'s IK target for point `p`, palm frame: the fingertip ball's centre.
    fn target(&self, f: usize, p: usize) -> Option<Vec3> {
        let (&t, &inward) = (self.targets.get(p)?, self.inward.get(p)?);
        Some(math::sub(t, math::scale(inward, self.tip_radius(f))))
    }

    /// The IK solutions finger `f` may use for point `p` (within limits and, if set, the
    /// approach cone; collisions are not checked here), nearest the rest configuration
    /// first; empty when the indices are out of range.
    pub fn solutions(&self, f: usize, p: usize) -> Vec<Vec<f64>> {
        let (Ok(finger), Some(target), Some(&inward)) =
            (self.hand.finger(f), self.target(f, p), self.inward.get(p))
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
        let rest = finger.rest();
        let distance =
            |q: &Vec<f64>| -> f64 { q.iter().zip(rest).map(|(a, b)| (a - b) * (a - b)).sum() };
        all.sort_by(|a, b| distance(a).total_cmp(&distance(b)));
        all
    }

    /// The configuration chosen for finger `f` at point `p` when collisions are checked:
    /// the feasible solution nearest rest, with its shapes (object frame); computed once.
    fn choice(&self, f: usize, p: usize) -> Option<&Choice> {
        let c = self.collisions.as_ref()?;
        let slot = c.chosen.get(self.slot(f, p)?)?;
        slot.get_or_init(|| self.choose(c, f, p)).as_ref()
    }

    fn choose(&self, c: &Collisions, f: usize, p: usize) -> Option<Choice> {
        if !c.palm_clear {
            return None;
        }
        let (finger, body, target) = (
            self.hand.finger(f).ok()?,
            c.bodies.get(f)?,
            self.target(f, p)?,
        );
        let palm = self.hand.palm();
        let centre = palm.apply(target);
        if !collision::tip_touches(&c.solid, centre, body.tip_radius) {
            return None;
        }
        // The cheap "no": a numeric solver's reachability test stops at its first solution,
        // where all the solutions are wanted below.
        if self.options.approach.is_none() && !finger.reaches(target, &self.options.ik) {
            return None;
        }
        for q in self.solutions(f, p) {
            let Ok(frames) = finger.frames(&q) else {
                continue;
            };
            let links: Vec<Pose> = std::iter::once(frames.base)
                .chain(frames.joints)
                .map(|t| palm.compose(&t))
                .collect();
            // The cheap palm check first, then the object.
            let mut placed = collision::place(&body.full, &links);
            if !collision::clear_of_palm(&placed, &c.palm) {
                continue;
            }
            let cut = collision::place(&body.object, &links);
            if !collision::clear_of_object(&cut, &c.solid, c.clearance) {
                continue;
            }
            if body.tip_radius > 0.0 {
                placed.push(collision::ball(centre, body.tip_radius));
            }
            return Some(Choice { q, placed });
        }
        None
    }

    fn decide(&self, f: usize, p: usize) -> bool {
        if self.collisions.is_some() {
            return self.choice(f, p).is_some();
        }
        match (
            self.options.approach,
            self.hand.finger(f),
            self.target(f, p),
        ) {
            (None, Ok(finger), Some(target)) => finger.reaches(target, &self.options.ik),
            _ => !self.solutions(f, p).is_empty(),
        }
    }

    /// The clearance kept from the object, when collisions are checked.
    pub fn clearance(&self) -> Option<f64> {
        self.collisions.as_ref().map(|c| c.clearance)
    }

    /// False when collisions are checked and the palm itself does not keep the clearance
    /// from the object: then no finger may take any point.
    pub fn palm_is_clear(&self) -> bool {
        self.collisions.as_ref().is_none_or(|c| c.palm_clear)
    }

    /// The positions of each finger's joint origins from base to fingertip point (the
    /// fingertip ball's centre), object frame, for the grasp's chosen configurations
    /// ([`joint_angles`](Self::joint_angles)).
    pub fn link_points(&self, grasp: &[usize]) -> Result<Vec<Vec<Vec3>>> {
        let angles = self.joint_angles(grasp)?;
        let palm = self.hand.palm();
        angles
            .iter()
            .enumerate()
            .map(|(f, q)| {
                let frames = self.hand.finger(f)?.frames(q)?;
                let mut line = vec![palm.apply(frames.base.translation)];
                line.extend(frames.joints.iter().map(|j| palm.apply(j.translation)));
                line.push(palm.apply(frames.tip));
                Ok(line)
            })
            .collect()
    }

    /// True when fingers `f` and `g`, at points `p` and `q` in their chosen
    /// configurations, do not touch. True when collisions are not checked.
    pub fn fingers_apart(&self, f: usize, p: usize, g: usize, q: usize) -> bool {
        let Some(c) = self.collisions.as_ref() else {
            return true;
        };
        let (Some(a), Some(b)) = (self.slot(f, p), self.slot(g, q)) else {
            return false;
        };
        let (lo, hi) = (a.min(b), a.max(b));
        let total = c.chosen.len() as u64;
        let key = (lo as u64)
            .checked_mul(total)
            .and_then(|k| k.checked_add(hi as u64));
        let cell = key.filter(|&k| k < (1 << 62)).map(|k| {
            (
                k,
                &c.pairs[(k.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 48) as usize % PAIR_SLOTS],
            )
        });
        if let Some((k, cell)) = cell {
            let v = cell.load(Ordering::Relaxed);
            if v != 0 && (v - 1) >> 1 == k {
                return (v - 1) & 1 == 1;
            }
        }
        let answer = match (self.choice(f, p), self.choice(g, q)) {
            (Some(x), Some(y)) => collision::apart(&x.placed, &y.placed),
            _ => false,
        };
        if let Some((k, cell)) = cell {
            cell.store(((k << 1) | u64::from(answer)) + 1, Ordering::Relaxed);
        }
        answer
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
                let chosen = match &self.collisions {
                    Some(_) => self.choice(f, p).map(|c| c.q.clone()),
                    None => nearest(self.solutions(f, p), finger.rest()),
                };
                chosen.ok_or_else(|| {
                    KinematicsErrorKind::Unreachable {
                        finger: f,
                        name: finger.name().to_owned(),
                        point: self
                            .hand
                            .palm()
                            .apply(self.target(f, p).unwrap_or_default()),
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

    fn grasp_filter(&self) -> Option<&dyn GraspFilter> {
        let c = self.collisions.as_ref()?;
        (c.fingers && self.hand.fingers().len() > 1).then_some(self as &dyn GraspFilter)
    }
}

impl GraspFilter for HandFilter {
    /// Every pair of fingers apart ([`HandFilter::fingers_apart`]).
    fn allows_grasp(&self, grasp: &[usize]) -> bool {
        (0..grasp.len())
            .all(|f| (f + 1..grasp.len()).all(|g| self.fingers_apart(f, grasp[f], g, grasp[g])))
    }
}

impl Collisions {
    fn new(
        hand: &Hand,
        positions: &[Vec3],
        solid: Option<Arc<Solid>>,
        options: CollisionOptions,
        slots: usize,
    ) -> Result<Collisions> {
        let clearance = options
            .clearance
            .unwrap_or_else(|| collision::default_clearance(hand.units()));
        if !(clearance.is_finite() && clearance >= 0.0) {
            return Err(KinematicsErrorKind::InvalidParameter {
                name: "clearance",
                message: format!("{clearance} is not a non-negative length"),
            }
            .into());
        }
        let solid = match solid {
            Some(s) => s,
            None => Arc::new(Solid::from_points(positions, None)?),
        };
        // A cloud's balls thicken the surface by their radius: the contact patch grows by
        // as much, or the fingertip's own link would meet the ball of its contact point.
        let inflation = match solid.kind() {
            collision::SolidKind::Balls { radius } => radius,
            _ => 0.0,
        };
        let bodies = hand
            .fingers()
            .iter()
            .map(|f| {
                let b = f.body();
                let with = Some((f, b.tip_link_is_patch));
                Ok(Body {
                    object: collision::parts(
                        f.name(),
                        &b.colliders,
                        with,
                        b.tip_radius + clearance + inflation,
                        clearance,
                    )?,
                    full: collision::parts(f.name(), &b.colliders, Some((f, false)), 0.0, 0.0)?,
                    tip_radius: b.tip_radius,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let palm_parts = collision::parts("palm", hand.palm_body(), None, 0.0, clearance)?;
        let palm = collision::place(&palm_parts, &[*hand.palm()]);
        let palm_clear = collision::clear_of_object(&palm, &solid, clearance);
        Ok(Collisions {
            solid,
            clearance,
            fingers: options.fingers,
            bodies,
            palm,
            palm_clear,
            chosen: (0..slots).map(|_| OnceLock::new()).collect(),
            pairs: (0..PAIR_SLOTS).map(|_| AtomicU64::new(0)).collect(),
        })
    }
}
