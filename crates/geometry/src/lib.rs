//! Surface point sets for grasp synthesis.
//!
//! An object is a finite set Ω of N surface points `r_i`, each with an outward unit normal
//! `n_i` and a list of neighbouring points (thesis section 2.2). All positions in a
//! [`PointSet`] are expressed in the *object frame*: the origin is the object's centre of
//! mass (the thesis's assumption), the axes are those of the input file. The centre of mass
//! that was subtracted is kept in [`PointSet::center_of_mass`] so results can be reported in
//! the input's coordinates too.
//!
//! The neighbour graph takes any degree: the thesis's grids have four neighbours per point,
//! real meshes have other valences, and nothing in fcgrasp assumes four.
//!
//! # Example
//! ```
//! use fcgrasp_geometry::{Neighbors, PointSet};
//! // Two points facing each other, each the other's neighbour.
//! let positions = vec![[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
//! let normals = vec![[0.0, 0.0, 2.0], [0.0, 0.0, -1.0]]; // normalised on construction
//! let graph = Neighbors::from_edges(2, [(0, 1)]).unwrap();
//! let set = PointSet::new(positions, normals, graph).unwrap();
//! assert_eq!(set.len(), 2);
//! assert_eq!(set.normal(0), [0.0, 0.0, 1.0]);
//! assert_eq!(set.neighbors().of(1), &[0]);
//! ```
//!
//! Architecture invariant: this crate knows nothing about wrenches, linear programming or
//! rayon.
#![deny(missing_docs)]

pub mod com;
pub mod error;
pub mod estimate;
pub mod filter;
pub mod generators;
pub mod graph;
pub mod io;
mod load;
pub mod math;
mod mesh;
mod neighbors;
pub mod orient;
mod point_set;
mod resample;
pub mod triangles;

pub use com::CenterOfMass;
pub use error::{GeometryError, GeometryErrorKind};
pub use filter::{FeasibilityFilter, GraspFilter, NoFilter};
pub use io::{read_mesh, write_ply, write_ply_to, Format, MeshFile};
pub use load::{
    from_file, from_mesh, from_views, load, load_views, LoadOptions, Loaded, NeighborChoice,
    PreparedMesh, Resample, View, Viewpoint, DEFAULT_KNN,
};
pub use math::Vec3;
pub use mesh::Mesh;
pub use neighbors::{Asymmetry, Neighbors};
pub use orient::NormalPolicy;
pub use point_set::PointSet;
pub use resample::{resample_surface, MAX_RESAMPLE};
