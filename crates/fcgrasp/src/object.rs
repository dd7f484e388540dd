//! Where an object comes from: a file, or one of the thesis's objects by name.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use fcgrasp_geometry::generators;
use fcgrasp_geometry::math;
use fcgrasp_geometry::{from_mesh, load, LoadOptions, Loaded, Mesh};

use fcgrasp_kinematics::Solid;

use crate::error::Error;

/// The prefix that names a built-in object: `builtin:sphere`.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// An object: a mesh or point-cloud file, or a built-in generator
/// ([`fcgrasp_geometry::generators::NAMES`]).
///
/// Parses from the CLI's `OBJECT` argument: `builtin:NAME` or a path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ObjectSource {
    /// A generator by name (`revolved`, `patch`, `airfoil`, `sphere`, `bulb`).
    Builtin(String),
    /// A file in any format [`fcgrasp_geometry::io`] reads.
    File(PathBuf),
}

impl FromStr for ObjectSource {
    type Err = Error;

    /// `builtin:NAME` (the name must be one of the generators) or a non-empty path.
    fn from_str(s: &str) -> Result<Self, Error> {
        if let Some(name) = s.strip_prefix(BUILTIN_PREFIX) {
            if !generators::NAMES.contains(&name) {
                return Err(Error::invalid(
                    "object",
                    format!(
                        "unknown built-in object {name:?}; expected one of {}",
                        generators::NAMES.join(", ")
                    ),
                ));
            }
            return Ok(ObjectSource::Builtin(name.to_owned()));
        }
        if s.is_empty() {
            return Err(Error::invalid("object", "the object path is empty"));
        }
        Ok(ObjectSource::File(PathBuf::from(s)))
    }
}

impl fmt::Display for ObjectSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ObjectSource::Builtin(name) => write!(f, "{BUILTIN_PREFIX}{name}"),
            ObjectSource::File(path) => write!(f, "{}", path.display()),
        }
    }
}

impl ObjectSource {
    /// Loads the object by the rules of [`fcgrasp_geometry::load`].
    ///
    /// A built-in object is generated with `seed` (which sets the phase of its grid, see
    /// [`fcgrasp_geometry::generators`]) and then goes through exactly the path a file
    /// written by `fcgrasp generate` would: its points (in the generator's object frame,
    /// origin at the solid's centroid), its exact normals and its faces become a [`Mesh`]
    /// that [`from_mesh`] turns into the point set with `options`. So `builtin:NAME` and the
    /// PLY file `generate NAME` writes give the same point set, neighbours and indices.
    pub fn load(&self, options: &LoadOptions, seed: u64) -> Result<Loaded, Error> {
        match self {
            ObjectSource::File(path) => Ok(load(path, options)?),
            ObjectSource::Builtin(name) => {
                let g = generators::by_name(name, seed)?;
                Ok(from_mesh(builtin_mesh(&g), options)?)
            }
        }
    }
}

impl ObjectSource {
    /// The object as a solid for a hand's collision checks, in the frame of `loaded.set`
    /// (`loaded` as [`load`](Self::load) gave it, with the same `seed`):
    ///
    /// - a built-in object: its closed solid ([`generators::Generated::solid`]; the open
    ///   patch has none, and gets its faces as a surface);
    /// - a file with faces: its mesh, with an inside when it is closed;
    /// - a point cloud: `None` (the filter then uses balls about the points).
    pub fn collision_solid(&self, loaded: &Loaded, seed: u64) -> Result<Option<Solid>, Error> {
        let com = loaded.set.center_of_mass();
        if let ObjectSource::Builtin(name) = self {
            if let Some(solid) = builtin_solid(name, seed, com)? {
                return Ok(Some(solid));
            }
        }
        mesh_solid(&loaded.mesh, loaded.closed, com)
    }
}

/// The closed solid of the built-in object `name` generated with `seed`, in the frame whose
/// origin is `center_of_mass` (input coordinates); `None` for the open patch.
pub fn builtin_solid(
    name: &str,
    seed: u64,
    center_of_mass: math::Vec3,
) -> Result<Option<Solid>, Error> {
    let g = generators::by_name(name, seed)?;
    let Some((positions, triangles)) = g.solid() else {
        return Ok(None);
    };
    let offset = math::sub(g.set.center_of_mass(), center_of_mass);
    let positions: Vec<math::Vec3> = positions.iter().map(|&p| math::add(p, offset)).collect();
    Ok(Some(Solid::from_mesh(&positions, &triangles, true)?))
}

/// A mesh's solid (its faces, with an inside when `closed`) in the frame whose origin is
/// `center_of_mass` (input coordinates); `None` when it has no faces.
pub fn mesh_solid(
    mesh: &Mesh,
    closed: bool,
    center_of_mass: math::Vec3,
) -> Result<Option<Solid>, Error> {
    let triangles: Vec<[u32; 3]> = mesh.triangles().collect();
    if triangles.is_empty() {
        return Ok(None);
    }
    let positions: Vec<math::Vec3> = mesh
        .positions
        .iter()
        .map(|&p| math::sub(p, center_of_mass))
        .collect();
    Ok(Some(Solid::from_mesh(&positions, &triangles, closed)?))
}

/// The mesh of a generated object, in input coordinates (`r_i + center_of_mass`).
pub fn builtin_mesh(g: &generators::Generated) -> Mesh {
    let c = g.set.center_of_mass();
    Mesh {
        positions: g.set.positions().iter().map(|&r| math::add(r, c)).collect(),
        normals: Some(g.set.normals().to_vec()),
        faces: g.faces.clone(),
    }
}
