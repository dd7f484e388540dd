//! The [`Planner`] builder and its result, [`Plan`].

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use fcgrasp_closure::{ClosureOptions, Verdict};
use fcgrasp_geometry::PointSet;
use fcgrasp_kinematics::{FilterOptions, Hand, HandFilter};
use fcgrasp_lp::AnySolver;
use fcgrasp_search::{
    multi_start, AllowedSets, Cancel, FeasibilityFilter, HeuristicKind, Neighborhood, NoFilter,
    Par, Problem, SearchError, SearchOptions, Status, TraceStep,
};
use fcgrasp_tree::{
    exhaustive, Budget, ExhaustiveOptions, Member, NoSolutionReason, Outcome, Portfolio,
    PortfolioOptions, TreeOptions, TreeSearch, TreeStats, TreeTraceStep,
};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use serde::Serialize;

use crate::error::{Error, ErrorKind};
use crate::report::{CertificateReport, ContactReport, TraceEntry};

/// The default of [`Planner::max_iterations`]: moves per local search (the search crate's
/// default).
pub const DEFAULT_MAX_ITERATIONS: usize = fcgrasp_search::DEFAULT_MAX_ITERATIONS;

/// The default of [`ExhaustiveSettings::max_grasps`]: `exhaustive` refuses to start on a
/// larger search space (about a minute and a half of closure tests at 1 microsecond each).
pub const DEFAULT_MAX_GRASPS: u64 = 100_000_000;

/// Which search [`Planner::plan`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Random sampling, restarted local search and the tree interleaved at fixed shares of
    /// the work (`fcgrasp_tree::portfolio`): as complete as the tree, without its heavy
    /// tail. The default.
    #[default]
    Portfolio,
    /// The complete divide-and-conquer tree alone (thesis chapter 4): a form-closure grasp,
    /// or a proof that there is none, or a budget ran out.
    Tree,
    /// The local search alone (thesis section 3.2): a form-closure grasp or a local
    /// minimum.
    Local,
}

impl FromStr for Method {
    type Err = Error;
    /// `portfolio`, `tree` or `local`.
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "portfolio" => Ok(Method::Portfolio),
            "tree" => Ok(Method::Tree),
            "local" => Ok(Method::Local),
            other => Err(Error::invalid(
                "method",
                format!("unknown method {other:?}: expected portfolio, tree or local"),
            )),
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Method::Portfolio => "portfolio",
            Method::Tree => "tree",
            Method::Local => "local",
        })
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
    pub certificate: Option<CertificateReport>,
    /// With a hand: one array per finger of its actuated joint angles (radians, chain
    /// order) that put the fingertip on its contact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_angles: Option<Vec<Vec<f64>>>,
    /// Wall time of the search, in seconds (the only field that varies between runs).
    pub elapsed_seconds: f64,
    /// The grasp's full verdict, for library users (not serialised).
    #[serde(skip)]
    pub verdict: Option<Verdict>,
}

/// One trace step as a plan entry.
fn entry(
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
fn tree_trace(trace: &[TreeTraceStep], omitted: usize) -> Vec<TraceEntry> {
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
fn local_trace(trace: &[TraceStep]) -> Vec<TraceEntry> {
    trace
        .iter()
        .map(|t| entry(t.iteration, t, None, None))
        .collect()
}

/// Keeps the first `cap / 2` and the last `cap - cap / 2` entries; also returns how many
/// were left out.
fn cap(mut trace: Vec<TraceEntry>, cap: Option<usize>) -> (Vec<TraceEntry>, usize) {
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

/// The default of [`Planner::trace_cap`]: the first 200 and the last 200 steps.
pub const DEFAULT_TRACE_CAP: usize = 400;

/// Settings of [`Planner::exhaustive`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExhaustiveSettings {
    /// Count every form-closure grasp instead of stopping at the first.
    pub count_all: bool,
    /// Refuse to start when the search space is larger than this.
    pub max_grasps: u64,
}

impl Default for ExhaustiveSettings {
    fn default() -> Self {
        ExhaustiveSettings {
            count_all: false,
            max_grasps: DEFAULT_MAX_GRASPS,
        }
    }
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
    pub certificate: Option<CertificateReport>,
    /// With a hand: the grasp's joint angles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_angles: Option<Vec<Vec<f64>>>,
    /// Wall time, in seconds.
    pub elapsed_seconds: f64,
}

/// Which points each finger may take.
#[derive(Clone, Default)]
enum FilterChoice {
    #[default]
    None,
    Hand(Box<Hand>, FilterOptions),
    Custom(Arc<dyn FeasibilityFilter + Send + Sync>),
}

impl fmt::Debug for FilterChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FilterChoice::None => f.write_str("None"),
            FilterChoice::Hand(h, o) => f.debug_tuple("Hand").field(&h.name()).field(o).finish(),
            FilterChoice::Custom(_) => f.write_str("Custom(..)"),
        }
    }
}

/// The filter of one run.
enum ActiveFilter {
    None(NoFilter),
    Hand(Box<HandFilter>),
    Custom(Arc<dyn FeasibilityFilter + Send + Sync>),
}

impl ActiveFilter {
    fn get(&self) -> &dyn FeasibilityFilter {
        match self {
            ActiveFilter::None(f) => f,
            ActiveFilter::Hand(f) => &**f,
            ActiveFilter::Custom(f) => &**f,
        }
    }

    fn joint_angles(&self, grasp: Option<&[usize]>) -> Result<Option<Vec<Vec<f64>>>, Error> {
        match (self, grasp) {
            (ActiveFilter::Hand(h), Some(g)) => Ok(Some(h.joint_angles(g)?)),
            (ActiveFilter::Hand(_), None) => Ok(Some(Vec::new())),
            _ => Ok(None),
        }
    }
}

/// Everything a run needs, validated.
struct Prepared {
    fingers: usize,
    table: WrenchTable,
    filter: ActiveFilter,
}

/// A grasp planner: an object, a contact model and the search's settings, as a builder.
///
/// ```
/// use fcgrasp::{Planner, PlanStatus};
/// use fcgrasp::wrench::ContactModel;
/// let sphere = fcgrasp::geometry::generators::by_name("sphere", 0)?.set;
/// // Frictionless contacts can never hold a sphere: every normal meets its centre.
/// let plan = Planner::new(sphere.clone()).plan()?;
/// assert_eq!(plan.status, PlanStatus::NoSolution);
/// // With friction, three fingers do.
/// let plan = Planner::new(sphere)
///     .contact_model(ContactModel::frictional(0.5, 8)?)
///     .seed(1)
///     .plan()?;
/// assert_eq!(plan.status, PlanStatus::FormClosure);
/// assert_eq!(plan.grasp.as_ref().map(Vec::len), Some(3));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Planner {
    set: PointSet,
    model: ContactModel,
    fingers: Option<usize>,
    heuristic: HeuristicKind,
    method: Method,
    neighborhood: Neighborhood,
    local_optimal: bool,
    filter: FilterChoice,
    max_iterations: usize,
    max_nodes: Option<usize>,
    time_limit: Option<Duration>,
    seed: u64,
    starts: usize,
    probes: usize,
    threads: Option<usize>,
    solver: AnySolver,
    torque_scale: TorqueScale,
    record_trace: bool,
    trace_cap: Option<usize>,
    cancel: Option<Cancel>,
    closure: ClosureOptions,
}

impl Planner {
    /// A planner for the object `set` with the defaults: frictionless contacts, the
    /// contact model's minimum number of fingers (7 frictionless, 3 frictional), the
    /// `||PO||` heuristic, the tree, the search crate's default neighbourhood, no hand,
    /// [`DEFAULT_MAX_ITERATIONS`], no node or time limit, seed 0, one start,
    /// [`fcgrasp_tree::ROOT_PROBES`] probes, the current rayon pool, the built-in LP solver, the automatic torque scale, traces recorded.
    pub fn new(set: PointSet) -> Self {
        Planner {
            set,
            model: ContactModel::Frictionless,
            fingers: None,
            heuristic: HeuristicKind::default(),
            method: Method::default(),
            neighborhood: Neighborhood::default(),
            local_optimal: false,
            filter: FilterChoice::None,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            max_nodes: None,
            time_limit: None,
            seed: 0,
            starts: TreeOptions::default().starts_per_node,
            probes: fcgrasp_tree::ROOT_PROBES,
            threads: None,
            solver: AnySolver::Builtin(fcgrasp_lp::Builtin),
            torque_scale: TorqueScale::Auto,
            record_trace: true,
            trace_cap: Some(DEFAULT_TRACE_CAP),
            cancel: None,
            closure: ClosureOptions::default(),
        }
    }

    /// The object.
    pub fn object(&self) -> &PointSet {
        &self.set
    }

    /// The contact model (checked when planning).
    pub fn contact_model(mut self, model: ContactModel) -> Self {
        self.model = model;
        self
    }

    /// The number of fingers; `None` (the default) means the contact model's minimum
    /// ([`ContactModel::min_contacts`]), or with a hand, its number of fingers.
    pub fn fingers(mut self, fingers: Option<usize>) -> Self {
        self.fingers = fingers;
        self
    }

    /// The local search's index: `||PO||` (default) or `||PO|| - ||PQ||`.
    pub fn heuristic(mut self, heuristic: HeuristicKind) -> Self {
        self.heuristic = heuristic;
        self
    }

    /// Tree (default) or local search alone.
    pub fn method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// The local search's moves: graph neighbours or any point of the cell.
    pub fn neighborhood(mut self, neighborhood: Neighborhood) -> Self {
        self.neighborhood = neighborhood;
        self
    }

    /// Keep improving past form-closure while the index strictly decreases, never leaving
    /// form-closure (end of thesis section 3.2).
    pub fn local_optimal(mut self, on: bool) -> Self {
        self.local_optimal = on;
        self
    }

    /// Plan for this hand: finger `f` may only take points its inverse kinematics reaches
    /// within the joint limits, and the plan reports the joint angles. Positions are taken
    /// in the hand's units (convert the hand with [`Hand::in_units`] first if needed).
    pub fn hand(self, hand: Hand) -> Self {
        self.hand_with(hand, FilterOptions::default())
    }

    /// [`hand`](Self::hand) with the filter's options.
    pub fn hand_with(mut self, hand: Hand, options: FilterOptions) -> Self {
        self.filter = FilterChoice::Hand(Box::new(hand), options);
        self
    }

    /// Plan under any feasibility filter (replaces a hand).
    pub fn filter(mut self, filter: Arc<dyn FeasibilityFilter + Send + Sync>) -> Self {
        self.filter = FilterChoice::Custom(filter);
        self
    }

    /// The most moves per local search.
    pub fn max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self
    }

    /// The most tree nodes searched (`None`: no limit).
    pub fn max_nodes(mut self, n: Option<usize>) -> Self {
        self.max_nodes = n;
        self
    }

    /// The wall-time budget (`None`: no limit).
    pub fn time_limit(mut self, limit: Option<Duration>) -> Self {
        self.time_limit = limit;
        self
    }

    /// The seed of every random choice (initial grasps).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Local-search starts: per tree node, or in all for the local method (at least 1).
    pub fn starts(mut self, starts: usize) -> Self {
        self.starts = starts;
        self
    }

    /// Random grasps closure-tested before the local search: the tree's root
    /// ([`TreeOptions::root_probes`]), or every start of the local method
    /// ([`SearchOptions::probes`](fcgrasp_search::SearchOptions::probes)). A form-closure
    /// probe is the answer at once; otherwise the best one starts the search. 0 runs the
    /// thesis's algorithm (one random start).
    pub fn probes(mut self, probes: usize) -> Self {
        self.probes = probes;
        self
    }

    /// Run in a rayon pool of this many threads (`None`: the current pool). The result
    /// does not depend on it.
    pub fn threads(mut self, threads: Option<usize>) -> Self {
        self.threads = threads;
        self
    }

    /// The LP backend of the closure tests.
    pub fn solver(mut self, solver: AnySolver) -> Self {
        self.solver = solver;
        self
    }

    /// The torque scale `rho`.
    pub fn torque_scale(mut self, scale: TorqueScale) -> Self {
        self.torque_scale = scale;
        self
    }

    /// Record the search trace (default true).
    pub fn record_trace(mut self, on: bool) -> Self {
        self.record_trace = on;
        self
    }

    /// Keep at most this many trace steps, the first half and the last half (default
    /// [`DEFAULT_TRACE_CAP`]; `None` keeps them all). The tree applies the cap while it
    /// searches, so a long search's memory does not grow with its running time.
    pub fn trace_cap(mut self, cap: Option<usize>) -> Self {
        self.trace_cap = cap;
        self
    }

    /// Stop the search, as when its time runs out, once `flag` is set (a `static
    /// AtomicBool` that a signal handler or another thread sets): the plan then ends
    /// `budget_exhausted` (`time`). Without a time limit this is the only way to end a
    /// search early. Polled where the deadline is (every local-search move, start and tree
    /// node).
    pub fn cancel(mut self, flag: Option<&'static AtomicBool>) -> Self {
        self.cancel = flag.map(Cancel);
        self
    }

    /// The closure test's options (tolerances, fast path).
    pub fn closure_options(mut self, options: ClosureOptions) -> Self {
        self.closure = options;
        self
    }

    /// The number of fingers a run uses.
    pub fn finger_count(&self) -> usize {
        match (self.fingers, &self.filter) {
            (Some(n), _) => n,
            (None, FilterChoice::Hand(h, _)) => h.fingers().len(),
            (None, _) => self.model.min_contacts(),
        }
    }

    /// Checks the settings and builds the wrench table and the filter.
    fn prepare(&self) -> Result<Prepared, Error> {
        self.model.validate()?;
        let fingers = self.finger_count();
        if fingers == 0 {
            return Err(Error::invalid("fingers", "at least one finger is needed"));
        }
        if self.starts == 0 {
            return Err(Error::invalid("starts", "at least one start is needed"));
        }
        if self.threads == Some(0) {
            return Err(Error::invalid("threads", "at least one thread is needed"));
        }
        if self.set.len() < fingers {
            return Err(Error::invalid(
                "fingers",
                format!(
                    "{} points cannot hold {fingers} fingers on distinct points",
                    self.set.len()
                ),
            ));
        }
        let filter = match &self.filter {
            FilterChoice::None => ActiveFilter::None(NoFilter),
            FilterChoice::Custom(f) => ActiveFilter::Custom(Arc::clone(f)),
            FilterChoice::Hand(hand, options) => {
                let have = hand.fingers().len();
                if have < fingers {
                    return Err(Error::invalid(
                        "fingers",
                        format!(
                            "the hand {} has {have} fingers, {fingers} requested",
                            hand.name()
                        ),
                    ));
                }
                ActiveFilter::Hand(Box::new(HandFilter::new(
                    (**hand).clone(),
                    &self.set,
                    *options,
                )?))
            }
        };
        let table = WrenchTable::new(&self.set, self.model, self.torque_scale)?;
        Ok(Prepared {
            fingers,
            table,
            filter,
        })
    }

    /// Runs `f` in the configured thread pool.
    fn in_pool<T: Send>(&self, f: impl FnOnce() -> T + Send) -> Result<T, Error> {
        match self.threads {
            None => Ok(f()),
            Some(t) => {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .map_err(|e| ErrorKind::ThreadPool(e.to_string()))?;
                Ok(pool.install(f))
            }
        }
    }

    fn search_options(&self, deadline: Option<Instant>) -> SearchOptions {
        SearchOptions {
            max_iterations: self.max_iterations,
            neighborhood: self.neighborhood,
            local_optimal: self.local_optimal,
            par: Par::Rayon,
            record_trace: self.record_trace,
            closure: self.closure,
            deadline,
            cancel: self.cancel,
            ..SearchOptions::default()
        }
    }

    /// An empty plan (no grasp, no counts) with the run's constants filled in.
    fn blank(&self, status: PlanStatus, fingers: usize, rho: f64) -> Plan {
        Plan {
            status,
            reason: None,
            budget: None,
            method: self.method,
            found_by: None,
            fingers,
            points: self.set.len(),
            seed: self.seed,
            torque_scale: rho,
            grasp: None,
            contacts: Vec::new(),
            center_of_mass: self.set.center_of_mass(),
            iterations: 0,
            fc_tests: 0,
            local_minima: 0,
            nodes_expanded: 0,
            max_depth: 0,
            trace: Vec::new(),
            trace_omitted: 0,
            certificate: None,
            joint_angles: None,
            elapsed_seconds: 0.0,
            verdict: None,
        }
    }

    /// Plans a grasp.
    ///
    /// Errors are for bad settings ([`Error::is_input_error`]) and solver failures; every
    /// outcome of the search, including no solution and an exhausted budget, is a
    /// [`Plan`].
    pub fn plan(&self) -> Result<Plan, Error> {
        let start = Instant::now();
        let prepared = self.prepare()?;
        let fingers = prepared.fingers;
        let rho = prepared.table.rho();
        let required = self.model.min_contacts();
        let mut plan = if fingers < required {
            // Answered at once, for both methods.
            let mut plan = self.blank(PlanStatus::NoSolution, fingers, rho);
            plan.reason = Some(NoSolutionReason::TooFewFingers { fingers, required }.to_string());
            plan.joint_angles = prepared.filter.joint_angles(None)?;
            plan
        } else {
            match self.method {
                Method::Portfolio => self.in_pool(|| self.run_portfolio(&prepared, start))??,
                Method::Tree => self.in_pool(|| self.run_tree(&prepared, start))??,
                Method::Local => self.in_pool(|| self.run_local(&prepared, start))??,
            }
        };
        plan.elapsed_seconds = start.elapsed().as_secs_f64();
        Ok(plan)
    }

    fn tree_options(&self, start: Instant) -> TreeOptions {
        TreeOptions {
            search: self.search_options(None),
            starts_per_node: self.starts,
            root_probes: self.probes,
            max_nodes: self.max_nodes,
            time_limit: self.time_limit.map(|t| t.saturating_sub(start.elapsed())),
            trace_cap: self.trace_cap,
            ..TreeOptions::default()
        }
    }

    fn run_tree(&self, p: &Prepared, start: Instant) -> Result<Plan, Error> {
        let options = self.tree_options(start);
        let mut tree = TreeSearch::new(self.solver, &options);
        let result = tree.run(
            &self.set,
            &p.table,
            p.fingers,
            p.filter.get(),
            &self.heuristic,
            &options,
            self.seed,
        )?;
        let mut plan = self.tree_plan(p, result.outcome, &result.stats)?;
        plan.trace = tree_trace(&result.trace, result.trace_omitted);
        plan.trace_omitted = result.trace_omitted;
        Ok(plan)
    }

    fn run_portfolio(&self, p: &Prepared, start: Instant) -> Result<Plan, Error> {
        let mut options = PortfolioOptions {
            tree: self.tree_options(start),
            ..PortfolioOptions::default()
        };
        if self.local_optimal {
            // A random grasp is not locally optimal: only the searches take part.
            options.shares.sampling = 0;
            options.head_start = 0;
        }
        let mut portfolio = Portfolio::new(self.solver, &options);
        let result = portfolio.run(
            &self.set,
            &p.table,
            p.fingers,
            p.filter.get(),
            &self.heuristic,
            &options,
            self.seed,
        )?;
        let stats = result.stats;
        let mut plan = self.tree_plan(p, result.outcome, &stats.tree)?;
        plan.found_by = result.winner.map(Member::name);
        plan.iterations = stats.iterations();
        plan.fc_tests = stats.fc_tests();
        plan.local_minima = stats.tree.local_minima + stats.local_starts
            - usize::from(result.winner == Some(Member::Local));
        if result.winner == Some(Member::Tree) || result.trace.is_empty() {
            plan.trace = tree_trace(&result.tree_trace, result.tree_trace_omitted);
            plan.trace_omitted = result.tree_trace_omitted;
        } else {
            let (trace, omitted) = cap(local_trace(&result.trace), self.trace_cap);
            plan.trace = trace;
            plan.trace_omitted = omitted;
        }
        Ok(plan)
    }

    /// The plan of a tree or portfolio outcome, counts from the tree's stats, no trace.
    fn tree_plan(&self, p: &Prepared, outcome: Outcome, stats: &TreeStats) -> Result<Plan, Error> {
        let status = match &outcome {
            Outcome::FormClosure { .. } => PlanStatus::FormClosure,
            Outcome::NoSolution(_) => PlanStatus::NoSolution,
            Outcome::BudgetExhausted(_) => PlanStatus::BudgetExhausted,
        };
        let mut plan = self.blank(status, p.fingers, p.table.rho());
        plan.iterations = stats.iterations;
        plan.fc_tests = stats.fc_tests;
        plan.local_minima = stats.local_minima;
        plan.nodes_expanded = stats.nodes_expanded;
        plan.max_depth = stats.max_depth;
        match outcome {
            Outcome::FormClosure { grasp, verdict } => {
                self.fill_grasp(&mut plan, &p.filter, grasp, *verdict)?;
            }
            Outcome::NoSolution(reason) => {
                plan.reason = Some(reason.to_string());
                plan.joint_angles = p.filter.joint_angles(None)?;
            }
            Outcome::BudgetExhausted(budget) => {
                let (kind, reason) = match budget {
                    Budget::Nodes => (
                        BudgetKind::Nodes,
                        format!(
                            "the node limit ({} nodes) was reached",
                            self.max_nodes.unwrap_or(stats.nodes_expanded)
                        ),
                    ),
                    Budget::Time => (BudgetKind::Time, self.time_reason()),
                };
                plan.budget = Some(kind);
                plan.reason = Some(reason);
                plan.joint_angles = p.filter.joint_angles(None)?;
            }
        }
        Ok(plan)
    }

    fn time_reason(&self) -> String {
        match self.time_limit {
            Some(t) => format!("the time limit ({} s) was reached", t.as_secs_f64()),
            None => "the time limit was reached".into(),
        }
    }

    fn run_local(&self, p: &Prepared, start: Instant) -> Result<Plan, Error> {
        let options = SearchOptions {
            probes: self.probes,
            ..self.search_options(self.time_limit.and_then(|t| start.checked_add(t)))
        };
        let allowed = AllowedSets::all(self.set.len(), p.fingers);
        let problem = Problem {
            set: &self.set,
            table: &p.table,
            allowed: &allowed,
            filter: p.filter.get(),
        };
        let rho = p.table.rho();
        let result = match multi_start(
            &self.solver,
            &problem,
            &self.heuristic,
            &options,
            self.seed,
            self.starts,
        ) {
            Ok(r) => r,
            Err(SearchError::NoFeasibleGrasp { reason }) => {
                let mut plan = self.blank(PlanStatus::NoSolution, p.fingers, rho);
                plan.reason = Some(format!("no feasible grasp: {reason}"));
                plan.joint_angles = p.filter.joint_angles(None)?;
                return Ok(plan);
            }
            Err(e) => return Err(e.into()),
        };
        let best = result.best;
        let (status, budget) = match best.status {
            Status::FormClosure => (PlanStatus::FormClosure, None),
            Status::LocalMinimum => (PlanStatus::LocalMinimum, None),
            Status::IterationLimit => (PlanStatus::BudgetExhausted, Some(BudgetKind::Iterations)),
            Status::TimeLimit => (PlanStatus::BudgetExhausted, Some(BudgetKind::Time)),
        };
        let mut plan = self.blank(status, p.fingers, rho);
        plan.budget = budget;
        plan.reason = match budget {
            Some(BudgetKind::Iterations) => Some(format!(
                "the iteration limit ({} moves) was reached",
                self.max_iterations
            )),
            Some(_) => Some(self.time_reason()),
            None => None,
        };
        plan.iterations = result.iterations;
        plan.fc_tests = result.fc_tests;
        plan.local_minima = usize::from(status == PlanStatus::LocalMinimum);
        let (trace, omitted) = cap(local_trace(&best.trace), self.trace_cap);
        plan.trace = trace;
        plan.trace_omitted = omitted;
        self.fill_grasp(&mut plan, &p.filter, best.grasp, best.verdict)?;
        Ok(plan)
    }

    fn fill_grasp(
        &self,
        plan: &mut Plan,
        filter: &ActiveFilter,
        grasp: Vec<usize>,
        verdict: Verdict,
    ) -> Result<(), Error> {
        plan.contacts = ContactReport::of(&self.set, &grasp);
        plan.certificate = Some((&verdict.certificate).into());
        plan.joint_angles = filter.joint_angles(Some(&grasp))?;
        plan.grasp = Some(grasp);
        plan.verdict = Some(verdict);
        Ok(())
    }

    /// Tests every grasp (the exhaustive baseline, [`fn@fcgrasp_tree::exhaustive`]) with this
    /// planner's object, contact model, fingers, filter, LP backend, torque scale and
    /// threads. The search settings (method, heuristic, budgets, seed) do not apply.
    pub fn exhaustive(&self, settings: &ExhaustiveSettings) -> Result<ExhaustiveReport, Error> {
        let start = Instant::now();
        let p = self.prepare()?;
        let filter = p.filter.get();
        let n = self.set.len();
        let search_space = if filter.is_finger_independent() {
            let allowed = (0..n).filter(|&q| filter.allows(0, q)).count();
            binomial(allowed as u64, p.fingers as u64)
        } else {
            (0..p.fingers)
                .map(|f| (0..n).filter(|&q| filter.allows(f, q)).count() as u64)
                .fold(1u64, u64::saturating_mul)
        };
        if search_space > settings.max_grasps {
            return Err(Error::invalid(
                "max_grasps",
                format!(
                    "the search space has {} grasps, more than the limit of {}; use a smaller \
                     object or raise the limit (--max-grasps)",
                    if search_space == u64::MAX {
                        "more than 1.8e19".to_string()
                    } else {
                        search_space.to_string()
                    },
                    settings.max_grasps
                ),
            ));
        }
        let options = ExhaustiveOptions {
            count_all: settings.count_all,
            par: Par::Rayon,
            closure: self.closure,
        };
        let result =
            self.in_pool(|| exhaustive(&self.solver, &p.table, p.fingers, filter, &options))??;
        let mut report = ExhaustiveReport {
            status: PlanStatus::NoSolution,
            fingers: p.fingers,
            points: n,
            search_space,
            grasp: None,
            contacts: Vec::new(),
            center_of_mass: self.set.center_of_mass(),
            grasps_tested: result.grasps_tested,
            form_closure_count: result.form_closure_count,
            certificate: None,
            joint_angles: p.filter.joint_angles(None)?,
            elapsed_seconds: 0.0,
        };
        if let Some((grasp, verdict)) = result.first {
            report.status = PlanStatus::FormClosure;
            report.contacts = ContactReport::of(&self.set, &grasp);
            report.certificate = Some((&verdict.certificate).into());
            report.joint_angles = p.filter.joint_angles(Some(&grasp))?;
            report.grasp = Some(grasp);
        }
        report.elapsed_seconds = start.elapsed().as_secs_f64();
        Ok(report)
    }
}

/// `C(n, k)`, saturating at `u64::MAX`.
fn binomial(n: u64, k: u64) -> u64 {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    let mut acc: u128 = 1;
    for i in 0..k {
        // acc = C(n, i); C(n, i) (n - i) is divisible by i + 1, and the product fits u128.
        acc = acc * u128::from(n - i) / u128::from(i + 1);
        if acc > u128::from(u64::MAX) {
            return u64::MAX;
        }
    }
    u64::try_from(acc).unwrap_or(u64::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binomials() {
        for (n, k, want) in [
            (5, 0, 1),
            (5, 2, 10),
            (14, 7, 3432),
            (3, 4, 0),
            (800, 7, 40_529_210_272_690_400),
        ] {
            assert_eq!(binomial(n, k), want, "C({n}, {k})");
        }
        assert_eq!(binomial(10_000, 100), u64::MAX);
    }
}
