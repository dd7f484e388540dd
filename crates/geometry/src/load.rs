//! The one entry point from a file (or a generated mesh) to a [`PointSet`].
//!
//! The rules it follows are documented on [`from_mesh`].

use std::path::Path;
use std::str::FromStr;

use crate::com::CenterOfMass;
use crate::error::{GeometryError, GeometryErrorKind};
use crate::estimate;
use crate::graph;
use crate::io::{self, Format};
use crate::math::{self, Vec3};
use crate::mesh::Mesh;
use crate::orient::{self, NormalPolicy};
use crate::point_set::PointSet;
use crate::resample::resample_surface;

/// The number of nearest neighbours `Auto` uses for point clouds and resampled meshes.
pub const DEFAULT_KNN: usize = 4;

/// Where the neighbour graph comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NeighborChoice {
    /// Face edges when the mesh has faces and is not resampled, else `Knn(DEFAULT_KNN)`.
    #[default]
    Auto,
    /// The mesh's face edges (an error when there are none, or when resampling).
    Faces,
    /// The symmetrised k nearest neighbours ([`graph::knn`]).
    Knn(usize),
}

impl FromStr for NeighborChoice {
    type Err = GeometryError;

    /// Parses `auto`, `faces` or `knn:K` with `K >= 1`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |message: String| {
            GeometryError::from(GeometryErrorKind::InvalidParameter {
                name: "neighbors",
                message,
            })
        };
        match s.trim() {
            "auto" => Ok(NeighborChoice::Auto),
            "faces" => Ok(NeighborChoice::Faces),
            t => {
                let k = t
                    .strip_prefix("knn:")
                    .ok_or_else(|| bad(format!("'{s}': expected faces or knn:K")))?;
                match k.trim().parse::<usize>() {
                    Ok(k) if k >= 1 => Ok(NeighborChoice::Knn(k)),
                    _ => Err(bad(format!(
                        "'{s}': K in knn:K must be a whole number of at least 1"
                    ))),
                }
            }
        }
    }
}

/// Resampling: `points` points drawn uniformly by area, seeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resample {
    /// How many points to draw (at least 1).
    pub points: usize,
    /// The seed of the `ChaCha8Rng` that draws them.
    pub seed: u64,
}

/// How to turn a mesh into a point set.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoadOptions {
    /// The centre of mass (default: the origin).
    pub center_of_mass: CenterOfMass,
    /// The neighbour graph (default: `Auto`).
    pub neighbors: NeighborChoice,
    /// Resample the surface (default: no, use the mesh's vertices).
    pub resample: Option<Resample>,
    /// What to do with the normals of an open mesh or a point cloud (default: refuse
    /// suspicious ones, [`NormalPolicy::Check`]; see [`crate::orient`]).
    pub normals: NormalPolicy,
    /// The sensor's position, in the input's coordinates: every normal is turned to face
    /// it (`n . (v - p) >= 0`), the orientation of a single camera view, instead of the
    /// checks of [`LoadOptions::normals`] (whose `estimate` still supplies the normals).
    /// `None` (the default): no viewpoint. A viewpoint inside the object turns every normal
    /// inward, so there is no implicit one, and a file's own (a PCD's `VIEWPOINT`) is used
    /// only when asked for ([`Viewpoint::File`]).
    pub viewpoint: Option<Viewpoint>,
}

/// Where [`LoadOptions::viewpoint`] is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Viewpoint {
    /// This point, in the input's coordinates.
    At(Vec3),
    /// The one the file states (a PCD's `VIEWPOINT` translation); a file that states none
    /// is refused ([`GeometryErrorKind::NoViewpoint`]).
    File,
}

impl FromStr for Viewpoint {
    type Err = GeometryError;

    /// `file`, or three finite numbers `X,Y,Z`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.trim() == "file" {
            return Ok(Viewpoint::File);
        }
        let bad = || -> GeometryError {
            GeometryErrorKind::InvalidParameter {
                name: "viewpoint",
                message: format!("'{s}': expected file or three finite numbers X,Y,Z"),
            }
            .into()
        };
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let [x, y, z] = parts[..] else {
            return Err(bad());
        };
        let mut p = [0.0; 3];
        for (slot, text) in p.iter_mut().zip([x, y, z]) {
            *slot = text
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(bad)?;
        }
        Ok(Viewpoint::At(p))
    }
}

/// A loaded object.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    /// The validated point set, relative to the centre of mass.
    pub set: PointSet,
    /// The mesh as read (input coordinates, file normals if any). Without resampling,
    /// point `i` of `set` is vertex `i` of this mesh.
    pub mesh: Mesh,
    /// Whether the mesh is closed ([`Mesh::is_closed`]).
    pub closed: bool,
    /// Vertices of the file merged into others (STL only; see [`io::MeshFile`]).
    pub merged_vertices: usize,
    /// Faces of the file dropped as degenerate (STL only; see [`io::MeshFile`]).
    pub dropped_faces: usize,
    /// True when the mesh is closed and its faces wind inward (negative signed volume),
    /// so the normals derived from the winding were negated.
    pub winding_flipped: bool,
    /// The file format, `None` for a mesh given directly to [`from_mesh`].
    pub format: Option<Format>,
    /// Normals negated by [`LoadOptions::normals`] (`flip` or `reorient`; 0 otherwise).
    pub normals_flipped: usize,
    /// With `--normals estimate`: each point's planarity, the estimate's confidence (1 on a
    /// plane, 0 for an isotropic blob; [`crate::estimate`]), in point order.
    pub planarity: Option<Vec<f64>>,
    /// With several views ([`from_views`]): the number of points each view contributed, in
    /// order (view `v`'s points follow those of views `0..v`). Empty for one input.
    pub views: Vec<usize>,
}

/// One view of a scan merged by [`from_views`]: its points (a cloud, or a mesh whose faces
/// serve as neighbour edges) and the sensor's position when it was taken.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// The points, in the common coordinates of every view (registered).
    pub mesh: Mesh,
    /// The sensor's position, in the same coordinates.
    pub viewpoint: Vec3,
}

/// Reads the file at `path` ([`io::read_mesh`]) and builds the point set ([`from_file`]).
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded, GeometryError> {
    from_file(io::read_mesh(path)?, opts)
}

/// Builds the point set of a file already read ([`io::read_mesh`]): [`from_mesh`], with the
/// file's own viewpoint for [`Viewpoint::File`] and its merge counts and format in the
/// [`Loaded`]. A caller that loads one file under many options (a batch of plans) reads it
/// once and builds from a copy each time.
pub fn from_file(file: io::MeshFile, opts: &LoadOptions) -> Result<Loaded, GeometryError> {
    from_file_memo(file, &Memo::default(), opts)
}

/// [`from_file`] with the mesh's own checks taken from `memo`.
fn from_file_memo(
    file: io::MeshFile,
    memo: &Memo,
    opts: &LoadOptions,
) -> Result<Loaded, GeometryError> {
    let mut opts = *opts;
    if opts.viewpoint == Some(Viewpoint::File) {
        let v = file.viewpoint.ok_or(GeometryErrorKind::NoViewpoint)?;
        opts.viewpoint = Some(Viewpoint::At(v));
    }
    let mut loaded = build(file.mesh, memo, &opts, None)?;
    loaded.merged_vertices = file.merged_vertices;
    loaded.dropped_faces = file.dropped_faces;
    loaded.format = Some(file.format);
    Ok(loaded)
}

/// A file read once and checked once, to build point sets from under many load options
/// (a batch of plans on one object): [`load`](Self::load) gives exactly what
/// [`from_file`] gives for a copy of the file, without repeating the checks that depend on
/// the mesh alone (its validity, closedness, orientation and winding: a third of an entry's
/// time on a YCB mesh resampled to 3000 points). The file is private, so the kept checks
/// always describe it.
#[derive(Debug)]
pub struct PreparedMesh {
    file: io::MeshFile,
    memo: Memo,
}

impl PreparedMesh {
    /// Keeps `file`; nothing is checked until the first [`load`](Self::load).
    pub fn new(file: io::MeshFile) -> Self {
        PreparedMesh {
            file,
            memo: Memo::default(),
        }
    }

    /// The file as read.
    pub fn file(&self) -> &io::MeshFile {
        &self.file
    }

    /// [`from_file`] of a copy of the file with `opts`.
    pub fn load(&self, opts: &LoadOptions) -> Result<Loaded, GeometryError> {
        from_file_memo(self.file.clone(), &self.memo, opts)
    }
}

/// The checks of a mesh that do not depend on the load options, once computed (a failed
/// check is not kept: it fails again, with its error, on the next build).
#[derive(Debug, Default)]
struct Memo {
    facts: std::sync::OnceLock<Facts>,
    open: std::sync::OnceLock<orient::OpenWinding>,
}

/// Rules 1 to 3 of [`from_mesh`] for one mesh.
#[derive(Debug, Clone, Copy)]
struct Facts {
    closed: bool,
    /// -1 when the closed mesh's faces wind inward, else 1.
    winding_sign: f64,
}

impl Facts {
    fn of(mesh: &Mesh) -> Result<Facts, GeometryError> {
        mesh.validate()?;
        let closed = mesh.is_closed();
        let mut winding_sign = 1.0;
        if closed {
            mesh.check_orientation()?;
            if mesh.signed_volume() < 0.0 {
                winding_sign = -1.0;
            }
        }
        Ok(Facts {
            closed,
            winding_sign,
        })
    }
}

/// Reads each view's file ([`io::read_mesh`]) with its viewpoint ([`Viewpoint::File`]: the
/// file's own) and merges them ([`from_views`]). The counts of merged vertices and dropped
/// faces add up over the files; [`Loaded::format`] is the first file's.
pub fn load_views(
    views: &[(&Path, Viewpoint)],
    opts: &LoadOptions,
) -> Result<Loaded, GeometryError> {
    let mut merged_vertices = 0;
    let mut dropped_faces = 0;
    let mut format = None;
    let mut read = Vec::with_capacity(views.len());
    for &(path, viewpoint) in views {
        let file = io::read_mesh(path)?;
        let viewpoint = match viewpoint {
            Viewpoint::At(v) => v,
            Viewpoint::File => file.viewpoint.ok_or(GeometryErrorKind::NoViewpoint)?,
        };
        merged_vertices += file.merged_vertices;
        dropped_faces += file.dropped_faces;
        format.get_or_insert(file.format);
        read.push(View {
            mesh: file.mesh,
            viewpoint,
        });
    }
    let mut loaded = from_views(read, opts)?;
    loaded.merged_vertices = merged_vertices;
    loaded.dropped_faces = dropped_faces;
    loaded.format = format;
    Ok(loaded)
}

/// Merges several views of one object, registered in common coordinates, into one point
/// set: the points of every view in order, one neighbour graph over all of them, normals
/// from the files or estimated over the merged points (`--normals estimate`, so a point's
/// neighbours may come from any view), and each normal turned to face its own view's
/// sensor, `n . (v_view - p) >= 0` (the rule of [`LoadOptions::viewpoint`], point by
/// point; `opts.viewpoint` is ignored). The centre of mass is resolved on the merged
/// points. Faces, if any, are kept with their indices shifted, so `faces` neighbours work.
///
/// Refused: no views, resampling (it would lose which view a point came from), and a
/// view without normals unless they are estimated ([`GeometryErrorKind::MissingNormals`]).
/// A single view gives what [`from_mesh`] gives with that viewpoint.
pub fn from_views(views: Vec<View>, opts: &LoadOptions) -> Result<Loaded, GeometryError> {
    let invalid = |message: &str| -> GeometryError {
        GeometryErrorKind::InvalidParameter {
            name: "views",
            message: message.into(),
        }
        .into()
    };
    if views.is_empty() {
        return Err(invalid("no views to merge"));
    }
    if opts.resample.is_some() {
        return Err(invalid(
            "several views cannot be resampled; load them as points",
        ));
    }
    let estimate = matches!(opts.normals, NormalPolicy::Estimate { .. });
    let total: usize = views.iter().map(|v| v.mesh.positions.len()).sum();
    let mut mesh = Mesh {
        positions: Vec::with_capacity(total),
        normals: Some(Vec::with_capacity(total)),
        faces: Vec::new(),
    };
    let mut viewpoints = Vec::with_capacity(total);
    let mut sizes = Vec::with_capacity(views.len());
    for view in views {
        let offset = mesh.positions.len();
        let n = view.mesh.positions.len();
        match (&mut mesh.normals, view.mesh.normals) {
            (Some(all), Some(given)) => all.extend(given),
            (all, _) => {
                if !estimate {
                    return Err(GeometryErrorKind::MissingNormals { points: n }.into());
                }
                *all = None;
            }
        }
        if !view.mesh.faces.is_empty() {
            let shift = u32::try_from(offset)
                .map_err(|_| invalid("too many points for face indices (u32)"))?;
            for face in view.mesh.faces {
                let shifted: Option<Vec<u32>> =
                    face.iter().map(|&i| i.checked_add(shift)).collect();
                mesh.faces.push(
                    shifted.ok_or_else(|| invalid("too many points for face indices (u32)"))?,
                );
            }
        }
        mesh.positions.extend(view.mesh.positions);
        viewpoints.extend(std::iter::repeat_n(view.viewpoint, n));
        sizes.push(n);
    }
    let mut loaded = build(mesh, &Memo::default(), opts, Some(&viewpoints))?;
    loaded.views = sizes;
    Ok(loaded)
}

/// Builds the point set from a mesh.
///
/// Rules, in order:
/// 1. The mesh is validated ([`Mesh::validate`]).
/// 2. `closed` = the mesh has faces and every edge has exactly two ([`Mesh::is_closed`]).
///    A closed mesh must be consistently oriented, else
///    [`GeometryErrorKind::InconsistentOrientation`]. Its signed volume says which way its
///    winding points; inward winding (`V < 0`) is recorded in [`Loaded::winding_flipped`]
///    and the normals derived from it are negated, so they point out.
/// 3. Points and normals: without resampling, the mesh's vertices, with the file's
///    normals, or else area-weighted vertex normals from the faces
///    ([`Mesh::area_weighted_normals`]; a vertex no face of non-zero area touches is
///    [`GeometryErrorKind::UndeterminedNormal`]). With [`Resample`], points drawn uniformly
///    by area on the faces with face normals ([`resample_surface`]).
/// 4. Orientation check on a closed mesh with normals from the file: a normal whose dot
///    product with the outward area-weighted normal at its vertex is negative points into
///    the solid; any such normal is [`GeometryErrorKind::InwardNormals`] (it counts them and
///    names the first), because a grasp planned on inverted normals would be silently wrong.
///    Open meshes and point clouds have no inside: their normals go through
///    [`LoadOptions::normals`] after the neighbour graph is built, which by default
///    refuses normals that look inconsistent or inward ([`crate::orient`]): by the faces'
///    winding when the normals come from it, else by the points and their neighbours.
///    `Estimate` replaces the normals by local PCA ([`crate::estimate`]), oriented
///    consistently and outward; a point cloud without normals needs it
///    ([`GeometryErrorKind::MissingNormals`] otherwise). A [`LoadOptions::viewpoint`]
///    orients every normal toward it instead (closed meshes included).
/// 5. Neighbours ([`NeighborChoice`]): `Auto` takes the face edges when there are faces and
///    no resampling, else `knn:4`.
/// 6. The centre of mass ([`CenterOfMass::resolve`]) is subtracted.
pub fn from_mesh(mesh: Mesh, opts: &LoadOptions) -> Result<Loaded, GeometryError> {
    build(mesh, &Memo::default(), opts, None)
}

/// [`from_mesh`], with the mesh's own checks taken from `memo` (and kept there), and one
/// viewpoint per point (several views) in place of `opts.viewpoint` when given.
fn build(
    mesh: Mesh,
    memo: &Memo,
    opts: &LoadOptions,
    viewpoints: Option<&[Vec3]>,
) -> Result<Loaded, GeometryError> {
    let facts = match memo.facts.get() {
        Some(f) => *f,
        None => {
            let f = Facts::of(&mesh)?;
            let _ = memo.facts.set(f);
            f
        }
    };
    let Facts {
        closed,
        winding_sign,
    } = facts;
    let winding_flipped = winding_sign < 0.0;

    let (positions, normals) = match opts.resample {
        Some(r) => {
            if mesh.faces.is_empty() {
                return Err(GeometryErrorKind::InvalidParameter {
                    name: "resample",
                    message: "resampling needs a mesh with faces; this one is a point cloud".into(),
                }
                .into());
            }
            resample_surface(&mesh, r.points, r.seed, winding_sign)?
        }
        None => {
            let outward = || -> Vec<Vec3> {
                mesh.area_weighted_normals()
                    .into_iter()
                    .map(|n| math::scale(n, winding_sign))
                    .collect()
            };
            let estimate = matches!(opts.normals, NormalPolicy::Estimate { .. });
            let normals = match &mesh.normals {
                // Replaced by the estimate below.
                _ if estimate => vec![[0.0, 0.0, 1.0]; mesh.positions.len()],
                Some(given) => {
                    if closed {
                        check_given_normals(given, &outward())?;
                    }
                    given.clone()
                }
                None if mesh.faces.is_empty() => {
                    return Err(GeometryErrorKind::MissingNormals {
                        points: mesh.positions.len(),
                    }
                    .into());
                }
                None => {
                    let derived = outward();
                    if let Some(index) = derived.iter().position(|&n| math::normalize(n).is_none())
                    {
                        return Err(GeometryErrorKind::UndeterminedNormal { index }.into());
                    }
                    derived
                }
            };
            (mesh.positions.clone(), normals)
        }
    };

    let neighbors = match (opts.neighbors, opts.resample.is_some()) {
        (NeighborChoice::Faces, true) => {
            return Err(GeometryErrorKind::InvalidParameter {
                name: "neighbors",
                message: "resampled points have no faces; use knn:K".into(),
            }
            .into())
        }
        (NeighborChoice::Faces, false) if mesh.faces.is_empty() => {
            return Err(GeometryErrorKind::InvalidParameter {
                name: "neighbors",
                message: "the object has no faces (a point cloud); use knn:K".into(),
            }
            .into())
        }
        (NeighborChoice::Faces, false) => mesh.edge_graph()?,
        (NeighborChoice::Auto, false) if !mesh.faces.is_empty() => mesh.edge_graph()?,
        (NeighborChoice::Auto, _) => graph::knn(&positions, DEFAULT_KNN)?,
        (NeighborChoice::Knn(k), _) => graph::knn(&positions, k)?,
    };

    let mut normals = normals;
    let mut planarity = None;
    if let NormalPolicy::Estimate { k } = opts.normals {
        let (estimated, confidence) = estimate::estimate(&positions, k)?;
        normals = estimated;
        planarity = Some(confidence);
    }
    let from_winding = opts.resample.is_some() || mesh.normals.is_none();
    let normals_flipped = if let Some(viewpoints) = viewpoints {
        orient::toward_each(viewpoints, &positions, &mut normals)
    } else if let Some(v) = opts.viewpoint {
        let Viewpoint::At(v) = v else {
            return Err(GeometryErrorKind::NoViewpoint.into());
        };
        orient::toward(v, &positions, &mut normals)
    } else if closed || matches!(opts.normals, NormalPolicy::Estimate { .. }) {
        0
    } else if !mesh.faces.is_empty() && from_winding {
        orient::apply_winding_memo(
            opts.normals,
            &mesh,
            &memo.open,
            &positions,
            &mut normals,
            &neighbors,
        )?
    } else {
        orient::apply(opts.normals, &positions, &mut normals, &neighbors)?
    };

    let com = opts.center_of_mass.resolve(&mesh, &positions)?;
    let set = PointSet::with_center_of_mass(positions, normals, neighbors, com)?;
    Ok(Loaded {
        set,
        mesh,
        closed,
        merged_vertices: 0,
        dropped_faces: 0,
        winding_flipped,
        format: None,
        normals_flipped,
        planarity,
        views: Vec::new(),
    })
}

/// Rule 4: no given normal may point into a closed mesh.
fn check_given_normals(given: &[Vec3], outward: &[Vec3]) -> Result<(), GeometryError> {
    let mut inward = 0;
    let mut first = None;
    let mut total = 0;
    for (i, (g, o)) in given.iter().zip(outward).enumerate() {
        let (Some(g), Some(o)) = (math::normalize(*g), math::normalize(*o)) else {
            continue;
        };
        total += 1;
        if math::dot(g, o) < 0.0 {
            inward += 1;
            first.get_or_insert(i);
        }
    }
    match first {
        Some(first) => Err(GeometryErrorKind::InwardNormals {
            inward,
            total,
            first,
        }
        .into()),
        None => Ok(()),
    }
}
