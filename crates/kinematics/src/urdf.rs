//! Hands from URDF.
//!
//! The user names the fingertip links; finger `f` is the chain of joints from the palm link
//! (the URDF's root link unless [`UrdfOptions::palm_link`] names another) down to fingertip
//! link `f`, and its fingertip point is [`UrdfOptions::tip_offset`] in that link's frame.
//! The palm frame is the palm link's frame, and lengths are in metres (URDF's unit).
//!
//! Joints map one to one: `revolute` with its `<limit lower upper>`, `continuous` as an
//! unlimited revolute joint, `fixed`, and `<mimic joint multiplier offset>` on either
//! (the followed joint must be on the same finger's chain). `prismatic`, `floating`,
//! `planar` and `spherical` joints on a finger's chain are errors
//! ([`KinematicsErrorKind::UnsupportedJoint`]). An actuated joint on two fingers' chains
//! (a wrist) is an error too: pick a palm link below it.

use std::collections::HashMap;
use std::path::Path;

use fcgrasp_geometry::math::Vec3;
use urdf_rs::JointType;

use crate::chain::Finger;
use crate::collision::{self, Collider, FingerBody, Geometry};
use crate::error::{joint_err, KinematicsError, KinematicsErrorKind, Result};
use crate::hand::{read_hand_text, Hand, LengthUnit};
use crate::joint::{JointSpec, JointSpecKind, Limits};
use crate::transform::Pose;

/// How to cut fingers out of a URDF.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UrdfOptions {
    /// The fingertip links, one finger each, in finger order.
    pub fingertips: Vec<String>,
    /// The fingertip point in each fingertip link's frame (metres).
    pub tip_offset: Vec3,
    /// The palm link (default: the URDF's root link).
    pub palm_link: Option<String>,
    /// The fingertip radius (metres), replacing the one derived from the fingertip link's
    /// collision shapes.
    pub tip_radius: Option<f64>,
}

/// A URDF `<collision>` as a [`Collider`] on `link`; meshes are read relative to `dir`
/// (`package://NAME/` and `file://` prefixes dropped) and used as their convex hull.
fn collider(dir: &Path, link: usize, c: &urdf_rs::Collision) -> Result<Collider> {
    let pose = Pose::from_xyz_rpy(c.origin.xyz.0, c.origin.rpy.0);
    let geometry = match &c.geometry {
        urdf_rs::Geometry::Box { size } => Geometry::Box { size: size.0 },
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let rel = filename
                .strip_prefix("package://")
                .map(|r| r.split_once('/').map_or(r, |(_, rest)| rest))
                .or_else(|| filename.strip_prefix("file://"))
                .unwrap_or(filename);
            let path = dir.join(rel);
            let file = fcgrasp_geometry::io::read_mesh(&path).map_err(|e| {
                urdf_error(
                    &path,
                    format!("the collision mesh {filename:?} cannot be read: {e}"),
                )
            })?;
            let k = scale.as_ref().map_or([1.0; 3], |s| s.0);
            Geometry::Hull {
                vertices: file
                    .mesh
                    .positions
                    .iter()
                    .map(|p| [p[0] * k[0], p[1] * k[1], p[2] * k[2]])
                    .collect(),
            }
        }
    };
    Ok(Collider {
        link,
        pose,
        geometry,
    })
}

fn urdf_error(path: &Path, message: impl Into<String>) -> KinematicsError {
    KinematicsErrorKind::Urdf {
        path: path.to_owned(),
        message: message.into(),
    }
    .into()
}

fn type_name(t: &JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Fixed => "fixed",
        JointType::Floating => "floating",
        JointType::Planar => "planar",
        JointType::Spherical => "spherical",
    }
}

fn joint_spec(finger: &str, j: &urdf_rs::Joint) -> Result<JointSpec> {
    let axis = j.axis.xyz.0;
    let origin = Pose::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
    let limits = match j.joint_type {
        JointType::Revolute => Limits::new(j.limit.lower, j.limit.upper).ok_or_else(|| {
            joint_err(
                finger,
                &j.name,
                "limit",
                format!("[{}, {}] is not an interval", j.limit.lower, j.limit.upper),
            )
        })?,
        JointType::Continuous => Limits::UNLIMITED,
        JointType::Fixed => {
            return Ok(JointSpec {
                name: j.name.clone(),
                origin,
                kind: JointSpecKind::Fixed,
            })
        }
        ref other => {
            return Err(KinematicsErrorKind::UnsupportedJoint {
                joint: j.name.clone(),
                joint_type: type_name(other).to_owned(),
            }
            .into())
        }
    };
    let kind = match &j.mimic {
        None => JointSpecKind::Revolute { axis, limits },
        Some(m) => JointSpecKind::Mimic {
            axis,
            limits,
            joint: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        },
    };
    Ok(JointSpec {
        name: j.name.clone(),
        origin,
        kind,
    })
}

/// The deepest element nesting a URDF may have. URDF nests about four levels (`robot`,
/// `joint`, `origin`); the XML parser recurses per level, so deeper documents are refused
/// before parsing (200 000 nested elements, 1.4 MB, overflowed the stack).
pub const MAX_URDF_DEPTH: usize = 64;

/// The deepest element nesting of an XML document, read with `quick-xml`'s streaming
/// reader (which keeps no stack of its own): start tags open a level, end tags close one.
/// Returns as soon as `limit` is exceeded; malformed XML stops the count and is left to
/// the URDF parser to report.
fn xml_depth(text: &str, limit: usize) -> usize {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let (mut depth, mut max) = (0usize, 0usize);
    loop {
        match reader.read_event() {
            Ok(Event::Start(_)) => {
                depth += 1;
                max = max.max(depth);
                if max > limit {
                    return max;
                }
            }
            Ok(Event::End(_)) => depth = depth.saturating_sub(1),
            Ok(Event::Eof) | Err(_) => return max,
            Ok(_) => {}
        }
    }
}

fn parse(text: &str, path: &Path, options: &UrdfOptions) -> Result<Hand> {
    let dir = path.parent().unwrap_or(Path::new("."));
    if xml_depth(text, MAX_URDF_DEPTH) > MAX_URDF_DEPTH {
        return Err(urdf_error(
            path,
            format!("elements are nested more than {MAX_URDF_DEPTH} levels deep"),
        ));
    }
    let robot = urdf_rs::read_from_string(text).map_err(|e| urdf_error(path, e.to_string()))?;
    if options.fingertips.is_empty() {
        return Err(KinematicsErrorKind::InvalidOption {
            name: "fingertips",
            message: "a URDF hand needs the names of its fingertip links".into(),
        }
        .into());
    }
    let links: std::collections::HashSet<&str> =
        robot.links.iter().map(|l| l.name.as_str()).collect();
    let links_by_name: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    for j in &robot.joints {
        for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains(link.as_str()) {
                return Err(urdf_error(
                    path,
                    format!(
                        "joint `{}` names the {role} link `{link}`, which no <link> declares",
                        j.name
                    ),
                ));
            }
        }
        if parent_joint.insert(j.child.link.as_str(), j).is_some() {
            return Err(urdf_error(
                path,
                format!("link `{}` is the child of two joints", j.child.link),
            ));
        }
    }
    let has_link = |name: &str| links.contains(name);
    let palm = match &options.palm_link {
        Some(p) => {
            if !has_link(p) {
                return Err(KinematicsErrorKind::UnknownLink { link: p.clone() }.into());
            }
            p.clone()
        }
        None => {
            let roots: Vec<&str> = robot
                .links
                .iter()
                .map(|l| l.name.as_str())
                .filter(|n| !parent_joint.contains_key(n))
                .collect();
            match roots.as_slice() {
                [one] => (*one).to_owned(),
                [] => {
                    return Err(KinematicsErrorKind::NoUniqueRoot {
                        message: "every link has a parent joint".into(),
                    }
                    .into())
                }
                many => {
                    return Err(KinematicsErrorKind::NoUniqueRoot {
                        message: format!("links without a parent joint: {}", many.join(", ")),
                    }
                    .into())
                }
            }
        }
    };
    let mut fingers = Vec::with_capacity(options.fingertips.len());
    let mut owner: HashMap<String, String> = HashMap::new();
    for tip in &options.fingertips {
        if !has_link(tip) {
            return Err(KinematicsErrorKind::UnknownLink { link: tip.clone() }.into());
        }
        let mut chain = Vec::new();
        let mut link = tip.as_str();
        while link != palm {
            let Some(j) = parent_joint.get(link) else {
                return Err(KinematicsErrorKind::NotBelowPalm {
                    palm: palm.clone(),
                    tip: tip.clone(),
                }
                .into());
            };
            if chain.len() > robot.joints.len() {
                return Err(urdf_error(
                    path,
                    format!("the joints above `{tip}` form a cycle"),
                ));
            }
            chain.push(*j);
            link = j.parent.link.as_str();
        }
        chain.reverse();
        let specs = chain
            .iter()
            .map(|j| joint_spec(tip, j))
            .collect::<Result<Vec<_>>>()?;
        for s in &specs {
            if let JointSpecKind::Revolute { .. } = s.kind {
                if let Some(first) = owner.insert(s.name.clone(), tip.clone()) {
                    return Err(KinematicsErrorKind::SharedJoint {
                        joint: s.name.clone(),
                        first,
                        second: tip.clone(),
                    }
                    .into());
                }
            }
        }
        let finger = Finger::new(tip.clone(), Pose::IDENTITY, specs, options.tip_offset, None)?;
        // Link k + 1 is joint k's child; links without <collision> get a segment to the
        // next joint (a line: zero radius).
        let bare = FingerBody::chain(&finger, |_| 0.0, 0.0);
        let mut colliders = Vec::new();
        for (k, j) in chain.iter().enumerate() {
            let shapes = links_by_name
                .get(j.child.link.as_str())
                .map_or(&[][..], |l| &l.collision[..]);
            if shapes.is_empty() {
                colliders.extend(bare.colliders.iter().filter(|c| c.link == k + 1).cloned());
            }
            for c in shapes {
                colliders.push(collider(dir, k + 1, c)?);
            }
        }
        let tip_link = chain.len();
        let tip_link_is_patch = chain
            .last()
            .and_then(|j| links_by_name.get(j.child.link.as_str()))
            .is_some_and(|l| !l.collision.is_empty());
        let tip_radius = match options.tip_radius {
            Some(r) => r,
            None => collision::inscribed_radius(
                colliders.iter().filter(|c| c.link == tip_link),
                options.tip_offset,
            ),
        };
        fingers.push(finger.with_body(FingerBody {
            colliders,
            tip_radius,
            tip_link_is_patch,
        })?);
    }
    let palm_body = links_by_name
        .get(palm.as_str())
        .map(|l| {
            l.collision
                .iter()
                .map(|c| collider(dir, 0, c))
                .collect::<Result<Vec<_>>>()
        })
        .transpose()?
        .unwrap_or_default();
    Hand::new(robot.name, LengthUnit::Metre, Pose::IDENTITY, fingers)?.with_palm_body(palm_body)
}

impl Hand {
    /// Reads a hand from a URDF file (see [`crate::urdf`]).
    pub fn from_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<Hand> {
        let path = path.as_ref();
        let text = read_hand_text(path)?;
        parse(&text, path, options)
    }

    /// Reads a hand from URDF text held in memory.
    pub fn from_urdf_str(text: &str, options: &UrdfOptions) -> Result<Hand> {
        parse(text, Path::new("<memory>"), options)
    }
}

#[cfg(test)]
mod depth_tests {
    #[test]
    fn xml_depth_counts_open_elements_only() {
        assert_eq!(super::xml_depth("<robot><link name=\"a\"/></robot>", 64), 1);
        assert_eq!(super::xml_depth("<a><b x='>'><c></c></b></a>", 64), 3);
        assert_eq!(
            super::xml_depth(
                "<?xml version=\"1.0\"?><!-- <x><y> --><a><![CDATA[<b>]]></a>",
                64
            ),
            1
        );
        let deep = format!("{}{}", "<a>".repeat(1000), "</a>".repeat(1000));
        assert_eq!(super::xml_depth(&deep, 64), 65, "stops once past the limit");
    }
}
