//! A hand: the palm's pose in the object frame and its fingers.
//!
//! Frames:
//!
//! ```text
//! object frame O   the point set's frame: origin at the centre of mass, the object's units
//! palm frame H     x_O = R_H x_H + t_H        (Hand::palm)
//! finger base B_f  x_H = R_B x_B + t_B        (Finger::base)
//! ```
//!
//! Every length of a hand is in [`Hand::units`]; it must match the object's units before a
//! filter is built ([`Hand::in_units`] converts).

use std::fmt;
use std::path::Path;

use fcgrasp_geometry::math::Vec3;
use serde::{Deserialize, Serialize};

use crate::chain::Finger;
use crate::collision::Collider;
use crate::error::{invalid_hand, KinematicsError, KinematicsErrorKind, Result};
use crate::ik::IkOptions;
use crate::transform::{self, Pose};

/// A unit of length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    /// Metres (`m`), URDF's unit.
    #[serde(rename = "m")]
    Metre,
    /// Centimetres (`cm`).
    #[serde(rename = "cm")]
    Centimetre,
    /// Millimetres (`mm`).
    #[serde(rename = "mm")]
    Millimetre,
    /// Inches (`in`).
    #[serde(rename = "in")]
    Inch,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Centimetre => 0.01,
            LengthUnit::Millimetre => 0.001,
            LengthUnit::Inch => 0.0254,
        }
    }

    /// The symbol: `m`, `cm`, `mm` or `in`.
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Metre => "m",
            LengthUnit::Centimetre => "cm",
            LengthUnit::Millimetre => "mm",
            LengthUnit::Inch => "in",
        }
    }

    /// Parses a symbol (`m`, `cm`, `mm`, `in`).
    pub fn from_symbol(s: &str) -> Option<LengthUnit> {
        [
            LengthUnit::Metre,
            LengthUnit::Centimetre,
            LengthUnit::Millimetre,
            LengthUnit::Inch,
        ]
        .into_iter()
        .find(|u| u.symbol() == s)
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// A hand: a palm pose in the object frame and fingers, all lengths in one unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    name: String,
    units: LengthUnit,
    palm: Pose,
    fingers: Vec<Finger>,
    palm_body: Vec<Collider>,
}

/// How [`Hand::load`] finds a hand.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadOptions {
    /// For URDF: the fingertip links, one finger each, in finger order (required).
    pub fingertips: Vec<String>,
    /// For URDF: the fingertip point in each tip link's frame (default the link origin).
    pub tip_offset: Vec3,
    /// For URDF: the palm link, root of every finger chain (default the URDF's root link).
    pub palm_link: Option<String>,
    /// For URDF: the fingertip radius (metres) instead of the one derived from the
    /// fingertip link's collision shapes.
    pub tip_radius: Option<f64>,
    /// Converts the hand to these units (those of the object).
    pub units: Option<LengthUnit>,
    /// Replaces the palm pose by `R = I, t = (0, 0, -offset)` (the thesis's palm: the
    /// object frame's orientation, moved along -z), in the hand's units after any
    /// conversion by `units`.
    pub palm_offset: Option<f64>,
}

/// The largest hand file (TOML or URDF) read: 64 MiB. Real hands are a few hundred
/// kilobytes (the Allegro URDF is 60 kB); an endless stream or a larger file is refused
/// once this many bytes were read.
pub const MAX_HAND_FILE_BYTES: u64 = 64 << 20;

/// The text of a hand file, at most [`MAX_HAND_FILE_BYTES`].
pub(crate) fn read_hand_text(path: &Path) -> Result<String> {
    let io = |source| -> KinematicsError {
        KinematicsErrorKind::Io {
            path: path.to_owned(),
            source,
        }
        .into()
    };
    let bytes = fcgrasp_geometry::io::read_file_bounded(path, MAX_HAND_FILE_BYTES).map_err(io)?;
    String::from_utf8(bytes).map_err(|e| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("the file is not UTF-8 text: {e}"),
        ))
    })
}

impl Hand {
    /// Builds a hand. Errors when there is no finger, two fingers share a name, or the palm
    /// pose is not finite.
    pub fn new(
        name: impl Into<String>,
        units: LengthUnit,
        palm: Pose,
        fingers: Vec<Finger>,
    ) -> Result<Hand> {
        let name = name.into();
        if fingers.is_empty() {
            return Err(invalid_hand("finger", "a hand needs at least one finger"));
        }
        if !palm.is_finite() {
            return Err(invalid_hand("palm", "the palm pose is not finite"));
        }
        for (i, f) in fingers.iter().enumerate() {
            if fingers[..i].iter().any(|g| g.name() == f.name()) {
                return Err(KinematicsErrorKind::InvalidFinger {
                    finger: f.name().to_owned(),
                    field: "name".into(),
                    message: "is used by an earlier finger".into(),
                }
                .into());
            }
        }
        Ok(Hand {
            name,
            units,
            palm,
            fingers,
            palm_body: Vec::new(),
        })
    }

    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The unit of every length.
    pub fn units(&self) -> LengthUnit {
        self.units
    }
    /// The palm frame in the object frame.
    pub fn palm(&self) -> &Pose {
        &self.palm
    }
    /// The fingers, in grasp order.
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }
    /// Finger `f`.
    pub fn finger(&self, f: usize) -> Result<&Finger> {
        self.fingers.get(f).ok_or_else(|| {
            KinematicsErrorKind::FingerOutOfRange {
                finger: f,
                fingers: self.fingers.len(),
            }
            .into()
        })
    }

    /// The palm's shapes, in the palm frame ([`crate::collision`]).
    pub fn palm_body(&self) -> &[Collider] {
        &self.palm_body
    }

    /// The same hand with these palm shapes (in the palm frame). Errors on an invalid
    /// shape.
    pub fn with_palm_body(mut self, body: Vec<Collider>) -> Result<Hand> {
        crate::collision::parts("palm", &body, None, 0.0, 0.0)?;
        self.palm_body = body;
        Ok(self)
    }

    /// True when no finger and not the palm has a shape: collisions cannot be checked.
    pub fn has_geometry(&self) -> bool {
        !self.palm_body.is_empty() || self.fingers.iter().any(|f| !f.body().is_empty())
    }

    /// The same hand with another palm pose.
    pub fn with_palm(mut self, palm: Pose) -> Result<Hand> {
        if !palm.is_finite() {
            return Err(invalid_hand("palm", "the palm pose is not finite"));
        }
        self.palm = palm;
        Ok(self)
    }

    /// The same hand with the thesis's palm: the object frame's orientation, translated by
    /// `-offset` along z (`R = I`, `t = (0, 0, -offset)`, in the hand's units).
    pub fn with_palm_offset(self, offset: f64) -> Result<Hand> {
        if !offset.is_finite() {
            return Err(invalid_hand(
                "palm_offset",
                format!("{offset} is not finite"),
            ));
        }
        self.with_palm(Pose::from_translation([0.0, 0.0, -offset]))
    }

    /// The same hand with every length (palm position included) converted to `units`.
    pub fn in_units(&self, units: LengthUnit) -> Hand {
        let factor = self.units.metres() / units.metres();
        if units == self.units {
            return self.clone();
        }
        Hand {
            name: self.name.clone(),
            units,
            palm: self.palm.scaled(factor),
            fingers: self.fingers.iter().map(|f| f.scaled(factor)).collect(),
            palm_body: self.palm_body.iter().map(|c| c.scaled(factor)).collect(),
        }
    }

    /// A point of the object frame in the palm frame.
    pub fn to_palm(&self, p: Vec3) -> Vec3 {
        self.palm.inverse().apply(p)
    }

    /// Finger `f`'s fingertip in the object frame for configuration `q`.
    pub fn fingertip(&self, f: usize, q: &[f64]) -> Result<Vec3> {
        Ok(self.palm.apply(self.finger(f)?.fingertip(q)?))
    }

    /// Finger `f`'s IK solutions for a point of the object frame
    /// ([`Finger::inverse_kinematics`]).
    pub fn inverse_kinematics(
        &self,
        f: usize,
        point: Vec3,
        options: &IkOptions,
    ) -> Result<Vec<Vec<f64>>> {
        Ok(self
            .finger(f)?
            .inverse_kinematics(self.to_palm(point), options))
    }

    /// The rotation of the palm as roll, pitch, yaw.
    pub fn palm_rpy(&self) -> Vec3 {
        transform::to_rpy(&self.palm.rotation)
    }
}
