#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The tree finds a form-closure grasp exactly when the exhaustive baseline does.

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use common::{ring, MaskFilter};

use fcgrasp_closure::verify;
use fcgrasp_geometry::generators::random::cone_cloud;
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::{
    check_grasp, AllowedSets, FeasibilityFilter, HeuristicKind, Neighborhood, NoFilter, Problem,
    SearchOptions,
};
use fcgrasp_tree::*;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` random points in the unit cube whose outward normals lie within `aperture` of +z
/// (an aperture below 90 degrees makes form-closure impossible: no force pushes up), with a
/// random sparse graph.
fn instance(n: usize, aperture_deg: f64, seed: u64) -> PointSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (positions, normals) = cone_cloud(n, aperture_deg, &mut rng);
    ring(positions, normals)
}

static FOUND: AtomicUsize = AtomicUsize::new(0);
static NONE: AtomicUsize = AtomicUsize::new(0);

/// Runs tree and exhaustive on one instance; returns whether a form-closure grasp exists.
fn check<F: FeasibilityFilter>(
    set: &PointSet,
    model: ContactModel,
    fingers: usize,
    filter: &F,
    seed: u64,
) -> bool {
    let table = WrenchTable::new(set, model, TorqueScale::Auto).unwrap();
    let ex = exhaustive(
        &Builtin,
        &table,
        fingers,
        filter,
        &ExhaustiveOptions::default(),
    )
    .unwrap();
    let closure = fcgrasp_closure::ClosureOptions::default();
    let judge = |who: &str, outcome: &Outcome| match outcome {
        Outcome::FormClosure { grasp, verdict } => {
            assert!(
                ex.first.is_some(),
                "{who} found {grasp:?} but exhaustive found none"
            );
            let mut w = Vec::new();
            table.gather(grasp, &mut w);
            verify(&w, verdict, &closure.tolerances).unwrap();
            let allowed = AllowedSets::all(set.len(), fingers);
            check_grasp(
                &Problem {
                    set,
                    table: &table,
                    allowed: &allowed,
                    filter,
                },
                grasp,
            )
            .unwrap();
        }
        Outcome::NoSolution(_) => {
            assert!(
                ex.first.is_none(),
                "{who} proved no solution but exhaustive found {:?}",
                ex.first.as_ref().map(|f| &f.0)
            );
        }
        Outcome::BudgetExhausted(b) => panic!("{who}: unbounded search hit budget {b:?}"),
    };
    for neighborhood in [Neighborhood::Graph, Neighborhood::Cell] {
        let options = TreeOptions {
            search: SearchOptions {
                neighborhood,
                ..SearchOptions::default()
            },
            record_tree: true,
            ..TreeOptions::default()
        };
        let mut tree = TreeSearch::new(Builtin);
        let r = tree
            .run(
                &TreeProblem {
                    set,
                    table: &table,
                    fingers,
                    filter,
                    heuristic: &HeuristicKind::Po,
                    min_epsilon: None,
                },
                &options,
                seed,
            )
            .unwrap();
        judge("tree", &r.outcome);
        // The default planner: sampling, restarts and the tree interleaved. Small head
        // starts and shares make every member take part on these small instances.
        for head_start in [0, 4, HEAD_START] {
            let p_options = PortfolioOptions {
                tree: options,
                head_start,
                ..PortfolioOptions::default()
            };
            let mut portfolio = Portfolio::new(Builtin);
            let r = portfolio
                .run(
                    &TreeProblem {
                        set,
                        table: &table,
                        fingers,
                        filter,
                        heuristic: &HeuristicKind::Po,
                        min_epsilon: None,
                    },
                    &p_options,
                    seed,
                )
                .unwrap();
            if let Outcome::NoSolution(_) = r.outcome {
                assert_eq!(r.winner, Some(Member::Tree), "only the tree proves");
            }
            judge("portfolio", &r.outcome);
        }
    }
    let found = ex.first.is_some();
    if found {
        FOUND.fetch_add(1, Ordering::Relaxed)
    } else {
        NONE.fetch_add(1, Ordering::Relaxed)
    };
    found
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(250))]

    #[test]
    fn frictionless_seven(n in 8usize..=14, aperture in 60.0f64..180.0, seed in 0u64..u64::MAX) {
        let set = instance(n, aperture, seed);
        check(&set, ContactModel::Frictionless, 7, &NoFilter, seed);
    }

    #[test]
    fn frictional_three_and_four(
        n in 4usize..=20, fingers in 3usize..=4, m in 4usize..=8, mu in 0.2f64..0.8,
        aperture in 60.0f64..180.0, seed in 0u64..u64::MAX,
    ) {
        let set = instance(n, aperture, seed);
        check(&set, ContactModel::frictional(mu, m).unwrap(), fingers, &NoFilter, seed);
    }

    #[test]
    fn with_a_random_per_finger_filter(
        n in 5usize..=12, fingers in 3usize..=4, aperture in 80.0f64..180.0, density in 0.4f64..0.9,
        seed in 0u64..u64::MAX,
    ) {
        let set = instance(n, aperture, seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        let filter = MaskFilter((0..fingers).map(|_| (0..n).map(|_| rng.random_bool(density)).collect()).collect());
        check(&set, ContactModel::frictional(0.5, 5).unwrap(), fingers, &filter, seed);
    }
}

/// Both outcomes occur often on the instance families above (seeded, not proptest, so the
/// proportions are reproducible); prints them.
#[test]
fn both_outcomes_occur() {
    let mut found = [0usize; 2];
    for seed in 0..24u64 {
        let aperture = 60.0 + 120.0 * (seed as f64 / 24.0);
        let set = instance(12, aperture, seed);
        found[check(
            &set,
            ContactModel::frictional(0.4, 6).unwrap(),
            3,
            &NoFilter,
            seed,
        ) as usize] += 1;
    }
    println!(
        "frictional: {} with a form-closure grasp, {} without",
        found[1], found[0]
    );
    assert!(
        found[0] >= 6 && found[1] >= 6,
        "unbalanced instance family: {found:?}"
    );
    println!(
        "all instances so far in this process: {} found, {} none",
        FOUND.load(Ordering::Relaxed),
        NONE.load(Ordering::Relaxed)
    );
}

#[test]
fn frictionless_with_too_few_fingers_is_no_solution_at_once() {
    let set = instance(10, 180.0, 1);
    let table = WrenchTable::new(&set, ContactModel::Frictionless, TorqueScale::Auto).unwrap();
    let options = TreeOptions::default();
    let r = TreeSearch::new(Builtin)
        .run(
            &TreeProblem {
                set: &set,
                table: &table,
                fingers: 6,
                filter: &NoFilter,
                heuristic: &HeuristicKind::Po,
                min_epsilon: None,
            },
            &options,
            0,
        )
        .unwrap();
    assert_eq!(
        r.outcome,
        Outcome::NoSolution(NoSolutionReason::TooFewFingers {
            fingers: 6,
            required: 7
        })
    );
    assert_eq!(r.stats.nodes_expanded, 0);
}

#[test]
fn budgets_are_reported() {
    // The airfoil at seed 2 sends the tree into thousands of nodes without an answer
    // (crates/tree/tests/portfolio.rs checks 2000), so a node budget is what stops it.
    let set = fcgrasp_geometry::generators::by_name("airfoil", 2)
        .unwrap()
        .set;
    let table = WrenchTable::new(&set, ContactModel::Frictionless, TorqueScale::Auto).unwrap();
    for budget in [1, 3, 10] {
        let options = TreeOptions {
            max_nodes: Some(budget),
            ..TreeOptions::default()
        };
        let r = TreeSearch::new(Builtin)
            .run(
                &TreeProblem {
                    set: &set,
                    table: &table,
                    fingers: 7,
                    filter: &NoFilter,
                    heuristic: &HeuristicKind::Po,
                    min_epsilon: None,
                },
                &options,
                2,
            )
            .unwrap();
        assert_eq!(
            r.outcome,
            Outcome::BudgetExhausted(Budget::Nodes),
            "budget {budget}"
        );
        assert_eq!(r.stats.nodes_expanded, budget);
    }
}
