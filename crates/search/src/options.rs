//! The inputs and outputs of a local search: its options ([`SearchOptions`], with the
//! [`Neighborhood`] of its moves, [`Par`] and the [`Cancel`] flag), the [`Problem`] it works
//! on, and what it returns ([`SearchResult`], [`Status`], [`TraceStep`], [`SearchError`]).
//!
//! Every item here is re-exported from [`crate::local`], which is its public path.

use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::time::Instant;

use fcgrasp_closure::{ClosureError, ClosureOptions, Verdict};
use fcgrasp_geometry::PointSet;
use fcgrasp_wrench::WrenchTable;

use crate::allowed::AllowedSets;
use crate::heuristic::Heuristic;

/// Which points a finger may move to in one iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Neighborhood {
    /// The graph neighbours of the finger's point (the thesis's 4n candidates). Finger
    /// trajectories are paths on the surface (Fig. 5.20).
    Graph,
    /// Any allowed point of the finger's cell: a jump, not a step. With the `||PO||`
    /// heuristic each candidate costs a few additions, so thousands per step are cheap.
    Cell,
    /// The default: [`Cell`](Self::Cell) for heuristics without a closure test per
    /// candidate (`||PO||`), [`Graph`](Self::Graph) for those with one (`||PO|| -
    /// ||PQ||`, where a `cell` step runs an LP for every point of every finger's cell).
    /// Chosen by measurement (docs/search.md); [`resolve`](Self::resolve) says which.
    #[default]
    Auto,
}

impl Neighborhood {
    /// The neighbourhood a search with `heuristic` uses: `self`, or for
    /// [`Auto`](Self::Auto) `Cell` or `Graph` as documented there (never `Auto`).
    pub fn resolve<H: Heuristic + ?Sized>(self, heuristic: &H) -> Neighborhood {
        match self {
            Neighborhood::Auto if heuristic.needs_closure_test() => Neighborhood::Graph,
            Neighborhood::Auto => Neighborhood::Cell,
            other => other,
        }
    }

    /// The lower-case name (`graph`, `cell`, `auto`), as [`FromStr`](std::str::FromStr)
    /// reads it.
    pub fn name(self) -> &'static str {
        match self {
            Neighborhood::Graph => "graph",
            Neighborhood::Cell => "cell",
            Neighborhood::Auto => "auto",
        }
    }
}

impl std::str::FromStr for Neighborhood {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "graph" => Ok(Neighborhood::Graph),
            "cell" => Ok(Neighborhood::Cell),
            "auto" => Ok(Neighborhood::Auto),
            other => Err(format!(
                "unknown neighbourhood {other:?}: expected graph, cell or auto"
            )),
        }
    }
}

/// How candidates are evaluated: an explicit value, never a global.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Par {
    /// On the calling thread.
    #[default]
    Seq,
    /// With rayon, in the current rayon pool (install a pool with `ThreadPool::install` to
    /// choose the thread count), when a step has enough work ([`PAR_MIN_WORK`],
    /// [`PAR_MIN_TESTS`]).
    Rayon,
}

/// The least work per step, in units of one `||PO||` evaluation, for which [`Par::Rayon`]
/// goes parallel; below it the step runs sequentially even when asked for rayon, because
/// splitting costs more than it saves. A closure test counts as [`LP_WORK`] units.
pub const PAR_MIN_WORK: usize = 4096;

/// The work of one closure test in units of one `||PO||` evaluation (a rough measured
/// ratio: a ray-shooting LP costs about a thousand times a centroid update).
pub const LP_WORK: usize = 1000;

/// The fewest closure tests a step (or a batch of its branch and bound) must have for
/// [`Par::Rayon`] to split them; fewer run on the calling thread. Chosen by measurement
/// (`cargo xtask bench search` on 2 cores, run before this grain existed): a `graph` step
/// of about 30 tests on 5 x 20 contacts (some 70 us of work) ran 0.88 times as fast split
/// as on one thread, since waking the pool's other thread costs about as much as it
/// saves, while `cell` steps of thousands of tests ran 1.8 times as fast. 64 tests is 130 to
/// 500 us of work, so a split step is never slower than its sequential run.
pub const PAR_MIN_TESTS: usize = 64;

/// The default of [`SearchOptions::max_iterations`].
pub const DEFAULT_MAX_ITERATIONS: usize = 10_000;

/// Options of a local search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchOptions {
    /// The most moves before giving up with [`Status::IterationLimit`].
    pub max_iterations: usize,
    /// Which moves are candidates ([`Neighborhood::Auto`] by default: `cell` for `||PO||`,
    /// `graph` for `||PO|| - ||PQ||`).
    pub neighborhood: Neighborhood,
    /// Keep going past form-closure while the index strictly decreases, never leaving
    /// form-closure once reached (end of section 3.2).
    pub local_optimal: bool,
    /// Sequential or rayon.
    pub par: Par,
    /// Random draws of an initial grasp before falling back to an exact matching.
    pub initial_attempts: usize,
    /// Seeded random grasps [`LocalSearch::run`](crate::local::LocalSearch::run)
    /// closure-tests before it searches (0 and 1 are the thesis's single random start): the
    /// first form-closure one is the answer at once, and otherwise the search starts from
    /// the one of smallest index. Where form-closure grasps are common (the YCB objects,
    /// `docs/real-objects.md`) a few microseconds of probing find one long before a local
    /// search's first move.
    pub probes: usize,
    /// Record a [`TraceStep`] per iteration.
    pub record_trace: bool,
    /// Options of the closure test.
    pub closure: ClosureOptions,
    /// Stop with [`Status::TimeLimit`] at the first iteration that starts after this.
    pub deadline: Option<Instant>,
    /// Stop as at the deadline once this flag is set (polled where the deadline is): how a
    /// signal handler ends a search without a time limit.
    pub cancel: Option<Cancel>,
}

/// A cancellation flag for [`SearchOptions::cancel`]: a `'static` flag (a `static
/// AtomicBool`, or a leaked one) that another thread or a signal handler sets. Compared by
/// address.
#[derive(Debug, Clone, Copy)]
pub struct Cancel(pub &'static AtomicBool);

impl PartialEq for Cancel {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.0, other.0)
    }
}

impl Cancel {
    /// Has the flag been set?
    #[inline]
    pub fn is_set(&self) -> bool {
        self.0.load(AtomicOrdering::Relaxed)
    }
}

impl SearchOptions {
    /// True once the deadline has passed or the cancellation flag is set.
    #[inline]
    pub fn should_stop(&self) -> bool {
        self.cancel.is_some_and(|c| c.is_set())
            || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            max_iterations: DEFAULT_MAX_ITERATIONS,
            neighborhood: Neighborhood::default(),
            local_optimal: false,
            par: Par::Seq,
            initial_attempts: 100,
            probes: 0,
            record_trace: true,
            closure: ClosureOptions::default(),
            deadline: None,
            cancel: None,
        }
    }
}

/// What one local search works on.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a, F: ?Sized> {
    /// The object (its neighbour graph gives the `graph` moves).
    pub set: &'a PointSet,
    /// The object's primitive wrenches.
    pub table: &'a WrenchTable,
    /// The points each finger may take; its length is the number of fingers `n`.
    pub allowed: &'a AllowedSets,
    /// Which finger may touch which point.
    pub filter: &'a F,
}

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The final grasp is form-closure.
    FormClosure,
    /// No candidate strictly improves the index (Step 5).
    LocalMinimum,
    /// [`SearchOptions::max_iterations`] moves were made.
    IterationLimit,
    /// [`SearchOptions::deadline`] passed (or [`SearchOptions::cancel`] was set).
    TimeLimit,
}

/// One finger's move.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Move {
    /// The finger.
    pub finger: usize,
    /// The point it left.
    pub from: usize,
    /// The point it took.
    pub to: usize,
}

/// One iteration of the trace: the grasp at the start of the iteration and its measures.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceStep {
    /// 0 for the initial grasp.
    pub iteration: usize,
    /// Finger `f` at `grasp[f]`.
    pub grasp: Vec<usize>,
    /// `||PO||` from the closure test.
    pub po: f64,
    /// `||PQ||` (None when the ray never leaves the hull's span).
    pub pq: Option<f64>,
    /// The closure verdict.
    pub form_closure: bool,
    /// The heuristic's index, strictly decreasing along a trace.
    pub index: f64,
    /// The move that led to this grasp (None for the initial grasp).
    pub moved: Option<Move>,
}

/// The result of a local search.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// How it ended.
    pub status: Status,
    /// The final grasp.
    pub grasp: Vec<usize>,
    /// The final grasp's closure verdict (at a local minimum its separating hyperplane is
    /// what the tree refines by).
    pub verdict: Verdict,
    /// The heuristic's index of the final grasp.
    pub index: f64,
    /// Moves made.
    pub iterations: usize,
    /// Closure tests run.
    pub fc_tests: usize,
    /// One step per iteration, when recorded.
    pub trace: Vec<TraceStep>,
}

/// A search failure (a local minimum is an answer, not an error).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SearchError {
    /// There are no fingers.
    #[error("a grasp needs at least one finger")]
    NoFingers,
    /// The allowed sets are over a different number of points than the object.
    #[error("the allowed sets are over {found} points but the object has {expected}")]
    UniverseMismatch {
        /// The object's point count.
        expected: usize,
        /// The allowed sets' universe.
        found: usize,
    },
    /// No grasp meets the allowed sets and the filter.
    #[error("no feasible initial grasp: {reason}")]
    NoFeasibleGrasp {
        /// Why.
        reason: String,
    },
    /// A given grasp breaks the problem's constraints.
    #[error("invalid grasp: {reason}")]
    InvalidGrasp {
        /// Why.
        reason: String,
    },
    /// The closure test failed (an LP backend error).
    #[error(transparent)]
    Closure(#[from] ClosureError),
}

impl SearchError {
    /// True when the caller's input is at fault (no fingers, a given grasp that breaks the
    /// constraints, or a closure-test input error); false otherwise, including
    /// [`SearchError::NoFeasibleGrasp`], which is an answer the callers report as such.
    pub fn is_input_error(&self) -> bool {
        match self {
            SearchError::NoFingers | SearchError::InvalidGrasp { .. } => true,
            SearchError::Closure(e) => e.is_input_error(),
            _ => false,
        }
    }
}
