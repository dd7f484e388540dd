//! Fingers placed in the object frame, and the checks of the feasibility filter: clearance
//! from the object, the fingertip's contact, the palm, and other fingers.

use fcgrasp_geometry::math::{self, Vec3};
use parry3d_f64::math::{Mat3 as PMat3, Pose as PPose, Rot3};
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;

use super::shape::{Collider, Geometry};
use super::solid::{v, Solid};
use crate::chain::{Finger, Motion};
use crate::error::{invalid_hand, Result};
use crate::transform::Pose;

/// A fingertip ball may sink into the object by at most this fraction of its radius (the
/// contact point lies on the surface, the ball's centre on its normal; faceting and vertex
/// normals move the surface by a little, concave regions by more).
pub const TIP_TOLERANCE: f64 = 0.1;

/// Converts a pose.
pub(crate) fn pose(p: &Pose) -> PPose {
    let m = &p.rotation;
    let cols = PMat3::from_cols(
        v([m[0][0], m[1][0], m[2][0]]),
        v([m[0][1], m[1][1], m[2][1]]),
        v([m[0][2], m[1][2], m[2][2]]),
    );
    PPose::from_parts(v(p.translation), Rot3::from_mat3(&cols).normalize())
}

/// The parry shape of a geometry and the pose that maps parry's frame of it into the
/// geometry's frame (parry's cylinder is along y, URDF's along z).
fn shape(g: &Geometry) -> Option<(SharedShape, Pose)> {
    let along_z = Pose::from_axis_angle([1.0, 0.0, 0.0], std::f64::consts::FRAC_PI_2);
    Some(match g {
        Geometry::Sphere { radius } => (SharedShape::ball(*radius), Pose::IDENTITY),
        Geometry::Box { size } => (
            SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
            Pose::IDENTITY,
        ),
        Geometry::Cylinder { radius, length } => {
            (SharedShape::cylinder(length / 2.0, *radius), along_z)
        }
        Geometry::Capsule { radius, length } => (
            SharedShape::capsule_z(length / 2.0, *radius),
            Pose::IDENTITY,
        ),
        Geometry::Segment { a, b, radius } => {
            (SharedShape::capsule(v(*a), v(*b), *radius), Pose::IDENTITY)
        }
        Geometry::Hull { vertices } => {
            let points: Vec<_> = vertices.iter().map(|&p| v(p)).collect();
            (SharedShape::convex_hull(&points)?, Pose::IDENTITY)
        }
    })
}

/// One shape of a finger or the palm, ready to be placed.
#[derive(Clone)]
pub(crate) struct Part {
    link: usize,
    local: Pose,
    shape: SharedShape,
    /// Part of the contact patch: exempt from the object clearance.
    patch: bool,
    /// Rigid with the palm or moved only by the first moving joint: exempt from the palm
    /// check, which it touches by construction.
    attached: bool,
    /// The shape grown by the clearance (round shapes by their radius, others with a round
    /// border): an intersection test then decides the clearance, cheaper than a distance.
    grown: Option<SharedShape>,
}

/// Builds the parts of colliders (all on links of `finger`, or of the palm when `finger` is
/// `None`), with distal segments cut back by `cut` from the fingertip point, and round
/// shapes also grown by `grow` (the clearance).
pub(crate) fn parts(
    owner: &str,
    colliders: &[Collider],
    finger: Option<(&Finger, bool)>,
    cut: f64,
    grow: f64,
) -> Result<Vec<Part>> {
    let (tip_link, first_moving, tip, tip_link_is_patch) = match finger {
        Some((f, tip_link_is_patch)) => {
            let first = f
                .joints()
                .iter()
                .position(|j| j.motion() != Motion::Fixed)
                .map_or(0, |k| k + 1);
            (f.joints().len(), first, f.tip(), tip_link_is_patch)
        }
        None => (usize::MAX, usize::MAX, [0.0; 3], false),
    };
    let near = |a: Vec3, b: Vec3| math::norm(math::sub(a, b)) <= 1e-9 * (1.0 + math::norm(b));
    let mut out = Vec::with_capacity(colliders.len());
    for c in colliders {
        if !c.geometry.is_valid() || !c.pose.is_finite() {
            return Err(invalid_hand(
                "collision",
                format!(
                    "{owner}: link {} has an invalid shape {:?}",
                    c.link, c.geometry
                ),
            ));
        }
        if finger.is_some() && c.link > tip_link {
            return Err(invalid_hand(
                "collision",
                format!("{owner}: link {} does not exist", c.link),
            ));
        }
        let mut geometry = c.geometry.clone();
        let on_tip = c.link == tip_link;
        if let (true, Geometry::Segment { a, b, .. }) = (on_tip, &mut geometry) {
            // A distal segment ending at the fingertip: its last `cut` is the patch.
            let tip_local = c.pose.inverse().apply(tip);
            let cut_back = |end: Vec3, other: Vec3| {
                let d = math::sub(other, end);
                let len = math::norm(d);
                if len <= cut {
                    other
                } else {
                    math::add(end, math::scale(d, cut / len))
                }
            };
            if near(*b, tip_local) {
                *b = cut_back(*b, *a);
            } else if near(*a, tip_local) {
                *a = cut_back(*a, *b);
            }
            if let Geometry::Segment { a, b, .. } = &geometry {
                if a == b {
                    continue;
                }
            }
        }
        let Some((shape, inner)) = shape(&geometry) else {
            return Err(invalid_hand(
                "collision",
                format!("{owner}: link {}: the mesh has no convex hull", c.link),
            ));
        };
        // Every shape grown by the clearance (a round border for boxes, cylinders and
        // hulls): the clearance is then an intersection test.
        let grown = match &geometry {
            Geometry::Sphere { radius } => Some(SharedShape::ball(radius + grow)),
            Geometry::Capsule { radius, length } => {
                Some(SharedShape::capsule_z(length / 2.0, radius + grow))
            }
            Geometry::Segment { a, b, radius } => {
                Some(SharedShape::capsule(v(*a), v(*b), radius + grow))
            }
            _ if grow == 0.0 => None,
            Geometry::Box { size } => Some(SharedShape::round_cuboid(
                size[0] / 2.0,
                size[1] / 2.0,
                size[2] / 2.0,
                grow,
            )),
            Geometry::Cylinder { radius, length } => {
                Some(SharedShape::round_cylinder(length / 2.0, *radius, grow))
            }
            Geometry::Hull { vertices } => {
                let points: Vec<_> = vertices.iter().map(|&p| v(p)).collect();
                SharedShape::round_convex_hull(&points, grow)
            }
        };
        out.push(Part {
            link: c.link,
            local: c.pose.compose(&inner),
            shape,
            patch: on_tip && tip_link_is_patch,
            attached: c.link <= first_moving,
            grown,
        });
    }
    Ok(out)
}

/// A part placed in the object frame, with a bounding ball.
#[derive(Clone)]
pub(crate) struct Placed {
    pose: PPose,
    shape: SharedShape,
    grown: Option<SharedShape>,
    patch: bool,
    attached: bool,
    centre: Vec3,
    bound: f64,
}

impl std::fmt::Debug for Placed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Placed")
            .field("centre", &self.centre)
            .field("bound", &self.bound)
            .finish()
    }
}

/// Places `parts` with link frames `links` (object frame).
pub(crate) fn place(parts: &[Part], links: &[Pose]) -> Vec<Placed> {
    parts
        .iter()
        .filter_map(|p| {
            let frame = links.get(p.link)?.compose(&p.local);
            let pose = pose(&frame);
            let aabb = p.shape.compute_local_aabb();
            let centre = pose.transform_point(aabb.center());
            Some(Placed {
                pose,
                shape: p.shape.clone(),
                grown: p.grown.clone(),
                patch: p.patch,
                attached: p.attached,
                centre: [centre.x, centre.y, centre.z],
                bound: aabb.half_extents().length(),
            })
        })
        .collect()
}

/// A ball part (a fingertip) at `centre`.
pub(crate) fn ball(centre: Vec3, radius: f64) -> Placed {
    Placed {
        pose: PPose::from_translation(v(centre)),
        shape: SharedShape::ball(radius),
        grown: None,
        patch: true,
        attached: false,
        centre,
        bound: radius,
    }
}

fn overlap(a: &Placed, b: &Placed) -> bool {
    if math::norm(math::sub(a.centre, b.centre)) > a.bound + b.bound {
        return false;
    }
    // An unsupported pair counts as a collision: never a false "free".
    query::intersection_test(&a.pose, &*a.shape, &b.pose, &*b.shape)
        .map_or(true, |i| i.intersecting)
}

/// True when every part outside the contact patch keeps `clearance` from the object.
pub(crate) fn clear_of_object(placed: &[Placed], solid: &Solid, clearance: f64) -> bool {
    placed.iter().filter(|p| !p.patch).all(|p| match &p.grown {
        Some(g) => solid.misses(&p.pose, &**g),
        None => solid.keeps_clear(&p.pose, &*p.shape, clearance),
    })
}

/// True when the fingertip ball about `centre` does not sink into the object by more than
/// [`TIP_TOLERANCE`] of its radius.
pub(crate) fn tip_touches(solid: &Solid, centre: Vec3, radius: f64) -> bool {
    radius == 0.0
        || (!solid.contains(centre)
            && solid.surface_distance(centre) >= radius * (1.0 - TIP_TOLERANCE))
}

/// True when no part of the finger that is not attached to the palm meets a palm part.
pub(crate) fn clear_of_palm(placed: &[Placed], palm: &[Placed]) -> bool {
    placed
        .iter()
        .filter(|p| !p.attached)
        .all(|p| palm.iter().all(|q| !overlap(p, q)))
}

/// True when no part of one finger meets a part of the other.
pub(crate) fn apart(a: &[Placed], b: &[Placed]) -> bool {
    a.iter().all(|p| b.iter().all(|q| !overlap(p, q)))
}

/// The radius of the largest ball about `point` inside the union of `colliders` (all in
/// one link's frame): the fingertip radius a URDF's fingertip shape implies. 0 when no
/// shape contains the point.
pub fn inscribed_radius<'a>(colliders: impl Iterator<Item = &'a Collider>, point: Vec3) -> f64 {
    colliders
        .filter_map(|c| {
            let (shape, inner) = shape(&c.geometry)?;
            let frame = pose(&c.pose.compose(&inner));
            let local = frame.inverse_transform_point(v(point));
            if !shape.contains_local_point(local) {
                return None;
            }
            if let Geometry::Sphere { radius } = c.geometry {
                // Analytic: the projection is undefined at the centre itself.
                return Some(radius - local.length());
            }
            let d = (shape.project_local_point(local, false).point - local).length();
            d.is_finite().then_some(d)
        })
        .fold(0.0, f64::max)
}
