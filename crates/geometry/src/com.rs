//! The centre of mass: the origin of the object frame.
//!
//! The thesis takes every position relative to the object's centre of mass; for real input
//! that point must come from somewhere. [`CenterOfMass`] says where.

use std::str::FromStr;

use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::{self, Vec3};
use crate::mesh::Mesh;

/// A closed mesh whose `|V|` is at or below this fraction of the cube of its bounding-box
/// diagonal encloses no usable volume, and [`solid_volume_centroid`] refuses to divide by it.
pub const MIN_RELATIVE_VOLUME: f64 = 1e-12;

/// Where the centre of mass (the origin of the object frame) is.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum CenterOfMass {
    /// The input's origin `[0, 0, 0]` (the thesis's assumption, and the default).
    #[default]
    Origin,
    /// A given point, in the input's coordinates.
    Point(Vec3),
    /// The centroid of the solid bounded by a closed mesh (uniform density), see
    /// [`solid_volume_centroid`].
    MeshSolid,
    /// The mean of the surface points actually used (after any resampling, so a resampled
    /// mesh gives the area-weighted surface centroid), see [`points_centroid`].
    SurfacePoints,
}

impl FromStr for CenterOfMass {
    type Err = GeometryError;

    /// Parses the CLI forms `origin`, `mesh`, `points` and `X,Y,Z` (three finite numbers,
    /// spaces around the commas allowed).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |message: String| {
            GeometryError::from(GeometryErrorKind::InvalidParameter {
                name: "center_of_mass",
                message,
            })
        };
        match s.trim() {
            "origin" => return Ok(CenterOfMass::Origin),
            "mesh" => return Ok(CenterOfMass::MeshSolid),
            "points" => return Ok(CenterOfMass::SurfacePoints),
            _ => {}
        }
        let expected = "expected origin, mesh, points or X,Y,Z";
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let [x, y, z] = parts[..] else {
            return Err(bad(format!("'{s}': {expected}")));
        };
        let mut p = [0.0; 3];
        for (slot, text) in p.iter_mut().zip([x, y, z]) {
            *slot = text
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(format!(
                        "'{text}' in '{s}' is not a finite number; {expected}"
                    ))
                })?;
        }
        Ok(CenterOfMass::Point(p))
    }
}

impl CenterOfMass {
    /// The centre of mass in the input's coordinates for this mesh and these surface
    /// points (input coordinates too).
    pub fn resolve(&self, mesh: &Mesh, points: &[Vec3]) -> Result<Vec3, GeometryError> {
        match *self {
            CenterOfMass::Origin => Ok([0.0; 3]),
            CenterOfMass::Point(p) => {
                if math::is_finite(p) {
                    Ok(p)
                } else {
                    Err(GeometryErrorKind::InvalidParameter {
                        name: "center_of_mass",
                        message: format!("{p:?} is not finite"),
                    }
                    .into())
                }
            }
            CenterOfMass::MeshSolid => solid_volume_centroid(mesh).map(|(_, c)| c),
            CenterOfMass::SurfacePoints => points_centroid(points),
        }
    }
}

/// The mean `(1 / N) sum_i p_i` of the points. [`GeometryErrorKind::Empty`] for none.
pub fn points_centroid(points: &[Vec3]) -> Result<Vec3, GeometryError> {
    if points.is_empty() {
        return Err(GeometryErrorKind::Empty.into());
    }
    let sum = points.iter().fold([0.0; 3], |a, &p| math::add(a, p));
    Ok(math::scale(sum, 1.0 / points.len() as f64))
}

/// The volume `|V|` and centroid `C` of the uniform solid bounded by a closed, consistently
/// oriented mesh (polygons are fan-triangulated), by the divergence theorem:
/// ```text
/// for each triangle (a, b, c), relative to o = the first vertex:
///     d  = a . (b x c)                (6 x the signed tetrahedron (o, a, b, c))
///     V += d / 6
///     S += d (a + b + c) / 24
/// C = o + S / V
/// ```
/// The sign of `V` cancels in `S / V`, so inward winding gives the same centroid.
///
/// Errors: [`GeometryErrorKind::NotClosed`] (an edge without exactly two faces),
/// [`GeometryErrorKind::InconsistentOrientation`], [`GeometryErrorKind::DegenerateSolid`]
/// when `|V| <= MIN_RELATIVE_VOLUME * diag^3`, plus the errors of [`Mesh::validate`].
pub fn solid_volume_centroid(mesh: &Mesh) -> Result<(f64, Vec3), GeometryError> {
    mesh.validate()?;
    mesh.check_orientation()?;
    let o = mesh.positions.first().copied().unwrap_or([0.0; 3]);
    let (mut v6, mut s24) = (0.0, [0.0; 3]);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &p in &mesh.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| math::sub(mesh.positions[i as usize], o));
        let d = math::dot(a, math::cross(b, c));
        v6 += d;
        s24 = math::add(s24, math::scale(math::add(math::add(a, b), c), d));
    }
    let volume = v6 / 6.0;
    let diag = math::norm(math::sub(hi, lo));
    if !volume.is_finite() || volume.abs() <= MIN_RELATIVE_VOLUME * diag.powi(3) {
        return Err(GeometryErrorKind::DegenerateSolid {
            reason: format!("signed volume {volume:e} against a bounding-box diagonal of {diag:e}"),
        }
        .into());
    }
    // S / V = (s24 / 24) / (v6 / 6) = s24 / (4 v6).
    let c = math::add(o, math::scale(s24, 1.0 / (4.0 * v6)));
    Ok((volume.abs(), c))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(s: &str, expected: Option<CenterOfMass>) {
        match (s.parse::<CenterOfMass>(), expected) {
            (Ok(got), Some(want)) => assert_eq!(got, want, "{s}"),
            (Err(e), None) => {
                assert!(
                    matches!(e.kind(), GeometryErrorKind::InvalidParameter { .. }),
                    "{s}: {e}"
                )
            }
            (got, want) => panic!("{s}: got {got:?}, want {want:?}"),
        }
    }

    #[test]
    fn parse_cli_forms() {
        check("origin", Some(CenterOfMass::Origin));
        check("mesh", Some(CenterOfMass::MeshSolid));
        check("points", Some(CenterOfMass::SurfacePoints));
        check("1, -2.5,3e2", Some(CenterOfMass::Point([1.0, -2.5, 300.0])));
        check("1,2", None);
        check("1,2,3,4", None);
        check("1,nan,3", None);
        check("1,inf,3", None);
        check("centroid", None);
        check("", None);
    }
}
