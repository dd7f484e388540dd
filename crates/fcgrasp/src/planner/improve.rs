//! Improving a plan's grasp: the epsilon search from the first form-closure grasp
//! ([`fcgrasp_search::polish()`]), and restarts of the whole search from other seeds
//! ([`Planner::improve_restarts`]), keeping the best local optimum.

use std::time::Instant;

use fcgrasp_closure::ClosureTester;
use fcgrasp_quality::QualityError;
use fcgrasp_search::heuristic::tie_key;
use fcgrasp_search::multistart::start_seed;
use fcgrasp_search::polish::{Step, DEFAULT_MAX_MOVES};
use fcgrasp_search::{polish, AllowedSets, PolishOptions, PolishStatus, QualityTable};

use super::run::Prepared;
use super::Planner;
use crate::error::{Error, ErrorKind};
use crate::report::{
    ContactReport, ImprovementReport, ImprovementStep, Plan, PlanStatus, RestartReport,
};

/// Restart `i`'s seed is `start_seed(seed ^ RESTART_SALT, i)`, so restarts draw other
/// grasps than the plan's own search and its portfolio's members.
const RESTART_SALT: u64 = 0x5245_5354_4152_5401;

impl Planner {
    /// Improves a form-closure plan's grasp by the epsilon search, and reports the grasp
    /// it ends at (contacts, verdict, certificate, joint angles) and the path to it.
    pub(super) fn improve(
        &self,
        prepared: &Prepared,
        plan: &mut Plan,
        start: Instant,
    ) -> Result<(), Error> {
        let Some(first) = plan.grasp.clone() else {
            return Ok(());
        };
        let built;
        let table = match &prepared.quality {
            Some(t) => t,
            None => {
                built = QualityTable::new(&self.set, self.model, prepared.table.rho())?;
                &built
            }
        };
        let allowed = AllowedSets::all(self.set.len(), first.len());
        let options = PolishOptions {
            objective: self.objective,
            neighborhood: self.improve_neighborhood,
            max_moves: DEFAULT_MAX_MOVES,
            step: Step::First,
            par: self.tree.search.par,
            deadline: self.tree.time_limit.and_then(|t| start.checked_add(t)),
            cancel: self.tree.search.cancel,
            target: None,
        };
        let offset = start.elapsed().as_secs_f64();
        let r = self.in_pool(|| {
            polish(
                &self.set,
                table,
                &allowed,
                prepared.filter.get(),
                &first,
                &options,
            )
        })??;
        if r.grasp != first {
            let mut tester = ClosureTester::with_options(self.solver, self.tree.search.closure);
            let verdict = tester.test_grasp(&prepared.table, &r.grasp)?;
            if !verdict.form_closure {
                // A positive epsilon is form-closure; a verdict that disagrees is a
                // failure inside fcgrasp, not an answer.
                return Err(ErrorKind::Quality(QualityError::Certificate(
                    "a grasp of positive epsilon failed the closure test",
                ))
                .into());
            }
            plan.certificate = Some(verdict.certificate.clone());
            plan.verdict = Some(verdict);
            plan.contacts = ContactReport::of(&self.set, &r.grasp);
            plan.joint_angles = prepared.filter.joint_angles(Some(&r.grasp))?;
            plan.grasp = Some(r.grasp.clone());
        }
        plan.improvement = Some(ImprovementReport {
            status: match r.status {
                PolishStatus::LocalOptimum => "local_optimum",
                PolishStatus::MoveLimit => "move_limit",
                PolishStatus::TimeLimit => "time_limit",
                PolishStatus::Reached => "reached",
                PolishStatus::Unresolved => "unresolved",
            },
            moves: r.moves,
            evaluations: r.evaluations,
            screened: r.screened,
            path: r
                .path
                .iter()
                .map(|s| ImprovementStep {
                    grasp: s.grasp.clone(),
                    epsilon: s.epsilon,
                    evaluations: s.evaluations,
                    seconds: offset + s.seconds,
                })
                .collect(),
            restarts: Vec::new(),
            from_restart: 0,
        });
        Ok(())
    }

    /// Runs the search again from [`Planner::improve_restarts`] other seeds, each followed
    /// by the epsilon search, while the time limit allows, and keeps the plan whose final
    /// epsilon is highest (on the tie grid; ties keep the earlier). The work counters add
    /// up over every run; `improvement.restarts` lists each restart.
    pub(super) fn restart(
        &self,
        prepared: &Prepared,
        plan: &mut Plan,
        start: Instant,
    ) -> Result<(), Error> {
        if self.improve_restarts == 0 {
            return Ok(());
        }
        let final_epsilon = |p: &Plan| {
            p.improvement
                .as_ref()
                .and_then(|i| i.path.last())
                .map(|s| s.epsilon)
                .filter(|e| !e.is_nan())
        };
        let Some(mut best) = final_epsilon(plan) else {
            return Ok(());
        };
        let mut reports = Vec::new();
        let mut chosen = 0;
        for i in 1..=self.improve_restarts {
            let out_of_time = self.tree.time_limit.is_some_and(|t| start.elapsed() >= t);
            if out_of_time || self.tree.search.cancel.is_some_and(|c| c.is_set()) {
                break;
            }
            let seed = start_seed(self.seed ^ RESTART_SALT, i);
            let mut other = self.search(prepared, start, seed)?;
            if other.status == PlanStatus::FormClosure {
                self.improve(prepared, &mut other, start)?;
            }
            let first = other
                .improvement
                .as_ref()
                .and_then(|i| i.path.first())
                .map(|s| s.epsilon);
            let epsilon = final_epsilon(&other);
            reports.push(RestartReport {
                seed,
                status: other.status,
                first_epsilon: first,
                epsilon,
                seconds: start.elapsed().as_secs_f64(),
            });
            let (iterations, fc_tests, minima, nodes) = (
                other.iterations,
                other.fc_tests,
                other.local_minima,
                other.nodes_expanded,
            );
            if let Some(e) = epsilon.filter(|&e| tie_key(e) > tie_key(best)) {
                best = e;
                chosen = i;
                other.iterations = plan.iterations;
                other.fc_tests = plan.fc_tests;
                other.local_minima = plan.local_minima;
                other.nodes_expanded = plan.nodes_expanded;
                other.max_depth = other.max_depth.max(plan.max_depth);
                *plan = other;
            } else {
                plan.max_depth = plan.max_depth.max(other.max_depth);
            }
            plan.iterations += iterations;
            plan.fc_tests += fc_tests;
            plan.local_minima += minima;
            plan.nodes_expanded += nodes;
        }
        if let Some(i) = plan.improvement.as_mut() {
            i.restarts = reports;
            i.from_restart = chosen;
        }
        Ok(())
    }
}
