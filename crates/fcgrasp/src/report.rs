//! The serialisable reports behind the CLI's JSON: inspect, check, contacts, traces,
//! certificates. Every field is documented here; `docs/cli.md` shows them in use.

use fcgrasp_closure::{Certificate, Verdict};
use fcgrasp_geometry::{Loaded, PointSet};
use fcgrasp_wrench::Wrench;
use serde::Serialize;

/// A closure verdict's certificate, as JSON: `{"kind": "form_closure", "alpha": [...],
/// "residual": r}` or `{"kind": "not_form_closure", "direction": [6 numbers], "max_dot": d}`
/// (see [`fcgrasp_closure::Certificate`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CertificateReport {
    /// `alpha_i > 0`, `sum alpha_i = 1`, `||W alpha|| = residual`: one coefficient per
    /// primitive wrench, in grasp order (finger 0's wrenches first).
    FormClosure {
        /// The coefficients.
        alpha: Vec<f64>,
        /// `||W alpha||`.
        residual: f64,
    },
    /// A unit `e` in wrench space with `e.w_i <= max_dot` for every primitive wrench.
    NotFormClosure {
        /// The direction `e`.
        direction: Wrench,
        /// `max_i e.w_i`.
        max_dot: f64,
    },
}

impl From<&Certificate> for CertificateReport {
    fn from(c: &Certificate) -> Self {
        match c {
            Certificate::FormClosure { alpha, residual } => CertificateReport::FormClosure {
                alpha: alpha.clone(),
                residual: *residual,
            },
            Certificate::NotFormClosure { direction, max_dot } => {
                CertificateReport::NotFormClosure {
                    direction: *direction,
                    max_dot: *max_dot,
                }
            }
        }
    }
}

/// The answer of `fcgrasp check` for one grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    /// The grasp tested: finger `f` at point `grasp[f]`.
    pub grasp: Vec<usize>,
    /// Whether the grasp is form-closure.
    pub form_closure: bool,
    /// `||PO||`, the distance from the centroid of the primitive wrenches to the origin.
    pub po: f64,
    /// `||PQ||`, the distance from the centroid to the hull's boundary along the ray
    /// towards the origin; `null` when the ray never leaves the hull (and when it is
    /// infinite, which JSON cannot hold: the centroid at the origin with rank 6).
    pub pq: Option<f64>,
    /// The rank of the primitive wrenches (6 is needed for form-closure).
    pub rank: usize,
    /// The facet normal `e` of eq. 3.4 (`e.(w - P) = 1`), or `null` when there is none.
    pub facet: Option<Wrench>,
    /// The unit normal of the separating hyperplane through the origin (eq. 4.1).
    pub separating_hyperplane: Wrench,
    /// The verdict's witness, checkable without an LP.
    pub certificate: CertificateReport,
}

impl CheckReport {
    /// The report of `verdict` for `grasp`.
    pub fn new(grasp: &[usize], verdict: &Verdict) -> Self {
        CheckReport {
            grasp: grasp.to_vec(),
            form_closure: verdict.form_closure,
            po: verdict.po,
            pq: verdict.pq.filter(|v| v.is_finite()),
            rank: verdict.rank,
            facet: verdict.facet,
            separating_hyperplane: verdict.separating_hyperplane,
            certificate: (&verdict.certificate).into(),
        }
    }
}

/// One finger's contact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactReport {
    /// The point's index in the object's point list.
    pub index: usize,
    /// Its position relative to the centre of mass used (the object frame).
    pub position: [f64; 3],
    /// Its outward unit normal.
    pub normal: [f64; 3],
}

impl ContactReport {
    /// The contacts of `grasp` on `set`, in finger order. Indices must be in range.
    pub fn of(set: &PointSet, grasp: &[usize]) -> Vec<ContactReport> {
        grasp
            .iter()
            .filter(|&&i| i < set.len())
            .map(|&i| ContactReport {
                index: i,
                position: set.position(i),
                normal: set.normal(i),
            })
            .collect()
    }
}

/// One step of a search trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraceEntry {
    /// For the local search, the iteration (0 is the initial grasp). For the tree, the
    /// step's position in the concatenation of every node search's trace.
    pub iteration: usize,
    /// The grasp at this step.
    pub grasp: Vec<usize>,
    /// Its `||PO||`.
    pub po: f64,
    /// Its `||PQ||` (`null` when unbounded).
    pub pq: Option<f64>,
    /// Whether it is form-closure.
    pub form_closure: bool,
    /// Tree only: the node whose local search made this step (0 is the root).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub node: Option<usize>,
    /// Tree only: true on the last step of a node search that ended in a local minimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub local_minimum: Option<bool>,
}

/// Neighbour-degree statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DegreeReport {
    /// The smallest degree.
    pub min: usize,
    /// The largest degree.
    pub max: usize,
    /// The mean degree.
    pub mean: f64,
}

/// The answer of `fcgrasp inspect`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectReport {
    /// The object as given (`builtin:NAME` or the path).
    pub object: String,
    /// The file format read (`null` for a built-in object).
    pub format: Option<&'static str>,
    /// The number of points.
    pub points: usize,
    /// The number of faces of the mesh (0 for a point cloud).
    pub faces: usize,
    /// Neighbour degrees.
    pub degree: DegreeReport,
    /// The number of neighbour edges.
    pub edges: usize,
    /// Whether the mesh is closed (every edge in exactly two faces).
    pub closed: bool,
    /// The centre of mass used, in the input's coordinates.
    pub center_of_mass: [f64; 3],
    /// The object's radius about it, `max_i ||r_i||`.
    pub radius: f64,
    /// File vertices merged into others (STL).
    pub merged_vertices: usize,
    /// File faces dropped as degenerate (STL).
    pub dropped_faces: usize,
    /// Whether the closed mesh wound inward, so derived normals were negated.
    pub winding_flipped: bool,
    /// With `--points`: every point's position relative to the centre of mass, in index
    /// order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub positions: Option<Vec<[f64; 3]>>,
    /// With `--points`: every point's outward unit normal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normals: Option<Vec<[f64; 3]>>,
}

impl InspectReport {
    /// The report of a loaded object named `object`, with the point list when `points`.
    pub fn new(object: &str, loaded: &Loaded, points: bool) -> Self {
        let set = &loaded.set;
        let (min, max, mean) = set.neighbors().degree_stats().unwrap_or((0, 0, 0.0));
        InspectReport {
            object: object.to_owned(),
            format: loaded.format.map(|f| f.name()),
            points: set.len(),
            faces: loaded.mesh.faces.len(),
            degree: DegreeReport { min, max, mean },
            edges: set.neighbors().edge_count(),
            closed: loaded.closed,
            center_of_mass: set.center_of_mass(),
            radius: set.radius(),
            merged_vertices: loaded.merged_vertices,
            dropped_faces: loaded.dropped_faces,
            winding_flipped: loaded.winding_flipped,
            positions: points.then(|| set.positions().to_vec()),
            normals: points.then(|| set.normals().to_vec()),
        }
    }
}
