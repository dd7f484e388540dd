//! The object as a solid for collision queries, in the object frame.
//!
//! - A **closed mesh** (every edge on exactly two faces): its triangles, oriented outward,
//!   with a point-in-solid test (parry's pseudo-normals), so a link wholly inside the object
//!   is found as well as one crossing its surface.
//! - An **open mesh**: its triangles as a surface only. A link crossing the surface is
//!   found; one wholly inside is not (an open mesh has no inside).
//! - **Points** (a cloud without faces): the union of balls of radius
//!   [`Solid::ball_radius`] about the points, `ball_radius = BALL_SPACING_FACTOR` times the
//!   median distance from a point to its nearest other point, so that neighbouring balls
//!   overlap and the union has no holes on an evenly sampled surface. The proxy is thicker
//!   than the surface by the radius, which the clearance then includes; it has no inside.

use fcgrasp_geometry::math::{self, Vec3};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use parry3d_f64::math::{Pose as PPose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::{Shape, SharedShape, TriMesh, TriMeshFlags};

use crate::error::{KinematicsErrorKind, Result};

/// The balls of a point cloud's proxy have this many times the median nearest-neighbour
/// distance as radius (see the module docs).
pub const BALL_SPACING_FACTOR: f64 = 1.0;

/// What a [`Solid`] is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolidKind {
    /// A closed, outward-oriented triangle mesh with an inside.
    ClosedMesh,
    /// An open triangle mesh: a surface without inside.
    OpenMesh,
    /// Balls of this radius about the points.
    Balls {
        /// The balls' radius.
        radius: f64,
    },
}

pub(crate) fn v(p: Vec3) -> Vector {
    Vector::new(p[0], p[1], p[2])
}

/// The object for collision queries (object frame).
pub struct Solid {
    kind: SolidKind,
    shape: SharedShape,
    /// The ball centres, for point queries on a cloud.
    centres: Option<(Vec<Vec3>, ImmutableKdTree<f64, 3>)>,
}

impl std::fmt::Debug for Solid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solid").field("kind", &self.kind).finish()
    }
}

fn invalid(message: impl Into<String>) -> crate::error::KinematicsError {
    KinematicsErrorKind::InvalidParameter {
        name: "object",
        message: message.into(),
    }
    .into()
}

impl Solid {
    /// A mesh's solid: `positions` in the object frame, triangles as vertex indices.
    /// `closed` says the mesh is closed (as [`fcgrasp_geometry::Mesh::is_closed`] decides);
    /// a closed mesh wound inward (negative signed volume) is turned outward.
    pub fn from_mesh(positions: &[Vec3], triangles: &[[u32; 3]], closed: bool) -> Result<Solid> {
        if triangles.is_empty() {
            return Err(invalid("the mesh has no faces"));
        }
        if let Some(i) = positions.iter().position(|&p| !math::is_finite(p)) {
            return Err(invalid(format!("vertex {i} is not finite")));
        }
        let n = positions.len();
        if let Some(t) = triangles
            .iter()
            .find(|t| t.iter().any(|&i| i as usize >= n))
        {
            return Err(invalid(format!(
                "the face {t:?} names a vertex out of range"
            )));
        }
        let mut tris = triangles.to_vec();
        if closed {
            let volume: f64 = tris
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| positions[i as usize]);
                    math::dot(a, math::cross(b, c))
                })
                .sum();
            if volume < 0.0 {
                for t in &mut tris {
                    t.swap(1, 2);
                }
            }
        }
        let flags = if closed {
            TriMeshFlags::ORIENTED
        } else {
            TriMeshFlags::empty()
        };
        let mesh = TriMesh::with_flags(positions.iter().map(|&p| v(p)).collect(), tris, flags)
            .map_err(|e| invalid(format!("the mesh cannot be used for collisions: {e:?}")))?;
        Ok(Solid {
            kind: if closed {
                SolidKind::ClosedMesh
            } else {
                SolidKind::OpenMesh
            },
            shape: SharedShape::new(mesh),
            centres: None,
        })
    }

    /// A point cloud's proxy: balls of `radius` about `positions` (object frame). With
    /// `radius = None`, [`Solid::spacing_radius`] of the points.
    pub fn from_points(positions: &[Vec3], radius: Option<f64>) -> Result<Solid> {
        if positions.is_empty() {
            return Err(invalid("there are no points"));
        }
        if let Some(i) = positions.iter().position(|&p| !math::is_finite(p)) {
            return Err(invalid(format!("point {i} is not finite")));
        }
        let radius = match radius {
            Some(r) => r,
            None => Solid::spacing_radius(positions),
        };
        if !(radius.is_finite() && radius > 0.0) {
            return Err(invalid(format!(
                "the balls' radius {radius} is not a positive length (are all points coincident?)"
            )));
        }
        let ball = SharedShape::ball(radius);
        let parts = positions
            .iter()
            .map(|&p| (PPose::from_translation(v(p)), ball.clone()))
            .collect();
        let tree = ImmutableKdTree::new_from_slice(positions);
        Ok(Solid {
            kind: SolidKind::Balls { radius },
            shape: SharedShape::compound(parts),
            centres: Some((positions.to_vec(), tree)),
        })
    }

    /// [`BALL_SPACING_FACTOR`] times the median distance from a point to its nearest other
    /// point (0 for fewer than two distinct points).
    pub fn spacing_radius(positions: &[Vec3]) -> f64 {
        if positions.len() < 2 {
            return 0.0;
        }
        let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(positions);
        let mut nearest: Vec<f64> = positions
            .iter()
            .filter_map(|p| {
                tree.nearest_n::<SquaredEuclidean>(p, std::num::NonZero::new(8)?)
                    .into_iter()
                    .map(|n| n.distance.sqrt())
                    .find(|&d| d > 0.0)
            })
            .collect();
        if nearest.is_empty() {
            return 0.0;
        }
        nearest.sort_by(f64::total_cmp);
        BALL_SPACING_FACTOR * nearest[nearest.len() / 2]
    }

    /// What the solid is made of.
    pub fn kind(&self) -> SolidKind {
        self.kind
    }

    /// True when `x` lies inside (closed meshes only; always false otherwise).
    pub fn contains(&self, x: Vec3) -> bool {
        self.kind == SolidKind::ClosedMesh && self.shape.contains_local_point(v(x))
    }

    /// The distance from `x` to the object's surface: to the mesh's triangles, or to the
    /// nearest point of a cloud.
    pub fn surface_distance(&self, x: Vec3) -> f64 {
        match &self.centres {
            Some((_, tree)) => tree.nearest_one::<SquaredEuclidean>(&x).distance.sqrt(),
            None => {
                let p = self.shape.project_local_point(v(x), false).point;
                (p - v(x)).length()
            }
        }
    }

    /// True when the shape at `pose` (object frame), already grown by the clearance, does
    /// not meet the object's surface and does not lie inside it.
    pub(crate) fn misses(&self, pose: &PPose, shape: &dyn Shape) -> bool {
        let hit = query::intersection_test(&PPose::IDENTITY, &*self.shape, pose, shape)
            .map_or(true, |i| i.intersecting);
        !hit && !self.inside(pose, shape)
    }

    /// For a shape apart from the surface: true when it lies inside (closed meshes only).
    fn inside(&self, pose: &PPose, shape: &dyn Shape) -> bool {
        if self.kind != SolidKind::ClosedMesh {
            return false;
        }
        // Apart from the surface, the shape is wholly inside or wholly outside: any of its
        // points tells.
        let local = shape.compute_local_aabb().center();
        let inner = shape.project_local_point(local, true).point;
        self.shape.contains_local_point(pose.transform_point(inner))
    }

    /// True when the shape at `pose` (object frame) keeps at least `clearance` from the
    /// object and does not lie inside it. A distance of 0 (touching or overlapping) is a
    /// collision even for a clearance of 0.
    pub(crate) fn keeps_clear(&self, pose: &PPose, shape: &dyn Shape, clearance: f64) -> bool {
        let Ok(d) = query::distance(&PPose::IDENTITY, &*self.shape, pose, shape) else {
            return false;
        };
        if !(d.distance > 0.0 && d.distance >= clearance) {
            return false;
        }
        !self.inside(pose, shape)
    }
}
