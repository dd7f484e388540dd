//! The tree's options, outcomes, counters and errors: what goes into a search and what
//! comes out (the search itself is in `crate::tree`).

use std::sync::Arc;
use std::time::Duration;

use fcgrasp_closure::Verdict;
use fcgrasp_search::{PointMask, SearchError, SearchOptions, TraceStep};
use fcgrasp_wrench::ContactModel;

/// The smallest side tolerance the tree uses: a point's wrench counts as strictly on a side
/// of the separating hyperplane only beyond this distance, absolute (wrenches are O(1):
/// unit forces, torques divided by the object's radius; not to be confused with the closure
/// test's relative `fcgrasp_closure::Tolerances::separation`). The tree raises it per node to the
/// largest `e.w` of the local-minimum grasp, so that grasp is always excluded (see
/// `docs/tree.md`); the largest value used is reported in [`TreeStats::max_tolerance`].
pub const SIDE_TOLERANCE: f64 = 1e-9;

/// The default [`TreeOptions::root_probes`]. Measured (`cargo xtask bench ycb`): on the 78
/// YCB objects random sampling reached a first form-closure grasp in a median of 45, 9 and
/// 3 closure tests (7 frictionless, 3 and 4 frictional fingers), several times faster than
/// the root's local search; 16 probes cost about 16 us frictionless (and about 10 us each
/// with 4 x 20 cone edges) on instances where they find nothing.
pub const ROOT_PROBES: usize = 16;

/// Options of the tree search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeOptions {
    /// The local search run at every node.
    pub search: SearchOptions,
    /// Local-search starts per node (the best one refines the node).
    pub starts_per_node: usize,
    /// [`SearchOptions::probes`] at the root: random grasps closure-tested before the
    /// root's local search (below the root, `search.probes` applies). A form-closure probe
    /// ends the search at once; otherwise the best probe starts the local search, and the
    /// tree goes on as in the thesis, so completeness is untouched. Default
    /// [`ROOT_PROBES`]; 0 is the thesis's tree.
    pub root_probes: usize,
    /// Stop with [`Outcome::BudgetExhausted`] after this many node searches.
    pub max_nodes: Option<usize>,
    /// Stop with [`Outcome::BudgetExhausted`] after this long.
    pub time_limit: Option<Duration>,
    /// Keep a [`NodeRecord`] per node.
    pub record_tree: bool,
    /// The base side tolerance, absolute (at least [`SIDE_TOLERANCE`] is sensible).
    pub side_tolerance: f64,
    /// Keep at most this many steps of the concatenated trace (when the node searches record
    /// traces): the first half and the last half, counting the steps left out in
    /// [`TreeResult::trace_omitted`], so a long search's memory does not grow with its
    /// running time. `None` keeps every step.
    pub trace_cap: Option<usize>,
    /// Before searching a node below the root, test whether the primitive wrenches of all
    /// its points together positively span R^6; if they do not, no grasp of the node can,
    /// and the node is a leaf ([`NodeResult::Pruned`]). Exact (it only removes nodes
    /// without form-closure grasps), and one closure test per node.
    pub prune_union: bool,
}

impl Default for TreeOptions {
    fn default() -> Self {
        TreeOptions {
            search: SearchOptions::default(),
            starts_per_node: 1,
            root_probes: ROOT_PROBES,
            max_nodes: None,
            time_limit: None,
            record_tree: false,
            trace_cap: None,
            side_tolerance: SIDE_TOLERANCE,
            prune_union: true,
        }
    }
}

/// Why there is no solution.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NoSolutionReason {
    /// Fewer fingers than the contact model can ever make form-closure (7 frictionless,
    /// 3 frictional, in 3-D); answered without searching.
    TooFewFingers {
        /// Fingers asked for.
        fingers: usize,
        /// The minimum.
        required: usize,
    },
    /// Every node of the tree was explored.
    TreeExhausted,
    /// No grasp at all meets the allowed sets and the per-finger filter.
    NoFeasibleGrasp,
    /// Every node of the tree was explored, but the filter also constrains whole grasps
    /// ([`FeasibilityFilter::grasp_filter`](fcgrasp_search::FeasibilityFilter::grasp_filter)) and `nodes` nodes were closed because no grasp
    /// the search drew there passed it. The tree's proof covers the per-finger
    /// constraints: a grasp the whole-grasp filter accepts may exist in those nodes.
    PerFingerOnly {
        /// Nodes closed without a feasible grasp found.
        nodes: usize,
    },
    /// The primitive wrenches of all the points the fingers may take together do not
    /// positively span R^6, so no grasp drawn from them can (the union test of
    /// [`TreeOptions::prune_union`] applied to the root).
    NoSpanningUnion,
    /// The primitive wrenches of all the points the fingers may take together have an L1
    /// epsilon below the quality floor ([`TreeProblem::min_epsilon`](crate::TreeProblem::min_epsilon)), so no grasp drawn
    /// from them reaches it.
    UnionBelowEpsilon,
}

impl std::fmt::Display for NoSolutionReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoSolutionReason::TooFewFingers { fingers, required } => write!(
                f,
                "{fingers} fingers can never be form-closure with this contact model in 3-D (at least {required} are needed)"
            ),
            NoSolutionReason::TreeExhausted => write!(f, "the whole search tree was explored"),
            NoSolutionReason::NoFeasibleGrasp => write!(f, "no grasp meets the fingers' feasibility constraints"),
            NoSolutionReason::PerFingerOnly { nodes } => write!(f, "the whole search tree was explored, but in {nodes} nodes no grasp the search drew passed the whole-grasp filter: the proof covers the per-finger constraints only"),
            NoSolutionReason::NoSpanningUnion => write!(f, "the wrenches of all the allowed points together do not positively span R^6"),
            NoSolutionReason::UnionBelowEpsilon => write!(f, "the wrenches of all the allowed points together have an epsilon_l1 below the floor"),
        }
    }
}

/// Which budget ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Budget {
    /// [`TreeOptions::max_nodes`].
    Nodes,
    /// [`TreeOptions::time_limit`].
    Time,
}

/// How the tree search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A form-closure grasp (finger `f` at `grasp[f]`) with its verdict.
    FormClosure {
        /// The grasp.
        grasp: Vec<usize>,
        /// Its verdict and certificate.
        verdict: Box<Verdict>,
    },
    /// A proof, up to the reported tolerances, that no form-closure grasp exists.
    NoSolution(NoSolutionReason),
    /// A budget ran out before the tree was explored; what was explored is in the stats.
    BudgetExhausted(Budget),
}

/// Counters of a tree search.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TreeStats {
    /// Child nodes generated (the root included).
    pub nodes_created: usize,
    /// Nodes whose local search ran.
    pub nodes_expanded: usize,
    /// The deepest node searched (the root is depth 0).
    pub max_depth: usize,
    /// Node searches that ended without form-closure.
    pub local_minima: usize,
    /// Nodes cut by [`TreeOptions::prune_union`].
    pub pruned: usize,
    /// Union tests run for [`TreeOptions::prune_union`] (each one or two closure tests,
    /// counted in [`fc_tests`](Self::fc_tests) too); a child whose cells use every part of
    /// its parent's refined cells has the parent's union and skips the test.
    pub union_tests: usize,
    /// Local-search moves over all nodes.
    pub iterations: usize,
    /// Closure tests over all nodes (local searches and union tests).
    pub fc_tests: usize,
    /// The largest separation tolerance used (see [`SIDE_TOLERANCE`]).
    pub max_tolerance: f64,
    /// With a quality floor: union tests of the nodes' epsilon ([`crate::quality`]).
    pub epsilon_union_tests: usize,
    /// With a quality floor: nodes closed because their union's epsilon is below it.
    pub epsilon_pruned: usize,
    /// With a quality floor: nodes refined by a direction below it at a form-closure grasp.
    pub quality_splits: usize,
    /// With a quality floor: exact epsilons computed by the nodes' epsilon searches.
    pub epsilon_evaluations: usize,
    /// Wall time.
    pub elapsed: Duration,
}

/// One cell of a node: its points and the fingers drawn from it.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The points (shared with siblings).
    pub mask: Arc<PointMask>,
    /// The fingers that must take points of this cell.
    pub fingers: Vec<usize>,
}

/// What happened at a node.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeResult {
    /// The node's local search found form-closure.
    FormClosure,
    /// A local minimum refined the node into this many children.
    Refined {
        /// The number of children satisfying the existence condition.
        children: usize,
    },
    /// No grasp meets the node's cells and the filter.
    Empty,
    /// The wrenches of all the node's points do not positively span R^6.
    Pruned,
    /// The wrenches of all the node's points have an epsilon below the quality floor.
    BelowEpsilon,
    /// The search stopped before this node was searched.
    Unvisited,
}

/// A node of the tree, for plots and docs.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeRecord {
    /// Order of creation (the root is 0).
    pub id: usize,
    /// The parent's id.
    pub parent: Option<usize>,
    /// Depth (the root is 0).
    pub depth: usize,
    /// Eq. 4.3's `h` among its siblings.
    pub h: f64,
    /// Per cell: (points, fingers).
    pub cells: Vec<(usize, usize)>,
    /// Outcome.
    pub result: NodeResult,
}

/// One step of the concatenated trace over all node searches.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeTraceStep {
    /// The node searched.
    pub node: usize,
    /// The local-search step.
    pub step: TraceStep,
    /// True on the last step of a node search that ended without form-closure.
    pub local_minimum: bool,
}

/// The result of [`TreeSearch::run`](crate::TreeSearch::run).
#[derive(Debug, Clone, PartialEq)]
pub struct TreeResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Counters.
    pub stats: TreeStats,
    /// The nodes, when [`TreeOptions::record_tree`].
    pub nodes: Vec<NodeRecord>,
    /// Every node search's trace, concatenated, when the search records traces (its first
    /// and last steps when [`TreeOptions::trace_cap`] cut it).
    pub trace: Vec<TreeTraceStep>,
    /// Trace steps left out by [`TreeOptions::trace_cap`], between the kept head and tail.
    pub trace_omitted: usize,
}

/// The answers that need no search, in this order: fewer fingers than the contact model's
/// minimum ([`ContactModel::min_contacts`]) is `no_solution`
/// ([`NoSolutionReason::TooFewFingers`]); fewer points than fingers is an error
/// ([`TreeError::TooFewPoints`]). `Ok(None)`: a search is needed. The tree, the portfolio
/// and the umbrella's planner (for every method) ask this one function.
pub fn answer_without_search(
    model: ContactModel,
    points: usize,
    fingers: usize,
) -> Result<Option<NoSolutionReason>, TreeError> {
    let required = model.min_contacts();
    if fingers < required {
        return Ok(Some(NoSolutionReason::TooFewFingers { fingers, required }));
    }
    if points < fingers {
        return Err(TreeError::TooFewPoints { points, fingers });
    }
    Ok(None)
}

/// A tree-search failure (no solution and budget exhaustion are outcomes, not errors).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TreeError {
    /// Fewer points than fingers.
    #[error("{points} points cannot hold {fingers} fingers on distinct points")]
    TooFewPoints {
        /// Points.
        points: usize,
        /// Fingers.
        fingers: usize,
    },
    /// The wrench table is not for this point set.
    #[error("the wrench table has {found} points but the object has {expected}")]
    TableMismatch {
        /// Object points.
        expected: usize,
        /// Table points.
        found: usize,
    },
    /// A local search failed (an LP backend error).
    #[error(transparent)]
    Search(#[from] SearchError),
    /// The epsilon of a `--min-epsilon` search could not be computed (a nearly degenerate
    /// wrench set that defeats the hull search: no grasp is counted or excluded on a value
    /// that may be wrong).
    #[error("quality: {0}")]
    Quality(#[from] fcgrasp_quality::QualityError),
}

impl TreeError {
    /// True when the caller's input is at fault (fewer points than fingers, or a search
    /// input error); false for a mismatched table (a programming error) and LP failures.
    pub fn is_input_error(&self) -> bool {
        match self {
            TreeError::TooFewPoints { .. } => true,
            TreeError::Search(e) => e.is_input_error(),
            _ => false,
        }
    }
}
