//! Planning over palm poses: one plan per pose, in parallel (rayon), the best kept.
//!
//! The best plan is the form-closure one with the largest `epsilon_l1` (a plan whose
//! quality could not be resolved counts as 0), ties to the lower pose index; without a
//! form-closure plan, the first that ran out of budget, else the first `no_solution`
//! (whose proof then holds for that pose only, which its reason says).

use rayon::prelude::*;

use fcgrasp_kinematics::{palm, Pose};

use super::{FilterChoice, PalmPlacement, Planner};
use crate::error::Error;
use crate::report::{Plan, PlanStatus, PoseSearchReport};

impl Planner {
    /// The palm poses this planner tries, when they are not just the hand's own.
    pub(super) fn palm_pose_list(&self) -> Result<Option<Vec<Pose>>, Error> {
        let FilterChoice::Hand(hand, _) = &self.filter else {
            return match self.palm {
                PalmPlacement::Hand => Ok(None),
                _ => Err(Error::invalid("palm_poses", "palm poses need a hand")),
            };
        };
        Ok(match self.palm {
            PalmPlacement::Hand => None,
            PalmPlacement::Pose(p) => Some(vec![p]),
            PalmPlacement::Sample(0) => {
                return Err(Error::invalid("palm_poses", "at least one pose is needed"))
            }
            // The hand's own pose first, so more poses never give a worse plan.
            PalmPlacement::Sample(k) => Some(
                std::iter::once(*hand.palm())
                    .chain(palm::sample_poses(
                        hand,
                        self.set.positions(),
                        k - 1,
                        self.seed,
                    ))
                    .collect(),
            ),
        })
    }

    /// Plans at every pose and keeps the best (see the module docs).
    pub(super) fn plan_poses(&self, poses: Vec<Pose>) -> Result<Plan, Error> {
        let FilterChoice::Hand(hand, options) = &self.filter else {
            return Err(Error::invalid("palm_poses", "palm poses need a hand"));
        };
        let planners = poses
            .iter()
            .map(|pose| {
                let mut p = self.clone();
                p.palm = PalmPlacement::Hand;
                p.threads = None;
                p.filter =
                    FilterChoice::Hand(Box::new((**hand).clone().with_palm(*pose)?), *options);
                Ok(p)
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let plans = self.in_pool(|| {
            planners
                .par_iter()
                .map(Planner::plan)
                .collect::<Result<Vec<Plan>, Error>>()
        })??;
        let epsilon = |p: &Plan| p.quality.as_ref().map_or(0.0, |q| q.epsilon_l1);
        let closed = plans
            .iter()
            .filter(|p| p.status == PlanStatus::FormClosure)
            .count();
        let chosen = (0..plans.len())
            .filter(|&i| plans[i].status == PlanStatus::FormClosure)
            .fold(None, |best: Option<usize>, i| match best {
                Some(b) if epsilon(&plans[b]) >= epsilon(&plans[i]) => Some(b),
                _ => Some(i),
            })
            .or_else(|| {
                plans
                    .iter()
                    .position(|p| p.status == PlanStatus::BudgetExhausted)
            })
            .unwrap_or(0);
        let fc_tests = plans.iter().map(|p| p.fc_tests).sum();
        let seconds = plans.iter().map(|p| p.elapsed_seconds).fold(0.0, f64::max);
        let mut plan = plans
            .into_iter()
            .nth(chosen)
            .ok_or_else(|| Error::invalid("palm_poses", "at least one pose is needed"))?;
        if plan.status == PlanStatus::NoSolution && poses.len() > 1 {
            plan.reason = Some(format!(
                "no form-closure grasp at any of the {} palm poses; at the first: {}",
                poses.len(),
                plan.reason.as_deref().unwrap_or("no solution")
            ));
        }
        plan.palm_poses = Some(PoseSearchReport {
            tried: poses.len(),
            form_closure: closed,
            chosen,
            fc_tests,
        });
        plan.elapsed_seconds = seconds.max(plan.elapsed_seconds);
        Ok(plan)
    }
}
