//! The divide-and-conquer search tree (thesis chapter 4).

use std::sync::Arc;
use std::time::Instant;

use fcgrasp_closure::{ClosureOptions, ClosureTester};
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::LpSolver;
use fcgrasp_search::multistart::start_seed;
use fcgrasp_search::polish::DEFAULT_MAX_MOVES;
use fcgrasp_search::{
    multi_start, AllowedSets, FeasibilityFilter, Heuristic, LocalSearch, PointMask, Problem,
    SearchError, SearchOptions, SearchResult, Status,
};
use fcgrasp_wrench::WrenchTable;

pub use crate::outcome::{
    answer_without_search, Budget, Cell, NoSolutionReason, NodeRecord, NodeResult, Outcome,
    TreeError, TreeOptions, TreeResult, TreeStats, TreeTraceStep, ROOT_PROBES, SIDE_TOLERANCE,
};
use crate::quality::{raise, union_below, MinEpsilon, RaiseSpace, Raised};
use crate::refine::{next_child, refine, Frame, Pending, Split};
use crate::union::UnionTest;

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

/// A union test's answer for a node: its parent's, when the node has its parent's union
/// and the parent's frame knows it (`slot`), else `test`'s, which the parent's frame then
/// keeps for the node's siblings with the same union.
fn known_or_tested(
    stack: &mut [Frame],
    same_union: bool,
    slot: impl Fn(&mut Frame) -> &mut Option<bool>,
    test: impl FnOnce() -> Result<bool, TreeError>,
) -> Result<bool, TreeError> {
    let mut parent = if same_union { stack.last_mut() } else { None };
    if let Some(v) = parent.as_mut().and_then(|f| *slot(f)) {
        return Ok(v);
    }
    let v = test()?;
    if let Some(f) = parent {
        *slot(f) = Some(v);
    }
    Ok(v)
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
            let spans = known_or_tested(
                stack,
                same_union,
                |f| &mut f.union_spans,
                || {
                    stats.union_tests += 1;
                    let (v, tests) =
                        self.union
                            .cells_span(&cells, table, n, options.side_tolerance)?;
                    stats.fc_tests += tests;
                    Ok(v)
                },
            )?;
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
            let may_reach = known_or_tested(
                stack,
                same_union,
                |f| &mut f.union_may_reach,
                || {
                    stats.epsilon_union_tests += 1;
                    Ok(union_below(&cells, goal, n)?.is_none())
                },
            )?;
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
