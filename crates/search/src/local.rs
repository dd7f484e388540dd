//! The local search of thesis section 3.2 (Fig. 3.4): the engine ([`LocalSearch`], its
//! move loop and candidate evaluation).
//!
//! The search's options and result types live in `options.rs`, the `cell` neighbourhood's
//! fast path in `cell.rs`, and initial grasps in `initial.rs`; all their public items are
//! re-exported here, so `fcgrasp_search::local::X` names every one of them.

use std::sync::Mutex;

use fcgrasp_closure::{ClosureOptions, ClosureTester, Summary, Verdict};
use fcgrasp_lp::LpSolver;
use fcgrasp_math::vec6::{add_into, squared_norm_paired, sub_into};
use fcgrasp_wrench::{Wrench, WrenchTable};
use rayon::prelude::*;

use crate::bound::{Ranked, StepBounds};
use crate::cell::best_cell_move;
use crate::filter::FeasibilityFilter;
use crate::heuristic::{tie_key, Heuristic};
use crate::initial::check_problem;
use crate::seed::start_seed;

pub use crate::bound::{BOUND_BATCH, BOUND_DIRECTIONS, LEARNED_PER_BATCH};
pub use crate::initial::{check_grasp, check_points, initial_grasp, DRAWS_PER_FINGER};
pub use crate::options::{
    Cancel, Move, Neighborhood, Par, Problem, SearchError, SearchOptions, SearchResult, Status,
    TraceStep, DEFAULT_MAX_ITERATIONS, LP_WORK, PAR_MIN_TESTS, PAR_MIN_WORK,
};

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
    /// newest last: the directions a step's bounds start from ([`crate::bound`]).
    hints: Vec<Wrench>,
}

/// A candidate's evaluation: index, then finger and point for deterministic tie-breaking.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scored {
    pub(crate) index: f64,
    pub(crate) finger: u32,
    pub(crate) point: u32,
    pub(crate) form_closure: Option<bool>,
}

impl Scored {
    /// The strict total order: smaller index on the [`TIE_GRID`](crate::heuristic::TIE_GRID),
    /// then lower finger, then lower point.
    fn better_than(&self, other: &Scored) -> bool {
        self.order(other) == std::cmp::Ordering::Less
    }

    /// [`better_than`](Self::better_than) as an ordering (`Less` is better).
    fn order(&self, other: &Scored) -> std::cmp::Ordering {
        tie_key(self.index)
            .total_cmp(&tie_key(other.index))
            .then((self.finger, self.point).cmp(&(other.finger, other.point)))
    }
}

/// The better of two candidates in [`Scored`]'s total order (either may be absent).
pub(crate) fn pick(a: Option<Scored>, b: Option<Scored>) -> Option<Scored> {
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
            if best
                .as_ref()
                .is_none_or(|(b, _)| tie_key(index) < tie_key(*b))
            {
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
                && problem.filter.grasp_filter().is_none();
            let best = if cell_fast {
                best_cell_move(problem, heuristic, options.par, &grasp, &sum, k)
                    .filter(|b| improves(b.index, index))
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
                best.filter(|b| improves(b.index, index))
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
        let whole = problem.filter.grasp_filter();
        let mut trial = grasp.to_vec();
        for (f, &g) in grasp.iter().enumerate() {
            let mask = problem.allowed.mask(f);
            let mut consider = |p: usize, out: &mut Vec<(u32, u32)>| {
                if p == g || grasp.contains(&p) || !mask.contains(p) || !problem.filter.allows(f, p)
                {
                    return;
                }
                if let Some(whole) = whole {
                    trial[f] = p;
                    let ok = whole.allows_grasp(&trial);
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

    /// Whether `count` candidates of this step go parallel: at least [`PAR_MIN_TESTS`]
    /// closure tests, or [`PAR_MIN_WORK`] `||PO||` evaluations without tests.
    fn go_parallel<H: Heuristic>(options: &SearchOptions, heuristic: &H, count: usize) -> bool {
        let enough = if heuristic.needs_closure_test() {
            count >= PAR_MIN_TESTS
        } else {
            count >= PAR_MIN_WORK
        };
        options.par == Par::Rayon && enough
    }

    /// The best candidate by (index, finger, point) among those `accept` takes, or None;
    /// also None when no candidate can have an index below `cutoff` (the callers take only
    /// candidates that strictly improve on the current index).
    ///
    /// With a heuristic that bounds its index from below without a closure test
    /// ([`Heuristic::lower_bound`]), the closure tests run in order of the bound, in
    /// batches of [`BOUND_BATCH`], each batch's best teaching the bounds of the rest a
    /// direction, and stop when no remaining candidate's bound can beat the best index
    /// found: branch and bound ([`crate::bound`]), with the same answer as testing every
    /// candidate. The batches do not depend on the thread count, so neither do the answer
    /// and the test count.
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
        // A candidate's score, whether `accept` takes it, and its LP's facet normal.
        let eval = |&(f, p): &(u32, u32)| -> Result<Evaluated, SearchError> {
            let (fu, pu) = (f as usize, p as usize);
            let po = po_after_move(table, grasp, sum, k, fu, pu);
            let (index, form_closure, facet) = if needs_lp {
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
                    sc.tester.facet_normal(),
                )
            } else {
                (heuristic.index(po, None), None, None)
            };
            let c = Scored {
                index,
                finger: f,
                point: p,
                form_closure,
            };
            Ok((c, accept(&c), facet))
        };
        let taken = |e: Evaluated| e.1.then_some(e.0);
        let parallel = Self::go_parallel(options, heuristic, self.candidates.len());
        if !needs_lp || heuristic.lower_bound(1.0, 0.0).is_none() {
            // No bound: every candidate.
            let best = if parallel {
                self.candidates
                    .par_iter()
                    .map(|c| eval(c).map(taken))
                    .try_reduce(|| None, |a, b| Ok(pick(a, b)))?
            } else {
                let mut best = None;
                for c in &self.candidates {
                    best = pick(best, taken(eval(c)?));
                }
                best
            };
            if needs_lp {
                *fc_tests += self.candidates.len();
            }
            return Ok(best);
        }
        // Branch and bound.
        let mut bounds = StepBounds::new(table, grasp, sum, k, &self.hints);
        let rank = |&(f, p): &(u32, u32)| {
            bounds
                .rank(heuristic, f, p)
                .filter(|r| improves(r.lb, cutoff))
        };
        let mut ranked: Vec<Ranked> = if parallel {
            self.candidates.par_iter().filter_map(rank).collect()
        } else {
            self.candidates.iter().filter_map(rank).collect()
        };
        let order = |a: &Ranked, b: &Ranked| {
            tie_key(a.lb)
                .total_cmp(&tie_key(b.lb))
                .then((a.finger, a.point).cmp(&(b.finger, b.point)))
        };
        let mut best: Option<Scored> = None;
        let mut batch = Vec::with_capacity(BOUND_BATCH);
        let mut tested = 0;
        loop {
            // Candidates whose bound cannot beat the best in the total order, or the cutoff,
            // are done.
            ranked.retain(|r| {
                improves(r.lb, cutoff)
                    && best.is_none_or(|b| match tie_key(r.lb).total_cmp(&tie_key(b.index)) {
                        std::cmp::Ordering::Greater => false,
                        std::cmp::Ordering::Equal => (r.finger, r.point) < (b.finger, b.point),
                        std::cmp::Ordering::Less => true,
                    })
            });
            if ranked.is_empty() {
                break;
            }
            let take = BOUND_BATCH.min(ranked.len());
            if take < ranked.len() {
                ranked.select_nth_unstable_by(take - 1, order);
            }
            ranked[..take].sort_unstable_by(order);
            batch.clear();
            batch.extend(ranked.drain(..take).map(|r| (r.finger, r.point)));
            // In a parallel step split even at 4 tests; in a step of fewer candidates
            // (`graph`) splitting them made the step slower, so they stay on this thread.
            let mut results: Vec<Evaluated> = if parallel {
                batch.par_iter().map(eval).collect::<Result<_, _>>()?
            } else {
                batch.iter().map(eval).collect::<Result<_, _>>()?
            };
            *fc_tests += take;
            tested += take;
            for e in &results {
                best = pick(best, taken(*e));
            }
            // The facets of the batch's best teach the rest's bounds.
            results.sort_by(|a, b| a.0.order(&b.0));
            // The first update also brings the starting directions' exact supports.
            let first = if tested == take {
                0
            } else {
                bounds.directions()
            };
            for (_, _, facet) in results.iter().take(LEARNED_PER_BATCH) {
                if let Some(a) = facet {
                    bounds.learn(a);
                }
            }
            if bounds.directions() > first && !ranked.is_empty() {
                bounds.start_pass(first, ranked.len());
                let bounds = &bounds;
                let enough = best.map_or(f64::INFINITY, |b| b.index);
                let update = |r: &mut Ranked| bounds.update(heuristic, r, first, enough);
                let new = bounds.directions() - first;
                if options.par == Par::Rayon && ranked.len() * new >= PAR_MIN_UPDATES {
                    ranked
                        .par_iter_mut()
                        .with_min_len((PAR_MIN_UPDATES / 2).div_ceil(new))
                        .for_each(update);
                } else {
                    ranked.iter_mut().for_each(update);
                }
            }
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
            let accept = |c: &Scored| improves(c.index, index) && c.form_closure == Some(true);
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
                improves(idx, index).then_some(Scored {
                    index: idx,
                    finger: f,
                    point: p,
                    form_closure: None,
                })
            })
            .collect();
        ranked.sort_by(|a, b| {
            tie_key(a.index)
                .total_cmp(&tie_key(b.index))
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

/// A candidate's evaluation: its score, whether the step's `accept` takes it, and the unit
/// normal of its LP's optimal facet (with a closure test).
type Evaluated = (Scored, bool, Option<Wrench>);

/// The fewest bound updates (candidates times new directions) of a branch-and-bound round
/// that [`Par::Rayon`] splits, in chunks of half as many: a `cell` step's first rounds
/// (thousands of candidates), not its last ones. `cargo xtask bench search` times the
/// `cell` step with it on 2 cores (docs/search.md).
const PAR_MIN_UPDATES: usize = 1024;

/// Does a move to index `new` improve on `current`? Only by a whole
/// [`TIE_GRID`](crate::heuristic::TIE_GRID) cell: a move within the tie of the current index
/// is no move, at any scale.
#[inline]
pub(crate) fn improves(new: f64, current: f64) -> bool {
    tie_key(new) < tie_key(current)
}

/// `||PO||` of `grasp` (whose wrenches sum to `sum`, `k` of them) after finger `f` moves to
/// point `p`: the same arithmetic as the incremental update of an accepted move, so the
/// new grasp's index equals the candidate's exactly.
#[inline]
pub(crate) fn po_after_move(
    table: &WrenchTable,
    grasp: &[usize],
    sum: &Wrench,
    k: f64,
    f: usize,
    p: usize,
) -> f64 {
    centroid_norm(&sum_after_move(table, grasp, sum, f, p), k)
}

/// The wrench sum of `grasp` (whose wrenches sum to `sum`) after finger `f` moves to point
/// `p`, in the order every caller uses: `sum - s(g_f) + s(p)`.
#[inline]
pub(crate) fn sum_after_move(
    table: &WrenchTable,
    grasp: &[usize],
    sum: &Wrench,
    f: usize,
    p: usize,
) -> Wrench {
    let mut s = *sum;
    sub_into(&mut s, table.sum(grasp[f]));
    add_into(&mut s, table.sum(p));
    s
}
