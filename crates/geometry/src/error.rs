//! The error type of this crate.
//!
//! Errors are concrete and can grow: match on [`GeometryError::kind`]. Every variant that is
//! about a specific point, face or line names it.

use std::path::PathBuf;

/// An error from building, reading or generating a point set.
#[derive(Debug, thiserror::Error)]
#[error("{kind}")]
pub struct GeometryError {
    kind: Box<GeometryErrorKind>,
}

impl GeometryError {
    /// What went wrong.
    pub fn kind(&self) -> &GeometryErrorKind {
        &self.kind
    }
}

impl From<GeometryErrorKind> for GeometryError {
    fn from(kind: GeometryErrorKind) -> Self {
        GeometryError {
            kind: Box::new(kind),
        }
    }
}

/// The kinds of [`GeometryError`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryErrorKind {
    /// A point set needs at least one point.
    #[error("the point set is empty")]
    Empty,
    /// Positions and normals (or another per-point array) differ in length.
    #[error("{what} has {found} entries but there are {expected} points")]
    LengthMismatch {
        /// Which array is too short or too long.
        what: &'static str,
        /// The number of points.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate {value:?}")]
    NonFinitePosition {
        /// The point.
        index: usize,
        /// Its coordinates.
        value: [f64; 3],
    },
    /// A normal is zero (of length at most [`crate::math::MIN_NORMAL_LENGTH`]), NaN or
    /// infinite.
    #[error("point {index} has a zero (length at most 1e-12), NaN or infinite normal {value:?}")]
    BadNormal {
        /// The point.
        index: usize,
        /// The normal as given.
        value: [f64; 3],
    },
    /// A neighbour index is not a point of the set.
    #[error("point {index} lists neighbour {neighbor}, but there are only {len} points")]
    NeighborOutOfRange {
        /// The point whose list is wrong.
        index: usize,
        /// The offending neighbour.
        neighbor: usize,
        /// The number of points.
        len: usize,
    },
    /// A point lists itself as a neighbour.
    #[error("point {index} lists itself as a neighbour")]
    SelfLoop {
        /// The point.
        index: usize,
    },
    /// `j` is a neighbour of `i` but not the other way round.
    #[error("point {index} lists neighbour {neighbor}, but {neighbor} does not list {index}")]
    AsymmetricEdge {
        /// The point whose list has the edge.
        index: usize,
        /// The neighbour whose list lacks it.
        neighbor: usize,
    },
    /// More points than a `u32` index can address.
    #[error("{len} points is more than fcgrasp can index (at most {max})")]
    TooManyPoints {
        /// The number asked for.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// An operating-system error reading or writing a file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file could not be parsed.
    #[error("{}: {location}: {message}", path.display())]
    Parse {
        /// The file (or `<memory>`).
        path: PathBuf,
        /// Where in the file: `line N`, `byte N`, or `header`.
        location: String,
        /// What was expected and what was found.
        message: String,
    },
    /// A file format could not be recognised from the extension or contents.
    #[error("{}: unknown file format ({hint})", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// What was looked at.
        hint: String,
    },
    /// A mesh face refers to a vertex that does not exist or repeats one.
    #[error("face {face} is invalid: {message}")]
    BadFace {
        /// The face's position in the file's face list.
        face: usize,
        /// What is wrong.
        message: String,
    },
    /// An operation needs a closed (watertight, consistently oriented) mesh.
    #[error("the mesh is not closed: {reason}")]
    NotClosed {
        /// Why, e.g. `edge (3, 7) has 1 face`.
        reason: String,
    },
    /// A generator or builder parameter is out of range.
    #[error("invalid parameter {name}: {message}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// A closed mesh whose faces do not all wind the same way, so "outward" is undefined.
    #[error("the mesh's faces are not consistently oriented: {reason}")]
    InconsistentOrientation {
        /// Which faces disagree, e.g. `faces 3 and 7 both traverse edge 2 -> 5`.
        reason: String,
    },
    /// Normals given in the file point into a closed mesh.
    #[error(
        "{inward} of {total} normals given in the file point into the closed mesh \
         (first: point {first}); the normals are inverted or inconsistent"
    )]
    InwardNormals {
        /// How many point inward (negative dot product with the outward face normal).
        inward: usize,
        /// How many were compared.
        total: usize,
        /// The first inward point.
        first: usize,
    },
    /// The normals of an open mesh or point cloud look inconsistent or inward
    /// ([`crate::orient`]).
    #[error(
        "the normals look {}: {opposed_edges} of {edges} neighbour pairs have opposed normals, \
         and {inward} points face the centroid against {outward} facing away; a grasp planned \
         on them would push the wrong way (use --normals reorient to make them consistent and \
         outward, --normals flip to negate them all, or --normals trust to take them as given)",
        if inward > outward { "inward" } else { "inconsistent" }
    )]
    SuspectNormals {
        /// Neighbour edges with opposed normals.
        opposed_edges: usize,
        /// Neighbour edges.
        edges: usize,
        /// Points whose normal faces the centroid.
        inward: usize,
        /// Points whose normal faces away from it.
        outward: usize,
    },
    /// An open mesh's faces wind inward about its vertices' centroid, so the normals
    /// derived from them point in ([`crate::orient::apply_winding`]).
    #[error(
        "the open mesh's faces wind inward (signed volume {volume:.3e} about the vertices' \
         centroid, in units of the largest coordinate cubed), so the normals derived from them \
         point in; a grasp planned on them would push the wrong way (use --normals flip to \
         negate them, or --normals trust to take them as given)"
    )]
    InwardWinding {
        /// The signed volume, coordinates divided by the largest one.
        volume: f64,
    },
    /// A point cloud without normals (a three-column text file), loaded without
    /// estimating them.
    #[error(
        "the {points} points have no normals (the file gives none and has no faces); estimate \
         them with --normals estimate (local PCA over the nearest neighbours, oriented \
         consistently and outward)"
    )]
    MissingNormals {
        /// The number of points.
        points: usize,
    },
    /// `--viewpoint file` on a file that states no viewpoint (only PCD does).
    #[error("the file states no viewpoint (only a PCD's VIEWPOINT line does); give one as X,Y,Z")]
    NoViewpoint,
    /// A point has no normal in the file and no face of non-zero area touches it.
    #[error(
        "point {index} has no normal: the file gives none and no face of non-zero area \
         touches it"
    )]
    UndeterminedNormal {
        /// The point.
        index: usize,
    },
    /// A closed mesh that encloses no volume (or too little to divide by).
    #[error("the mesh encloses no usable volume: {reason}")]
    DegenerateSolid {
        /// What was measured.
        reason: String,
    },
}
