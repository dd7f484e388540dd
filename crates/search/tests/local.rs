#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Behaviour of the local search on test objects.

mod common;

use fcgrasp_closure::{verify, ClosureOptions};
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_search::bound::pq_bound;
use fcgrasp_search::*;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use proptest::prelude::*;

fn frictionless() -> ContactModel {
    ContactModel::Frictionless
}

fn frictional() -> ContactModel {
    ContactModel::frictional(0.5, 8).unwrap()
}

/// Runs one search and checks the invariants every result must satisfy.
fn check_run(
    set: &fcgrasp_geometry::PointSet,
    model: ContactModel,
    fingers: usize,
    heuristic: HeuristicKind,
    options: SearchOptions,
    seed: u64,
) -> SearchResult {
    let table = WrenchTable::new(set, model, TorqueScale::Auto).unwrap();
    let allowed = AllowedSets::all(set.len(), fingers);
    let problem = Problem {
        set,
        table: &table,
        allowed: &allowed,
        filter: &NoFilter,
    };
    let mut search = LocalSearch::new(Builtin, options.closure);
    let r = search.run(&problem, &heuristic, &options, seed).unwrap();
    // The index strictly decreases along the trace, and the trace is consistent.
    assert_eq!(r.trace.len(), r.iterations + 1);
    for w in r.trace.windows(2) {
        assert!(
            w[1].index < w[0].index,
            "index did not decrease: {} then {}",
            w[0].index,
            w[1].index
        );
        let m = w[1].moved.unwrap();
        assert_eq!(w[0].grasp[m.finger], m.from);
        assert_eq!(w[1].grasp[m.finger], m.to);
        if options.neighborhood == Neighborhood::Graph {
            assert!(set.neighbors().of(m.from).contains(&(m.to as u32)));
        }
    }
    let last = r.trace.last().unwrap();
    assert_eq!(last.grasp, r.grasp);
    // Distinct points.
    let mut g = r.grasp.clone();
    g.sort_unstable();
    g.dedup();
    assert_eq!(g.len(), fingers);
    // The verdict verifies.
    let mut w = Vec::new();
    table.gather(&r.grasp, &mut w);
    verify(&w, &r.verdict, &options.closure.tolerances).unwrap();
    match r.status {
        Status::FormClosure => assert!(r.verdict.form_closure),
        Status::LocalMinimum | Status::IterationLimit | Status::TimeLimit => {
            assert!(!r.verdict.form_closure)
        }
    }
    r
}

#[test]
fn ellipsoid_frictionless_both_neighbourhoods_and_heuristics() {
    let set = common::ellipsoid(24, 12, [1.0, 0.7, 0.5], 0.02, 1);
    for neighborhood in [Neighborhood::Graph, Neighborhood::Cell] {
        for heuristic in [HeuristicKind::Po, HeuristicKind::PoMinusPq] {
            let options = SearchOptions {
                neighborhood,
                ..SearchOptions::default()
            };
            let mut fc = 0;
            for seed in 0..4 {
                let r = check_run(&set, frictionless(), 7, heuristic, options, seed);
                fc += (r.status == Status::FormClosure) as usize;
            }
            assert!(
                fc > 0,
                "{neighborhood:?} {heuristic:?}: no start reached form-closure"
            );
        }
    }
}

#[test]
fn ellipsoid_frictional_three_fingers() {
    let set = common::ellipsoid(20, 10, [1.0, 0.8, 0.6], 0.0, 2);
    for seed in 0..4 {
        check_run(
            &set,
            frictional(),
            3,
            HeuristicKind::Po,
            SearchOptions::default(),
            seed,
        );
    }
}

#[test]
fn local_optimal_mode_never_leaves_form_closure() {
    let set = common::ellipsoid(20, 10, [1.0, 0.8, 0.6], 0.0, 3);
    for heuristic in [HeuristicKind::Po, HeuristicKind::PoMinusPq] {
        let options = SearchOptions {
            local_optimal: true,
            neighborhood: Neighborhood::Graph,
            ..SearchOptions::default()
        };
        let r = check_run(
            &set,
            ContactModel::frictional(0.3, 6).unwrap(),
            5,
            heuristic,
            options,
            7,
        );
        let first = r.trace.iter().position(|s| s.form_closure);
        let first = first.unwrap_or_else(|| panic!("{heuristic:?}: never reached form-closure"));
        assert!(
            r.trace.len() > first + 1,
            "{heuristic:?}: local-optimal mode stopped at the first form-closure grasp"
        );
        assert!(
            r.trace[first..].iter().all(|s| s.form_closure),
            "{heuristic:?}: left form-closure"
        );
        assert_eq!(r.status, Status::FormClosure);
    }
}

#[test]
fn same_seed_same_trace_for_any_thread_count() {
    // 3200 points x 4 fingers: cell steps are above PAR_MIN_WORK, so rayon really splits them.
    let set = common::ellipsoid(80, 40, [1.0, 0.7, 0.5], 0.02, 4);
    let table = WrenchTable::new(&set, frictional(), TorqueScale::Auto).unwrap();
    let allowed = AllowedSets::all(set.len(), 4);
    let problem = Problem {
        set: &set,
        table: &table,
        allowed: &allowed,
        filter: &NoFilter,
    };
    for (heuristic, neighborhood) in [
        (HeuristicKind::Po, Neighborhood::Cell),
        (HeuristicKind::PoMinusPq, Neighborhood::Graph),
        (HeuristicKind::PoMinusPq, Neighborhood::Cell),
    ] {
        let run = |threads: usize, par: Par| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let options = SearchOptions {
                    par,
                    neighborhood,
                    ..SearchOptions::default()
                };
                let mut s = LocalSearch::new(Builtin, ClosureOptions::default());
                s.run(&problem, &heuristic, &options, 11).unwrap()
            })
        };
        let one = run(1, Par::Seq);
        assert_eq!(one, run(1, Par::Rayon));
        assert_eq!(one, run(4, Par::Rayon));
        let ms = |threads: usize, par: Par| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let options = SearchOptions {
                    par,
                    neighborhood,
                    ..SearchOptions::default()
                };
                multi_start(&Builtin, &problem, &heuristic, &options, 5, 6).unwrap()
            })
        };
        let a = ms(1, Par::Seq);
        assert_eq!(a, ms(4, Par::Rayon));
    }
}

/// A heuristic that hides the optional shortcuts of the one it wraps (the squared `cell`
/// scan, branch and bound), so a search with it evaluates every candidate plainly.
struct Plain(HeuristicKind);

impl Heuristic for Plain {
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn needs_closure_test(&self) -> bool {
        self.0.needs_closure_test()
    }
    fn index(&self, po: f64, summary: Option<&fcgrasp_closure::Summary>) -> f64 {
        self.0.index(po, summary)
    }
}

fn check_resolve(hood: Neighborhood, heuristic: HeuristicKind, expected: Neighborhood) {
    assert_eq!(hood.resolve(&heuristic), expected, "{hood:?} {heuristic:?}");
}

#[test]
fn auto_neighbourhood_is_cell_for_po_and_graph_for_po_pq() {
    use HeuristicKind::{Po, PoMinusPq};
    use Neighborhood::{Auto, Cell, Graph};
    assert_eq!(Neighborhood::default(), Auto);
    check_resolve(Auto, Po, Cell);
    check_resolve(Auto, PoMinusPq, Graph);
    check_resolve(Cell, PoMinusPq, Cell);
    check_resolve(Graph, Po, Graph);
    for h in [Graph, Cell, Auto] {
        assert_eq!(h.name().parse::<Neighborhood>().unwrap(), h);
    }
}

#[test]
fn shortcuts_give_the_same_search_as_plain_evaluation() {
    // The squared cell scan (||PO||) and branch and bound (||PO|| - ||PQ||) must not change
    // a single step: same trace, status and grasp; branch and bound runs fewer tests.
    let model = ContactModel::frictional(0.4, 6).unwrap();
    let mut saved = 0;
    for seed in 0..3 {
        let set = common::ellipsoid(14, 8, [1.0, 0.8, 0.6], 0.05, 20 + seed);
        let table = WrenchTable::new(&set, model, TorqueScale::Auto).unwrap();
        let allowed = AllowedSets::all(set.len(), 4);
        let problem = Problem {
            set: &set,
            table: &table,
            allowed: &allowed,
            filter: &NoFilter,
        };
        for heuristic in [HeuristicKind::Po, HeuristicKind::PoMinusPq] {
            for neighborhood in [Neighborhood::Graph, Neighborhood::Cell] {
                for local_optimal in [false, true] {
                    let options = SearchOptions {
                        neighborhood,
                        local_optimal,
                        ..SearchOptions::default()
                    };
                    let mut s = LocalSearch::new(Builtin, options.closure);
                    let fast = s.run(&problem, &heuristic, &options, seed).unwrap();
                    let plain = s.run(&problem, &Plain(heuristic), &options, seed).unwrap();
                    let what = format!("{heuristic:?} {neighborhood:?} {local_optimal} {seed}");
                    assert_eq!(fast.trace, plain.trace, "{what}");
                    assert_eq!(fast.status, plain.status, "{what}");
                    assert_eq!(fast.grasp, plain.grasp, "{what}");
                    assert!(fast.fc_tests <= plain.fc_tests, "{what}");
                    saved += plain.fc_tests - fast.fc_tests;
                }
            }
        }
    }
    assert!(saved > 0, "branch and bound never skipped a closure test");
}

#[test]
fn no_feasible_initial_grasp_is_a_clear_error() {
    let set = common::random_cloud(10, 1);
    let table = WrenchTable::new(&set, frictional(), TorqueScale::Auto).unwrap();
    // Two fingers confined to the same single point.
    let one = std::sync::Arc::new(PointMask::from_points(10, [3]));
    let allowed = AllowedSets::per_finger(vec![one.clone(), one]);
    let problem = Problem {
        set: &set,
        table: &table,
        allowed: &allowed,
        filter: &NoFilter,
    };
    let e = initial_grasp(&problem, 10, 0).unwrap_err();
    assert!(matches!(e, SearchError::NoFeasibleGrasp { .. }), "{e}");
    // The matching fallback finds the only assignment random draws are unlikely to hit.
    let a = std::sync::Arc::new(PointMask::from_points(10, [1, 2]));
    let b = std::sync::Arc::new(PointMask::from_points(10, [2]));
    let allowed = AllowedSets::per_finger(vec![a, b]);
    let problem = Problem {
        set: &set,
        table: &table,
        allowed: &allowed,
        filter: &NoFilter,
    };
    assert_eq!(initial_grasp(&problem, 0, 0).unwrap(), vec![1, 2]);
}

/// A seeded random per-finger filter.
#[derive(Debug)]
struct MaskFilter {
    allowed: Vec<Vec<bool>>,
}

impl FeasibilityFilter for MaskFilter {
    fn allows(&self, finger: usize, point: usize) -> bool {
        self.allowed[finger][point]
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn po_minus_pq_lower_bound_never_exceeds_the_index(
        n in 8usize..30,
        fingers in 3usize..7,
        seed in 0u64..1000,
        frictionless in any::<bool>(),
    ) {
        use rand::seq::index::sample;
        use rand::{Rng, SeedableRng};
        let set = common::random_cloud(n, seed);
        let model = if frictionless {
            ContactModel::Frictionless
        } else {
            ContactModel::frictional(0.4, 5).unwrap()
        };
        let table = WrenchTable::new(&set, model, TorqueScale::Auto).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let grasp = sample(&mut rng, n, fingers.min(n)).into_vec();
        let mut w = Vec::new();
        table.gather(&grasp, &mut w);
        let k = w.len() as f64;
        let mut centroid = [0.0; 6];
        for x in &w {
            for i in 0..6 {
                centroid[i] += x[i] / k;
            }
        }
        let po = centroid.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut tester = fcgrasp_closure::ClosureTester::new(Builtin);
        let summary = tester.summary(&w).unwrap();
        let index = PoMinusPq.index(po, Some(&summary));
        let own = tester.facet_normal();
        // Any unit directions are valid hints: random ones and the grasp's separating normal.
        let mut dirs: Vec<[f64; 6]> = (0..3)
            .map(|_| {
                let v: [f64; 6] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                v.map(|x| x / n)
            })
            .collect();
        dirs.push(tester.test(&w).unwrap().separating_hyperplane);
        let plain = PoMinusPq.lower_bound(po, pq_bound(po, &centroid, &w, &[])).unwrap();
        let bound = PoMinusPq.lower_bound(po, pq_bound(po, &centroid, &w, &dirs)).unwrap();
        prop_assert!(Po.lower_bound(po, 0.0).is_none());
        prop_assert!(bound >= plain - 1e-12, "directions made the bound weaker");
        // The LP's own facet makes the bound tight (the ray leaves through it).
        if let (Some(e), Some(_)) = (own, summary.pq) {
            let u = centroid.map(|v| -v / po);
            if e.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>() > 1e-3 {
                let tight = PoMinusPq.lower_bound(po, pq_bound(po, &centroid, &w, &[e])).unwrap();
                prop_assert!(tight <= index, "bound {tight} above index {index}");
                prop_assert!(tight >= index - 1e-7 * (1.0 + index.abs()), "{tight} far below {index}");
            }
        }
        prop_assert!(bound <= index, "bound {bound} above index {index}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn search_respects_filter_cells_and_occupancy(
        n in 8usize..40,
        fingers in 3usize..6,
        seed in 0u64..1000,
        density in 0.3f64..1.0,
        cell in any::<bool>(),
        po_pq in any::<bool>(),
    ) {
        use rand::{Rng, SeedableRng};
        let set = common::random_cloud(n, seed);
        let table = WrenchTable::new(&set, ContactModel::frictional(0.4, 4).unwrap(), TorqueScale::Auto).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0xABCD);
        let filter = MaskFilter {
            allowed: (0..fingers).map(|_| (0..n).map(|_| rng.random_bool(density)).collect()).collect(),
        };
        let masks = (0..fingers)
            .map(|_| std::sync::Arc::new(PointMask::from_points(n, (0..n).filter(|_| rng.random_bool(0.8)))))
            .collect();
        let allowed = AllowedSets::per_finger(masks);
        let problem = Problem { set: &set, table: &table, allowed: &allowed, filter: &filter };
        let options = SearchOptions {
            neighborhood: if cell { Neighborhood::Cell } else { Neighborhood::Graph },
            ..SearchOptions::default()
        };
        let heuristic = if po_pq { HeuristicKind::PoMinusPq } else { HeuristicKind::Po };
        let mut s = LocalSearch::new(Builtin, options.closure);
        match s.run(&problem, &heuristic, &options, seed) {
            Err(SearchError::NoFeasibleGrasp { .. }) => {}
            Err(e) => panic!("{e}"),
            Ok(r) => {
                for step in &r.trace {
                    check_grasp(&problem, &step.grasp).unwrap();
                    if let Some(m) = step.moved {
                        // The point moved onto was free before the move.
                        let before: Vec<usize> = step.grasp.iter().enumerate()
                            .map(|(f, &p)| if f == m.finger { m.from } else { p }).collect();
                        prop_assert!(!before.contains(&m.to));
                    }
                }
            }
        }
    }
}

#[test]
fn probes_answer_at_once_or_start_from_the_best_probe() {
    let set = common::ellipsoid(24, 12, [1.0, 0.7, 0.5], 0.02, 1);
    // Three frictional fingers: random grasps are sometimes form-closure, so both branches run.
    let table = WrenchTable::new(&set, frictional(), TorqueScale::Auto).unwrap();
    let allowed = AllowedSets::all(set.len(), 3);
    let problem = Problem {
        set: &set,
        table: &table,
        allowed: &allowed,
        filter: &NoFilter,
    };
    let plain = SearchOptions::default();
    let mut started_from_a_probe = 0;
    let mut search = LocalSearch::new(Builtin, plain.closure);
    let mut tester = fcgrasp_closure::ClosureTester::new(Builtin);
    let mut answered_by_a_probe = 0;
    for seed in 0..12 {
        // probes 1 is the single start.
        let one = SearchOptions { probes: 1, ..plain };
        assert_eq!(
            search
                .run(&problem, &HeuristicKind::Po, &one, seed)
                .unwrap(),
            search
                .run(&problem, &HeuristicKind::Po, &plain, seed)
                .unwrap()
        );
        let probes = 3;
        let options = SearchOptions { probes, ..plain };
        let r = search
            .run(&problem, &HeuristicKind::Po, &options, seed)
            .unwrap();
        // The same seed gives the same answer.
        assert_eq!(
            r,
            search
                .run(&problem, &HeuristicKind::Po, &options, seed)
                .unwrap()
        );
        let start = &r.trace[0];
        let start_fc = tester
            .summary_grasp(&table, &start.grasp)
            .unwrap()
            .form_closure;
        if start_fc {
            answered_by_a_probe += 1;
            assert_eq!(r.iterations, 0);
            assert_eq!(r.status, Status::FormClosure);
            assert!(r.fc_tests <= probes + 1);
        } else {
            // No probe was form-closure, and the search started from the smallest
            // index among them: at most the single start's.
            let single = search
                .run(&problem, &HeuristicKind::Po, &plain, seed)
                .unwrap();
            assert!(start.index <= single.trace[0].index);
            assert_eq!(r.fc_tests, probes + r.iterations + 1);
            started_from_a_probe += 1;
        }
    }
    assert!(answered_by_a_probe > 0, "no probe found form-closure");
    assert!(
        started_from_a_probe > 0,
        "every seed had a form-closure probe"
    );
}
