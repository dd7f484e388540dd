//! The portfolio: random sampling, restarted local search and the tree, interleaved at
//! fixed shares of the work, so that no instance waits on the tree's unlucky subtrees.
//!
//! The tree alone is complete but heavy-tailed: its first local minima choose the split, and
//! a bad split sends the depth-first search into a large subtree without a solution (the
//! airfoil at seed 2, boxes whose points share six normals). Random sampling and restarted
//! local search have no tail on instances where form-closure grasps are common, but prove
//! nothing. The portfolio runs all three in one thread, one step at a time:
//!
//! - **sampling**: one grasp of distinct points, each drawn uniformly from the points its
//!   finger may take, screened by [`screen::rejects`] (a cheap proof that it is not
//!   form-closure) and closure-tested (one unit of work either way);
//! - **local**: one local search from a fresh seeded start (its closure tests, plus its
//!   cell-neighbourhood scans in closure-test units, [`cell_scan_work`]);
//! - **tree**: one node of the one tree search ([`TreeSearch::step`]), which is never
//!   restarted.
//!
//! Scheduling is by counts, never by the clock, so a seed gives the same answer on any
//! machine, load and thread count:
//!
//! 1. sampling runs its first [`PortfolioOptions::head_start`] grasps alone (on objects
//!    where a random grasp closes within a few hundred tries this is the whole run);
//! 2. after the first [`PortfolioOptions::union_after`] of them, the root's union test
//!    (with [`TreeOptions::prune_union`]): when the wrenches of all the allowed points do
//!    not positively span R^6 the answer is `no_solution` at once;
//! 3. the tree runs alone for its first [`PortfolioOptions::tree_lead`] units of work, so
//!    its quick proofs and answers are not slowed down;
//! 4. then each step goes to the member whose work (the tree's less its lead) divided by
//!    its share ([`Shares`]) is smallest (ties: sampling, tree, local).
//!
//! A screened-out grasp is not form-closure (the screen is a proof), so sampling meets the
//! same first form-closure grasp as plain random sampling with the same seed.
//!
//! **Completeness.** The root's union test is the tree's own pruning rule applied to the
//! root (every grasp draws its wrenches from that union). Every step of every member is finite (a sample is one test, a local
//! search at most `max_iterations` moves, a node one local search and one union test), and
//! the tree's share is positive, so the tree is stepped again after a bounded amount of
//! other work; the tree terminates (docs/tree.md), so the portfolio does, at most
//! `total share / tree share` times the tree's own work plus one step of each other member.
//! A form-closure answer from any member carries its checkable certificate; `no_solution`
//! comes only from the tree, so it is exactly the tree's proof.

use std::time::Instant;

use fcgrasp_closure::{screen, ClosureOptions, ClosureTester, Summary, Verdict};
use fcgrasp_lp::LpSolver;
use fcgrasp_quality::{epsilon_l1_reaching, QualityError, Reaching};
use fcgrasp_search::filter::allows_grasp;
use fcgrasp_search::local::LP_WORK;
use fcgrasp_search::multistart::start_seed;
use fcgrasp_search::polish::DEFAULT_MAX_MOVES;
use fcgrasp_search::{
    AllowedSets, FeasibilityFilter, Heuristic, LocalSearch, Neighborhood, Problem, SearchError,
    SearchOptions, Status, TraceStep,
};
use fcgrasp_wrench::Wrench;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::quality::{allowed_union_below, raise, MinEpsilon, RaiseSpace, Raised};
use crate::tree::{
    answer_without_search, Budget, NoSolutionReason, Outcome, Started, TreeError, TreeOptions,
    TreeProblem, TreeRun, TreeSearch, TreeStats, TreeTraceStep,
};

/// The default [`PortfolioOptions::head_start`]: random grasps tried before the tree and
/// the restarts join. Over 3 seeds on each of the 78 YCB objects (`cargo xtask bench
/// tail`'s configurations, a throwaway count at d135392), random sampling had closed a grasp
/// within 64, 128 and 256 tries in 63 %, 86 % and 99 % of the runs with 7 frictionless
/// contacts, and in 49 %, 68 % and 82 % with 3 contacts of 20-sided cones at mu 0.2, whose
/// median of 68 tries the earlier head start of 64 missed. Proofs do not wait for it: the
/// root's union test runs after [`UNION_AFTER`] tries.
pub const HEAD_START: usize = 256;

/// The default [`PortfolioOptions::union_after`]: random grasps tried before the root's
/// union test, which answers most `no_solution` instances at once. One closure test on the
/// revolved object took 0.66 us with 7 frictionless contacts and 6.8 us with 3 contacts of
/// 20 cone edges (a throwaway loop over 2000 random grasps), so a proof waits 42 us to
/// 0.44 ms; the union test itself, seeded by the table's cached extreme wrenches, is
/// usually one closure test of 12 wrenches.
pub const UNION_AFTER: usize = 64;

/// The default [`PortfolioOptions::tree_lead`], in closure-test units: the tree's root node
/// (its 16 probes and a local search of a few moves, a few dozen units) runs before the
/// other members join. Measured with `cargo xtask bench tail`, a run at 4179495 (lead 256)
/// against one with lead 64 (cc84fa9): the slowest default run went from 18.9 to 10.2 ms
/// (built-in) and from 11.9 to 9.9 ms (YCB), the proofs' median from 129 to 126 us (they
/// mostly end at the root's union test).
pub const TREE_LEAD: u64 = 64;

/// The work of one exact epsilon in closure-test units: the wrenches per contact. Measured
/// (docs/performance.md, `cargo xtask bench quality` and `bench closure`): `epsilon_l1`
/// took 0.96 us against 0.77 us for the closure test with 7 frictionless contacts (1
/// wrench each), and 123 us against 7.07 us with 4 x 20 (17 times).
pub fn epsilon_work(per_point: usize) -> u64 {
    per_point.max(1) as u64
}

/// Random draws per finger before a sample is given up (its fingers' allowed points are
/// mostly taken by the other fingers); a given-up sample still counts one unit of work.
const DRAWS: usize = 32;

/// The local searches' starts are seeded from the run's seed with this salt, so that they
/// draw other grasps than the tree's nodes (`start_seed(seed, node)`). Sampling's generator
/// is `ChaCha8Rng::seed_from_u64(seed)` itself: with every point allowed it draws exactly
/// the grasps of plain random sampling with that seed (`cargo xtask bench tail` compares
/// the two on the same grasps).
const LOCAL_SALT: u64 = 0x4C4F_4341_4C53_5401;

/// Sampling checks the deadline every this many grasps (a clock read costs about a
/// twentieth of a 7-contact closure test).
const SAMPLES_PER_CLOCK_READ: usize = 16;

/// The members' shares of the work after the head start (each at least 1 to take part;
/// the tree's must be positive, which keeps the portfolio complete).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shares {
    /// Random sampling.
    pub sampling: u32,
    /// Restarted local search.
    pub local: u32,
    /// The tree.
    pub tree: u32,
}

impl Default for Shares {
    /// Half the work to the tree (its proofs and its strength on rare instances cost at
    /// most twice the tree alone), a quarter each to sampling and to restarts.
    fn default() -> Self {
        Shares {
            sampling: 1,
            local: 1,
            tree: 2,
        }
    }
}

/// Options of [`Portfolio::run`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortfolioOptions {
    /// The tree member's options. Its `time_limit` and `max_nodes` are the portfolio's
    /// budgets, and its `search` is also the restarted local searches' (with no probes).
    pub tree: TreeOptions,
    /// The members' shares.
    pub shares: Shares,
    /// Random grasps tested before any other member runs (default [`HEAD_START`]).
    pub head_start: usize,
    /// Random grasps tested before the root's union test (default [`UNION_AFTER`]; the
    /// test runs at the end of the head start when that is shorter).
    pub union_after: usize,
    /// Work the tree does alone after the head start, before the shares apply (default
    /// [`TREE_LEAD`]).
    pub tree_lead: u64,
}

impl Default for PortfolioOptions {
    fn default() -> Self {
        PortfolioOptions {
            tree: TreeOptions::default(),
            shares: Shares::default(),
            head_start: HEAD_START,
            union_after: UNION_AFTER,
            tree_lead: TREE_LEAD,
        }
    }
}

/// A member of the portfolio.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Member {
    /// Random sampling.
    Sampling,
    /// Restarted local search.
    Local,
    /// The tree.
    Tree,
}

impl Member {
    /// The name used in reports: `sampling`, `local` or `tree`.
    pub fn name(self) -> &'static str {
        match self {
            Member::Sampling => "sampling",
            Member::Local => "local",
            Member::Tree => "tree",
        }
    }
}

/// Counters of a portfolio run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PortfolioStats {
    /// The tree member's counters (its `elapsed` is the whole run's).
    pub tree: TreeStats,
    /// Random grasps drawn (closure-tested, or given up after too many draws).
    pub samples: usize,
    /// Local searches run.
    pub local_starts: usize,
    /// Moves over all local searches.
    pub local_iterations: usize,
    /// Closure tests over all local searches.
    pub local_fc_tests: usize,
    /// Closure tests of the root's union test (counted in the tree's work, not in
    /// `tree`).
    pub root_union_tests: usize,
    /// With a quality floor: exact epsilons computed by the restarted local searches'
    /// epsilon searches.
    pub local_epsilon_evaluations: usize,
    /// Work per member in closure-test units: sampling, local, tree.
    pub work: [u64; 3],
}

impl PortfolioStats {
    /// Closure tests over all members.
    pub fn fc_tests(&self) -> usize {
        self.samples + self.local_fc_tests + self.tree.fc_tests + self.root_union_tests
    }

    /// Moves over the local searches and the tree's node searches.
    pub fn iterations(&self) -> usize {
        self.local_iterations + self.tree.iterations
    }
}

/// The result of [`Portfolio::run`].
#[derive(Debug, Clone, PartialEq)]
pub struct PortfolioResult {
    /// How it ended: form-closure from any member, `NoSolution` from the tree, or a budget.
    pub outcome: Outcome,
    /// The member that found the form-closure grasp or gave the proof.
    pub winner: Option<Member>,
    /// Counters.
    pub stats: PortfolioStats,
    /// The tree's trace (kept when the tree search records traces; capped as the tree's).
    pub tree_trace: Vec<TreeTraceStep>,
    /// Tree trace steps left out by the cap.
    pub tree_trace_omitted: usize,
    /// The winning local search's trace, or the one step of the winning sample.
    pub trace: Vec<TraceStep>,
}

/// The work of one local-search move's cell scan in closure-test units: the cell fast path
/// scores every point for every finger by `||PO||` (no LP), `points * fingers / LP_WORK`.
pub fn cell_scan_work(points: usize, fingers: usize) -> u64 {
    (points * fingers).div_ceil(LP_WORK) as u64
}

/// The portfolio searcher: a reusable tree search, local search and closure tester over one
/// LP backend.
#[derive(Debug)]
pub struct Portfolio<S: LpSolver + Clone> {
    tree: TreeSearch<S>,
    local: LocalSearch<S>,
    tester: ClosureTester<S>,
    /// The sampled grasp's wrenches.
    wrenches: Vec<Wrench>,
}

/// Random sampling's state: per finger the points it may take (found lazily), and the
/// generator.
struct Sampler {
    /// The object's points.
    n: usize,
    /// Whether every finger has the same allowed points (then one list serves all).
    shared: bool,
    /// Per list (one when `shared`, else one per finger): `None` while points are drawn
    /// from all `n` and checked with the filter (rejection sampling, uniform over the
    /// allowed points); the explicit allowed points once [`DRAWS`] draws in a row were
    /// refused.
    allowed: Vec<Option<Vec<usize>>>,
    rng: ChaCha8Rng,
    grasp: Vec<usize>,
}

/// What one draw gave.
enum Draw {
    /// `Sampler::grasp` holds a grasp of distinct allowed points.
    Grasp,
    /// This draw was given up (taken points, or the whole-grasp filter refused).
    GivenUp,
    /// Some finger has no allowed point (or a shared list has fewer than the fingers):
    /// sampling cannot take part, and the tree proves there is no feasible grasp.
    Unusable,
}

impl Sampler {
    fn new(n: usize, fingers: usize, shared: bool, seed: u64) -> Self {
        Sampler {
            n,
            shared,
            allowed: vec![None; if shared { 1 } else { fingers }],
            rng: ChaCha8Rng::seed_from_u64(seed),
            grasp: Vec::with_capacity(fingers),
        }
    }

    /// Draws a grasp of distinct allowed points into `self.grasp`.
    fn draw<F: FeasibilityFilter + ?Sized>(&mut self, fingers: usize, filter: &F) -> Draw {
        self.grasp.clear();
        for f in 0..fingers {
            let (k, asked) = if self.shared { (0, 0) } else { (f, f) };
            let mut found = None;
            for _ in 0..DRAWS {
                let p = match &self.allowed[k] {
                    None => {
                        let p = self.rng.random_range(0..self.n);
                        if !filter.allows(asked, p) {
                            continue;
                        }
                        p
                    }
                    Some(pts) => pts[self.rng.random_range(0..pts.len())],
                };
                if !self.grasp.contains(&p) {
                    found = Some(p);
                    break;
                }
            }
            match found {
                Some(p) => self.grasp.push(p),
                None => {
                    if self.allowed[k].is_none() {
                        // Rejection sampling failed: list the allowed points once.
                        let pts: Vec<usize> =
                            (0..self.n).filter(|&p| filter.allows(asked, p)).collect();
                        if pts.is_empty() || (self.shared && pts.len() < fingers) {
                            return Draw::Unusable;
                        }
                        self.allowed[k] = Some(pts);
                    }
                    return Draw::GivenUp;
                }
            }
        }
        if allows_grasp(filter, &self.grasp) {
            Draw::Grasp
        } else {
            Draw::GivenUp
        }
    }
}

impl<S: LpSolver + Clone> Portfolio<S> {
    /// A portfolio whose members use `solver`. Every option, the closure test's included,
    /// comes with each [`run`](Self::run).
    pub fn new(solver: S) -> Self {
        let closure = ClosureOptions::default();
        Portfolio {
            tree: TreeSearch::new(solver.clone()),
            local: LocalSearch::new(solver.clone(), closure),
            tester: ClosureTester::with_options(solver, closure),
            wrenches: Vec::new(),
        }
    }

    /// Searches for a `problem.fingers`-finger form-closure grasp on `problem.set`: the
    /// first form-closure grasp any member finds, or the tree's proof that none exists, or
    /// a budget.
    pub fn run<H: Heuristic, F: FeasibilityFilter + ?Sized>(
        &mut self,
        problem: &TreeProblem<'_, F, H>,
        options: &PortfolioOptions,
        seed: u64,
    ) -> Result<PortfolioResult, TreeError> {
        let TreeProblem {
            set,
            table,
            fingers,
            filter,
            heuristic,
            min_epsilon,
        } = *problem;
        let eps_work = epsilon_work(table.per_point());
        let closure = options.tree.search.closure;
        if *self.tester.options() != closure {
            self.tester = ClosureTester::with_options(self.tester.solver().clone(), closure);
        }
        let mut stats = PortfolioStats::default();
        let started = Instant::now();
        // Bad arguments and the answers without a search come from the tree at once; else
        // its root is built when the tree first runs (most runs on objects where grasps
        // are common end in the head start).
        if table.len() != set.len()
            || !matches!(
                answer_without_search(table.model(), set.len(), fingers),
                Ok(None)
            )
        {
            if let Started::Done(result) = TreeRun::start(problem, &options.tree)? {
                stats.tree = result.stats;
                return Ok(PortfolioResult {
                    outcome: result.outcome,
                    winner: Some(Member::Tree),
                    stats,
                    tree_trace: result.trace,
                    tree_trace_omitted: result.trace_omitted,
                    trace: Vec::new(),
                });
            }
        }
        let deadline = options.tree.time_limit.and_then(|t| started.checked_add(t));
        let mut run: Option<TreeRun> = None;
        let n = set.len();
        let local_options = SearchOptions {
            probes: 0,
            deadline,
            ..options.tree.search
        };
        let scan = match local_options.neighborhood.resolve(heuristic) {
            Neighborhood::Cell if !heuristic.needs_closure_test() => cell_scan_work(n, fingers),
            _ => 0,
        };
        let mut sampler =
            (n >= fingers).then(|| Sampler::new(n, fingers, filter.is_finger_independent(), seed));
        let shares = [
            options.shares.sampling,
            options.shares.local,
            options.shares.tree.max(1),
        ];
        let mut local_alive = shares[1] > 0;
        if shares[0] == 0 && options.head_start == 0 {
            sampler = None;
        }
        let mut allowed: Option<AllowedSets> = None;
        let finish = |run: Option<TreeRun>,
                      outcome: Outcome,
                      winner: Option<Member>,
                      mut stats: PortfolioStats,
                      trace: Vec<TraceStep>| {
            let (tree_trace, tree_trace_omitted) = match run {
                Some(run) => {
                    let result = run.finish(outcome.clone());
                    stats.tree = result.stats;
                    (result.trace, result.trace_omitted)
                }
                None => (Vec::new(), 0),
            };
            stats.tree.elapsed = started.elapsed();
            PortfolioResult {
                outcome,
                winner,
                stats,
                tree_trace,
                tree_trace_omitted,
                trace,
            }
        };
        let mut union_checked = !options.tree.prune_union;
        loop {
            if !union_checked
                && (sampler.is_none()
                    || stats.samples >= options.union_after.min(options.head_start))
            {
                // The root's union test, from the table's cached extreme wrenches.
                union_checked = true;
                let (spans, tests) =
                    self.tree
                        .allowed_union_spans(table, fingers, filter, &options.tree)?;
                stats.work[2] += tests as u64;
                stats.root_union_tests = tests;
                if !spans {
                    let outcome = Outcome::NoSolution(NoSolutionReason::NoSpanningUnion);
                    return Ok(finish(run, outcome, Some(Member::Tree), stats, Vec::new()));
                }
                if let Some(goal) = &min_epsilon {
                    stats.work[2] += eps_work;
                    if allowed_union_below(goal, fingers, filter)?.is_some() {
                        let outcome = Outcome::NoSolution(NoSolutionReason::UnionBelowEpsilon);
                        return Ok(finish(run, outcome, Some(Member::Tree), stats, Vec::new()));
                    }
                }
            }
            // Pick the member: the head start, then the smallest work per share.
            let in_head = sampler.is_some() && stats.samples < options.head_start;
            let member = if in_head {
                Member::Sampling
            } else if stats.work[2] < options.tree_lead {
                Member::Tree
            } else {
                let mut best = (Member::Tree, f64::INFINITY);
                for (m, k, alive) in [
                    (Member::Sampling, 0, sampler.is_some() && shares[0] > 0),
                    (Member::Tree, 2, true),
                    (Member::Local, 1, local_alive),
                ] {
                    if !alive {
                        continue;
                    }
                    let lead = if k == 2 { options.tree_lead } else { 0 };
                    let ratio = stats.work[k].saturating_sub(lead) as f64 / f64::from(shares[k]);
                    if ratio < best.1 {
                        best = (m, ratio);
                    }
                }
                best.0
            };
            let read_clock = match member {
                Member::Sampling => stats.samples % SAMPLES_PER_CLOCK_READ == 0,
                Member::Local => true,
                Member::Tree => false,
            };
            let cancelled = options.tree.search.cancel.is_some_and(|c| c.is_set());
            if cancelled || (read_clock && deadline.is_some_and(|d| Instant::now() >= d)) {
                let outcome = Outcome::BudgetExhausted(Budget::Time);
                return Ok(finish(run, outcome, None, stats, Vec::new()));
            }
            match member {
                Member::Sampling => {
                    let Some(s) = sampler.as_mut() else {
                        continue;
                    };
                    stats.samples += 1;
                    stats.work[0] += 1;
                    match s.draw(fingers, filter) {
                        Draw::Grasp => {}
                        Draw::GivenUp => continue,
                        Draw::Unusable => {
                            sampler = None;
                            continue;
                        }
                    }
                    table.gather(&s.grasp, &mut self.wrenches);
                    if screen::rejects(&self.wrenches) {
                        continue;
                    }
                    let (summary, verdict) = self
                        .tester
                        .summary_and_verdict(&self.wrenches)
                        .map_err(SearchError::from)?;
                    if let Some(found) = verdict.filter(|v| v.form_closure) {
                        if let Some(goal) = &min_epsilon {
                            // A sample counts only when its epsilon reaches the floor.
                            stats.work[0] += eps_work;
                            if !reaches(goal, &s.grasp)? {
                                continue;
                            }
                        }
                        let trace = if options.tree.search.record_trace {
                            vec![sample_step(&s.grasp, &found, &summary, heuristic)]
                        } else {
                            Vec::new()
                        };
                        let outcome = Outcome::FormClosure {
                            grasp: s.grasp.clone(),
                            verdict: Box::new(found),
                        };
                        return Ok(finish(run, outcome, Some(member), stats, trace));
                    }
                }
                Member::Local => {
                    let start = start_seed(seed ^ LOCAL_SALT, stats.local_starts);
                    stats.local_starts += 1;
                    let problem = Problem {
                        set,
                        table,
                        allowed: allowed.get_or_insert_with(|| AllowedSets::all(n, fingers)),
                        filter,
                    };
                    let r = match self.local.run(&problem, heuristic, &local_options, start) {
                        Ok(r) => r,
                        Err(SearchError::NoFeasibleGrasp { .. }) => {
                            // The tree's root finds the same and proves it.
                            local_alive = false;
                            continue;
                        }
                        Err(e) => return Err(e.into()),
                    };
                    stats.local_iterations += r.iterations;
                    stats.local_fc_tests += r.fc_tests;
                    stats.work[1] += (r.fc_tests as u64 + r.iterations as u64 * scan).max(1);
                    match r.status {
                        Status::FormClosure => {
                            let (grasp, verdict) = match &min_epsilon {
                                None => (r.grasp, r.verdict),
                                Some(goal) => {
                                    // Raise the epsilon to the floor from here, or go on.
                                    let space = RaiseSpace {
                                        set,
                                        table,
                                        allowed: problem.allowed,
                                        filter,
                                        deadline,
                                        cancel: options.tree.search.cancel,
                                        max_moves: DEFAULT_MAX_MOVES,
                                    };
                                    let (raised, evaluations) =
                                        raise(&space, goal, &r.grasp, &mut self.tester)?;
                                    stats.local_epsilon_evaluations += evaluations;
                                    stats.work[1] += evaluations as u64 * eps_work;
                                    match raised {
                                        Raised::Reached { grasp, verdict } => (grasp, verdict),
                                        Raised::Short { .. } | Raised::NotClosure { .. } => {
                                            continue
                                        }
                                    }
                                }
                            };
                            let outcome = Outcome::FormClosure {
                                grasp,
                                verdict: Box::new(verdict),
                            };
                            return Ok(finish(run, outcome, Some(member), stats, r.trace));
                        }
                        Status::TimeLimit => {
                            let outcome = Outcome::BudgetExhausted(Budget::Time);
                            return Ok(finish(run, outcome, None, stats, Vec::new()));
                        }
                        Status::LocalMinimum | Status::IterationLimit => {}
                    }
                }
                Member::Tree if run.is_none() => {
                    // The tree's root, its time limit counted from the portfolio's start.
                    let tree_options = TreeOptions {
                        time_limit: options
                            .tree
                            .time_limit
                            .map(|t| t.saturating_sub(started.elapsed())),
                        ..options.tree
                    };
                    match TreeRun::start(problem, &tree_options)? {
                        Started::Running(r) => run = Some(*r),
                        Started::Done(result) => {
                            // Unreachable: the arguments were checked above.
                            stats.tree = result.stats;
                            return Ok(finish(
                                None,
                                result.outcome,
                                Some(member),
                                stats,
                                Vec::new(),
                            ));
                        }
                    }
                }
                Member::Tree => {
                    let Some(tree_run) = run.as_mut() else {
                        continue;
                    };
                    let before = *tree_run.stats();
                    let step = self.tree.step(tree_run, problem, &options.tree, seed)?;
                    let after = tree_run.stats();
                    let tests = (after.fc_tests - before.fc_tests) as u64;
                    let moves = (after.iterations - before.iterations) as u64;
                    let epsilons = (after.epsilon_evaluations - before.epsilon_evaluations
                        + after.epsilon_union_tests
                        - before.epsilon_union_tests) as u64;
                    stats.work[2] += (tests + moves * scan + epsilons * eps_work).max(1);
                    if let Some(outcome) = step {
                        let winner = match outcome {
                            Outcome::BudgetExhausted(_) => None,
                            _ => Some(Member::Tree),
                        };
                        return Ok(finish(run, outcome, winner, stats, Vec::new()));
                    }
                }
            }
        }
    }
}

/// Does the sampled form-closure `grasp` reach the floor? An epsilon the hull search cannot
/// resolve does not count.
fn reaches(goal: &MinEpsilon<'_>, grasp: &[usize]) -> Result<bool, TreeError> {
    let ws: Vec<Wrench> = grasp
        .iter()
        .flat_map(|&g| goal.table.point(g).iter().copied())
        .collect();
    let threshold = goal.threshold();
    match epsilon_l1_reaching(&ws, threshold) {
        Ok(Reaching::Value(e, _)) => Ok(e.value >= threshold),
        Ok(Reaching::Below { .. }) | Err(QualityError::Unresolved) => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// The trace step of a sampled form-closure grasp.
fn sample_step<H: Heuristic>(
    grasp: &[usize],
    v: &Verdict,
    summary: &Summary,
    heuristic: &H,
) -> TraceStep {
    TraceStep {
        iteration: 0,
        grasp: grasp.to_vec(),
        po: v.po,
        pq: v.pq,
        form_closure: true,
        index: heuristic.index(summary.po, Some(summary)),
        moved: None,
    }
}
