#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The portfolio: deterministic, the tree when the other members are off, and free of the
//! tree's tail on the instances that showed it (counted in nodes, never timed).

use fcgrasp_closure::verify;
use fcgrasp_geometry::generators::by_name;
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::{HeuristicKind, NoFilter};
use fcgrasp_tree::*;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

fn frictionless(name: &str, seed: u64) -> (fcgrasp_geometry::PointSet, WrenchTable) {
    let set = by_name(name, seed).unwrap().set;
    let table = WrenchTable::new(&set, ContactModel::Frictionless, TorqueScale::Auto).unwrap();
    (set, table)
}

fn portfolio(
    set: &fcgrasp_geometry::PointSet,
    table: &WrenchTable,
    options: &PortfolioOptions,
    seed: u64,
) -> PortfolioResult {
    Portfolio::new(Builtin)
        .run(
            &TreeProblem {
                set,
                table,
                fingers: 7,
                filter: &NoFilter,
                heuristic: &HeuristicKind::Po,
                min_epsilon: None,
            },
            options,
            seed,
        )
        .unwrap()
}

/// With sampling and restarts switched off, the portfolio is the tree: the same outcome
/// and the same counters.
#[test]
fn tree_only_portfolio_is_the_tree() {
    let (set, table) = frictionless("revolved", 0);
    for seed in 0..4 {
        let options = PortfolioOptions {
            shares: Shares {
                sampling: 0,
                local: 0,
                tree: 1,
            },
            head_start: 0,
            ..PortfolioOptions::default()
        };
        let p = portfolio(&set, &table, &options, seed);
        let t = TreeSearch::new(Builtin)
            .run(
                &TreeProblem {
                    set: &set,
                    table: &table,
                    fingers: 7,
                    filter: &NoFilter,
                    heuristic: &HeuristicKind::Po,
                    min_epsilon: None,
                },
                &options.tree,
                seed,
            )
            .unwrap();
        assert_eq!(p.outcome, t.outcome, "seed {seed}");
        assert_eq!(p.stats.tree.nodes_expanded, t.stats.nodes_expanded);
        assert_eq!(p.stats.tree.fc_tests, t.stats.fc_tests);
        assert_eq!(p.stats.samples + p.stats.local_starts, 0);
    }
}

/// The same seed gives the same grasp and the same counts; a form-closure answer carries a
/// certificate that `verify` accepts.
#[test]
fn portfolio_is_deterministic_and_certified() {
    let (set, table) = frictionless("airfoil", 0);
    let options = PortfolioOptions::default();
    for seed in 0..6 {
        let a = portfolio(&set, &table, &options, seed);
        let b = portfolio(&set, &table, &options, seed);
        assert_eq!(a.outcome, b.outcome);
        assert_eq!(a.stats.work, b.stats.work);
        let Outcome::FormClosure { grasp, verdict } = &a.outcome else {
            panic!("seed {seed}: {:?}", a.outcome);
        };
        let mut w = Vec::new();
        table.gather(grasp, &mut w);
        verify(&w, verdict, &options.tree.search.closure.tolerances).unwrap();
    }
}

/// The tail: instances where the tree alone searches thousands of nodes without an answer
/// are answered by the portfolio within the same node budget. Airfoil at seed 2 ran 3.49 M
/// nodes in 60 s; the box-like `patch`-free objects behave alike.
#[test]
fn portfolio_answers_where_the_tree_is_unlucky() {
    let (set, table) = frictionless("airfoil", 2);
    let budget = 2000;
    let tree_options = TreeOptions {
        max_nodes: Some(budget),
        ..TreeOptions::default()
    };
    let t = TreeSearch::new(Builtin)
        .run(
            &TreeProblem {
                set: &set,
                table: &table,
                fingers: 7,
                filter: &NoFilter,
                heuristic: &HeuristicKind::Po,
                min_epsilon: None,
            },
            &tree_options,
            2,
        )
        .unwrap();
    assert_eq!(
        t.outcome,
        Outcome::BudgetExhausted(Budget::Nodes),
        "the tree alone answers this seed now ({:?} after {} nodes): pick another",
        t.outcome,
        t.stats.nodes_expanded
    );
    let options = PortfolioOptions {
        tree: tree_options,
        ..PortfolioOptions::default()
    };
    let p = portfolio(&set, &table, &options, 2);
    assert!(
        matches!(p.outcome, Outcome::FormClosure { .. }),
        "{:?}",
        p.outcome
    );
    assert!(p.stats.tree.nodes_expanded < budget);
}

/// With too few fingers the answer comes at once, from the tree's argument.
#[test]
fn too_few_fingers_is_answered_without_search() {
    let (set, table) = frictionless("sphere", 0);
    let options = PortfolioOptions::default();
    let r = Portfolio::new(Builtin)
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
    assert!(matches!(
        r.outcome,
        Outcome::NoSolution(NoSolutionReason::TooFewFingers { .. })
    ));
    assert_eq!(r.stats.fc_tests(), 0);
}

/// Sampling's screen only drops grasps that are not form-closure: with every point allowed,
/// the portfolio's sampling member returns the first form-closure grasp of plain random
/// sampling with the same seed (distinct uniform points, each closure-tested), for
/// frictional grasps (screened) and frictionless ones (not screened).
#[test]
fn sampling_meets_plain_samplings_first_form_closure_grasp() {
    use fcgrasp_closure::ClosureTester;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    let set = by_name("revolved", 0).unwrap().set;
    let configs = [
        (ContactModel::frictional(0.2, 20).unwrap(), 3),
        (ContactModel::frictional(0.5, 8).unwrap(), 3),
        (ContactModel::Frictionless, 7),
    ];
    let mut screened = 0;
    for (model, fingers) in configs {
        let table = WrenchTable::new(&set, model, TorqueScale::Auto).unwrap();
        let options = PortfolioOptions {
            head_start: 1_000_000,
            ..PortfolioOptions::default()
        };
        for seed in 0..5 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut tester = ClosureTester::new(Builtin);
            let mut g = Vec::new();
            let mut tries = 0usize;
            let plain = loop {
                g.clear();
                while g.len() < fingers {
                    let i = rng.random_range(0..set.len());
                    if !g.contains(&i) {
                        g.push(i);
                    }
                }
                tries += 1;
                let mut w = Vec::new();
                table.gather(&g, &mut w);
                screened += usize::from(fcgrasp_closure::screen::separated_by_axes(&w));
                if tester.summary(&w).unwrap().form_closure {
                    break g.clone();
                }
            };
            let p = Portfolio::new(Builtin)
                .run(
                    &TreeProblem {
                        set: &set,
                        table: &table,
                        fingers,
                        filter: &NoFilter,
                        heuristic: &HeuristicKind::Po,
                        min_epsilon: None,
                    },
                    &options,
                    seed,
                )
                .unwrap();
            let Outcome::FormClosure { grasp, verdict } = &p.outcome else {
                panic!("seed {seed}: {:?}", p.outcome);
            };
            assert_eq!(p.winner, Some(Member::Sampling));
            assert_eq!(grasp, &plain, "{model:?}, seed {seed}");
            assert_eq!(p.stats.samples, tries);
            let mut w = Vec::new();
            table.gather(grasp, &mut w);
            verify(&w, verdict, &options.tree.search.closure.tolerances).unwrap();
        }
    }
    assert!(screened > 0, "the screen never rejected a grasp here");
}

/// A filter with a whole-grasp constraint: `banned` may not be in any grasp (every point
/// passes per finger), or no grasp at all passes when `banned` is `None`.
struct Banned {
    banned: Option<usize>,
}

impl fcgrasp_search::FeasibilityFilter for Banned {
    fn allows(&self, _finger: usize, _point: usize) -> bool {
        true
    }
    fn is_finger_independent(&self) -> bool {
        true
    }
    fn grasp_filter(&self) -> Option<&dyn fcgrasp_search::GraspFilter> {
        Some(self)
    }
}

impl fcgrasp_search::GraspFilter for Banned {
    fn allows_grasp(&self, grasp: &[usize]) -> bool {
        self.banned.is_some_and(|b| !grasp.contains(&b))
    }
}

/// A whole-grasp filter is never bypassed (the cell fast path included), and where it
/// rejects everything the tree says its proof covers the per-finger constraints only.
#[test]
fn whole_grasp_filters_are_respected_and_qualify_the_proof() {
    let (set, table) = frictionless("revolved", 0);
    let mut options = TreeOptions::default();
    options.search.neighborhood = fcgrasp_search::Neighborhood::Cell;
    let run = |filter: &Banned, options: &TreeOptions| {
        TreeSearch::new(Builtin)
            .run(
                &TreeProblem {
                    set: &set,
                    table: &table,
                    fingers: 7,
                    filter,
                    heuristic: &HeuristicKind::Po,
                    min_epsilon: None,
                },
                options,
                0,
            )
            .unwrap()
    };
    let free = run(
        &Banned {
            banned: Some(usize::MAX),
        },
        &options,
    );
    let Outcome::FormClosure { grasp, .. } = &free.outcome else {
        panic!("{:?}", free.outcome);
    };
    let banned = Banned {
        banned: Some(grasp[0]),
    };
    let r = run(&banned, &options);
    let Outcome::FormClosure { grasp: other, .. } = &r.outcome else {
        panic!("{:?}", r.outcome);
    };
    assert!(
        !other.contains(&grasp[0]),
        "{other:?} holds the banned point"
    );
    let small = TreeOptions {
        max_nodes: Some(200),
        ..options
    };
    let none = run(&Banned { banned: None }, &small);
    assert!(
        matches!(
            none.outcome,
            Outcome::NoSolution(NoSolutionReason::PerFingerOnly { nodes }) if nodes >= 1
        ),
        "{:?}",
        none.outcome
    );
}

/// Allows no point to any finger (a hand out of reach, or a palm inside the object).
struct Nothing;

impl fcgrasp_search::FeasibilityFilter for Nothing {
    fn allows(&self, _finger: usize, _point: usize) -> bool {
        false
    }
}

/// A filter that allows nothing is an answer, not an error: the empty union spans nothing
/// (the union test once handed the closure test no wrenches at all).
#[test]
fn a_filter_that_allows_nothing_has_no_solution() {
    let (set, table) = frictionless("sphere", 0);
    let problem = TreeProblem {
        set: &set,
        table: &table,
        fingers: 7,
        filter: &Nothing,
        heuristic: &HeuristicKind::Po,
        min_epsilon: None,
    };
    let r = Portfolio::new(Builtin)
        .run(&problem, &PortfolioOptions::default(), 0)
        .unwrap();
    assert!(
        matches!(r.outcome, Outcome::NoSolution(_)),
        "{:?}",
        r.outcome
    );
    let t = TreeSearch::new(Builtin)
        .run(&problem, &TreeOptions::default(), 0)
        .unwrap();
    assert!(
        matches!(t.outcome, Outcome::NoSolution(_)),
        "{:?}",
        t.outcome
    );
}
