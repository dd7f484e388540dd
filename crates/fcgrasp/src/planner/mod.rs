//! The [`Planner`] builder and its result, [`Plan`].

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

use fcgrasp_closure::ClosureOptions;
use fcgrasp_geometry::PointSet;
use fcgrasp_kinematics::{FilterOptions, Hand, Solid};
use fcgrasp_lp::AnySolver;
use fcgrasp_search::{
    Cancel, FeasibilityFilter, HeuristicKind, Neighborhood, Objective, Par, SearchOptions,
};
use fcgrasp_tree::TreeOptions;
use fcgrasp_wrench::{ContactModel, TorqueScale};
use serde::Serialize;

use crate::error::Error;

mod improve;
mod poses;
mod run;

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
    filter: FilterChoice,
    seed: u64,
    threads: Option<usize>,
    solver: AnySolver,
    torque_scale: TorqueScale,
    /// The tree's options, holding the local search's (`tree.search`): the builder's
    /// settings, handed down as they are. `tree.starts_per_node` and `tree.root_probes`
    /// serve the local method too (its starts and every start's probes); the deadline is
    /// set per run from `tree.time_limit`.
    tree: TreeOptions,
    /// What to optimise once a form-closure grasp is found.
    objective: Objective,
    /// The candidates of the epsilon search's moves.
    improve_neighborhood: Neighborhood,
    /// A floor on the plan's L1 epsilon.
    min_epsilon: Option<f64>,
    /// Restarts of the search and the epsilon search from other seeds.
    improve_restarts: usize,
    /// The object for a hand's collision checks.
    solid: Option<Arc<Solid>>,
    /// Where the hand's palm goes.
    palm: PalmPlacement,
}

/// Where [`Planner::palm_placement`] puts a hand's palm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PalmPlacement {
    /// The hand's own palm pose ([`Hand::palm`]), as the thesis fixes it. The default.
    #[default]
    Hand,
    /// This pose of the palm frame in the object frame.
    Pose(fcgrasp_kinematics::Pose),
    /// This many poses: the hand's own, then seeded approach poses around the object
    /// ([`fcgrasp_kinematics::palm::sample_poses`], seeded by [`Planner::seed`]), planned in
    /// parallel; the plan with the largest epsilon_l1 is kept (the hand's own on ties).
    Sample(usize),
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
            filter: FilterChoice::None,
            seed: 0,
            threads: None,
            solver: AnySolver::Builtin(fcgrasp_lp::Builtin),
            torque_scale: TorqueScale::Auto,
            tree: TreeOptions {
                search: SearchOptions {
                    max_iterations: DEFAULT_MAX_ITERATIONS,
                    par: Par::Rayon,
                    record_trace: true,
                    ..SearchOptions::default()
                },
                root_probes: fcgrasp_tree::ROOT_PROBES,
                trace_cap: Some(DEFAULT_TRACE_CAP),
                ..TreeOptions::default()
            },
            objective: Objective::default(),
            improve_neighborhood: Neighborhood::Auto,
            min_epsilon: None,
            improve_restarts: 0,
            solid: None,
            palm: PalmPlacement::Hand,
        }
    }

    /// What the plan optimises once it has a form-closure grasp: the L1 epsilon (the
    /// default), the L-infinity epsilon, or nothing ([`Objective::First`], the thesis's
    /// first form-closure grasp). With an epsilon, the first grasp is improved by
    /// single-finger moves ([`fcgrasp_search::polish()`]) until none increases the epsilon,
    /// within the time limit.
    pub fn objective(mut self, objective: Objective) -> Self {
        self.objective = objective;
        self
    }

    /// The candidates of the epsilon search's moves: a finger's graph neighbours (`graph`),
    /// every allowed point of its cell (`cell`), or the neighbours and, when none
    /// improves, the rest of the cell (`auto`, the default).
    pub fn improve_neighborhood(mut self, neighborhood: Neighborhood) -> Self {
        self.improve_neighborhood = neighborhood;
        self
    }

    /// A floor `X` on the plan's Ferrari-Canny L1 epsilon (`--min-epsilon`): a grasp counts
    /// only when its epsilon reaches `X` (to the relative [`fcgrasp_tree::EPSILON_SLACK`]),
    /// and the search answers such a grasp or a proof that none exists (`no_solution`):
    /// the tree closes the nodes whose points' wrenches together have an epsilon below
    /// `X`, and splits below it (`fcgrasp_tree::quality`). For the complete methods only
    /// (`portfolio`, `tree`), with the `epsilon-l1` or `first` objective; `X` must be
    /// positive and finite. In the quality convention's units, like the plan's `quality`.
    pub fn min_epsilon(mut self, floor: Option<f64>) -> Self {
        self.min_epsilon = floor;
        self
    }

    /// After the epsilon search, run the whole search again from this many other seeds
    /// (each followed by its own epsilon search) while the time limit allows, and keep the
    /// grasp with the highest epsilon: local optima differ from start to start, and the
    /// best of several is a better grasp at a proportional cost. Default 0. The plan
    /// lists every restart in `improvement.restarts` and names the one it kept in
    /// `improvement.from_restart` (0: the first search); its work counters add up over
    /// every run, and its trace is the kept run's.
    pub fn improve_restarts(mut self, restarts: usize) -> Self {
        self.improve_restarts = restarts;
        self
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
        self.tree.search.neighborhood = neighborhood;
        self
    }

    /// Keep improving past form-closure while the index strictly decreases, never leaving
    /// form-closure (end of thesis section 3.2).
    pub fn local_optimal(mut self, on: bool) -> Self {
        self.tree.search.local_optimal = on;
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

    /// The object as a solid for a hand's collision checks, in the object frame (the point
    /// set's: origin at the centre of mass). Without one, the hand's links are checked
    /// against balls about the points ([`Solid::from_points`]). See
    /// [`ObjectSource::collision_solid`](crate::ObjectSource::collision_solid).
    pub fn collision_solid(mut self, solid: Option<Arc<Solid>>) -> Self {
        self.solid = solid;
        self
    }

    /// Where the hand's palm goes (needs a hand): its own pose (the default), a given pose,
    /// or sampled approach poses planned in parallel, the best kept (the plan's
    /// `palm_poses` then says how many were tried and which won).
    pub fn palm_placement(mut self, palm: PalmPlacement) -> Self {
        self.palm = palm;
        self
    }

    /// Plan under any feasibility filter (replaces a hand).
    pub fn filter(mut self, filter: Arc<dyn FeasibilityFilter + Send + Sync>) -> Self {
        self.filter = FilterChoice::Custom(filter);
        self
    }

    /// The most moves per local search.
    pub fn max_iterations(mut self, n: usize) -> Self {
        self.tree.search.max_iterations = n;
        self
    }

    /// The most tree nodes searched (`None`: no limit).
    pub fn max_nodes(mut self, n: Option<usize>) -> Self {
        self.tree.max_nodes = n;
        self
    }

    /// The wall-time budget (`None`: no limit).
    pub fn time_limit(mut self, limit: Option<Duration>) -> Self {
        self.tree.time_limit = limit;
        self
    }

    /// The seed of every random choice (initial grasps).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Local-search starts: per tree node, or in all for the local method (at least 1).
    pub fn starts(mut self, starts: usize) -> Self {
        self.tree.starts_per_node = starts;
        self
    }

    /// Random grasps closure-tested before the local search: the tree's root
    /// ([`TreeOptions::root_probes`]), or every start of the local method
    /// ([`SearchOptions::probes`](fcgrasp_search::SearchOptions::probes)). A form-closure
    /// probe is the answer at once; otherwise the best one starts the search. 0 runs the
    /// thesis's algorithm (one random start).
    pub fn probes(mut self, probes: usize) -> Self {
        self.tree.root_probes = probes;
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
        self.tree.search.record_trace = on;
        self
    }

    /// Keep at most this many trace steps, the first half and the last half (default
    /// [`DEFAULT_TRACE_CAP`]; `None` keeps them all). The tree applies the cap while it
    /// searches, so a long search's memory does not grow with its running time.
    pub fn trace_cap(mut self, cap: Option<usize>) -> Self {
        self.tree.trace_cap = cap;
        self
    }

    /// Stop the search, as when its time runs out, once `flag` is set (a `static
    /// AtomicBool` that a signal handler or another thread sets): the plan then ends
    /// `budget_exhausted` (`time`). Without a time limit this is the only way to end a
    /// search early. Polled where the deadline is (every local-search move, start and tree
    /// node).
    pub fn cancel(mut self, flag: Option<&'static AtomicBool>) -> Self {
        self.tree.search.cancel = flag.map(Cancel);
        self
    }

    /// The closure test's options (tolerances, fast path).
    pub fn closure_options(mut self, options: ClosureOptions) -> Self {
        self.tree.search.closure = options;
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
}
