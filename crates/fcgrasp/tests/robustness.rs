#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Hostile numbers and bounded fuzzing through the umbrella crate (issue 8):
//!
//! - units: the same object in millimetres and in metres gives the same verdicts and, with
//!   the automatic torque scale, the same plans;
//! - near-degenerate contact sets never give a form-closure verdict whose certificate
//!   fails `verify`;
//! - time limits end the search and are reported (how closely: `cargo xtask bench tail`);
//! - the cargo-fuzz harnesses of `fuzz/src/lib.rs` (included below) as seeded, bounded
//!   property tests, plus every kept crashing input under `fuzz/regressions/`.
//!
//! Randomness is seeded: proptest runs with a deterministic ChaCha generator.

use std::path::Path;
use std::time::Duration;

use fcgrasp::closure::{verify, ClosureOptions};
use fcgrasp::geometry::{Format, LoadOptions, Neighbors, PointSet};
use fcgrasp::lp::{default_backend, AnySolver};
use fcgrasp::search::{HeuristicKind, Neighborhood};
use fcgrasp::wrench::{ContactModel, TorqueScale};
use fcgrasp::{BudgetKind, Checker, Method, ObjectSource, Plan, PlanStatus, Planner};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

#[path = "../../../fuzz/src/lib.rs"]
mod harness;

/// A proptest runner with `cases` cases and a fixed seed.
fn runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    )
}

fn builtin(name: &str) -> PointSet {
    let source: ObjectSource = format!("builtin:{name}").parse().unwrap();
    source.load(&LoadOptions::default(), 0).unwrap().set
}

/// `set` with every coordinate (positions and centre of mass) multiplied by `factor`; the
/// normals and the neighbour graph are unchanged.
fn scaled(set: &PointSet, factor: f64) -> PointSet {
    let c = set.center_of_mass();
    let s = |v: [f64; 3]| [v[0] * factor, v[1] * factor, v[2] * factor];
    let absolute = set
        .positions()
        .iter()
        .map(|r| s([r[0] + c[0], r[1] + c[1], r[2] + c[2]]))
        .collect();
    PointSet::with_center_of_mass(
        absolute,
        set.normals().to_vec(),
        set.neighbors().clone(),
        s(c),
    )
    .unwrap()
}

fn solver() -> AnySolver {
    AnySolver::new(default_backend()).unwrap()
}

/// Grasps of `fingers` distinct points of `n`, from a seeded runner.
fn grasps(n: usize, fingers: usize, count: usize, seed: u64) -> Vec<Vec<usize>> {
    let mut rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes(seed));
    let mut out = Vec::new();
    while out.len() < count {
        let mut g: Vec<usize> = Vec::new();
        while g.len() < fingers {
            let p = (rng.next_u64() % n as u64) as usize;
            if !g.contains(&p) {
                g.push(p);
            }
        }
        out.push(g);
    }
    out
}

fn seed_bytes(seed: u64) -> [u8; 32] {
    let mut b = [0u8; 32];
    b[..8].copy_from_slice(&seed.to_le_bytes());
    b
}

/// Millimetres (x 1000) and metres: the same form-closure verdicts on random grasps, and the
/// same plan (status, grasp, counts) with the same seed.
#[test]
fn millimetres_and_metres_agree() {
    let cases: &[(&str, ContactModel, usize)] = &[
        ("sphere", ContactModel::frictional(0.5, 8).unwrap(), 3),
        ("bulb", ContactModel::frictional(0.3, 6).unwrap(), 3),
        ("airfoil", ContactModel::frictional(0.2, 4).unwrap(), 4),
        ("bulb", ContactModel::Frictionless, 7),
        ("revolved", ContactModel::Frictionless, 7),
    ];
    for (i, &(name, model, fingers)) in cases.iter().enumerate() {
        let metres = builtin(name);
        let millimetres = scaled(&metres, 1000.0);
        let mut a = Checker::new(&metres, model, TorqueScale::Auto, solver()).unwrap();
        let mut b = Checker::new(&millimetres, model, TorqueScale::Auto, solver()).unwrap();
        let ratio = b.table().rho() / a.table().rho();
        assert!(
            (ratio - 1000.0).abs() < 1e-9 * 1000.0,
            "{name}: rho x {ratio}"
        );
        let mut closed = 0;
        for g in grasps(metres.len(), fingers, 150, i as u64) {
            let va = a.verdict(&g).unwrap();
            let vb = b.verdict(&g).unwrap();
            assert_eq!(va.form_closure, vb.form_closure, "{name} {g:?}");
            assert_eq!(va.rank, vb.rank, "{name} {g:?}");
            closed += usize::from(va.form_closure);
        }
        if model != ContactModel::Frictionless {
            assert!(closed > 0, "{name}: some random grasps are form-closure");
        }

        let plan = |set: &PointSet| {
            Planner::new(set.clone())
                .contact_model(model)
                .fingers(Some(fingers))
                .seed(5)
                .max_nodes(Some(200))
                .record_trace(false)
                .plan()
                .unwrap()
        };
        let (pa, pb) = (plan(&metres), plan(&millimetres));
        assert_eq!(pa.status, pb.status, "{name}");
        // The search to the first form-closure grasp is the same at both scales. The epsilon
        // search after it (the default objective) tries candidates in the order of bounds
        // from facet normals, which on a symmetric object's degenerate hulls follow the
        // rounding, so its first-improving step may end at another local optimum
        // (docs/reliability.md); the final grasp is form-closure at both scales.
        let first = |p: &fcgrasp::Plan| p.improvement.as_ref().map(|i| i.path[0].grasp.clone());
        assert_eq!(first(&pa), first(&pb), "{name}");
        if pa.improvement.is_none() {
            assert_eq!(pa.grasp, pb.grasp, "{name}");
        }
        for p in [&pa, &pb] {
            if let Some(g) = &p.grasp {
                let set = if std::ptr::eq(p, &pa) {
                    &metres
                } else {
                    &millimetres
                };
                let mut c = Checker::new(set, model, TorqueScale::Auto, solver()).unwrap();
                assert!(c.verdict(g).unwrap().form_closure, "{name} {g:?}");
            }
        }
        assert_eq!(pa.fc_tests, pb.fc_tests, "{name}");
        assert_eq!(pa.nodes_expanded, pb.nodes_expanded, "{name}");
        if model != ContactModel::Frictionless {
            assert_eq!(pa.status, PlanStatus::FormClosure, "{name}");
        }
    }
}

/// A box of half-sizes 50 x 30 x 20 (a 5 x 5 grid on each face, kept off the edges),
/// every coordinate times `factor`.
fn scaled_box(factor: f64) -> PointSet {
    grid_box(factor, 5, -0.8, 0.4)
}

/// A box of half-sizes 50 x 30 x 20 with a `grid` x `grid` grid on each face, at
/// `lo + step i` of the half-sizes, every coordinate times `factor`.
fn grid_box(factor: f64, grid: usize, lo: f64, step: f64) -> PointSet {
    let half = [50.0, 30.0, 20.0];
    let (mut positions, mut normals) = (Vec::new(), Vec::new());
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..grid {
                for j in 0..grid {
                    let mut p = [0.0; 3];
                    p[axis] = sign * half[axis];
                    p[u] = half[u] * (lo + step * i as f64);
                    p[v] = half[v] * (lo + step * j as f64);
                    let mut n = [0.0; 3];
                    n[axis] = sign;
                    positions.push(p.map(|x| x * factor));
                    normals.push(n);
                }
            }
        }
    }
    let n = positions.len();
    PointSet::new(positions, normals, Neighbors::empty(n).unwrap()).unwrap()
}

/// A box grasped with friction is form-closure at every scale a float holds, with the
/// automatic torque scale: the object's radius is computed without overflow or underflow
/// (it once gave a false `no_solution` at x 1e155 and x 1e-200).
#[test]
fn a_box_is_form_closure_at_any_scale() {
    for factor in [1e-300, 1e-200, 1e-9, 1.0, 1e3, 1e153, 1e155, 1e300] {
        let set = scaled_box(factor);
        let plan = Planner::new(set.clone())
            .contact_model(ContactModel::frictional(0.5, 8).unwrap())
            .seed(3)
            .max_nodes(Some(500))
            .record_trace(false)
            .plan()
            .unwrap();
        assert_eq!(
            plan.status,
            PlanStatus::FormClosure,
            "x {factor}: {:?}",
            plan.reason
        );
        let rho = plan.torque_scale;
        let radius = set.radius();
        assert!(
            (rho / radius - 1.0).abs() < 1e-12 && radius.is_finite() && radius > 0.0,
            "x {factor}: rho {rho}, radius {radius}"
        );
    }
}

/// Settings under which verdicts would depend on rounding are refused as input errors: a
/// torque scale far from the object's radius, a centre of mass far from the points, a
/// friction coefficient whose cone is numerically a half-space.
#[test]
fn ill_conditioned_settings_are_refused() {
    let sphere = builtin("sphere");
    let friction = ContactModel::frictional(0.5, 8).unwrap();
    let radius = sphere.radius();
    let plan = |set: &PointSet, model: ContactModel, scale: TorqueScale| {
        Planner::new(set.clone())
            .contact_model(model)
            .torque_scale(scale)
            .max_nodes(Some(50))
            .plan()
    };
    for rho in [radius * 2e4, radius / 2e4, 1e6 * radius] {
        let e = plan(&sphere, friction, TorqueScale::Fixed(rho)).unwrap_err();
        assert!(e.is_input_error(), "{e}");
        assert!(e.to_string().contains("torque scale"), "{e}");
    }
    for rho in [radius * 5e3, radius / 5e3, 1.0] {
        assert!(
            plan(&sphere, friction, TorqueScale::Fixed(rho)).is_ok(),
            "rho {rho}"
        );
    }
    let far = PointSet::with_center_of_mass(
        sphere.positions().to_vec(),
        sphere.normals().to_vec(),
        sphere.neighbors().clone(),
        [3e5 * radius, 0.0, 0.0],
    )
    .unwrap();
    let e = plan(&far, friction, TorqueScale::Auto).unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("centre of mass"),
        "{e}"
    );
    let near = PointSet::with_center_of_mass(
        sphere.positions().to_vec(),
        sphere.normals().to_vec(),
        sphere.neighbors().clone(),
        [100.0 * radius, 0.0, 0.0],
    )
    .unwrap();
    assert!(plan(&near, friction, TorqueScale::Auto).is_ok());
    for mu in [1e3, 1e154] {
        let e = ContactModel::frictional(mu, 8).unwrap_err();
        assert!(e.to_string().contains("at most 100"), "{e}");
    }
    assert!(plan(
        &sphere,
        ContactModel::frictional(100.0, 8).unwrap(),
        TorqueScale::Auto
    )
    .is_ok());
}

/// One family of near-degenerate contact sets.
#[derive(Debug, Clone, Copy)]
enum Family {
    /// Well-spread points on a sphere (the control: many form-closure verdicts).
    Spread,
    /// All points in the plane z = 0, normals anywhere.
    Coplanar,
    /// Normals within `tilt` of +z.
    NearlyParallel,
    /// Every contact twice (identical position and normal).
    Duplicated,
}

/// Contacts for `family`: `n` unit-sphere directions, scaled by `10^exponent`.
fn contacts(
    family: Family,
    dirs: &[[f64; 3]],
    tilt: f64,
    exponent: i32,
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let unit = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-300);
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let scale = 10f64.powi(exponent);
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for &d in dirs {
        let d = unit(d);
        let (p, n) = match family {
            Family::Spread | Family::Duplicated => (d, d),
            Family::Coplanar => ([d[0], d[1], 0.0], d),
            Family::NearlyParallel => (d, unit([d[0] * tilt, d[1] * tilt, 1.0])),
        };
        positions.push([p[0] * scale, p[1] * scale, p[2] * scale]);
        normals.push(n);
        if matches!(family, Family::Duplicated) {
            positions.push([p[0] * scale, p[1] * scale, p[2] * scale]);
            normals.push(n);
        }
    }
    (positions, normals)
}

/// Near-degenerate sets (coplanar, nearly parallel normals, duplicated contacts, scales
/// 1e-6 to 1e6, frictionless and frictional): a form-closure verdict always verifies.
#[test]
fn near_degenerate_sets_never_give_an_unverified_form_closure() {
    let family = prop_oneof![
        Just(Family::Spread),
        Just(Family::Coplanar),
        Just(Family::NearlyParallel),
        Just(Family::Duplicated),
    ];
    let dir = (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0).prop_map(|(x, y, z)| [x, y, z + 1e-3]);
    let strategy = (
        family,
        proptest::collection::vec(dir, 3..10),
        -12i32..-1,
        -6i32..=6,
        prop_oneof![Just(None), (0.05f64..1.5, 3usize..9).prop_map(Some)],
    );
    let closed = std::cell::Cell::new(0usize);
    runner(1200)
        .run(&strategy, |(family, dirs, tilt_exp, exponent, friction)| {
            let (positions, normals) = contacts(family, &dirs, 10f64.powi(tilt_exp), exponent);
            let n = positions.len();
            let set = PointSet::new(positions, normals, Neighbors::empty(n).unwrap()).unwrap();
            let model = match friction {
                None => ContactModel::Frictionless,
                Some((mu, sides)) => ContactModel::frictional(mu, sides).unwrap(),
            };
            let mut checker = Checker::new(&set, model, TorqueScale::Auto, solver()).unwrap();
            let grasp: Vec<usize> = (0..n).collect();
            let verdict = checker.verdict(&grasp).unwrap();
            if verdict.form_closure {
                closed.set(closed.get() + 1);
                let mut wrenches = Vec::new();
                checker.table().gather(&grasp, &mut wrenches);
                let checked = verify(&wrenches, &verdict, &ClosureOptions::default().tolerances);
                prop_assert!(checked.is_ok(), "{family:?} 1e{exponent}: {checked:?}");
            }
            Ok(())
        })
        .unwrap();
    assert!(
        closed.get() > 50,
        "only {} form-closure verdicts",
        closed.get()
    );
}

/// `n` points of a Fibonacci sphere (normals outward) with a 4-nearest-neighbour graph.
fn fibonacci_sphere(n: usize) -> PointSet {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let positions: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let t = golden * i as f64;
            [r * t.cos(), r * t.sin(), z]
        })
        .collect();
    let graph = fcgrasp::geometry::graph::knn(&positions, 4).unwrap();
    PointSet::new(positions.clone(), positions, graph).unwrap()
}

/// Twelve points whose frictionless wrenches are `+-v_1, ..., +-v_6` for a basis `v_i` of
/// R^6: a minimal positively spanning set, so the union of all points spans while no 7 of
/// them do (no 7-finger form-closure grasp exists). The wrench of a point `p` with normal
/// `n` is `(n, p x n / rho)`; the point `p + n` with normal `-n` gives its negative.
fn minimal_positive_basis() -> PointSet {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    // Six lines in general position (a basis of Plücker coordinates, checked by the
    // union test the portfolio runs first).
    let lines: [([f64; 3], [f64; 3]); 6] = [
        ([0.1, 0.2, 0.3], [1.0, 0.0, 0.0]),
        ([0.3, -0.2, 0.1], [0.0, 1.0, 0.0]),
        ([-0.2, 0.3, -0.1], [0.0, 0.0, 1.0]),
        ([0.4, 0.1, -0.3], [0.6, 0.8, 0.0]),
        ([-0.1, -0.4, 0.2], [0.0, 0.6, 0.8]),
        ([0.2, 0.3, 0.4], [0.8, 0.0, 0.6]),
    ];
    for (p, n) in lines {
        positions.push(p);
        normals.push(n);
        positions.push([p[0] + n[0], p[1] + n[1], p[2] + n[2]]);
        normals.push([-n[0], -n[1], -n[2]]);
    }
    let graph = fcgrasp::geometry::graph::knn(&positions, 3).unwrap();
    PointSet::new(positions, normals, graph).unwrap()
}

const LIMIT: Duration = Duration::from_millis(500);

/// Plans and checks that the time budget ended the run (`budget_exhausted`, `time`): the
/// searches here have no other budget and would otherwise run for minutes, so the status
/// proves the limit is honoured. How closely it is honoured is measured by `cargo xtask
/// bench tail`, never asserted here (the machine running the tests is shared). Returns the
/// plan for count-based checks.
fn check_time_limit(name: &str, planner: Planner) -> Plan {
    let plan = planner
        .threads(Some(1))
        .record_trace(false)
        .time_limit(Some(LIMIT))
        .plan()
        .unwrap();
    assert_eq!(plan.status, PlanStatus::BudgetExhausted, "{name}: {plan:?}");
    assert_eq!(plan.budget, Some(BudgetKind::Time), "{name}");
    plan
}

/// A tree search that needs far longer than its limit (the airfoil at seed 2, the tree
/// alone: 3.49 M nodes in 60 s without an answer, `docs/tree.md`) stops at its limit and
/// says so.
#[test]
fn time_limits_are_honoured() {
    let source: ObjectSource = "builtin:airfoil".parse().unwrap();
    let airfoil = source.load(&LoadOptions::default(), 2).unwrap().set;
    check_time_limit("tree", Planner::new(airfoil).method(Method::Tree).seed(2));
}

/// A set cancellation flag ends every method's search without a time limit, reported as
/// the time budget (only a signal's flag could end an unlimited search).
#[test]
fn a_set_cancellation_flag_ends_the_search() {
    static CANCELLED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);
    let source: ObjectSource = "builtin:airfoil".parse().unwrap();
    let airfoil = source.load(&LoadOptions::default(), 2).unwrap().set;
    for method in [Method::Portfolio, Method::Tree, Method::Local] {
        let plan = Planner::new(airfoil.clone())
            .method(method)
            .seed(2)
            .starts(1000)
            .cancel(Some(&CANCELLED))
            .plan()
            .unwrap();
        assert_eq!(
            plan.status,
            PlanStatus::BudgetExhausted,
            "{method}: {plan:?}"
        );
        assert_eq!(plan.budget, Some(BudgetKind::Time), "{method}");
    }
}

/// A limit too far away to add to the clock is no limit (`Duration::MAX` panicked on
/// `Instant` overflow).
#[test]
fn huge_time_limits_do_not_overflow() {
    for method in [Method::Portfolio, Method::Tree, Method::Local] {
        let plan = Planner::new(builtin("sphere"))
            .contact_model(ContactModel::frictional(0.5, 8).unwrap())
            .method(method)
            .time_limit(Some(Duration::MAX))
            .plan()
            .unwrap();
        assert!(
            matches!(
                plan.status,
                PlanStatus::FormClosure | PlanStatus::LocalMinimum
            ),
            "{method}: {plan:?}"
        );
    }
}

/// Many starts (local method, and per tree node): no start begins after the deadline, and
/// the plan reports the time budget (this overshot to 1.3 s and reported a local minimum
/// before `multi_start` checked the deadline between starts).
#[test]
fn time_limits_are_honoured_with_many_starts() {
    let sphere = fibonacci_sphere(4000);
    // 4 million starts of a graph search on 4000 points take many seconds at any speed
    // (each is at least one closure test): fewer tests than starts prove the later ones
    // were never begun. The starts' results are tallied as they finish, so the count
    // costs no memory.
    let plan = check_time_limit(
        "local, 400000 starts",
        Planner::new(sphere.clone())
            .method(Method::Local)
            .neighborhood(Neighborhood::Graph)
            .starts(4_000_000),
    );
    assert!(plan.fc_tests < 4_000_000, "{} closure tests", plan.fc_tests);
    // The fixture is what it claims: one start per node proves there is no solution, and
    // the proof is the tree's, not the root's union test (the union spans).
    let proof = Planner::new(minimal_positive_basis()).plan().unwrap();
    assert_eq!(proof.status, PlanStatus::NoSolution, "{proof:?}");
    assert!(proof.nodes_expanded >= 1, "{proof:?}");
    // No 7 of these 12 points hold the object, though all 12 do: sampling and restarts
    // never answer, the root's union test spans, and the tree's first node with 200000
    // starts takes seconds. Every member of the portfolio stops at the deadline.
    check_time_limit(
        "portfolio, 200000 starts per node",
        Planner::new(minimal_positive_basis())
            .neighborhood(Neighborhood::Graph)
            .starts(200_000),
    );
    // The tree's first node alone: fewer closure tests than starts prove the later starts
    // were never begun (the portfolio's count also holds its random grasps). 2 million
    // starts take far longer than the limit at any speed; with 200000, a fast moment of
    // this machine ran 210763 closure tests within the 0.5 s limit and failed this check.
    let plan = check_time_limit(
        "tree, 2 million starts per node",
        Planner::new(builtin("patch"))
            .method(Method::Tree)
            .neighborhood(Neighborhood::Graph)
            .starts(2_000_000),
    );
    assert!(plan.fc_tests < 2_000_000, "{} closure tests", plan.fc_tests);
}

/// Tokens the argument harness draws from: every flag, good values and bad ones.
const TOKENS: &[&str] = &[
    "--object",
    "--scale",
    "--neighbors",
    "--friction",
    "--cone-sides",
    "--fingers",
    "--method",
    "--heuristic",
    "--neighborhood",
    "--seed",
    "--starts",
    "--max-iterations",
    "--max-nodes",
    "--time-limit",
    "--torque-scale",
    "--local-optimal",
    "--bogus",
    "tetra",
    "octa",
    "cube",
    "icosa",
    "flat",
    "builtin:sphere",
    "builtin:patch",
    "builtin:teapot",
    "/etc/passwd",
    "knn:1",
    "knn:3",
    "knn:0",
    "faces",
    "auto",
    "tree",
    "local",
    "po",
    "po-pq",
    "graph",
    "cell",
    "true",
    "false",
    "0",
    "1",
    "2",
    "3",
    "4",
    "6",
    "7",
    "8",
    "12",
    "0.5",
    "0.2",
    "-1",
    "-0.5",
    "1e-6",
    "1e6",
    "1e308",
    "1e-320",
    "NaN",
    "inf",
    "-inf",
    "18446744073709551615",
    "99999999999999999999",
    "abc",
    "",
];

/// The argument-to-plan harness on token sequences and on raw bytes: no panics, every
/// invariant of `harness::check_plan` holds, and some inputs do plan.
#[test]
fn plan_args_harness_as_a_property_test() {
    // Half the inputs are free token sequences, half are `--flag value` pairs.
    let free = proptest::collection::vec(proptest::sample::select(TOKENS), 0..14);
    let pairs = proptest::collection::vec(
        (
            proptest::sample::select(&TOKENS[..16]),
            proptest::sample::select(&TOKENS[17..]),
        )
            .prop_map(|(f, v)| vec![f, v]),
        0..6,
    )
    .prop_map(|p| p.concat());
    let tokens = prop_oneof![free, pairs].prop_map(|t| t.join(" "));
    let planned = std::cell::Cell::new(0usize);
    let form_closure = std::cell::Cell::new(0usize);
    runner(400)
        .run(&tokens, |text| {
            if let harness::Outcome::Plan(p) = harness::plan_args(text.as_bytes()) {
                planned.set(planned.get() + 1);
                form_closure
                    .set(form_closure.get() + usize::from(p.status == PlanStatus::FormClosure));
            }
            Ok(())
        })
        .unwrap();
    assert!(planned.get() > 20, "only {} inputs planned", planned.get());
    assert!(form_closure.get() > 0, "no input reached form closure");
    runner(300)
        .run(&proptest::collection::vec(any::<u8>(), 0..64), |bytes| {
            harness::plan_args(&bytes);
            Ok(())
        })
        .unwrap();
}

/// Specific argument lines with the outcome they must get.
#[test]
fn plan_args_known_lines() {
    #[derive(Debug, PartialEq)]
    enum Want {
        Rejected,
        InputError(&'static str),
        Status(PlanStatus),
    }
    fn check(line: &str, want: Want) {
        let got = harness::plan_args(line.as_bytes());
        match (&got, &want) {
            (harness::Outcome::Rejected(_), Want::Rejected) => {}
            (harness::Outcome::Error(e), Want::InputError(needle)) => {
                assert!(e.to_string().contains(needle), "{line}: {e}");
            }
            (harness::Outcome::Plan(p), Want::Status(s)) => assert_eq!(p.status, *s, "{line}"),
            _ => panic!("{line}: got {got:?}, want {want:?}"),
        }
    }
    check("", Want::Status(PlanStatus::NoSolution));
    check(
        "--friction 0.5 --object icosa",
        Want::Status(PlanStatus::FormClosure),
    );
    check(
        "--friction 0.5 --scale 1e-6",
        Want::Status(PlanStatus::FormClosure),
    );
    check(
        "--friction 0.5 --scale 1e6",
        Want::Status(PlanStatus::FormClosure),
    );
    check("--fingers 6", Want::Status(PlanStatus::NoSolution));
    check("--friction 0", Want::InputError("friction"));
    check("--friction NaN", Want::InputError("friction"));
    check("--friction 0.5 --cone-sides 2", Want::InputError("sides"));
    check("--fingers 0", Want::InputError("at least one finger"));
    check(
        "--object tetra --friction 0.5 --fingers 5",
        Want::InputError("4 points"),
    );
    check("--object builtin:teapot", Want::InputError("teapot"));
    check("--scale NaN", Want::InputError("non-finite"));
    check("--neighbors knn:0", Want::Rejected);
    check("--torque-scale 0", Want::InputError("torque"));
    check("--starts 0", Want::InputError("start"));
    check("--time-limit -1", Want::Rejected);
    check("--seed abc", Want::Rejected);
    check("--object /etc/passwd", Want::Rejected);
    check("--friction", Want::Rejected);
    check("--bogus 1", Want::Rejected);
}

fn geometry_data() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../geometry/tests/data")
}

/// The formats the reader harness tries on every input: sniffing, then each one.
const FORMATS: [Option<Format>; 7] = [
    None,
    Some(Format::Ply),
    Some(Format::Obj),
    Some(Format::Stl),
    Some(Format::Off),
    Some(Format::Text),
    Some(Format::Pcd),
];

/// Valid reader inputs to mutate: the committed files, a builtin object's PLY, a binary
/// little-endian PLY and a binary STL triangle, and a PCD triangle in its three layouts.
fn reader_seeds() -> Vec<Vec<u8>> {
    let mut seeds: Vec<Vec<u8>> = [
        "cube.ply",
        "cube.obj",
        "cube.off",
        "cube_ascii.stl",
        "points.txt",
    ]
    .iter()
    .map(|n| std::fs::read(geometry_data().join(n)).unwrap())
    .collect();
    let g = fcgrasp::geometry::generators::by_name("patch", 0).unwrap();
    let mut ply = Vec::new();
    fcgrasp::geometry::write_ply_to(&mut ply, &g.set, &g.faces).unwrap();
    seeds.push(ply);
    let triangle = [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n\
end_header\n"
        .to_vec();
    for v in triangle {
        v.iter().for_each(|x| ply.extend(x.to_le_bytes()));
    }
    ply.push(3);
    [0i32, 1, 2]
        .iter()
        .for_each(|i| ply.extend(i.to_le_bytes()));
    seeds.push(ply);
    let mut stl = vec![0u8; 80];
    stl.extend(1u32.to_le_bytes());
    stl.extend([0u8; 12]);
    for v in triangle {
        v.iter().for_each(|x| stl.extend(x.to_le_bytes()));
    }
    stl.extend([0u8; 2]);
    seeds.push(stl);
    // PCD: ascii, binary, and binary_compressed (one literal LZF run).
    let header = |data: &str| {
        format!(
            "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\n\
             SIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\n\
             VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA {data}\n"
        )
        .into_bytes()
    };
    let rows = [
        [0f32, 0.0, 0.0, 0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    ];
    let mut ascii = header("ascii");
    for r in rows {
        ascii.extend(format!("{} {} {} {} {} {}\n", r[0], r[1], r[2], r[3], r[4], r[5]).bytes());
    }
    seeds.push(ascii);
    let mut binary = header("binary");
    rows.iter()
        .flatten()
        .for_each(|v| binary.extend(v.to_le_bytes()));
    seeds.push(binary);
    let mut raw = Vec::new();
    for f in 0..6 {
        rows.iter().for_each(|r| raw.extend(r[f].to_le_bytes()));
    }
    let mut compressed = header("binary_compressed");
    let mut packed = Vec::new();
    for chunk in raw.chunks(32) {
        packed.push((chunk.len() - 1) as u8);
        packed.extend_from_slice(chunk);
    }
    compressed.extend((packed.len() as u32).to_le_bytes());
    compressed.extend((raw.len() as u32).to_le_bytes());
    compressed.extend(packed);
    seeds.push(compressed);
    seeds
}

/// Every seed reads (sniffed), so the mutations start from valid files.
#[test]
fn reader_seeds_are_valid() {
    for (i, s) in reader_seeds().iter().enumerate() {
        assert!(
            fcgrasp::geometry::io::read_mesh_bytes(s, None, Path::new("seed")).is_ok(),
            "seed {i}"
        );
    }
}

/// The reader harness on mutated copies of the seeds, for each format and sniffing.
#[test]
fn read_harness_as_a_property_test() {
    let seeds = reader_seeds();
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..8),
        any::<prop::sample::Index>(),
        any::<bool>(),
    );
    runner(400)
        .run(&strategy, |(which, edits, cut, truncate)| {
            let mut bytes = seeds[which].clone();
            for (at, b) in edits {
                let i = at.index(bytes.len());
                bytes[i] = b;
            }
            if truncate {
                bytes.truncate(cut.index(bytes.len() + 1));
            }
            for f in FORMATS {
                harness::read(&bytes, f);
            }
            Ok(())
        })
        .unwrap();
}

/// The reader harness on random bytes, for each format and sniffing.
#[test]
fn read_harness_on_random_bytes() {
    runner(2000)
        .run(&proptest::collection::vec(any::<u8>(), 0..300), |bytes| {
            for f in FORMATS {
                harness::read(&bytes, f);
            }
            Ok(())
        })
        .unwrap();
}

/// Every input a fuzzing run found crashing, kept under `fuzz/regressions/TARGET/`, and the
/// seed corpus under `fuzz/seeds/TARGET/`, replayed through its harness.
#[test]
fn fuzz_regressions_and_seeds_replay() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut replayed = 0;
    for kind in ["regressions", "seeds"] {
        let Ok(targets) = std::fs::read_dir(root.join(kind)) else {
            continue;
        };
        for target in targets {
            let target = target.unwrap().path();
            let name = target.file_name().unwrap().to_string_lossy().into_owned();
            for file in std::fs::read_dir(&target).unwrap() {
                let bytes = std::fs::read(file.unwrap().path()).unwrap();
                match name.as_str() {
                    "plan_args" => drop(harness::plan_args(&bytes)),
                    "read_sniff" => harness::read(&bytes, None),
                    "read_ply" => harness::read(&bytes, Some(Format::Ply)),
                    "read_obj" => harness::read(&bytes, Some(Format::Obj)),
                    "read_stl" => harness::read(&bytes, Some(Format::Stl)),
                    "read_off" => harness::read(&bytes, Some(Format::Off)),
                    "read_text" => harness::read(&bytes, Some(Format::Text)),
                    other => panic!("unknown fuzz target directory {other}"),
                }
                replayed += 1;
            }
        }
    }
    assert!(replayed > 0, "the seed corpus is committed");
}

/// The OFF inputs fuzzing found crashing (a face vertex count of usize::MAX overflowed
/// `k + 1` in `crates/geometry/src/io/off.rs`) now give a typed error, not a panic.
#[test]
fn fuzzed_off_overflow_is_an_error() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions/read_off");
    let mut n = 0;
    for file in std::fs::read_dir(root).unwrap() {
        let path = file.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        assert!(
            fcgrasp::geometry::io::read_mesh_bytes(&bytes, Some(Format::Off), &path).is_err(),
            "{}",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 1);
}

/// Exact ties do not depend on scale (hostile-input case 15): the box's faces give many
/// grasps of equal index, and at x 1e-9, x 0.37, x 7.3 and x 1e3 they differ from x 1 only
/// in rounding. The searches compare indices on a grid (`TIE_GRID`), and the closure
/// test's degenerate choices (tied barycentric coordinates, pivots, the sign of a
/// direction orthogonal to a rank-deficient set) are broken by index, so every method
/// gives the same plan: status, grasp, iterations, nodes, and (outside the tree's union
/// test, whose LP rounds may differ) closure tests.
#[test]
fn ties_are_broken_the_same_at_every_scale() {
    let frictional = ContactModel::frictional(0.5, 8).unwrap();
    let cases: &[(&str, ContactModel, Method, HeuristicKind, usize)] = &[
        (
            "portfolio",
            ContactModel::Frictionless,
            Method::Portfolio,
            HeuristicKind::Po,
            16,
        ),
        (
            "portfolio mu",
            frictional,
            Method::Portfolio,
            HeuristicKind::Po,
            16,
        ),
        (
            "local",
            ContactModel::Frictionless,
            Method::Local,
            HeuristicKind::Po,
            16,
        ),
        (
            "local po-pq",
            ContactModel::Frictionless,
            Method::Local,
            HeuristicKind::PoMinusPq,
            16,
        ),
        ("local mu", frictional, Method::Local, HeuristicKind::Po, 0),
        (
            "tree",
            ContactModel::Frictionless,
            Method::Tree,
            HeuristicKind::Po,
            16,
        ),
    ];
    for &(name, model, method, heuristic, probes) in cases {
        let plan = |factor: f64| {
            Planner::new(scaled_box(factor))
                .contact_model(model)
                .method(method)
                .heuristic(heuristic)
                .probes(probes)
                .seed(0)
                .max_nodes(Some(400))
                .record_trace(false)
                .plan()
                .unwrap()
        };
        let reference = plan(1.0);
        for factor in [1e-9, 0.37, 7.3, 1e3] {
            let p = plan(factor);
            assert_eq!(p.status, reference.status, "{name} x {factor}");
            assert_eq!(p.grasp, reference.grasp, "{name} x {factor}");
            assert_eq!(p.iterations, reference.iterations, "{name} x {factor}");
            assert_eq!(
                p.nodes_expanded, reference.nodes_expanded,
                "{name} x {factor}"
            );
            if method != Method::Tree {
                assert_eq!(p.fc_tests, reference.fc_tests, "{name} x {factor}");
            }
        }
    }
    // The tree alone to the end on a 3 x 3 grid per face (about 49 000 nodes): its
    // children follow the separating hyperplanes of rank-deficient local minima, whose
    // choice among null directions once followed the rounding.
    let tree = |factor: f64| {
        Planner::new(grid_box(factor, 3, -0.6, 0.6))
            .contact_model(ContactModel::Frictionless)
            .method(Method::Tree)
            .seed(0)
            .max_nodes(Some(200_000))
            .record_trace(false)
            .plan()
            .unwrap()
    };
    let reference = tree(1.0);
    assert_eq!(reference.status, PlanStatus::FormClosure);
    for factor in [1e-9, 0.37, 7.3] {
        let p = tree(factor);
        assert_eq!(p.grasp, reference.grasp, "tree x {factor}");
        assert_eq!(
            p.nodes_expanded, reference.nodes_expanded,
            "tree x {factor}"
        );
        assert_eq!(p.iterations, reference.iterations, "tree x {factor}");
    }
}
