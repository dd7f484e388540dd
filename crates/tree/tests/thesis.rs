#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The thesis's no-solution cases on the built-in objects, and form-closure on the others.

use fcgrasp_closure::verify;
use fcgrasp_geometry::generators::by_name;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::{HeuristicKind, Neighborhood, NoFilter, SearchOptions};
use fcgrasp_tree::{NoSolutionReason, Outcome, TreeOptions, TreeProblem, TreeResult, TreeSearch};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

fn run(
    name: &str,
    model: ContactModel,
    fingers: usize,
    neighborhood: Neighborhood,
    seed: u64,
) -> TreeResult {
    let g = by_name(name, 0).unwrap();
    let table = WrenchTable::new(&g.set, model, TorqueScale::Auto).unwrap();
    let options = TreeOptions {
        search: SearchOptions {
            neighborhood,
            ..SearchOptions::default()
        },
        time_limit: Some(std::time::Duration::from_secs(60)),
        ..TreeOptions::default()
    };
    let r = TreeSearch::new(Builtin)
        .run(
            &TreeProblem {
                set: &g.set,
                table: &table,
                fingers,
                filter: &NoFilter,
                heuristic: &HeuristicKind::Po,
            },
            &options,
            seed,
        )
        .unwrap();
    if let Outcome::FormClosure { grasp, verdict } = &r.outcome {
        let mut w = Vec::new();
        table.gather(grasp, &mut w);
        verify(&w, verdict, &options.search.closure.tolerances).unwrap();
    }
    r
}

#[test]
fn example_2_patch_has_no_solution() {
    for hood in [Neighborhood::Graph, Neighborhood::Cell] {
        for seed in 0..3 {
            let r = run("patch", ContactModel::Frictionless, 7, hood, seed);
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
    let r = run(
        "sphere",
        ContactModel::Frictionless,
        7,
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
        let r = run(name, model, fingers, Neighborhood::Cell, 1);
        assert!(
            matches!(r.outcome, Outcome::FormClosure { .. }),
            "{name} {model:?}: {:?}",
            r.outcome
        );
    }
}
