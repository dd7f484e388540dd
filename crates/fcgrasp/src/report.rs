//! The serialisable reports behind the CLI's JSON: plans, exhaustive runs, inspect, check,
//! contacts, traces.
//! Verdicts and certificates serialise themselves (`fcgrasp-closure`'s `serde` feature).
//! Every field is documented here or on those types; `docs/cli.md` shows them in use.

use fcgrasp_closure::{Certificate, Verdict};
use fcgrasp_search::TraceStep;
use fcgrasp_tree::TreeTraceStep;

use crate::measure::QualityReport;
use crate::planner::Method;
#[cfg(doc)]
use crate::planner::{ExhaustiveSettings, Planner};
use fcgrasp_geometry::{Loaded, PointSet};
use serde::Serialize;

/// How a plan's epsilon search went from the first form-closure grasp to the final one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImprovementReport {
    /// `local_optimum` (no single-finger move increases the epsilon), `move_limit`,
    /// `time_limit`, or `unresolved` (the first grasp's epsilon could not be resolved).
    pub status: &'static str,
    /// Moves made.
    pub moves: usize,
    /// Exact epsilons computed.
    pub evaluations: usize,
    /// Candidate moves screened by their bound.
    pub screened: usize,
    /// The first form-closure grasp, then each grasp moved to: its epsilon, the exact
    /// epsilons computed so far, and the seconds since the plan started.
    pub path: Vec<ImprovementStep>,
    /// With [`Planner::improve_restarts`](crate::Planner::improve_restarts): each restart of
    /// the search from another seed, in order (absent without restarts).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub restarts: Vec<RestartReport>,
    /// The run whose grasp the plan kept: 0 for the first search, `i` for restart `i`
    /// (absent when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub from_restart: usize,
}

/// One restart of [`ImprovementReport::restarts`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RestartReport {
    /// The search's seed.
    pub seed: u64,
    /// How its search ended.
    pub status: PlanStatus,
    /// The epsilon of its first form-closure grasp (`null` without one).
    pub first_epsilon: Option<f64>,
    /// The epsilon its epsilon search ended at (`null` without a form-closure grasp).
    pub epsilon: Option<f64>,
    /// Seconds from the start of the plan to its end.
    pub seconds: f64,
}

/// One grasp of an [`ImprovementReport`]'s path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImprovementStep {
    /// The grasp.
    pub grasp: Vec<usize>,
    /// Its epsilon (of the plan's objective).
    pub epsilon: f64,
    /// Exact epsilons computed up to it.
    pub evaluations: usize,
    /// Seconds from the start of the plan.
    pub seconds: f64,
}

/// The answer of `fcgrasp check` for one grasp: the grasp and its verdict, whose fields
/// (`form_closure`, `po`, `pq`, `rank`, `facet`, `separating_hyperplane`, `certificate`)
/// sit beside `grasp` in the JSON (see [`Verdict`] and [`fcgrasp_closure::Certificate`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    /// The grasp tested: finger `f` at point `grasp[f]`.
    pub grasp: Vec<usize>,
    /// The closure test's verdict, with its certificate (checkable without an LP). `pq` is
    /// `null` in the JSON when the ray never leaves the hull or is infinite.
    #[serde(flatten)]
    pub verdict: Verdict,
    /// The grasp's quality (absent when not asked for).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quality: Option<QualityReport>,
}

impl CheckReport {
    /// The report of `verdict` for `grasp`, without a quality.
    pub fn new(grasp: &[usize], verdict: &Verdict) -> Self {
        CheckReport {
            grasp: grasp.to_vec(),
            verdict: verdict.clone(),
            quality: None,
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

/// Summary of a per-point confidence in `[0, 1]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfidenceReport {
    /// The smallest.
    pub min: f64,
    /// The median (nearest rank).
    pub median: f64,
    /// The mean.
    pub mean: f64,
}

impl ConfidenceReport {
    /// The summary of `values` (`None` when empty).
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Some(ConfidenceReport {
            min: v[0],
            median: v[v.len() / 2],
            mean: v.iter().sum::<f64>() / v.len() as f64,
        })
    }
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
    /// With `--normals estimate`: the estimate's confidence over the points (the local
    /// PCA's planarity, 1 on a plane): smallest, median and mean.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal_confidence: Option<ConfidenceReport>,
    /// With several views merged (`--view`): the points each view contributed, in order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub views: Vec<usize>,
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
            normal_confidence: loaded.planarity.as_deref().and_then(ConfidenceReport::of),
            views: loaded.views.clone(),
            positions: points.then(|| set.positions().to_vec()),
            normals: points.then(|| set.normals().to_vec()),
        }
    }
}

/// How a plan ended. Every status is an answer, not an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// The grasp is form-closure (and its certificate says why).
    FormClosure,
    /// The local search stopped where no move improves the index (`--method local`).
    LocalMinimum,
    /// There is no form-closure grasp: the tree was explored completely, or the contact
    /// model can never be form-closure with this many fingers, or no grasp is feasible.
    NoSolution,
    /// A budget (iterations, nodes or time) ran out first.
    BudgetExhausted,
}

/// Which budget ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BudgetKind {
    /// [`Planner::max_iterations`] (local method).
    Iterations,
    /// [`Planner::max_nodes`] (tree).
    Nodes,
    /// [`Planner::time_limit`].
    Time,
}

/// The result of [`Planner::plan`]: exactly the JSON `fcgrasp plan --json` prints.
///
/// Frames: `contacts[i].position` is relative to `center_of_mass` (the object frame);
/// `center_of_mass` is in the input's coordinates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// How it ended.
    pub status: PlanStatus,
    /// Why, for `no_solution` and `budget_exhausted`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Which budget ran out, for `budget_exhausted`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<BudgetKind>,
    /// The search that ran.
    pub method: Method,
    /// Portfolio only: the member that found the grasp or gave the proof (`sampling`,
    /// `local` or `tree`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub found_by: Option<&'static str>,
    /// The number of fingers.
    pub fingers: usize,
    /// The number of points of the object.
    pub points: usize,
    /// The seed.
    pub seed: u64,
    /// The torque scale `rho` used (the wrenches are `(f, (r x f) / rho)`).
    pub torque_scale: f64,
    /// The grasp, finger `f` at point `grasp[f]`: the form-closure grasp, the local
    /// minimum, or (local method, budget exhausted) the last grasp; `null` otherwise.
    pub grasp: Option<Vec<usize>>,
    /// The grasp's contacts, in finger order (empty without a grasp).
    pub contacts: Vec<ContactReport>,
    /// The centre of mass used, in the input's coordinates.
    pub center_of_mass: [f64; 3],
    /// Local-search moves, over all starts and (tree) all nodes.
    pub iterations: usize,
    /// Closure tests run.
    pub fc_tests: usize,
    /// Node searches (tree) or searches (local) that ended in a local minimum.
    pub local_minima: usize,
    /// Tree nodes whose local search ran (0 for the local method).
    pub nodes_expanded: usize,
    /// The deepest tree node searched (the root is 0).
    pub max_depth: usize,
    /// The search trace (empty when not recorded). Local method: the chosen start's
    /// iterations. Tree: every node search's steps, concatenated. Portfolio: the tree's,
    /// or the winning local search's (or the one step of the winning random grasp). Cut to
    /// its first and last steps by [`Planner::trace_cap`].
    pub trace: Vec<TraceEntry>,
    /// Trace steps left out by [`Planner::trace_cap`] (between the kept first and last
    /// steps; absent when none were).
    #[serde(skip_serializing_if = "is_zero")]
    pub trace_omitted: usize,
    /// The grasp's certificate (`null` without a grasp).
    pub certificate: Option<Certificate>,
    /// With a hand: one array per finger of its actuated joint angles (radians, chain
    /// order) that put the fingertip on its contact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_angles: Option<Vec<Vec<f64>>>,
    /// With a hand: where its palm is and where its links are (absent without a hand).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hand: Option<HandReport>,
    /// With several palm poses: how the pose was chosen (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub palm_poses: Option<PoseSearchReport>,
    /// The quality of `grasp` (absent when there is no grasp).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quality: Option<QualityReport>,
    /// What the plan optimised once it had a form-closure grasp.
    pub objective: &'static str,
    /// The floor on the grasp's epsilon_l1 the plan was asked for (absent without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_epsilon: Option<f64>,
    /// How the epsilon search improved the first form-closure grasp (absent with the
    /// `first` objective, or without a form-closure grasp).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub improvement: Option<ImprovementReport>,
    /// Wall time of the search, in seconds (the only field that varies between runs).
    pub elapsed_seconds: f64,
    /// The grasp's full verdict, for library users (not serialised).
    #[serde(skip)]
    pub verdict: Option<Verdict>,
}

/// A pose in the object frame: `x_O = R x + t`, `R` the unit quaternion
/// `(w, x, y, z)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseReport {
    /// `t`.
    pub translation: [f64; 3],
    /// `R` as a unit quaternion, `[w, x, y, z]` with `w >= 0`.
    pub quaternion: [f64; 4],
}

impl PoseReport {
    /// The report of `pose`.
    pub fn of(pose: &fcgrasp_kinematics::Pose) -> PoseReport {
        PoseReport {
            translation: pose.translation,
            quaternion: fcgrasp_kinematics::transform::to_quaternion(&pose.rotation),
        }
    }
}

/// How a plan over palm poses chose its pose ([`crate::PalmPlacement`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseSearchReport {
    /// Poses planned.
    pub tried: usize,
    /// Of them, those with a form-closure grasp.
    pub form_closure: usize,
    /// The index of the pose kept (its plan is this plan).
    pub chosen: usize,
    /// Closure tests over all poses (the plan's own `fc_tests` are the kept pose's).
    pub fc_tests: usize,
}

/// Where a plan puts the hand: its palm pose, and for each finger the positions of its
/// joints in the chosen configuration ([`Plan::joint_angles`]), all in the object frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HandReport {
    /// The palm frame's pose in the object frame.
    pub palm: PoseReport,
    /// True when the plan checked collisions (the default).
    pub collisions: bool,
    /// The clearance kept between the links and the object (absent without collision
    /// checks).
    pub clearance: Option<f64>,
    /// False when the palm itself is too close to the object: then no finger could take
    /// any point.
    pub palm_clear: bool,
    /// Each finger's fingertip radius: its fingertip point is the contact plus this along
    /// the normal (0 without collision checks).
    pub tip_radius: Vec<f64>,
    /// For each finger of the grasp, the origin of its base, of every joint in chain
    /// order, and its fingertip point (empty without a grasp).
    pub link_points: Vec<Vec<[f64; 3]>>,
}

/// The result of [`Planner::exhaustive`]: the JSON of `fcgrasp exhaustive --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExhaustiveReport {
    /// `form_closure` or `no_solution`.
    pub status: PlanStatus,
    /// The number of fingers.
    pub fingers: usize,
    /// The number of points of the object.
    pub points: usize,
    /// The size of the search space: `C(N, n)` grasps with interchangeable fingers; with a
    /// hand, the product of every finger's reachable point count (an upper bound on the
    /// ordered assignments).
    pub search_space: u64,
    /// The lexicographically first form-closure grasp, or `null`.
    pub grasp: Option<Vec<usize>>,
    /// Its contacts.
    pub contacts: Vec<ContactReport>,
    /// The centre of mass used, in the input's coordinates.
    pub center_of_mass: [f64; 3],
    /// Grasps tested in enumeration order up to the first form-closure one (all of them
    /// when there is none, or with `count_all`).
    pub grasps_tested: u64,
    /// With `count_all`: the number of form-closure grasps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub form_closure_count: Option<u64>,
    /// The grasp's certificate.
    pub certificate: Option<Certificate>,
    /// With a hand: the grasp's joint angles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_angles: Option<Vec<Vec<f64>>>,
    /// Wall time, in seconds.
    pub elapsed_seconds: f64,
}

/// One trace step as a plan entry.
pub(crate) fn entry(
    iteration: usize,
    step: &TraceStep,
    node: Option<usize>,
    local_minimum: Option<bool>,
) -> TraceEntry {
    TraceEntry {
        iteration,
        grasp: step.grasp.clone(),
        po: step.po,
        pq: step.pq.filter(|v| v.is_finite()),
        form_closure: step.form_closure,
        node,
        local_minimum,
    }
}

/// The tree's (possibly capped) trace as plan entries: `iteration` is the position in the
/// whole concatenation, so the kept tail continues after the `omitted` steps.
pub(crate) fn tree_trace(trace: &[TreeTraceStep], omitted: usize) -> Vec<TraceEntry> {
    // A cut trace is full: its first half is the head, its second half the tail.
    let head = if omitted > 0 {
        trace.len() / 2
    } else {
        trace.len()
    };
    trace
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let iteration = if i < head { i } else { i + omitted };
            entry(iteration, &t.step, Some(t.node), Some(t.local_minimum))
        })
        .collect()
}

/// A local search's trace as plan entries.
pub(crate) fn local_trace(trace: &[TraceStep]) -> Vec<TraceEntry> {
    trace
        .iter()
        .map(|t| entry(t.iteration, t, None, None))
        .collect()
}

/// Keeps the first `cap / 2` and the last `cap - cap / 2` entries; also returns how many
/// were left out.
pub(crate) fn cap(mut trace: Vec<TraceEntry>, cap: Option<usize>) -> (Vec<TraceEntry>, usize) {
    let Some(cap) = cap else {
        return (trace, 0);
    };
    if trace.len() <= cap {
        return (trace, 0);
    }
    let omitted = trace.len() - cap;
    trace.drain(cap / 2..cap / 2 + omitted);
    (trace, omitted)
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}
