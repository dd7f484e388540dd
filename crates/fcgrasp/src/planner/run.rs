//! Running a [`Planner`]: the settings checked, the wrench table and filter built, the
//! chosen search run, and its outcome turned into a [`Plan`] (or an [`ExhaustiveReport`]).
//! The searches themselves are the lower crates'; this only wires and reports.

use std::sync::Arc;
use std::time::Instant;

use fcgrasp_closure::Verdict;
use fcgrasp_kinematics::HandFilter;
use fcgrasp_quality::QualityError;
use fcgrasp_search::{
    multi_start, AllowedSets, FeasibilityFilter, HeuristicKind, NoFilter, Objective, Par, Problem,
    QualityTable, SearchError, SearchOptions, Status,
};
use fcgrasp_tree::{
    answer_without_search, exhaustive, search_space, Budget, ExhaustiveOptions, Member, MinEpsilon,
    NoSolutionReason, Outcome, Portfolio, PortfolioOptions, TreeOptions, TreeProblem, TreeSearch,
    TreeStats,
};
use fcgrasp_wrench::WrenchTable;

use super::{ExhaustiveSettings, FilterChoice, Method, Planner};
use crate::error::{Error, ErrorKind};
use crate::measure::{grasp_quality, QualityReport};
use crate::report::{
    cap, local_trace, tree_trace, BudgetKind, ContactReport, ExhaustiveReport, HandReport, Plan,
    PlanStatus, PoseReport,
};

/// The filter of one run.
pub(super) enum ActiveFilter {
    None(NoFilter),
    Hand(Box<HandFilter>),
    Custom(Arc<dyn FeasibilityFilter + Send + Sync>),
}

impl ActiveFilter {
    pub(super) fn get(&self) -> &dyn FeasibilityFilter {
        match self {
            ActiveFilter::None(f) => f,
            ActiveFilter::Hand(f) => &**f,
            ActiveFilter::Custom(f) => &**f,
        }
    }

    pub(super) fn joint_angles(
        &self,
        grasp: Option<&[usize]>,
    ) -> Result<Option<Vec<Vec<f64>>>, Error> {
        match (self, grasp) {
            (ActiveFilter::Hand(h), Some(g)) => Ok(Some(h.joint_angles(g)?)),
            (ActiveFilter::Hand(_), None) => Ok(Some(Vec::new())),
            _ => Ok(None),
        }
    }

    /// The hand's placement for the plan's grasp (`None` without a hand).
    pub(super) fn hand_report(&self, grasp: Option<&[usize]>) -> Result<Option<HandReport>, Error> {
        let ActiveFilter::Hand(h) = self else {
            return Ok(None);
        };
        let hand = h.hand();
        let collision = h.options().collision;
        Ok(Some(HandReport {
            palm: PoseReport::of(hand.palm()),
            collisions: collision.is_some(),
            clearance: h.clearance(),
            palm_clear: h.palm_is_clear(),
            tip_radius: hand
                .fingers()
                .iter()
                .map(|f| {
                    if collision.is_some() {
                        f.body().tip_radius
                    } else {
                        0.0
                    }
                })
                .collect(),
            link_points: match grasp {
                Some(g) => h.link_points(g)?,
                None => Vec::new(),
            },
        }))
    }
}

/// Everything a run needs, validated.
pub(super) struct Prepared {
    pub(super) fingers: usize,
    pub(super) table: WrenchTable,
    pub(super) filter: ActiveFilter,
    /// The answer without a search, when there is one (too few fingers).
    trivial: Option<NoSolutionReason>,
    /// The object's wrenches in the quality convention, with a quality floor.
    pub(super) quality: Option<QualityTable>,
}

impl Planner {
    /// Checks the settings and builds the wrench table and the filter.
    fn prepare(&self) -> Result<Prepared, Error> {
        self.model.validate()?;
        let fingers = self.finger_count();
        if fingers == 0 {
            return Err(Error::invalid("fingers", "at least one finger is needed"));
        }
        if self.tree.starts_per_node == 0 {
            return Err(Error::invalid("starts", "at least one start is needed"));
        }
        if self.threads == Some(0) {
            return Err(Error::invalid("threads", "at least one thread is needed"));
        }
        let trivial = answer_without_search(self.model, self.set.len(), fingers)
            .map_err(|e| Error::invalid("fingers", e.to_string()))?;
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
                let hand = (**hand).clone();
                ActiveFilter::Hand(Box::new(match (&self.solid, options.collision) {
                    (Some(solid), Some(_)) => {
                        HandFilter::with_solid(hand, &self.set, Arc::clone(solid), *options)?
                    }
                    _ => HandFilter::new(hand, &self.set, *options)?,
                }))
            }
        };
        let table = WrenchTable::new(&self.set, self.model, self.torque_scale)?;
        let quality = match self.min_epsilon {
            None => None,
            Some(x) => {
                if !(x > 0.0 && x.is_finite()) {
                    return Err(Error::invalid(
                        "min_epsilon",
                        format!("{x} is not a positive finite epsilon"),
                    ));
                }
                if self.method == Method::Local {
                    return Err(Error::invalid(
                        "min_epsilon",
                        "needs a complete method (portfolio or tree): the local search cannot prove that no grasp reaches the floor",
                    ));
                }
                if self.objective == Objective::EpsilonLinf {
                    return Err(Error::invalid(
                        "min_epsilon",
                        "bounds epsilon_l1, which the epsilon-linf objective's moves may lower: use the epsilon-l1 or first objective",
                    ));
                }
                Some(QualityTable::new(&self.set, self.model, table.rho())?)
            }
        };
        Ok(Prepared {
            fingers,
            table,
            filter,
            trivial,
            quality,
        })
    }

    /// Runs `f` in the configured thread pool.
    pub(super) fn in_pool<T: Send>(&self, f: impl FnOnce() -> T + Send) -> Result<T, Error> {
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
            hand: None,
            palm_poses: None,
            quality: None,
            objective: self.objective.name(),
            min_epsilon: self.min_epsilon,
            improvement: None,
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
        if let Some(poses) = self.palm_pose_list()? {
            return self.plan_poses(poses);
        }
        let start = Instant::now();
        let prepared = self.prepare()?;
        let fingers = prepared.fingers;
        let rho = prepared.table.rho();
        let mut plan = if let Some(reason) = &prepared.trivial {
            // Answered at once, for every method.
            let mut plan = self.blank(PlanStatus::NoSolution, fingers, rho);
            plan.reason = Some(reason.to_string());
            plan.joint_angles = prepared.filter.joint_angles(None)?;
            plan
        } else {
            self.search(&prepared, start, self.seed)?
        };
        if plan.status == PlanStatus::FormClosure && self.objective != Objective::First {
            self.improve(&prepared, &mut plan, start)?;
            self.restart(&prepared, &mut plan, start)?;
        }
        if let Some(g) = &plan.grasp {
            // A quality that cannot be resolved (a nearly degenerate set that defeats the
            // hull search) is left out rather than reported wrong; other failures are
            // errors.
            match grasp_quality(&self.set, g, self.model, rho) {
                Ok(q) => plan.quality = Some(QualityReport::new(&q, self.model, rho)),
                Err(e) if matches!(e.kind(), ErrorKind::Quality(QualityError::Unresolved)) => {}
                Err(e) => return Err(e),
            }
        }
        plan.hand = prepared.filter.hand_report(plan.grasp.as_deref())?;
        plan.elapsed_seconds = start.elapsed().as_secs_f64();
        Ok(plan)
    }

    /// The chosen method's search from `seed`, in the configured pool.
    pub(super) fn search(
        &self,
        prepared: &Prepared,
        start: Instant,
        seed: u64,
    ) -> Result<Plan, Error> {
        match self.method {
            Method::Portfolio => self.in_pool(|| self.run_portfolio(prepared, start, seed))?,
            Method::Tree => self.in_pool(|| self.run_tree(prepared, start, seed))?,
            Method::Local => self.in_pool(|| self.run_local(prepared, start, seed))?,
        }
    }

    /// The tree's options for a run that started at `start`: the time limit less the
    /// preparation's time.
    fn tree_options(&self, start: Instant) -> TreeOptions {
        TreeOptions {
            time_limit: self
                .tree
                .time_limit
                .map(|t| t.saturating_sub(start.elapsed())),
            ..self.tree
        }
    }

    /// The search's problem: this planner's object and heuristic with the run's table,
    /// fingers and filter.
    fn problem<'a>(
        &'a self,
        p: &'a Prepared,
    ) -> TreeProblem<'a, dyn FeasibilityFilter + 'a, HeuristicKind> {
        TreeProblem {
            set: &self.set,
            table: &p.table,
            fingers: p.fingers,
            filter: p.filter.get(),
            heuristic: &self.heuristic,
            min_epsilon: match (&p.quality, self.min_epsilon) {
                (Some(table), Some(floor)) => Some(MinEpsilon { table, floor }),
                _ => None,
            },
        }
    }

    fn run_tree(&self, p: &Prepared, start: Instant, seed: u64) -> Result<Plan, Error> {
        let options = self.tree_options(start);
        let mut tree = TreeSearch::new(self.solver);
        let result = tree.run(&self.problem(p), &options, seed)?;
        let mut plan = self.tree_plan(p, result.outcome, &result.stats)?;
        plan.trace = tree_trace(&result.trace, result.trace_omitted);
        plan.trace_omitted = result.trace_omitted;
        Ok(plan)
    }

    fn run_portfolio(&self, p: &Prepared, start: Instant, seed: u64) -> Result<Plan, Error> {
        let mut options = PortfolioOptions {
            tree: self.tree_options(start),
            ..PortfolioOptions::default()
        };
        if self.tree.search.local_optimal {
            // A random grasp is not locally optimal: only the searches take part.
            options.shares.sampling = 0;
            options.head_start = 0;
        }
        let mut portfolio = Portfolio::new(self.solver);
        let result = portfolio.run(&self.problem(p), &options, seed)?;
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
            let (trace, omitted) = cap(local_trace(&result.trace), self.tree.trace_cap);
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
                plan.reason = Some(match self.min_epsilon {
                    Some(x) => format!("no grasp has epsilon_l1 >= {x}: {reason}"),
                    None => reason.to_string(),
                });
                plan.joint_angles = p.filter.joint_angles(None)?;
            }
            Outcome::BudgetExhausted(budget) => {
                let (kind, reason) = match budget {
                    Budget::Nodes => (
                        BudgetKind::Nodes,
                        format!(
                            "the node limit ({} nodes) was reached",
                            self.tree.max_nodes.unwrap_or(stats.nodes_expanded)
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
        match self.tree.time_limit {
            Some(t) => format!("the time limit ({} s) was reached", t.as_secs_f64()),
            None => "the time limit was reached".into(),
        }
    }

    fn run_local(&self, p: &Prepared, start: Instant, seed: u64) -> Result<Plan, Error> {
        let options = SearchOptions {
            probes: self.tree.root_probes,
            deadline: self.tree.time_limit.and_then(|t| start.checked_add(t)),
            ..self.tree.search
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
            seed,
            self.tree.starts_per_node,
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
                self.tree.search.max_iterations
            )),
            Some(_) => Some(self.time_reason()),
            None => None,
        };
        plan.iterations = result.iterations;
        plan.fc_tests = result.fc_tests;
        plan.local_minima = usize::from(status == PlanStatus::LocalMinimum);
        let (trace, omitted) = cap(local_trace(&best.trace), self.tree.trace_cap);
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
        plan.certificate = Some(verdict.certificate.clone());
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
        let search_space = search_space(n, p.fingers, filter);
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
            closure: self.tree.search.closure,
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
            report.certificate = Some(verdict.certificate.clone());
            report.joint_angles = p.filter.joint_angles(Some(&grasp))?;
            report.grasp = Some(grasp);
        }
        report.elapsed_seconds = start.elapsed().as_secs_f64();
        Ok(report)
    }
}
