#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Planning for quality: the epsilon search after the first form-closure grasp.
//!
//! - every step raises the epsilon, and the final grasp is locally epsilon-optimal: no
//!   single-finger move to any allowed point raises it by a tie cell (checked by trying
//!   every move);
//! - `first` makes no move; `epsilon-linf` optimises the other epsilon;
//! - the default plan's grasp is at least as good as the first form-closure grasp, its
//!   verdict and quality certificates check, and its contacts and quality describe it.

use fcgrasp::closure::{verify, Tolerances};
use fcgrasp::geometry::PointSet;
use fcgrasp::quality;
use fcgrasp::search::heuristic::tie_key;
use fcgrasp::search::polish::{
    grasp_epsilon, polish, Objective, PolishOptions, PolishStatus, QualityTable, Step,
};
use fcgrasp::search::{AllowedSets, Neighborhood, NoFilter};
use fcgrasp::wrench::{ContactModel, WrenchTable};
use fcgrasp::{grasp_wrenches, ObjectSource, Plan, PlanStatus, Planner};

fn builtin(name: &str) -> PointSet {
    let source: ObjectSource = format!("builtin:{name}").parse().unwrap();
    source
        .load(&fcgrasp::geometry::LoadOptions::default(), 0)
        .unwrap()
        .set
}

fn first_grasp(set: &PointSet, model: ContactModel, fingers: usize, seed: u64) -> Plan {
    Planner::new(set.clone())
        .contact_model(model)
        .fingers(Some(fingers))
        .objective(Objective::First)
        .seed(seed)
        .record_trace(false)
        .plan()
        .unwrap()
}

/// Polishes the first grasp of each case with each neighbourhood, then tries every single
/// move of the final grasp.
#[test]
fn the_epsilon_search_ends_at_a_local_optimum() {
    let cases: &[(&str, ContactModel, usize, Objective)] = &[
        (
            "sphere",
            ContactModel::frictional(0.5, 6).unwrap(),
            3,
            Objective::EpsilonL1,
        ),
        (
            "bulb",
            ContactModel::frictional(0.3, 4).unwrap(),
            3,
            Objective::EpsilonL1,
        ),
        (
            "sphere",
            ContactModel::frictional(0.5, 4).unwrap(),
            3,
            Objective::EpsilonLinf,
        ),
        (
            "revolved",
            ContactModel::Frictionless,
            7,
            Objective::EpsilonL1,
        ),
    ];
    for &(name, model, fingers, objective) in cases {
        let set = builtin(name);
        let first = first_grasp(&set, model, fingers, 1);
        assert_eq!(first.status, PlanStatus::FormClosure, "{name}");
        let start = first.grasp.unwrap();
        let rho = first.torque_scale;
        let table = QualityTable::new(&set, model, rho).unwrap();
        let allowed = AllowedSets::all(set.len(), fingers);
        let runs = [
            (Neighborhood::Auto, Step::First),
            (Neighborhood::Cell, Step::First),
            (Neighborhood::Graph, Step::First),
            (Neighborhood::Auto, Step::Steepest),
            (Neighborhood::Cell, Step::Steepest),
        ];
        for (neighborhood, step) in runs {
            let options = PolishOptions {
                objective,
                neighborhood,
                step,
                ..PolishOptions::default()
            };
            let r = polish(&set, &table, &allowed, &NoFilter, &start, &options).unwrap();
            let what = format!("{name} {objective} {} {step:?}", neighborhood.name());
            if (neighborhood, step) == (Neighborhood::Cell, Step::Steepest) && r.moves > 0 {
                // The first move is the best single-finger move of all.
                let best = tie_key(r.path[1].epsilon);
                let mut trial = start.clone();
                for f in 0..fingers {
                    for p in 0..set.len() {
                        if start.contains(&p) {
                            continue;
                        }
                        trial[f] = p;
                        if let Ok((e, _)) = grasp_epsilon(&table, objective, &trial) {
                            assert!(tie_key(e) <= best, "{what}: {f} to {p} gives {e}");
                        }
                    }
                    trial[f] = start[f];
                }
            }
            assert_eq!(r.status, PolishStatus::LocalOptimum, "{what}");
            assert_eq!(r.path.first().unwrap().grasp, start, "{what}");
            assert_eq!(r.path.last().unwrap().grasp, r.grasp, "{what}");
            assert_eq!(r.path.len(), r.moves + 1, "{what}");
            for w in r.path.windows(2) {
                assert!(
                    tie_key(w[1].epsilon) > tie_key(w[0].epsilon),
                    "{what}: {w:?}"
                );
                let moved = w[0].grasp.iter().zip(&w[1].grasp).filter(|(a, b)| a != b);
                assert_eq!(moved.count(), 1, "{what}: one finger per move");
            }
            let (e, _) = grasp_epsilon(&table, objective, &r.grasp).unwrap();
            assert_eq!(e, r.epsilon, "{what}");
            if r.moves > 0 {
                assert!(r.epsilon > r.path[0].epsilon, "{what}");
            }
            // Local optimality, by trying every move the neighbourhood allows.
            let mut trial = r.grasp.clone();
            for f in 0..fingers {
                let moves: Vec<usize> = match neighborhood {
                    Neighborhood::Graph => set
                        .neighbors()
                        .of(r.grasp[f])
                        .iter()
                        .map(|&p| p as usize)
                        .collect(),
                    _ => (0..set.len()).collect(),
                };
                for p in moves {
                    if r.grasp.contains(&p) {
                        continue;
                    }
                    trial[f] = p;
                    let (e, _) = grasp_epsilon(&table, objective, &trial).unwrap();
                    assert!(
                        tie_key(e) <= tie_key(r.epsilon),
                        "{what}: moving finger {f} to {p} gives {e} > {}",
                        r.epsilon
                    );
                }
                trial[f] = r.grasp[f];
            }
        }
    }
}

#[test]
fn the_first_objective_makes_no_move() {
    let set = builtin("sphere");
    let model = ContactModel::frictional(0.5, 8).unwrap();
    let first = first_grasp(&set, model, 3, 2);
    assert_eq!(first.objective, "first");
    assert!(first.improvement.is_none());
    let table = QualityTable::new(&set, model, first.torque_scale).unwrap();
    let start = first.grasp.unwrap();
    let options = PolishOptions {
        objective: Objective::First,
        ..PolishOptions::default()
    };
    let allowed = AllowedSets::all(set.len(), 3);
    let r = polish(&set, &table, &allowed, &NoFilter, &start, &options).unwrap();
    assert_eq!((r.moves, r.grasp), (0, start));
}

/// The default plan improves on the first form-closure grasp, and reports the grasp it
/// ends at: verdict, certificates, contacts and quality all of it.
#[test]
fn the_default_plan_is_the_improved_grasp() {
    let cases: &[(&str, ContactModel, usize)] = &[
        ("bulb", ContactModel::frictional(0.3, 8).unwrap(), 3),
        ("airfoil", ContactModel::frictional(0.2, 8).unwrap(), 4),
        ("revolved", ContactModel::Frictionless, 7),
    ];
    for &(name, model, fingers) in cases {
        let set = builtin(name);
        for seed in 0..3 {
            let first = first_grasp(&set, model, fingers, seed);
            let plan = Planner::new(set.clone())
                .contact_model(model)
                .fingers(Some(fingers))
                .seed(seed)
                .record_trace(false)
                .plan()
                .unwrap();
            let what = format!("{name} seed {seed}");
            assert_eq!(plan.status, PlanStatus::FormClosure, "{what}");
            assert_eq!(plan.objective, "epsilon-l1");
            let improvement = plan.improvement.as_ref().unwrap();
            assert_eq!(
                improvement.path[0].grasp,
                *first.grasp.as_ref().unwrap(),
                "{what}"
            );
            let grasp = plan.grasp.clone().unwrap();
            assert_eq!(improvement.path.last().unwrap().grasp, grasp, "{what}");
            let q = plan.quality.as_ref().unwrap();
            let q0 = first.quality.as_ref().unwrap();
            assert!(
                q.epsilon_l1 >= q0.epsilon_l1,
                "{what}: {} < {}",
                q.epsilon_l1,
                q0.epsilon_l1
            );
            assert_eq!(
                q.epsilon_l1,
                improvement.path.last().unwrap().epsilon,
                "{what}"
            );
            // The verdict and its certificate are the final grasp's.
            let table = WrenchTable::new(&set, model, fcgrasp::wrench::TorqueScale::Auto).unwrap();
            let mut ws = Vec::new();
            table.gather(&grasp, &mut ws);
            verify(&ws, plan.verdict.as_ref().unwrap(), &Tolerances::default()).unwrap();
            let contacts: Vec<usize> = plan.contacts.iter().map(|c| c.index).collect();
            assert_eq!(contacts, grasp, "{what}");
            // And so is the quality, whose certificates check.
            let wrenches = grasp_wrenches(&set, &grasp, model, plan.torque_scale).unwrap();
            let full = quality::quality(&wrenches).unwrap();
            quality::verify(&wrenches, &full).unwrap();
            assert_eq!(full.epsilon_l1.value, q.epsilon_l1, "{what}");
        }
    }
}

/// Restarts keep the best local optimum of all the runs: the first search's and each
/// restart's, which are exactly the plans of their own seeds' epsilon searches.
#[test]
fn restarts_keep_the_best_local_optimum() {
    let set = builtin("sphere");
    let model = ContactModel::frictional(0.5, 8).unwrap();
    let planner = Planner::new(set.clone())
        .contact_model(model)
        .record_trace(false)
        .seed(2);
    let alone = planner.clone().plan().unwrap();
    let plan = planner.clone().improve_restarts(3).plan().unwrap();
    let i = plan.improvement.as_ref().unwrap();
    assert_eq!(i.restarts.len(), 3);
    let alone_eps = alone.quality.as_ref().unwrap().epsilon_l1;
    let all: Vec<f64> = std::iter::once(alone_eps)
        .chain(i.restarts.iter().map(|r| r.epsilon.unwrap()))
        .collect();
    // The kept run is the first with the highest epsilon on the tie grid.
    let best = all
        .iter()
        .map(|&e| tie_key(e))
        .fold(f64::NEG_INFINITY, f64::max);
    let kept = all.iter().position(|&e| tie_key(e) == best).unwrap();
    assert_eq!(i.from_restart, kept, "{all:?}");
    // With this seed a restart wins, so the kept plan is a restart's.
    assert!(kept > 0, "{all:?}");
    let eps = plan.quality.as_ref().unwrap().epsilon_l1;
    assert_eq!(eps, all[kept]);
    assert!(eps >= alone_eps);
    assert_eq!(i.path.last().unwrap().epsilon, eps);
    // Work adds up over the runs; the kept grasp is form-closure with its certificate.
    assert!(plan.fc_tests > alone.fc_tests);
    assert!(plan.verdict.as_ref().unwrap().form_closure);
    assert_eq!(plan.grasp.as_ref().unwrap(), &i.path.last().unwrap().grasp);
    // Each restart is its seed's plan.
    for r in &i.restarts {
        let own = planner.clone().seed(r.seed).plan().unwrap();
        assert_eq!(own.quality.unwrap().epsilon_l1, r.epsilon.unwrap());
    }
    // Without restarts, nothing is listed.
    assert!(alone.improvement.unwrap().restarts.is_empty());
}
