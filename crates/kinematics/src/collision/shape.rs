//! Link and palm geometry: shapes in a link's frame, independent of the collision library.
//!
//! A finger's links are numbered by the frames of [`Finger::frames`](crate::Finger::frames):
//! link 0 is rigid with the base frame `B`, link `k + 1` with the frame after joint `k`
//! (URDF: joint `k`'s child link). A [`Collider`] is a [`Geometry`] placed in its link's
//! frame by `pose` (`x_link = R x_shape + t`).

use fcgrasp_geometry::math::{self, Vec3};

use crate::transform::Pose;

/// A collision shape in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A ball of `radius` about the origin.
    Sphere {
        /// Its radius.
        radius: f64,
    },
    /// A box centred on the origin with these edge lengths along x, y, z (URDF's `size`).
    Box {
        /// Edge lengths.
        size: Vec3,
    },
    /// A cylinder along z, centred on the origin (URDF's convention).
    Cylinder {
        /// Its radius.
        radius: f64,
        /// Its length along z.
        length: f64,
    },
    /// A capsule along z, centred on the origin: a cylinder of `length` with hemispherical
    /// ends of `radius` (URDF's `capsule` extension; total length `length + 2 radius`).
    Capsule {
        /// Its radius.
        radius: f64,
        /// The length of its axis segment.
        length: f64,
    },
    /// A capsule around the segment `a`-`b`: a hand file's link.
    Segment {
        /// One end of the axis.
        a: Vec3,
        /// The other end.
        b: Vec3,
        /// Its radius.
        radius: f64,
    },
    /// A mesh, used as the convex hull of its vertices (URDF `<mesh>`, scaled).
    Hull {
        /// Its vertices.
        vertices: Vec<Vec3>,
    },
}

impl Geometry {
    /// True when every size is finite and positive (a segment's ends finite, its radius
    /// non-negative; a hull with at least four vertices).
    pub fn is_valid(&self) -> bool {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        match self {
            Geometry::Sphere { radius } => pos(*radius),
            Geometry::Box { size } => size.iter().all(|&x| pos(x)),
            Geometry::Cylinder { radius, length } => pos(*radius) && pos(*length),
            Geometry::Capsule { radius, length } => {
                pos(*radius) && length.is_finite() && *length >= 0.0
            }
            Geometry::Segment { a, b, radius } => {
                math::is_finite(*a) && math::is_finite(*b) && radius.is_finite() && *radius >= 0.0
            }
            Geometry::Hull { vertices } => {
                vertices.len() >= 4 && vertices.iter().all(|&v| math::is_finite(v))
            }
        }
    }

    /// The same shape with every length multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Geometry {
        let s = |x: f64| x * factor;
        match self {
            Geometry::Sphere { radius } => Geometry::Sphere { radius: s(*radius) },
            Geometry::Box { size } => Geometry::Box {
                size: math::scale(*size, factor),
            },
            Geometry::Cylinder { radius, length } => Geometry::Cylinder {
                radius: s(*radius),
                length: s(*length),
            },
            Geometry::Capsule { radius, length } => Geometry::Capsule {
                radius: s(*radius),
                length: s(*length),
            },
            Geometry::Segment { a, b, radius } => Geometry::Segment {
                a: math::scale(*a, factor),
                b: math::scale(*b, factor),
                radius: s(*radius),
            },
            Geometry::Hull { vertices } => Geometry::Hull {
                vertices: vertices.iter().map(|&v| math::scale(v, factor)).collect(),
            },
        }
    }
}

/// A shape fixed to a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Collider {
    /// The link: 0 for the base frame, `k + 1` for the frame after joint `k`; for the
    /// palm, always 0 (the palm frame).
    pub link: usize,
    /// The shape's frame in the link's frame.
    pub pose: Pose,
    /// The shape.
    pub geometry: Geometry,
}

impl Collider {
    /// The same collider with every length multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Collider {
        Collider {
            link: self.link,
            pose: self.pose.scaled(factor),
            geometry: self.geometry.scaled(factor),
        }
    }
}

/// A finger's body: its links' shapes and its fingertip.
///
/// The fingertip is a ball of [`tip_radius`](Self::tip_radius) about the fingertip point,
/// which is therefore placed at `contact + tip_radius * n`: the ball touches the object at
/// the contact. The *contact patch*, exempt from the clearance, is that ball, the colliders
/// of the fingertip's own link when [`tip_link_is_patch`](Self::tip_link_is_patch) (URDF,
/// whose fingertip link is the tip's shape), and the last `tip_radius + clearance` of every
/// [`Geometry::Segment`] that ends at the fingertip point (a hand file's distal link).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FingerBody {
    /// The shapes, on any of the finger's links.
    pub colliders: Vec<Collider>,
    /// The fingertip ball's radius (0: a point fingertip).
    pub tip_radius: f64,
    /// True when the colliders of the fingertip point's link are the fingertip itself.
    pub tip_link_is_patch: bool,
}

impl FingerBody {
    /// True when the finger has no shape at all (nothing to check).
    pub fn is_empty(&self) -> bool {
        self.colliders.is_empty() && self.tip_radius == 0.0
    }

    /// The same body with every length multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> FingerBody {
        FingerBody {
            colliders: self.colliders.iter().map(|c| c.scaled(factor)).collect(),
            tip_radius: self.tip_radius * factor,
            tip_link_is_patch: self.tip_link_is_patch,
        }
    }
}

impl FingerBody {
    /// A finger drawn as capsules along its chain: link 0 from the base origin to the
    /// first joint's origin, link `k + 1` from joint `k`'s origin to the next joint's origin
    /// or, for the last, to the fingertip point. `radius(link)` gives each capsule's radius
    /// (0: a segment); links of zero length get no shape.
    pub fn chain(
        finger: &crate::Finger,
        radius: impl Fn(usize) -> f64,
        tip_radius: f64,
    ) -> FingerBody {
        let joints = finger.joints();
        let colliders = (0..=joints.len())
            .filter_map(|link| {
                let end = match joints.get(link) {
                    Some(j) => j.origin().translation,
                    None => finger.tip(),
                };
                (math::norm(end) > 0.0).then(|| Collider {
                    link,
                    pose: Pose::IDENTITY,
                    geometry: Geometry::Segment {
                        a: [0.0; 3],
                        b: end,
                        radius: radius(link),
                    },
                })
            })
            .collect();
        FingerBody {
            colliders,
            tip_radius,
            tip_link_is_patch: false,
        }
    }
}
