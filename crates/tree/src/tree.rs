//! The divide-and-conquer search tree (thesis chapter 4).

use std::sync::Arc;
use std::time::{Duration, Instant};

use fcgrasp_closure::{ClosureOptions, ClosureTester, Verdict};
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::LpSolver;
use fcgrasp_search::multistart::start_seed;
use fcgrasp_search::polish::DEFAULT_MAX_MOVES;
use fcgrasp_search::{
    multi_start, AllowedSets, FeasibilityFilter, Heuristic, LocalSearch, PointMask, Problem,
    SearchError, SearchOptions, SearchResult, Status, TraceStep,
};
use fcgrasp_wrench::{ContactModel, WrenchTable};

use crate::quality::{raise, union_below, MinEpsilon, RaiseSpace, Raised};
use crate::refine::{next_child, refine, Frame, Pending, Split};
use crate::union::UnionTest;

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
    /// ([`FeasibilityFilter::grasp_filter`]) and `nodes` nodes were closed because no grasp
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
    /// epsilon below the quality floor ([`TreeProblem::min_epsilon`]), so no grasp drawn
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

/// The result of [`TreeSearch::run`].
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

/// What a tree search (or the portfolio) works on: the object, its wrench table, the
/// number of fingers, which points each finger may take, and the local search's index.
#[derive(Debug)]
pub struct TreeProblem<'a, F: ?Sized, H> {
    /// The object (its neighbour graph gives the `graph` moves).
    pub set: &'a PointSet,
    /// The object's primitive wrenches (built for `set`).
    pub table: &'a WrenchTable,
    /// The number of fingers.
    pub fingers: usize,
    /// Which finger may take which point.
    pub filter: &'a F,
    /// The local search's index.
    pub heuristic: &'a H,
    /// A floor on the L1 epsilon of the grasp to find (`None`: any form-closure grasp).
    /// With one, `Outcome::FormClosure` is a grasp whose epsilon reaches
    /// [`MinEpsilon::threshold`], and `Outcome::NoSolution` proves that none exists
    /// ([`crate::quality`]).
    pub min_epsilon: Option<MinEpsilon<'a>>,
}

impl<F: ?Sized, H> Clone for TreeProblem<'_, F, H> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<F: ?Sized, H> Copy for TreeProblem<'_, F, H> {}

/// A tree search in progress: the depth-first stack of refined nodes, the next node to
/// search, and the counters so far. Made by [`TreeRun::start`], advanced by
/// [`TreeSearch::step`]; its memory is the stack (one frame per level of the current path)
/// plus, when asked for, the trace and the node records.
#[derive(Debug)]
pub struct TreeRun {
    started: Instant,
    /// The node searches' options: the tree's, with the run's deadline.
    search_options: SearchOptions,
    fingers: usize,
    stats: TreeStats,
    nodes: Vec<NodeRecord>,
    trace: CappedTrace,
    stack: Vec<Frame>,
    pending: Option<Pending>,
    next_id: usize,
    root_empty: bool,
    /// Nodes closed as empty while the filter has a whole-grasp constraint.
    unproven_empty: usize,
}

/// What [`TreeRun::start`] gives: an answer without a search, or a run to step.
#[derive(Debug)]
pub enum Started {
    /// Answered at once (too few fingers for the contact model).
    Done(TreeResult),
    /// The root node is ready to search.
    Running(Box<TreeRun>),
}

impl TreeRun {
    /// Validates the arguments and prepares the root: one cell of the points the filter
    /// allows (finger-independent filters), else one cell per finger. The time limit of
    /// `options` counts from here.
    pub fn start<F: FeasibilityFilter + ?Sized, H>(
        problem: &TreeProblem<'_, F, H>,
        options: &TreeOptions,
    ) -> Result<Started, TreeError> {
        let TreeProblem {
            set,
            table,
            fingers,
            filter,
            ..
        } = *problem;
        let started = Instant::now();
        if table.len() != set.len() {
            return Err(TreeError::TableMismatch {
                expected: set.len(),
                found: table.len(),
            });
        }
        let deadline = options.time_limit.and_then(|t| started.checked_add(t));
        let mut run = TreeRun {
            started,
            search_options: SearchOptions {
                deadline,
                ..options.search
            },
            fingers,
            stats: TreeStats {
                max_tolerance: options.side_tolerance,
                ..TreeStats::default()
            },
            nodes: Vec::new(),
            trace: CappedTrace::new(options.trace_cap),
            stack: Vec::new(),
            pending: None,
            next_id: 1,
            root_empty: false,
            unproven_empty: 0,
        };
        if let Some(reason) = answer_without_search(table.model(), set.len(), fingers)? {
            return Ok(Started::Done(run.finish(Outcome::NoSolution(reason))));
        }
        let n = set.len();
        let root: Vec<Cell> = if filter.is_finger_independent() {
            let mask = PointMask::all(n).filter(|p| filter.allows(0, p));
            vec![Cell {
                mask: Arc::new(mask),
                fingers: (0..fingers).collect(),
            }]
        } else {
            (0..fingers)
                .map(|f| Cell {
                    mask: Arc::new(PointMask::all(n).filter(|p| filter.allows(f, p))),
                    fingers: vec![f],
                })
                .collect()
        };
        run.stats.nodes_created = 1;
        run.pending = Some(Pending {
            cells: root,
            id: 0,
            depth: 0,
            h: 0.0,
            parent: None,
            same_union: false,
        });
        Ok(Started::Running(Box::new(run)))
    }

    /// When the time limit runs out.
    pub fn deadline(&self) -> Option<Instant> {
        self.search_options.deadline
    }

    /// The counters so far (`elapsed` is filled in by [`finish`](Self::finish)).
    pub fn stats(&self) -> &TreeStats {
        &self.stats
    }

    /// Ends the run with `outcome`.
    pub fn finish(self, outcome: Outcome) -> TreeResult {
        let mut stats = self.stats;
        stats.elapsed = self.started.elapsed();
        let (trace, trace_omitted) = self.trace.into_parts();
        TreeResult {
            outcome,
            stats,
            nodes: self.nodes,
            trace,
            trace_omitted,
        }
    }
}

/// A trace that keeps its first `cap / 2` steps and its last `cap - cap / 2`.
#[derive(Debug)]
struct CappedTrace {
    head: Vec<TreeTraceStep>,
    tail: std::collections::VecDeque<TreeTraceStep>,
    cap: Option<usize>,
    omitted: usize,
}

impl CappedTrace {
    fn new(cap: Option<usize>) -> Self {
        CappedTrace {
            head: Vec::new(),
            tail: std::collections::VecDeque::new(),
            cap,
            omitted: 0,
        }
    }

    fn push(&mut self, step: TreeTraceStep) {
        let Some(cap) = self.cap else {
            self.head.push(step);
            return;
        };
        if self.head.len() < cap / 2 {
            self.head.push(step);
            return;
        }
        self.tail.push_back(step);
        if self.tail.len() > cap - cap / 2 {
            self.tail.pop_front();
            self.omitted += 1;
        }
    }

    fn into_parts(self) -> (Vec<TreeTraceStep>, usize) {
        let mut trace = self.head;
        trace.extend(self.tail);
        (trace, self.omitted)
    }
}

/// The complete search: a reusable searcher over one LP backend.
#[derive(Debug)]
pub struct TreeSearch<S: LpSolver + Clone> {
    search: LocalSearch<S>,
    union: UnionTest<S>,
    /// Tests the grasps that reach a quality floor.
    tester: ClosureTester<S>,
}

impl<S: LpSolver + Clone> TreeSearch<S> {
    /// A tree search whose node searches and closure tests use `solver`. Every option,
    /// the closure test's included, comes with each [`run`](Self::run).
    pub fn new(solver: S) -> Self {
        let closure = ClosureOptions::default();
        TreeSearch {
            union: UnionTest::new(solver.clone(), closure),
            tester: ClosureTester::with_options(solver.clone(), closure),
            search: LocalSearch::new(solver, closure),
        }
    }

    /// Searches for a `problem.fingers`-finger form-closure grasp on `problem.set`.
    ///
    /// With a finger-independent filter ([`FeasibilityFilter::is_finger_independent`]) the
    /// fingers are interchangeable and cells carry finger counts (the thesis's tree);
    /// otherwise each finger is assigned to a part and completeness holds over ordered
    /// assignments.
    pub fn run<H: Heuristic, F: FeasibilityFilter + ?Sized>(
        &mut self,
        problem: &TreeProblem<'_, F, H>,
        options: &TreeOptions,
        seed: u64,
    ) -> Result<TreeResult, TreeError> {
        let mut run = match TreeRun::start(problem, options)? {
            Started::Done(result) => return Ok(result),
            Started::Running(run) => *run,
        };
        loop {
            if let Some(outcome) = self.step(&mut run, problem, options, seed)? {
                return Ok(run.finish(outcome));
            }
        }
    }

    /// Searches one node of `run` (prunes it, finds it empty, finds form-closure or refines
    /// it into children), or ends the run: `Some` is the outcome, and the run must not be
    /// stepped again. `run` must have been started with the same problem and options.
    ///
    /// Stepping a run to its end is [`TreeSearch::run`]; the portfolio
    /// (`crate::portfolio`) interleaves these steps with other searches, and the tree's
    /// state between steps (the depth-first stack of refined frames) is what keeps it
    /// complete: a node search is never repeated or skipped.
    #[allow(clippy::too_many_arguments)]
    pub fn step<H: Heuristic, F: FeasibilityFilter + ?Sized>(
        &mut self,
        run: &mut TreeRun,
        problem: &TreeProblem<'_, F, H>,
        options: &TreeOptions,
        seed: u64,
    ) -> Result<Option<Outcome>, TreeError> {
        let TreeProblem {
            set,
            table,
            filter,
            heuristic,
            min_epsilon,
            ..
        } = *problem;
        self.union.set_closure(options.search.closure);
        if *self.tester.options() != options.search.closure {
            self.tester =
                ClosureTester::with_options(self.tester.solver().clone(), options.search.closure);
        }
        let fingers = run.fingers;
        let n = set.len();
        let Pending {
            cells,
            id,
            depth,
            h,
            parent,
            same_union,
        } = match run.pending.take() {
            Some(p) => p,
            None => match next_child(&mut run.stack) {
                Some(c) => c,
                None => {
                    let reason = if run.unproven_empty > 0 {
                        NoSolutionReason::PerFingerOnly {
                            nodes: run.unproven_empty,
                        }
                    } else if run.root_empty {
                        NoSolutionReason::NoFeasibleGrasp
                    } else {
                        NoSolutionReason::TreeExhausted
                    };
                    return Ok(Some(Outcome::NoSolution(reason)));
                }
            },
        };
        let stats = &mut run.stats;
        if options.max_nodes.is_some_and(|m| stats.nodes_expanded >= m) {
            return Ok(Some(Outcome::BudgetExhausted(Budget::Nodes)));
        }
        if run.search_options.should_stop() {
            return Ok(Some(Outcome::BudgetExhausted(Budget::Time)));
        }
        stats.nodes_expanded += 1;
        stats.max_depth = stats.max_depth.max(depth);
        let mut record = NodeRecord {
            id,
            parent,
            depth,
            h,
            cells: cells
                .iter()
                .map(|c| (c.mask.len(), c.fingers.len()))
                .collect(),
            result: NodeResult::Unvisited,
        };
        let stack = &mut run.stack;
        let nodes = &mut run.nodes;
        let mut union_spans = None;
        if options.prune_union && depth > 0 {
            let known = if same_union {
                stack.last().and_then(|f| f.union_spans)
            } else {
                None
            };
            let spans = match known {
                Some(v) => v,
                None => {
                    stats.union_tests += 1;
                    let (v, tests) =
                        self.union
                            .cells_span(&cells, table, n, options.side_tolerance)?;
                    stats.fc_tests += tests;
                    if same_union {
                        if let Some(f) = stack.last_mut() {
                            f.union_spans = Some(v);
                        }
                    }
                    v
                }
            };
            if !spans {
                stats.pruned += 1;
                record.result = NodeResult::Pruned;
                if options.record_tree {
                    nodes.push(record);
                }
                return Ok(None);
            }
            union_spans = Some(true);
        }
        let mut union_may_reach = None;
        if let Some(goal) = &min_epsilon {
            let known = if same_union {
                stack.last().and_then(|f| f.union_may_reach)
            } else {
                None
            };
            let may_reach = match known {
                Some(v) => v,
                None => {
                    stats.epsilon_union_tests += 1;
                    let v = union_below(&cells, goal, n)?.is_none();
                    if same_union {
                        if let Some(f) = stack.last_mut() {
                            f.union_may_reach = Some(v);
                        }
                    }
                    v
                }
            };
            if !may_reach {
                stats.epsilon_pruned += 1;
                record.result = NodeResult::BelowEpsilon;
                if options.record_tree {
                    nodes.push(record);
                }
                return Ok(None);
            }
            union_may_reach = Some(true);
        }
        // The node's per-finger allowed sets.
        let mut masks: Vec<Option<Arc<PointMask>>> = vec![None; fingers];
        for c in &cells {
            for &f in &c.fingers {
                masks[f] = Some(c.mask.clone());
            }
        }
        let masks: Vec<Arc<PointMask>> = masks
            .into_iter()
            .map(|m| m.unwrap_or_else(|| Arc::new(PointMask::from_points(n, []))))
            .collect();
        let allowed = AllowedSets::per_finger(masks);
        let problem = Problem {
            set,
            table,
            allowed: &allowed,
            filter,
        };
        let result =
            match self.node_search(&problem, heuristic, &run.search_options, options, seed, id) {
                Ok(r) => r,
                Err(SearchError::NoFeasibleGrasp { .. }) => {
                    run.root_empty |= id == 0;
                    // With a whole-grasp filter, "none found" is not "none exists".
                    run.unproven_empty += usize::from(filter.grasp_filter().is_some());
                    record.result = NodeResult::Empty;
                    if options.record_tree {
                        nodes.push(record);
                    }
                    return Ok(None);
                }
                Err(e) => return Err(e.into()),
            };
        stats.iterations += result.iterations;
        stats.fc_tests += result.fc_tests;
        let fc = result.status == Status::FormClosure;
        if !result.trace.is_empty() {
            let last = result.trace.len() - 1;
            for (i, step) in result.trace.iter().enumerate() {
                run.trace.push(TreeTraceStep {
                    node: id,
                    step: step.clone(),
                    local_minimum: !fc && i == last,
                });
            }
        }
        let mut split = Split::Separating {
            e: result.verdict.separating_hyperplane,
            goal: min_epsilon,
        };
        let mut grasp = result.grasp;
        if fc {
            let Some(goal) = &min_epsilon else {
                record.result = NodeResult::FormClosure;
                if options.record_tree {
                    nodes.push(record);
                }
                return Ok(Some(Outcome::FormClosure {
                    grasp,
                    verdict: Box::new(result.verdict),
                }));
            };
            // The floor: raise the grasp's epsilon within the node, and split below it.
            let space = RaiseSpace {
                set,
                table,
                allowed: &allowed,
                filter,
                deadline: run.search_options.deadline,
                cancel: run.search_options.cancel,
                max_moves: if depth == 0 { DEFAULT_MAX_MOVES } else { 0 },
            };
            let (raised, evaluations) = raise(&space, goal, &grasp, &mut self.tester)?;
            stats.epsilon_evaluations += evaluations;
            match raised {
                Raised::Reached { grasp, verdict } => {
                    stats.fc_tests += 1;
                    record.result = NodeResult::FormClosure;
                    if options.record_tree {
                        nodes.push(record);
                    }
                    return Ok(Some(Outcome::FormClosure {
                        grasp,
                        verdict: Box::new(verdict),
                    }));
                }
                Raised::Short { grasp: g, below } => {
                    stats.quality_splits += 1;
                    split = Split::Quality {
                        direction: below.direction,
                        goal: *goal,
                    };
                    grasp = g;
                }
                Raised::NotClosure { grasp: g, verdict } => {
                    stats.fc_tests += 1;
                    split = Split::Separating {
                        e: verdict.separating_hyperplane,
                        goal: min_epsilon,
                    };
                    grasp = g;
                }
            }
        } else if result.status == Status::TimeLimit {
            if options.record_tree {
                nodes.push(record);
            }
            return Ok(Some(Outcome::BudgetExhausted(Budget::Time)));
        } else {
            stats.local_minima += 1;
        }
        let mut frame = refine(
            cells,
            split,
            &grasp,
            table,
            options.side_tolerance,
            id,
            depth,
            &mut run.next_id,
            stats,
        );
        frame.union_spans = union_spans;
        frame.union_may_reach = union_may_reach;
        record.result = NodeResult::Refined {
            children: frame.children.len(),
        };
        stats.nodes_created += frame.children.len();
        if options.record_tree {
            nodes.push(record);
        }
        stack.push(frame);
        Ok(None)
    }

    /// Do the wrenches of every point some finger may take (`filter.allows`) positively
    /// span R^6? Also returns the closure tests run. Where they do not, no grasp is
    /// form-closure (with the tree's separation tolerance, as for any pruned node), and the
    /// tree would prune its root; this answers it without a [`TreeRun`], from the table's
    /// cached extreme wrenches ([`crate::union`]).
    pub fn allowed_union_spans<F: FeasibilityFilter + ?Sized>(
        &mut self,
        table: &WrenchTable,
        fingers: usize,
        filter: &F,
        options: &TreeOptions,
    ) -> Result<(bool, usize), TreeError> {
        self.union.set_closure(options.search.closure);
        Ok(self
            .union
            .allowed_span(table, fingers, filter, options.side_tolerance)?)
    }

    fn node_search<H: Heuristic, F: FeasibilityFilter + ?Sized>(
        &mut self,
        problem: &Problem<'_, F>,
        heuristic: &H,
        search_options: &SearchOptions,
        options: &TreeOptions,
        seed: u64,
        id: usize,
    ) -> Result<SearchResult, SearchError> {
        let node_seed = start_seed(seed, id);
        let probed;
        let search_options = if id == 0 && options.root_probes != search_options.probes {
            probed = SearchOptions {
                probes: options.root_probes,
                ..*search_options
            };
            &probed
        } else {
            search_options
        };
        if options.starts_per_node > 1 {
            let r = multi_start(
                self.search.solver(),
                problem,
                heuristic,
                search_options,
                node_seed,
                options.starts_per_node,
            )?;
            Ok(SearchResult {
                iterations: r.iterations,
                fc_tests: r.fc_tests,
                ..r.best
            })
        } else {
            self.search
                .run(problem, heuristic, search_options, node_seed)
        }
    }
}
