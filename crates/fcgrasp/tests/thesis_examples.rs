#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The thesis's examples end to end: the no-solution cases on the built-in objects and
//! form-closure on the others (Example 2 and the objects of chapter 5), and Examples 8 and
//! 9, a kinematically feasible form-closure grasp on the bulb with five fingers of the
//! Yaskawa hand (mu = 0.3), with the tree against the exhaustive baseline under a real
//! hand's reachability. They live in the umbrella because they need the tree and the
//! kinematics together.

use fcgrasp_closure::verify;
use fcgrasp_geometry::generators::by_name;
use fcgrasp_geometry::{Neighbors, PointSet};
use fcgrasp_kinematics::{FilterOptions, Hand, HandFilter};
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::{FeasibilityFilter, HeuristicKind, Neighborhood, NoFilter, SearchOptions};
use fcgrasp_tree::{
    exhaustive, ExhaustiveOptions, NoSolutionReason, Outcome, TreeOptions, TreeProblem, TreeResult,
    TreeSearch,
};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

/// The tree on `set` as the thesis runs it (the `||PO||` heuristic, the given neighbourhood
/// and seed, a 60 s safety limit), with a form-closure answer's certificate verified.
fn thesis_run<F: FeasibilityFilter>(
    set: &PointSet,
    model: ContactModel,
    fingers: usize,
    filter: &F,
    neighborhood: Neighborhood,
    seed: u64,
) -> (TreeResult, WrenchTable) {
    let table = WrenchTable::new(set, model, TorqueScale::Auto).unwrap();
    let options = TreeOptions {
        search: SearchOptions {
            neighborhood,
            ..SearchOptions::default()
        },
        time_limit: Some(std::time::Duration::from_secs(60)),
        ..TreeOptions::default()
    };
    let problem = TreeProblem {
        set,
        table: &table,
        fingers,
        filter,
        heuristic: &HeuristicKind::Po,
        min_epsilon: None,
    };
    let r = TreeSearch::new(Builtin)
        .run(&problem, &options, seed)
        .unwrap();
    if let Outcome::FormClosure { grasp, verdict } = &r.outcome {
        let mut w = Vec::new();
        table.gather(grasp, &mut w);
        verify(&w, verdict, &options.search.closure.tolerances).unwrap();
    }
    (r, table)
}

#[test]
fn example_2_patch_has_no_solution() {
    for hood in [Neighborhood::Graph, Neighborhood::Cell] {
        for seed in 0..3 {
            let (r, _) = thesis_run(
                &by_name("patch", 0).unwrap().set,
                ContactModel::Frictionless,
                7,
                &NoFilter,
                hood,
                seed,
            );
            assert_eq!(
                r.outcome,
                Outcome::NoSolution(NoSolutionReason::TreeExhausted),
                "{hood:?} seed {seed}"
            );
        }
    }
}

#[test]
fn frictionless_sphere_has_no_solution_at_once() {
    // Every normal of a sphere meets its centre: no frictionless grasp resists a torque.
    let sphere = by_name("sphere", 0).unwrap().set;
    let (r, _) = thesis_run(
        &sphere,
        ContactModel::Frictionless,
        7,
        &NoFilter,
        Neighborhood::Cell,
        0,
    );
    assert_eq!(
        r.outcome,
        Outcome::NoSolution(NoSolutionReason::TreeExhausted)
    );
    assert!(r.stats.nodes_expanded <= 2, "{:?}", r.stats);
}

#[test]
fn thesis_objects_with_form_closure_grasps() {
    let cases = [
        ("revolved", ContactModel::Frictionless, 7),
        ("airfoil", ContactModel::Frictionless, 7),
        ("airfoil", ContactModel::frictional(0.2, 20).unwrap(), 4),
        ("airfoil", ContactModel::frictional(0.2, 20).unwrap(), 3),
        ("sphere", ContactModel::frictional(0.3, 20).unwrap(), 5),
    ];
    for (name, model, fingers) in cases {
        let set = by_name(name, 0).unwrap().set;
        let (r, _) = thesis_run(&set, model, fingers, &NoFilter, Neighborhood::Cell, 1);
        assert!(
            matches!(r.outcome, Outcome::FormClosure { .. }),
            "{name} {model:?}: {:?}",
            r.outcome
        );
    }
}

/// The thesis's filter: the fingertip point reaches the contact within the joint limits;
/// no collision checks (`tests/hand_collisions.rs` plans Examples 8 and 9 collision-free).
fn reach_only() -> FilterOptions {
    FilterOptions {
        collision: None,
        ..FilterOptions::default()
    }
}

/// Plans on the bulb with the Yaskawa hand as the thesis does (reachability only) and
/// checks the joint angles put the fingertips on the contacts.
fn check_bulb(seed: u64, neighborhood: Neighborhood) {
    let bulb = by_name("bulb", 0).unwrap();
    let filter = HandFilter::new(Hand::yaskawa(), &bulb.set, reach_only()).unwrap();
    let model = ContactModel::frictional(0.3, 20).unwrap();
    let (r, _) = thesis_run(&bulb.set, model, 5, &filter, neighborhood, seed);
    let Outcome::FormClosure { grasp, .. } = r.outcome else {
        panic!("no grasp: {:?}", r.outcome)
    };
    let angles = filter.joint_angles(&grasp).unwrap();
    let hand = filter.hand();
    assert_eq!(angles.len(), 5);
    for (f, q) in angles.iter().enumerate() {
        assert!(filter.allows(f, grasp[f]));
        let finger = hand.finger(f).unwrap();
        assert_eq!(q.len(), 3, "the Yaskawa fingers have theta1..theta3");
        for (angle, lim) in q.iter().zip(finger.limits()) {
            assert!(
                lim.contains(*angle),
                "finger {f}: {angle} outside [{}, {}]",
                lim.lower(),
                lim.upper()
            );
        }
        let tip = hand.fingertip(f, q).unwrap();
        let target = bulb.set.position(grasp[f]);
        let err = (0..3)
            .map(|k| (tip[k] - target[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let scale = (0..3)
            .map(|k| target[k].powi(2))
            .sum::<f64>()
            .sqrt()
            .max(1.0);
        assert!(
            err / scale <= 1e-6,
            "finger {f}: fingertip {tip:?} misses contact {target:?} by {err}"
        );
    }
}

#[test]
fn example_8_bulb_with_the_yaskawa_hand() {
    check_bulb(8, Neighborhood::Graph);
}

#[test]
fn example_9_bulb_with_the_yaskawa_hand_another_start() {
    check_bulb(9, Neighborhood::Cell);
}

/// A small random subset of the bulb under the hand's filter: the tree and the exhaustive
/// baseline (over ordered assignments) agree.
#[test]
fn tree_agrees_with_exhaustive_under_the_hand() {
    let bulb = by_name("bulb", 0).unwrap();
    let model = ContactModel::frictional(0.15, 6).unwrap();
    let mut agree = [0usize; 2];
    for trial in 0..10u64 {
        // Every (97 + 20 trial)-th point with a trial offset: 7 to 16 points spread over the bulb.
        let keep: Vec<usize> = (0..bulb.set.len())
            .filter(|i| (i + 13 * trial as usize) % (97 + 20 * trial as usize) == 0)
            .collect();
        let sub = bulb.set.subset(&keep).unwrap();
        let sub = PointSet::with_center_of_mass(
            sub.positions().to_vec(),
            sub.normals().to_vec(),
            Neighbors::empty(sub.len()).unwrap(),
            [0.0; 3],
        )
        .unwrap();
        let filter = HandFilter::new(Hand::yaskawa(), &sub, reach_only()).unwrap();
        let table = WrenchTable::new(&sub, model, TorqueScale::Auto).unwrap();
        let fingers = 3;
        let ex = exhaustive(
            &Builtin,
            &table,
            fingers,
            &filter,
            &ExhaustiveOptions::default(),
        )
        .unwrap();
        let options = TreeOptions::default();
        let r = TreeSearch::new(Builtin)
            .run(
                &TreeProblem {
                    set: &sub,
                    table: &table,
                    fingers,
                    filter: &filter,
                    heuristic: &HeuristicKind::Po,
                    min_epsilon: None,
                },
                &options,
                trial,
            )
            .unwrap();
        let tree_found = matches!(r.outcome, Outcome::FormClosure { .. });
        assert_eq!(
            tree_found,
            ex.first.is_some(),
            "trial {trial}: tree {:?}",
            r.outcome
        );
        assert!(!matches!(r.outcome, Outcome::BudgetExhausted(_)));
        agree[tree_found as usize] += 1;
    }
    println!(
        "hand-filtered subsets: {} with a grasp, {} without",
        agree[1], agree[0]
    );
    assert!(
        agree[0] >= 1 && agree[1] >= 1,
        "both outcomes should occur: {agree:?}"
    );
}
