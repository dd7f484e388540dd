//! The local search of thesis section 3.2 (Fig. 3.4).

use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::sync::Mutex;
use std::time::Instant;

use fcgrasp_closure::{ClosureError, ClosureOptions, ClosureTester, Summary, Verdict};
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::LpSolver;
use fcgrasp_wrench::{Wrench, WrenchTable};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::allowed::AllowedSets;
use crate::filter::FeasibilityFilter;
use crate::heuristic::Heuristic;
use crate::seed::start_seed;
use fcgrasp_math::vec6::{add_into, squared_norm_paired, sub_into};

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
    /// choose the thread count), when a step has enough work ([`PAR_MIN_WORK`]).
    Rayon,
}

/// The least work per step, in units of one `||PO||` evaluation, for which [`Par::Rayon`]
/// goes parallel; below it the step runs sequentially even when asked for rayon, because
/// splitting costs more than it saves. A closure test counts as [`LP_WORK`] units.
pub const PAR_MIN_WORK: usize = 4096;

/// The work of one closure test in units of one `||PO||` evaluation (a rough measured
/// ratio: a ray-shooting LP costs about a thousand times a centroid update).
pub const LP_WORK: usize = 1000;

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
    /// Seeded random grasps [`LocalSearch::run`] closure-tests before it searches (0 and 1
    /// are the thesis's single random start): the first form-closure one is the answer at
    /// once, and otherwise the search starts from the one of smallest index. Where
    /// form-closure grasps are common (the YCB objects, `docs/real-objects.md`) a few
    /// microseconds of probing find one long before a local search's first move.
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

/// Per-thread scratch: a closure tester and a grasp buffer.
#[derive(Debug)]
struct Scratch<S: LpSolver> {
    tester: ClosureTester<S>,
    grasp: Vec<usize>,
    wrenches: Vec<Wrench>,
}

/// A reusable local searcher: owns the LP solver and one closure tester per rayon thread,
/// so repeated searches (the tree runs one per node) allocate little.
#[derive(Debug)]
pub struct LocalSearch<S: LpSolver + Clone> {
    solver: S,
    closure: ClosureOptions,
    scratch: Vec<Mutex<Scratch<S>>>,
    candidates: Vec<(u32, u32)>,
    /// The facet normals of the last [`BOUND_DIRECTIONS`] grasps of the current search,
    /// newest last: the directions [`Heuristic::lower_bound`] may use.
    hints: Vec<Wrench>,
}

/// A candidate's evaluation: index, then finger and point for deterministic tie-breaking.
#[derive(Debug, Clone, Copy)]
struct Scored {
    index: f64,
    finger: u32,
    point: u32,
    form_closure: Option<bool>,
}

impl Scored {
    /// The strict total order: smaller index, then lower finger, then lower point.
    fn better_than(&self, other: &Scored) -> bool {
        match self.index.total_cmp(&other.index) {
            std::cmp::Ordering::Less => true,
            std::cmp::Ordering::Greater => false,
            std::cmp::Ordering::Equal => (self.finger, self.point) < (other.finger, other.point),
        }
    }
}

fn pick(a: Option<Scored>, b: Option<Scored>) -> Option<Scored> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.better_than(&x) { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// `||(1/k) s||` for a wrench sum `s` over `k` primitive wrenches.
#[inline]
fn centroid_norm(sum: &Wrench, k: f64) -> f64 {
    squared_norm_paired(sum).sqrt() / k
}

impl<S: LpSolver + Clone> LocalSearch<S> {
    /// A searcher using `solver` for its closure tests.
    pub fn new(solver: S, closure: ClosureOptions) -> Self {
        LocalSearch {
            solver,
            closure,
            scratch: Vec::new(),
            candidates: Vec::new(),
            hints: Vec::new(),
        }
    }

    /// The LP solver.
    pub fn solver(&self) -> &S {
        &self.solver
    }

    fn ensure_scratch(&mut self, closure: ClosureOptions) {
        if closure != self.closure {
            self.closure = closure;
            self.scratch.clear();
        }
        let want = rayon::current_num_threads() + 1;
        while self.scratch.len() < want {
            self.scratch.push(Mutex::new(Scratch {
                tester: ClosureTester::with_options(self.solver.clone(), self.closure),
                grasp: Vec::new(),
                wrenches: Vec::new(),
            }));
        }
    }

    /// Draws a seeded initial grasp and searches from it.
    pub fn run<H: Heuristic, F: FeasibilityFilter + ?Sized>(
        &mut self,
        problem: &Problem<'_, F>,
        heuristic: &H,
        options: &SearchOptions,
        seed: u64,
    ) -> Result<SearchResult, SearchError> {
        let grasp = initial_grasp(problem, options.initial_attempts, seed)?;
        if options.probes <= 1 {
            return self.run_from(problem, heuristic, options, grasp);
        }
        // Probe i > 0 draws from its own seed; probe 0 is the single start's grasp.
        self.ensure_scratch(options.closure);
        let mut best: Option<(f64, Vec<usize>)> = None;
        for i in 0..options.probes {
            let g = if i == 0 {
                grasp.clone()
            } else {
                initial_grasp(problem, options.initial_attempts, start_seed(seed, i))?
            };
            let s = self.summary(problem.table, &g)?;
            if s.form_closure {
                let mut r = self.run_from(problem, heuristic, options, g)?;
                r.fc_tests += i + 1;
                return Ok(r);
            }
            let index = heuristic.index(s.po, Some(&s));
            if best.as_ref().is_none_or(|(b, _)| index < *b) {
                best = Some((index, g));
            }
        }
        let start = best.map_or(grasp, |(_, g)| g);
        let mut r = self.run_from(problem, heuristic, options, start)?;
        r.fc_tests += options.probes;
        Ok(r)
    }

    /// Searches from a given initial grasp, which must meet the problem's constraints.
    pub fn run_from<H: Heuristic, F: FeasibilityFilter + ?Sized>(
        &mut self,
        problem: &Problem<'_, F>,
        heuristic: &H,
        options: &SearchOptions,
        mut grasp: Vec<usize>,
    ) -> Result<SearchResult, SearchError> {
        check_problem(problem)?;
        check_grasp(problem, &grasp)?;
        self.ensure_scratch(options.closure);
        let neighborhood = options.neighborhood.resolve(heuristic);
        self.hints.clear();
        let table = problem.table;
        let k = (grasp.len() * table.per_point()) as f64;
        let mut sum = [0.0; 6];
        for &g in &grasp {
            add_into(&mut sum, table.sum(g));
        }
        let mut fc_tests = 0usize;
        let mut trace = Vec::new();
        let mut iterations = 0usize;
        let mut moved: Option<Move> = None;
        let mut reached_fc = false;
        // The index of the current grasp; the candidate that became it computed exactly
        // this value, so the trace's indices decrease strictly.
        let mut index = {
            let po = centroid_norm(&sum, k);
            if heuristic.needs_closure_test() {
                let s = self.summary(table, &grasp)?;
                fc_tests += 1;
                heuristic.index(po, Some(&s))
            } else {
                heuristic.index(po, None)
            }
        };
        loop {
            let verdict = self.verdict(table, &grasp)?;
            fc_tests += 1;
            // The bound's directions (read only by heuristics with a lower bound).
            if self.hints.len() >= BOUND_DIRECTIONS {
                self.hints.remove(0);
            }
            self.hints.push(verdict.separating_hyperplane);
            reached_fc |= verdict.form_closure;
            if options.record_trace {
                trace.push(TraceStep {
                    iteration: iterations,
                    grasp: grasp.clone(),
                    po: verdict.po,
                    pq: verdict.pq,
                    form_closure: verdict.form_closure,
                    index,
                    moved,
                });
            }
            macro_rules! done {
                ($status:expr) => {
                    SearchResult {
                        status: $status,
                        grasp: grasp.clone(),
                        verdict: verdict.clone(),
                        index,
                        iterations,
                        fc_tests,
                        trace: std::mem::take(&mut trace),
                    }
                };
            }
            if verdict.form_closure && !options.local_optimal {
                return Ok(done!(Status::FormClosure));
            }
            let end_status = if reached_fc {
                Status::FormClosure
            } else {
                Status::LocalMinimum
            };
            if iterations >= options.max_iterations {
                let status = if reached_fc {
                    Status::FormClosure
                } else {
                    Status::IterationLimit
                };
                return Ok(done!(status));
            }
            if options.should_stop() {
                let status = if reached_fc {
                    Status::FormClosure
                } else {
                    Status::TimeLimit
                };
                return Ok(done!(status));
            }
            let cell_fast = !reached_fc
                && neighborhood == Neighborhood::Cell
                && !heuristic.needs_closure_test()
                && problem.filter.is_per_finger_only();
            let best = if cell_fast {
                best_cell_move(problem, heuristic, options.par, &grasp, &sum, k)
                    .filter(|b| b.index < index)
            } else if reached_fc {
                self.collect_candidates(problem, &grasp, neighborhood);
                self.best_form_closure_candidate(
                    problem,
                    heuristic,
                    options,
                    &grasp,
                    &sum,
                    k,
                    index,
                    &mut fc_tests,
                )?
            } else {
                self.collect_candidates(problem, &grasp, neighborhood);
                let best = self.best_candidate(
                    problem,
                    heuristic,
                    options,
                    &grasp,
                    &sum,
                    k,
                    index,
                    &mut fc_tests,
                    &|_| true,
                )?;
                best.filter(|b| b.index < index)
            };
            let Some(best) = best else {
                return Ok(done!(end_status));
            };
            let (f, p) = (best.finger as usize, best.point as usize);
            sub_into(&mut sum, table.sum(grasp[f]));
            add_into(&mut sum, table.sum(p));
            moved = Some(Move {
                finger: f,
                from: grasp[f],
                to: p,
            });
            grasp[f] = p;
            index = best.index;
            iterations += 1;
        }
    }

    /// The candidate moves of the current grasp, in (finger, point) order.
    fn collect_candidates<F: FeasibilityFilter + ?Sized>(
        &mut self,
        problem: &Problem<'_, F>,
        grasp: &[usize],
        neighborhood: Neighborhood,
    ) {
        self.candidates.clear();
        let whole = !problem.filter.is_per_finger_only();
        let mut trial = grasp.to_vec();
        for (f, &g) in grasp.iter().enumerate() {
            let mask = problem.allowed.mask(f);
            let mut consider = |p: usize, out: &mut Vec<(u32, u32)>| {
                if p == g || grasp.contains(&p) || !mask.contains(p) || !problem.filter.allows(f, p)
                {
                    return;
                }
                if whole {
                    trial[f] = p;
                    let ok = problem.filter.allows_grasp(&trial);
                    trial[f] = g;
                    if !ok {
                        return;
                    }
                }
                out.push((f as u32, p as u32));
            };
            match neighborhood {
                Neighborhood::Graph => {
                    for &p in problem.set.neighbors().of(g) {
                        consider(p as usize, &mut self.candidates);
                    }
                }
                // `Auto` is resolved before the search starts; as a fallback it is `cell`.
                Neighborhood::Cell | Neighborhood::Auto => {
                    for &p in mask.points() {
                        consider(p as usize, &mut self.candidates);
                    }
                }
            }
        }
    }

    fn go_parallel<H: Heuristic>(&self, options: &SearchOptions, heuristic: &H) -> bool {
        let unit = if heuristic.needs_closure_test() {
            LP_WORK
        } else {
            1
        };
        options.par == Par::Rayon && self.candidates.len().saturating_mul(unit) >= PAR_MIN_WORK
    }

    /// The best candidate by (index, finger, point) among those `accept` takes, or None;
    /// also None when no candidate can have an index below `cutoff` (the callers take only
    /// candidates that strictly improve on the current index).
    ///
    /// With a heuristic that bounds its index from below without a closure test
    /// ([`Heuristic::lower_bound`]), the closure tests run in order of the bound, in
    /// batches of [`BOUND_BATCH`], doubling, and stop when no remaining candidate's bound
    /// can beat the best index found: branch and bound, with the same answer as testing
    /// every candidate. The batches do not depend on the thread count, so neither do the
    /// answer and the test count.
    #[allow(clippy::too_many_arguments)]
    fn best_candidate<H: Heuristic, F: FeasibilityFilter + ?Sized>(
        &mut self,
        problem: &Problem<'_, F>,
        heuristic: &H,
        options: &SearchOptions,
        grasp: &[usize],
        sum: &Wrench,
        k: f64,
        cutoff: f64,
        fc_tests: &mut usize,
        accept: &(dyn Fn(&Scored) -> bool + Sync),
    ) -> Result<Option<Scored>, SearchError> {
        let table = problem.table;
        let needs_lp = heuristic.needs_closure_test();
        let scratch = &self.scratch;
        let eval = |&(f, p): &(u32, u32)| -> Result<Option<Scored>, SearchError> {
            let (fu, pu) = (f as usize, p as usize);
            let po = po_after_move(table, grasp, sum, k, fu, pu);
            let (index, form_closure) = if needs_lp {
                let slot = rayon::current_thread_index()
                    .map_or(scratch.len() - 1, |i| i.min(scratch.len() - 1));
                let mut guard = scratch[slot].lock().unwrap_or_else(|e| e.into_inner());
                let sc = &mut *guard;
                sc.grasp.clear();
                sc.grasp.extend_from_slice(grasp);
                sc.grasp[fu] = pu;
                table.gather(&sc.grasp, &mut sc.wrenches);
                let summary = sc.tester.summary(&sc.wrenches)?;
                (
                    heuristic.index(po, Some(&summary)),
                    Some(summary.form_closure),
                )
            } else {
                (heuristic.index(po, None), None)
            };
            let c = Scored {
                index,
                finger: f,
                point: p,
                form_closure,
            };
            Ok(accept(&c).then_some(c))
        };
        let parallel = self.go_parallel(options, heuristic);
        let run = |cands: &[(u32, u32)]| -> Result<Option<Scored>, SearchError> {
            if parallel {
                cands
                    .par_iter()
                    .map(eval)
                    .try_reduce(|| None, |a, b| Ok(pick(a, b)))
            } else {
                let mut best = None;
                for c in cands {
                    best = pick(best, eval(c)?);
                }
                Ok(best)
            }
        };
        // Branch and bound: each candidate's bound from its wrenches, without a test (None
        // when the heuristic has no bound, or none is needed).
        let ranked: Option<Vec<(f64, u32, u32)>> = if needs_lp {
            let mut ranked = Vec::with_capacity(self.candidates.len());
            let mut trial = grasp.to_vec();
            let mut wrenches = Vec::new();
            let mut bounded = true;
            for &(f, p) in &self.candidates {
                let (fu, pu) = (f as usize, p as usize);
                let mut s = *sum;
                sub_into(&mut s, table.sum(grasp[fu]));
                add_into(&mut s, table.sum(pu));
                let centroid = s.map(|v| v / k);
                trial[fu] = pu;
                table.gather(&trial, &mut wrenches);
                trial[fu] = grasp[fu];
                let po = centroid_norm(&s, k);
                let Some(lb) = heuristic.lower_bound(po, &centroid, &wrenches, &self.hints) else {
                    bounded = false;
                    break;
                };
                if lb < cutoff {
                    ranked.push((lb, f, p));
                }
            }
            bounded.then_some(ranked)
        } else {
            None
        };
        let Some(mut ranked) = ranked else {
            let best = run(&self.candidates)?;
            if needs_lp {
                *fc_tests += self.candidates.len();
            }
            return Ok(best);
        };
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
        let mut best: Option<Scored> = None;
        let mut start = 0;
        let mut batch = BOUND_BATCH;
        let mut cands = Vec::with_capacity(ranked.len());
        while start < ranked.len() {
            // Candidates whose bound cannot beat the best in the total order are done.
            let (lb, f, p) = ranked[start];
            if let Some(b) = &best {
                let beaten = match lb.total_cmp(&b.index) {
                    std::cmp::Ordering::Greater => true,
                    std::cmp::Ordering::Equal => (f, p) > (b.finger, b.point),
                    std::cmp::Ordering::Less => false,
                };
                if beaten {
                    break;
                }
            }
            let end = (start + batch).min(ranked.len());
            cands.clear();
            cands.extend(ranked[start..end].iter().map(|&(_, f, p)| (f, p)));
            best = pick(best, run(&cands)?);
            *fc_tests += end - start;
            start = end;
            batch = batch.saturating_mul(2);
        }
        Ok(best)
    }

    /// In local-optimal mode past form-closure: the best candidate that strictly improves
    /// the index and is itself form-closure.
    #[allow(clippy::too_many_arguments)]
    fn best_form_closure_candidate<H: Heuristic, F: FeasibilityFilter + ?Sized>(
        &mut self,
        problem: &Problem<'_, F>,
        heuristic: &H,
        options: &SearchOptions,
        grasp: &[usize],
        sum: &Wrench,
        k: f64,
        index: f64,
        fc_tests: &mut usize,
    ) -> Result<Option<Scored>, SearchError> {
        let table = problem.table;
        if heuristic.needs_closure_test() {
            // The summaries already say which candidates are form-closure: keep those.
            let accept = |c: &Scored| c.index < index && c.form_closure == Some(true);
            return self.best_candidate(
                problem, heuristic, options, grasp, sum, k, index, fc_tests, &accept,
            );
        }
        // ||PO||: rank the improving candidates, then test them in order.
        let mut ranked: Vec<Scored> = self
            .candidates
            .iter()
            .filter_map(|&(f, p)| {
                let po = po_after_move(table, grasp, sum, k, f as usize, p as usize);
                let idx = heuristic.index(po, None);
                (idx < index).then_some(Scored {
                    index: idx,
                    finger: f,
                    point: p,
                    form_closure: None,
                })
            })
            .collect();
        ranked.sort_by(|a, b| {
            a.index
                .total_cmp(&b.index)
                .then((a.finger, a.point).cmp(&(b.finger, b.point)))
        });
        let mut trial = grasp.to_vec();
        for c in ranked {
            trial[c.finger as usize] = c.point as usize;
            let s = self.summary(table, &trial)?;
            *fc_tests += 1;
            trial[c.finger as usize] = grasp[c.finger as usize];
            if s.form_closure {
                return Ok(Some(c));
            }
        }
        Ok(None)
    }

    fn with_scratch<T>(&mut self, f: impl FnOnce(&mut Scratch<S>) -> T) -> T {
        let last = self.scratch.len() - 1;
        let sc = self.scratch[last]
            .get_mut()
            .unwrap_or_else(|e| e.into_inner());
        f(sc)
    }

    fn summary(&mut self, table: &WrenchTable, grasp: &[usize]) -> Result<Summary, SearchError> {
        Ok(self.with_scratch(|sc| sc.tester.summary_grasp(table, grasp))?)
    }

    fn verdict(&mut self, table: &WrenchTable, grasp: &[usize]) -> Result<Verdict, SearchError> {
        Ok(self.with_scratch(|sc| sc.tester.test_grasp(table, grasp))?)
    }
}

/// How many recent facet normals [`Heuristic::lower_bound`] is given.
pub const BOUND_DIRECTIONS: usize = 4;

/// The first batch of closure tests in a branch-and-bound step (see
/// [`Heuristic::lower_bound`]); later batches double.
pub const BOUND_BATCH: usize = 8;

/// Points per rayon task in [`best_cell_move`].
const CELL_CHUNK: usize = 2048;

/// The best `cell` move under a heuristic without closure tests, evaluated in place (no
/// candidate list): for finger `f`, `base = S - s(g_f)` once, then `||base + s(p)||^2` per
/// point `p` of its cell, in the same floating-point order as [`po_after_move`] so the
/// accepted move's index equals the next grasp's exactly.
///
/// When the heuristic is non-decreasing in `||PO||` ([`Heuristic::increasing_in_po`], true
/// for `||PO||`) candidates are ranked by the squared norm itself and only the winner's
/// index is computed (no square root, division or index call per point: about 2x faster
/// scans); otherwise by the index. Either way the order is total: the key, then the
/// lowest finger, then the lowest point, so the result does not depend on the chunking or
/// the thread count. (With the squared key, two candidates whose squared norms differ but
/// whose indices round to the same value go to the smaller norm, not the lower finger.)
fn best_cell_move<H: Heuristic, F: FeasibilityFilter + ?Sized>(
    problem: &Problem<'_, F>,
    heuristic: &H,
    par: Par,
    grasp: &[usize],
    sum: &Wrench,
    k: f64,
) -> Option<Scored> {
    let table = problem.table;
    let squared = heuristic.increasing_in_po();
    // Returns the best candidate of `points` for finger `f` with its key in `index`.
    let scan = |f: usize, points: &[u32]| -> Option<Scored> {
        let sg = table.sum(grasp[f]);
        let mut base = *sum;
        sub_into(&mut base, sg);
        let mut best_key = f64::INFINITY;
        let mut best_point: Option<u32> = None;
        for &p in points {
            let pu = p as usize;
            let sp = table.sum(pu);
            let mut v = [0.0; 6];
            for i in 0..6 {
                v[i] = base[i] + sp[i];
            }
            let acc = squared_norm_paired(&v);
            let key = if squared {
                acc
            } else {
                heuristic.index(acc.sqrt() / k, None)
            };
            // Ties keep the earlier (lower) point; infinite and NaN keys never win.
            if key.is_nan() || key >= best_key {
                continue;
            }
            if grasp.contains(&pu) || !problem.filter.allows(f, pu) {
                continue;
            }
            best_key = key;
            best_point = Some(p);
        }
        best_point.map(|point| Scored {
            index: best_key,
            finger: f as u32,
            point,
            form_closure: None,
        })
    };
    let n = grasp.len();
    let total: usize = (0..n).map(|f| problem.allowed.mask(f).len()).sum();
    let best = if par == Par::Rayon && total >= PAR_MIN_WORK {
        let tasks: Vec<(usize, &[u32])> = (0..n)
            .flat_map(|f| {
                problem
                    .allowed
                    .mask(f)
                    .points()
                    .chunks(CELL_CHUNK)
                    .map(move |c| (f, c))
            })
            .collect();
        tasks
            .par_iter()
            .map(|&(f, c)| scan(f, c))
            .reduce(|| None, pick)
    } else {
        (0..n).fold(None, |best, f| {
            pick(best, scan(f, problem.allowed.mask(f).points()))
        })
    };
    best.map(|b| {
        if squared {
            Scored {
                index: heuristic.index(b.index.sqrt() / k, None),
                ..b
            }
        } else {
            b
        }
    })
}

/// `||PO||` of `grasp` (whose wrenches sum to `sum`, `k` of them) after finger `f` moves to
/// point `p`: the same arithmetic as the incremental update of an accepted move, so the
/// new grasp's index equals the candidate's exactly.
#[inline]
fn po_after_move(
    table: &WrenchTable,
    grasp: &[usize],
    sum: &Wrench,
    k: f64,
    f: usize,
    p: usize,
) -> f64 {
    let mut s = *sum;
    sub_into(&mut s, table.sum(grasp[f]));
    add_into(&mut s, table.sum(p));
    centroid_norm(&s, k)
}

fn check_problem<F: FeasibilityFilter + ?Sized>(
    problem: &Problem<'_, F>,
) -> Result<(), SearchError> {
    let n = problem.allowed.fingers();
    if n == 0 {
        return Err(SearchError::NoFingers);
    }
    let expected = problem.set.len();
    for f in 0..n {
        let found = problem.allowed.mask(f).universe();
        if found != expected {
            return Err(SearchError::UniverseMismatch { expected, found });
        }
    }
    if problem.table.len() != expected {
        return Err(SearchError::UniverseMismatch {
            expected,
            found: problem.table.len(),
        });
    }
    Ok(())
}

/// Checks that `grasp` has one distinct, allowed, feasible point per finger.
pub fn check_grasp<F: FeasibilityFilter + ?Sized>(
    problem: &Problem<'_, F>,
    grasp: &[usize],
) -> Result<(), SearchError> {
    let n = problem.allowed.fingers();
    let bad = |reason: String| Err(SearchError::InvalidGrasp { reason });
    if grasp.len() != n {
        return bad(format!("{} points for {n} fingers", grasp.len()));
    }
    for (f, &p) in grasp.iter().enumerate() {
        if p >= problem.set.len() {
            return bad(format!(
                "finger {f}: point {p} is out of range ({} points)",
                problem.set.len()
            ));
        }
        if grasp[..f].contains(&p) {
            return bad(format!("point {p} is taken by two fingers"));
        }
        if !problem.allowed.mask(f).contains(p) {
            return bad(format!(
                "finger {f} may not take point {p} (outside its cell)"
            ));
        }
        if !problem.filter.allows(f, p) {
            return bad(format!(
                "finger {f} cannot take point {p} (the filter rejects it)"
            ));
        }
    }
    if !problem.filter.allows_grasp(grasp) {
        return bad("the filter rejects the grasp as a whole".into());
    }
    Ok(())
}

/// A seeded random grasp meeting the allowed sets and the filter.
///
/// Draws up to `attempts` random grasps (each finger a random allowed point, up to
/// [`DRAWS_PER_FINGER`] tries), then falls back to an exact bipartite matching of fingers to
/// their feasible points (in a seeded random order), which finds a grasp whenever one
/// exists for a per-finger filter. The error therefore means "none exists" for per-finger
/// filters, and "none found" when the filter also checks whole grasps.
pub fn initial_grasp<F: FeasibilityFilter + ?Sized>(
    problem: &Problem<'_, F>,
    attempts: usize,
    seed: u64,
) -> Result<Vec<usize>, SearchError> {
    check_problem(problem)?;
    let n = problem.allowed.fingers();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for f in 0..n {
        if problem.allowed.mask(f).is_empty() {
            return Err(SearchError::NoFeasibleGrasp {
                reason: format!("finger {f} has no allowed point"),
            });
        }
    }
    let mut grasp = Vec::with_capacity(n);
    'attempt: for _ in 0..attempts {
        grasp.clear();
        for f in 0..n {
            let pts = problem.allowed.mask(f).points();
            let mut found = None;
            for _ in 0..DRAWS_PER_FINGER {
                let p = pts[rng.random_range(0..pts.len())] as usize;
                if !grasp.contains(&p) && problem.filter.allows(f, p) {
                    found = Some(p);
                    break;
                }
            }
            match found {
                Some(p) => grasp.push(p),
                None => continue 'attempt,
            }
        }
        if problem.filter.allows_grasp(&grasp) {
            return Ok(grasp);
        }
    }
    // Exact fallback: Kuhn's augmenting paths over the feasible points.
    let options: Vec<Vec<usize>> = (0..n)
        .map(|f| {
            let mut v: Vec<usize> = problem
                .allowed
                .mask(f)
                .points()
                .iter()
                .map(|&p| p as usize)
                .filter(|&p| problem.filter.allows(f, p))
                .collect();
            shuffle(&mut v, &mut rng);
            v
        })
        .collect();
    for (f, o) in options.iter().enumerate() {
        if o.is_empty() {
            return Err(SearchError::NoFeasibleGrasp {
                reason: format!("no point is feasible for finger {f}"),
            });
        }
    }
    let Some(grasp) = matching(&options, problem.set.len()) else {
        return Err(SearchError::NoFeasibleGrasp {
            reason: "the fingers' feasible points admit no assignment of distinct points".into(),
        });
    };
    if problem.filter.allows_grasp(&grasp) {
        Ok(grasp)
    } else {
        Err(SearchError::NoFeasibleGrasp {
            reason: format!("{attempts} random grasps and a matching were all rejected by the whole-grasp filter"),
        })
    }
}

/// Random draws per finger and attempt in [`initial_grasp`].
pub const DRAWS_PER_FINGER: usize = 64;

fn shuffle(v: &mut [usize], rng: &mut ChaCha8Rng) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

/// A perfect matching of fingers to distinct points (`options[f]` lists finger `f`'s), or
/// None: Kuhn's augmenting paths (recursion depth at most the number of fingers).
fn matching(options: &[Vec<usize>], universe: usize) -> Option<Vec<usize>> {
    fn augment(
        f: usize,
        options: &[Vec<usize>],
        owner: &mut [usize],
        visited: &mut [bool],
    ) -> bool {
        for &p in &options[f] {
            if visited[p] {
                continue;
            }
            visited[p] = true;
            if owner[p] == usize::MAX || augment(owner[p], options, owner, visited) {
                owner[p] = f;
                return true;
            }
        }
        false
    }
    let mut owner = vec![usize::MAX; universe];
    let mut visited = vec![false; universe];
    for f in 0..options.len() {
        visited.iter_mut().for_each(|v| *v = false);
        if !augment(f, options, &mut owner, &mut visited) {
            return None;
        }
    }
    let mut assigned = vec![usize::MAX; options.len()];
    for (p, &f) in owner.iter().enumerate() {
        if f != usize::MAX {
            assigned[f] = p;
        }
    }
    Some(assigned)
}
