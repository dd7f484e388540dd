//! The hand description file (TOML), version 1.
//!
//! ```toml
//! version = 1                 # optional; 1 is the only version
//! name = "my-hand"
//! units = "mm"                # m | cm | mm | in: the unit of every length below
//!
//! [palm]                      # the palm frame H in the object frame O: x_O = R x_H + t
//! translation = [0.0, 0.0, -80.0]
//! rpy = [0.0, 0.0, 0.0]       # radians, URDF order: R = Rz(yaw) Ry(pitch) Rx(roll)
//!
//! [[finger]]                  # one table per finger, in grasp order
//! name = "index"
//! base = { translation = [50.0, 0.0, 0.0], rpy = [0.0, 0.0, 3.141592653589793] }
//! tip = [0.0, 0.0, 50.0]      # fingertip point in the last joint's frame
//! rest = [0.0, 0.0]           # optional rest pose (radians, actuated joints in order)
//!
//! [[finger.joint]]            # the chain, base to tip
//! name = "abduct"
//! type = "revolute"           # revolute | continuous | fixed
//! origin = { translation = [0.0, 0.0, 20.0] }   # joint frame in the previous link's frame
//! axis = [0.0, 0.0, 1.0]      # in the joint frame
//! lower = -0.785              # radians; required for revolute joints
//! upper = 0.785
//!
//! [[finger.joint]]
//! name = "flex"
//! type = "revolute"
//! origin = { translation = [0.0, 0.0, 40.0] }
//! axis = [0.0, -1.0, 0.0]
//! lower = -1.5
//! upper = 1.5
//! ```
//!
//! A mimic joint is a revolute joint with `mimic = { joint = "flex", multiplier = 1.0,
//! offset = 0.0 }` (multiplier and offset optional, defaults 1 and 0; `lower`/`upper`
//! optional). `origin`, `translation` and `rpy` default to zero. Unknown keys are errors.
//! Syntax and shape errors report the line and column; value errors name the finger, the
//! joint and the field.

use std::path::Path;

use fcgrasp_geometry::math::Vec3;
use serde::{Deserialize, Serialize};

use crate::chain::Finger;
use crate::collision::{Collider, FingerBody, Geometry};
use crate::error::{invalid_hand, joint_err, KinematicsErrorKind, Result};
use crate::hand::{read_hand_text, Hand, LengthUnit};
use crate::joint::{JointSpec, JointSpecKind, Limits};
use crate::transform::Pose;

/// The only file version.
pub const VERSION: u32 = 1;

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct PoseFile {
    #[serde(default)]
    translation: Vec3,
    #[serde(default)]
    rpy: Vec3,
}

impl PoseFile {
    fn pose(&self) -> Pose {
        Pose::from_xyz_rpy(self.translation, self.rpy)
    }
    fn from_pose(p: &Pose) -> PoseFile {
        // `+ 0.0` turns -0.0 into 0.0, for tidy files.
        PoseFile {
            translation: p.translation.map(|x| x + 0.0),
            rpy: p.rpy(),
        }
    }
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct MimicFile {
    joint: String,
    #[serde(default = "one")]
    multiplier: f64,
    #[serde(default)]
    offset: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct JointFile {
    name: String,
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    origin: PoseFile,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis: Option<Vec3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    lower: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    upper: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mimic: Option<MimicFile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct CollisionFile {
    #[serde(default)]
    link: usize,
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    origin: PoseFile,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    size: Option<Vec3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    a: Option<Vec3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    b: Option<Vec3>,
}

impl CollisionFile {
    fn collider(&self, owner: &str) -> Result<Collider> {
        let need = |v: Option<f64>, what: &str| {
            v.ok_or_else(|| {
                invalid_hand(
                    "collision",
                    format!("{owner}: a {} shape needs `{what}`", self.kind),
                )
            })
        };
        let needv = |v: Option<Vec3>, what: &str| {
            v.ok_or_else(|| {
                invalid_hand(
                    "collision",
                    format!("{owner}: a {} shape needs `{what}`", self.kind),
                )
            })
        };
        let geometry = match self.kind.as_str() {
            "sphere" => Geometry::Sphere {
                radius: need(self.radius, "radius")?,
            },
            "box" => Geometry::Box {
                size: needv(self.size, "size")?,
            },
            "cylinder" => Geometry::Cylinder {
                radius: need(self.radius, "radius")?,
                length: need(self.length, "length")?,
            },
            "capsule" => Geometry::Capsule {
                radius: need(self.radius, "radius")?,
                length: need(self.length, "length")?,
            },
            "segment" => Geometry::Segment {
                a: needv(self.a, "a")?,
                b: needv(self.b, "b")?,
                radius: self.radius.unwrap_or(0.0),
            },
            other => {
                return Err(invalid_hand(
                    "collision",
                    format!("{owner}: unknown shape type `{other}` (expected sphere, box, cylinder, capsule or segment)"),
                ))
            }
        };
        Ok(Collider {
            link: self.link,
            pose: self.origin.pose(),
            geometry,
        })
    }

    fn from_collider(c: &Collider) -> Result<CollisionFile> {
        let mut f = CollisionFile {
            link: c.link,
            kind: String::new(),
            origin: PoseFile::from_pose(&c.pose),
            radius: None,
            length: None,
            size: None,
            a: None,
            b: None,
        };
        match &c.geometry {
            Geometry::Sphere { radius } => {
                f.kind = "sphere".into();
                f.radius = Some(*radius);
            }
            Geometry::Box { size } => {
                f.kind = "box".into();
                f.size = Some(*size);
            }
            Geometry::Cylinder { radius, length } => {
                f.kind = "cylinder".into();
                (f.radius, f.length) = (Some(*radius), Some(*length));
            }
            Geometry::Capsule { radius, length } => {
                f.kind = "capsule".into();
                (f.radius, f.length) = (Some(*radius), Some(*length));
            }
            Geometry::Segment { a, b, radius } => {
                f.kind = "segment".into();
                (f.a, f.b, f.radius) = (Some(*a), Some(*b), Some(*radius));
            }
            Geometry::Hull { .. } => {
                return Err(invalid_hand(
                    "collision",
                    "a mesh shape (from a URDF) cannot be written to a hand file",
                ))
            }
        }
        Ok(f)
    }
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct PalmFile {
    #[serde(default)]
    translation: Vec3,
    #[serde(default)]
    rpy: Vec3,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    collision: Vec<CollisionFile>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FingerFile {
    name: String,
    #[serde(default)]
    base: PoseFile,
    tip: Vec3,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rest: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tip_radius: Option<f64>,
    joint: Vec<JointFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    collision: Vec<CollisionFile>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct HandFile {
    #[serde(default = "version")]
    version: u32,
    name: String,
    units: String,
    #[serde(default)]
    palm: PalmFile,
    finger: Vec<FingerFile>,
}

fn version() -> u32 {
    VERSION
}

/// 1-based line and column of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn limits(finger: &str, j: &JointFile, required: bool) -> Result<Limits> {
    let (lo, hi) = match (j.lower, j.upper) {
        (Some(lo), Some(hi)) => (lo, hi),
        (None, None) if !required => return Ok(Limits::UNLIMITED),
        (None, _) => return Err(joint_err(finger, &j.name, "lower", "is missing")),
        (_, None) => return Err(joint_err(finger, &j.name, "upper", "is missing")),
    };
    Limits::new(lo, hi).ok_or_else(|| {
        joint_err(
            finger,
            &j.name,
            "lower",
            format!("the limits [{lo}, {hi}] are not an interval (lower must be at most upper)"),
        )
    })
}

fn joint_spec(finger: &str, j: &JointFile) -> Result<JointSpec> {
    let axis = || {
        j.axis
            .ok_or_else(|| joint_err(finger, &j.name, "axis", "is missing"))
    };
    let no_limits = |what: &str| -> Result<()> {
        if j.lower.is_some() || j.upper.is_some() {
            return Err(joint_err(
                finger,
                &j.name,
                "lower",
                format!("a {what} joint has no limits"),
            ));
        }
        Ok(())
    };
    let kind = match j.kind.as_str() {
        "fixed" => {
            no_limits("fixed")?;
            if j.axis.is_some() || j.mimic.is_some() {
                return Err(joint_err(
                    finger,
                    &j.name,
                    "axis",
                    "a fixed joint has no axis or mimic",
                ));
            }
            JointSpecKind::Fixed
        }
        "revolute" => match &j.mimic {
            None => JointSpecKind::Revolute {
                axis: axis()?,
                limits: limits(finger, j, true)?,
            },
            Some(m) => JointSpecKind::Mimic {
                axis: axis()?,
                limits: limits(finger, j, false)?,
                joint: m.joint.clone(),
                multiplier: m.multiplier,
                offset: m.offset,
            },
        },
        "continuous" => {
            no_limits("continuous")?;
            match &j.mimic {
                None => JointSpecKind::Revolute {
                    axis: axis()?,
                    limits: Limits::UNLIMITED,
                },
                Some(m) => JointSpecKind::Mimic {
                    axis: axis()?,
                    limits: Limits::UNLIMITED,
                    joint: m.joint.clone(),
                    multiplier: m.multiplier,
                    offset: m.offset,
                },
            }
        }
        "prismatic" | "floating" | "planar" | "spherical" => {
            return Err(KinematicsErrorKind::UnsupportedJoint {
                joint: j.name.clone(),
                joint_type: j.kind.clone(),
            }
            .into())
        }
        other => {
            return Err(joint_err(
                finger,
                &j.name,
                "type",
                format!("unknown type `{other}` (expected revolute, continuous or fixed)"),
            ))
        }
    };
    Ok(JointSpec {
        name: j.name.clone(),
        origin: j.origin.pose(),
        kind,
    })
}

impl Hand {
    /// Reads a hand file (see [`crate::file`]).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Hand> {
        let path = path.as_ref();
        let text = read_hand_text(path)?;
        parse(&text, path)
    }

    /// Parses a hand file held in memory.
    pub fn from_toml_str(text: &str) -> Result<Hand> {
        parse(text, Path::new("<memory>"))
    }

    /// The hand as a hand file (round-trips through [`Hand::from_toml_str`]).
    pub fn to_toml_string(&self) -> Result<String> {
        write(self)
    }
}

/// Parses a hand file; `path` names it in errors.
fn parse(text: &str, path: &Path) -> Result<Hand> {
    let file: HandFile = toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
        KinematicsErrorKind::Parse {
            path: path.to_owned(),
            line,
            column,
            message: e.message().to_owned(),
        }
    })?;
    if file.version != VERSION {
        return Err(invalid_hand(
            "version",
            format!("version {} is not supported (only {VERSION})", file.version),
        ));
    }
    let units = LengthUnit::from_symbol(&file.units).ok_or_else(|| {
        invalid_hand(
            "units",
            format!("unknown unit `{}` (expected m, cm, mm or in)", file.units),
        )
    })?;
    let palm = Pose::from_xyz_rpy(file.palm.translation, file.palm.rpy);
    if !palm.is_finite() {
        return Err(invalid_hand("palm", "the palm pose is not finite"));
    }
    let mut fingers = Vec::with_capacity(file.finger.len());
    for f in &file.finger {
        let joints = f
            .joint
            .iter()
            .map(|j| joint_spec(&f.name, j))
            .collect::<Result<Vec<_>>>()?;
        let finger = Finger::new(f.name.clone(), f.base.pose(), joints, f.tip, f.rest.clone())?;
        let tip_radius = f.tip_radius.unwrap_or(0.0);
        let body = if f.collision.is_empty() {
            let radius = f.radius.unwrap_or(0.0);
            FingerBody::chain(
                &finger,
                |link| {
                    link.checked_sub(1)
                        .and_then(|k| f.joint.get(k))
                        .and_then(|j| j.radius)
                        .unwrap_or(radius)
                },
                tip_radius,
            )
        } else {
            if f.radius.is_some() || f.joint.iter().any(|j| j.radius.is_some()) {
                return Err(invalid_hand(
                    "collision",
                    format!(
                        "finger `{}`: give link radii or collision shapes, not both",
                        f.name
                    ),
                ));
            }
            FingerBody {
                colliders: f
                    .collision
                    .iter()
                    .map(|c| c.collider(&f.name))
                    .collect::<Result<_>>()?,
                tip_radius,
                tip_link_is_patch: false,
            }
        };
        fingers.push(finger.with_body(body)?);
    }
    let palm_body = file
        .palm
        .collision
        .iter()
        .map(|c| c.collider("palm"))
        .collect::<Result<Vec<_>>>()?;
    Hand::new(file.name, units, palm, fingers)?.with_palm_body(palm_body)
}

/// Writes a hand as a version-1 hand file.
fn write(hand: &Hand) -> Result<String> {
    let file = HandFile {
        version: VERSION,
        name: hand.name().to_owned(),
        units: hand.units().symbol().to_owned(),
        palm: {
            let p = PoseFile::from_pose(hand.palm());
            PalmFile {
                translation: p.translation,
                rpy: p.rpy,
                collision: hand
                    .palm_body()
                    .iter()
                    .map(CollisionFile::from_collider)
                    .collect::<Result<_>>()?,
            }
        },
        finger: hand
            .fingers()
            .iter()
            .map(|f| -> Result<FingerFile> {
                Ok(FingerFile {
                    name: f.name().to_owned(),
                    base: PoseFile::from_pose(f.base()),
                    tip: f.tip(),
                    rest: Some(f.rest().to_vec()),
                    radius: None,
                    tip_radius: (f.body().tip_radius > 0.0).then_some(f.body().tip_radius),
                    collision: f
                        .body()
                        .colliders
                        .iter()
                        .map(CollisionFile::from_collider)
                        .collect::<Result<_>>()?,
                    joint: f
                        .joint_specs()
                        .into_iter()
                        .map(|s| {
                            let origin = PoseFile::from_pose(&s.origin);
                            let bound = |l: Limits| {
                                if l == Limits::UNLIMITED {
                                    (None, None)
                                } else {
                                    (Some(l.lower()), Some(l.upper()))
                                }
                            };
                            match s.kind {
                                JointSpecKind::Fixed => JointFile {
                                    name: s.name,
                                    kind: "fixed".into(),
                                    origin,
                                    axis: None,
                                    lower: None,
                                    upper: None,
                                    mimic: None,
                                    radius: None,
                                },
                                JointSpecKind::Revolute { axis, limits } => {
                                    let (lower, upper) = bound(limits);
                                    JointFile {
                                        name: s.name,
                                        kind: if lower.is_some() {
                                            "revolute"
                                        } else {
                                            "continuous"
                                        }
                                        .into(),
                                        origin,
                                        axis: Some(axis),
                                        lower,
                                        upper,
                                        mimic: None,
                                        radius: None,
                                    }
                                }
                                JointSpecKind::Mimic {
                                    axis,
                                    limits,
                                    joint,
                                    multiplier,
                                    offset,
                                } => {
                                    let (lower, upper) = bound(limits);
                                    JointFile {
                                        name: s.name,
                                        kind: "revolute".into(),
                                        origin,
                                        axis: Some(axis),
                                        lower,
                                        upper,
                                        mimic: Some(MimicFile {
                                            joint,
                                            multiplier,
                                            offset,
                                        }),
                                        radius: None,
                                    }
                                }
                            }
                        })
                        .collect(),
                })
            })
            .collect::<Result<_>>()?,
    };
    toml::to_string(&file).map_err(|e| {
        KinematicsErrorKind::InvalidParameter {
            name: "hand",
            message: format!("cannot be written as TOML: {e}"),
        }
        .into()
    })
}
