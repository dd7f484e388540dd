//! The error type of this crate.
//!
//! Errors are concrete and can grow: match on [`KinematicsError::kind`]. Every variant that
//! is about a specific finger, joint, link or field names it.

use std::path::PathBuf;

use fcgrasp_geometry::Vec3;

/// An error from building, loading or querying a hand.
#[derive(Debug, thiserror::Error)]
#[error("{kind}")]
pub struct KinematicsError {
    kind: Box<KinematicsErrorKind>,
}

impl KinematicsError {
    /// What went wrong.
    pub fn kind(&self) -> &KinematicsErrorKind {
        &self.kind
    }
}

impl From<KinematicsErrorKind> for KinematicsError {
    fn from(kind: KinematicsErrorKind) -> Self {
        KinematicsError {
            kind: Box::new(kind),
        }
    }
}

/// The kinds of [`KinematicsError`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsErrorKind {
    /// An operating-system error reading or writing a file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A hand file (TOML) is not valid TOML or does not have the documented shape
    /// (unknown or missing key, wrong type).
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    Parse {
        /// The file (or `<memory>`).
        path: PathBuf,
        /// 1-based line of the offending text (0 when unknown).
        line: usize,
        /// 1-based column (0 when unknown).
        column: usize,
        /// What the parser expected and found.
        message: String,
    },
    /// A URDF file could not be parsed as URDF.
    #[error("{}: invalid URDF: {message}", path.display())]
    Urdf {
        /// The file (or `<memory>`).
        path: PathBuf,
        /// The message of the URDF parser.
        message: String,
    },
    /// A hand-level field has an invalid value (units, version, palm pose, no fingers).
    #[error("invalid hand: {field}: {message}")]
    InvalidHand {
        /// The field, e.g. `units` or `palm.rpy`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A finger-level field has an invalid value.
    #[error("finger `{finger}`: {field}: {message}")]
    InvalidFinger {
        /// The finger's name.
        finger: String,
        /// The field, e.g. `tip`, `rest` or `name`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A joint has an invalid value.
    #[error("finger `{finger}`, joint `{joint}`: {field}: {message}")]
    InvalidJoint {
        /// The finger's name.
        finger: String,
        /// The joint's name.
        joint: String,
        /// The field, e.g. `axis`, `lower`, `upper`, `origin.rpy` or `mimic.joint`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A joint type this crate does not model (prismatic, floating, planar, spherical).
    #[error("joint `{joint}` has type {joint_type}, which fcgrasp does not support (only revolute, continuous and fixed joints)")]
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its type as written in the file.
        joint_type: String,
    },
    /// A link named by the user does not exist in the URDF.
    #[error("the URDF has no link named `{link}`")]
    UnknownLink {
        /// The name asked for.
        link: String,
    },
    /// The URDF has no unique root link (none, or several).
    #[error("the URDF has no unique root link: {message}")]
    NoUniqueRoot {
        /// Which roots were found.
        message: String,
    },
    /// A fingertip link does not descend from the palm link.
    #[error("fingertip link `{tip}` is not below palm link `{palm}` in the URDF tree")]
    NotBelowPalm {
        /// The palm (root) link.
        palm: String,
        /// The fingertip link.
        tip: String,
    },
    /// An actuated joint lies on the chains of two fingers, so the fingers are not independent.
    #[error("actuated joint `{joint}` is shared by fingers `{first}` and `{second}`; choose a palm link below it")]
    SharedJoint {
        /// The joint.
        joint: String,
        /// One finger.
        first: String,
        /// Another finger.
        second: String,
    },
    /// A loader option is missing or invalid (no fingertip links for a URDF, unknown
    /// hand spec).
    #[error("invalid option {name}: {message}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// A finger index is not a finger of the hand.
    #[error("finger {finger} does not exist: the hand has {fingers} fingers")]
    FingerOutOfRange {
        /// The index asked for.
        finger: usize,
        /// The number of fingers.
        fingers: usize,
    },
    /// A point index is not a point of the filter's point set.
    #[error("point {point} does not exist: there are {points} points")]
    PointOutOfRange {
        /// The index asked for.
        point: usize,
        /// The number of points.
        points: usize,
    },
    /// A joint-angle vector has the wrong length.
    #[error("finger `{finger}` has {expected} actuated joints but {found} angles were given")]
    AngleCount {
        /// The finger's name.
        finger: String,
        /// Its number of actuated joints.
        expected: usize,
        /// The number of angles given.
        found: usize,
    },
    /// A finger cannot reach a point within its joint limits.
    #[error("finger {finger} (`{name}`) cannot reach point {point:?} within its joint limits")]
    Unreachable {
        /// The finger's index.
        finger: usize,
        /// The finger's name.
        name: String,
        /// The point, in the object frame.
        point: Vec3,
    },
    /// A numeric parameter is out of range.
    #[error("invalid parameter {name}: {message}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// What is wrong with it.
        message: String,
    },
}

/// Shorthand for `Result<T, KinematicsError>`.
pub type Result<T> = std::result::Result<T, KinematicsError>;

/// A [`KinematicsErrorKind::InvalidJoint`] error naming the finger, joint and field.
pub(crate) fn joint_err(
    finger: &str,
    joint: &str,
    field: &str,
    message: impl Into<String>,
) -> KinematicsError {
    KinematicsErrorKind::InvalidJoint {
        finger: finger.to_owned(),
        joint: joint.to_owned(),
        field: field.to_owned(),
        message: message.into(),
    }
    .into()
}

/// A [`KinematicsErrorKind::InvalidHand`] error naming the hand-level field.
pub(crate) fn invalid_hand(field: &str, message: impl Into<String>) -> KinematicsError {
    KinematicsErrorKind::InvalidHand {
        field: field.to_owned(),
        message: message.into(),
    }
    .into()
}
