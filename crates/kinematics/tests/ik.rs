#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Forward and inverse kinematics: round trips, unreachable points, closed form against
//! numeric, workspaces.

use fcgrasp_geometry::math::{self, Vec3};
use fcgrasp_kinematics::workspace::{write_csv, write_ply};
use fcgrasp_kinematics::yaskawa;
use fcgrasp_kinematics::{
    Finger, Hand, IkMethod, IkOptions, JointSpec, JointSpecKind, KinematicsErrorKind, Limits, Pose,
    Sampling,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x6b696e),
        failure_persistence: None,
        ..Config::default()
    }
}

fn numeric() -> IkOptions {
    IkOptions {
        method: IkMethod::Numeric,
        ..IkOptions::default()
    }
}

fn yaskawa_finger(f: usize) -> Finger {
    Hand::yaskawa().fingers()[f].clone()
}

fn revolute(name: &str, origin: Vec3, axis: Vec3, lo: f64, hi: f64) -> JointSpec {
    JointSpec {
        name: name.into(),
        origin: Pose::from_translation(origin),
        kind: JointSpecKind::Revolute {
            axis,
            limits: Limits::new(lo, hi).unwrap(),
        },
    }
}

/// An Allegro-like redundant finger: abduction then three flexion joints (4 DOF).
fn redundant_finger() -> Finger {
    Finger::new(
        "redundant",
        Pose::from_xyz_rpy([0.0, 0.04, 0.0], [-0.087, 0.0, 0.0]),
        vec![
            revolute("j0", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], -0.47, 0.47),
            revolute("j1", [0.0, 0.0, 0.0164], [0.0, 1.0, 0.0], -0.196, 1.61),
            revolute("j2", [0.0, 0.0, 0.054], [0.0, 1.0, 0.0], -0.174, 1.709),
            revolute("j3", [0.0, 0.0, 0.0384], [0.0, 1.0, 0.0], -0.227, 1.618),
            JointSpec {
                name: "tip".into(),
                origin: Pose::from_translation([0.0, 0.0, 0.0267]),
                kind: JointSpecKind::Fixed,
            },
        ],
        [0.0, 0.0, 0.0],
        None,
    )
    .unwrap()
}

/// A finger whose distal joint follows the middle one (`q3 = 0.8 q2 + 0.1`), with an
/// off-axis fixed joint in between.
fn mimic_finger() -> Finger {
    Finger::new(
        "mimic",
        Pose::IDENTITY,
        vec![
            revolute("spread", [0.0, 0.0, 0.01], [1.0, 0.0, 0.0], -0.5, 0.5),
            revolute("flex", [0.0, 0.0, 0.02], [0.0, 1.0, 0.0], -0.3, 1.5),
            JointSpec {
                name: "bracket".into(),
                origin: Pose::from_xyz_rpy([0.002, 0.0, 0.04], [0.0, 0.1, 0.0]),
                kind: JointSpecKind::Fixed,
            },
            JointSpec {
                name: "distal".into(),
                origin: Pose::IDENTITY,
                kind: JointSpecKind::Mimic {
                    axis: [0.0, 1.0, 0.0],
                    limits: Limits::new(-0.2, 1.2).unwrap(),
                    joint: "flex".into(),
                    multiplier: 0.8,
                    offset: 0.1,
                },
            },
        ],
        [0.0, 0.0, 0.03],
        None,
    )
    .unwrap()
}

fn config_in_limits(finger: &Finger, u: &[f64]) -> Vec<f64> {
    finger
        .limits()
        .iter()
        .zip(u)
        .map(|(l, &t)| l.lower() + t * (l.upper() - l.lower()))
        .collect()
}

/// Every solution is within limits and on the target; returns the largest angle error of
/// the solution nearest `q`.
fn check_solutions(finger: &Finger, target: Vec3, solutions: &[Vec<f64>], q: &[f64]) -> f64 {
    let tol = finger.ik_tolerance(&IkOptions::default());
    for s in solutions {
        assert!(finger.within_limits(s), "{s:?} outside the limits");
        let tip = finger.fingertip(s).unwrap();
        let err = math::norm(math::sub(tip, target));
        assert!(err <= tol, "residual {err} > {tol} for {s:?}");
    }
    solutions
        .iter()
        .map(|s| {
            s.iter()
                .zip(q)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
        })
        .fold(f64::INFINITY, f64::min)
}

/// The distance of a palm-frame point from finger `f`'s abduction axis.
fn off_axis(finger: &Finger, target: Vec3) -> f64 {
    let local = finger.base().inverse().apply(target);
    local[0].hypot(local[1])
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn analytic_round_trip(u in proptest::collection::vec(0.0..=1.0f64, 3), f in 0usize..5) {
        let finger = yaskawa_finger(f);
        let q = config_in_limits(&finger, &u);
        let target = finger.fingertip(&q).unwrap();
        let solutions = finger.ik_analytic(target, &IkOptions::default()).unwrap();
        prop_assert!(!solutions.is_empty());
        let nearest = check_solutions(&finger, target, &solutions, &q);
        if off_axis(&finger, target) > 1e-6 {
            prop_assert!(nearest < 1e-6, "no solution near {q:?}: {solutions:?}");
        }
    }
}

proptest! {
    #![proptest_config(config(48))]

    #[test]
    fn numeric_round_trip(u in proptest::collection::vec(0.02..=0.98f64, 4), which in 0usize..3) {
        let finger = match which {
            0 => yaskawa_finger(1),
            1 => redundant_finger(),
            _ => mimic_finger(),
        };
        let q = config_in_limits(&finger, &u[..finger.dof()]);
        let target = finger.fingertip(&q).unwrap();
        let solutions = finger.ik_numeric(target, &numeric());
        prop_assert!(!solutions.is_empty(), "numeric IK missed {q:?}");
        check_solutions(&finger, target, &solutions, &q);
        // The nearest-rest answer is one of them.
        let best = finger.ik_nearest_rest(target, &numeric()).unwrap();
        prop_assert!(solutions.contains(&best));
    }

    #[test]
    fn beyond_reach_is_unreachable(dir in proptest::array::uniform3(-1.0..1.0f64), extra in 1.001..3.0f64, which in 0usize..3) {
        let finger = match which {
            0 => yaskawa_finger(2),
            1 => redundant_finger(),
            _ => mimic_finger(),
        };
        let Some(d) = math::normalize(dir) else { return Ok(()) };
        let target = math::add(finger.pivot(), math::scale(d, extra * finger.reach()));
        prop_assert!(finger.inverse_kinematics(target, &IkOptions::default()).is_empty());
        prop_assert!(finger.ik_numeric(target, &numeric()).is_empty());
        prop_assert!(!finger.reaches(target, &IkOptions::default()));
    }

    #[test]
    fn yaskawa_dead_zones_are_unreachable(
        x in -120.0..120.0f64,
        y in -120.0..120.0f64,
        below in 1.0..80.0f64,
        dir in proptest::array::uniform3(-1.0..1.0f64),
        r in 0.0..25.0f64,
    ) {
        // Below the lowest the fingertip gets: joint 2 is l1 + l2 above the base and the
        // fingertip stays within l3 + l4 of it.
        let finger = yaskawa_finger(0);
        let lowest = yaskawa::L1 + yaskawa::L2 - yaskawa::L3 - yaskawa::L4;
        let low = finger.base().apply([x, y, lowest - below]);
        // Inside the hole round joint 2: |l3 + l4 e^{i q3}| >= 26.28 for q3 in [-5 pi/6, 0].
        let joint2 = finger.base().apply([0.0, 0.0, yaskawa::L1 + yaskawa::L2]);
        let hole = math::add(joint2, math::scale(math::normalize(dir).unwrap_or([0.0, 0.0, 1.0]), r));
        for target in [low, hole] {
            prop_assert!(finger.ik_analytic(target, &IkOptions::default()).unwrap().is_empty());
            prop_assert!(finger.ik_numeric(target, &numeric()).is_empty());
        }
    }
}

/// A joint of the closed-form solution is at least `margin` inside its limits and the
/// finger is not stretched straight.
fn well_inside(finger: &Finger, q: &[f64], margin: f64) -> bool {
    q.iter()
        .zip(finger.limits())
        .all(|(&a, l)| a - l.lower() >= margin && l.upper() - a >= margin)
}

proptest! {
    #![proptest_config(config(160))]

    #[test]
    fn analytic_and_numeric_agree(x in -110.0..110.0f64, y in -110.0..110.0f64, z in -40.0..170.0f64) {
        let finger = yaskawa_finger(3);
        let target = finger.base().apply([x, y, z]);
        let exact = finger.ik_analytic(target, &IkOptions::default()).unwrap();
        let found = finger.ik_numeric(target, &numeric());
        // Whatever the numeric solver finds is a true solution, so the closed form has it.
        for s in &found {
            let closest = exact
                .iter()
                .map(|e| e.iter().zip(s).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs())))
                .fold(f64::INFINITY, f64::min);
            prop_assert!(closest < 1e-5, "numeric {s:?} not among closed-form {exact:?}");
        }
        // A closed-form solution comfortably inside the limits is found numerically.
        if exact.iter().any(|q| well_inside(&finger, q, 0.02)) && off_axis(&finger, target) > 1.0 {
            prop_assert!(!found.is_empty(), "numeric IK missed {exact:?}");
        }
    }
}

#[test]
fn analytic_applies_to_yaskawa_only() {
    assert!(yaskawa_finger(0).has_analytic_ik());
    assert!(!redundant_finger().has_analytic_ik());
    assert!(!mimic_finger().has_analytic_ik());
}

#[test]
fn frames_end_at_the_fingertip_and_wrong_lengths_are_errors() {
    for finger in [yaskawa_finger(4), redundant_finger(), mimic_finger()] {
        let q = finger.rest().to_vec();
        let frames = finger.frames(&q).unwrap();
        assert_eq!(frames.joints.len(), finger.joints().len());
        assert_eq!(frames.tip, finger.fingertip(&q).unwrap());
        let last = frames.joints.last().unwrap();
        assert_eq!(last.apply(finger.tip()), frames.tip);
        let err = finger.fingertip(&[0.0; 7]).unwrap_err();
        assert!(
            matches!(err.kind(), KinematicsErrorKind::AngleCount { found: 7, .. }),
            "{err}"
        );
    }
}

#[test]
fn mimic_limits_fold_into_the_source() {
    // flex in [-0.3, 1.5]; distal = 0.8 flex + 0.1 in [-0.2, 1.2] => flex in [-0.375, 1.375].
    let finger = mimic_finger();
    let l = finger.limits()[1];
    assert_eq!(l.lower(), -0.3);
    assert!((l.upper() - 1.375).abs() < 1e-12);
    // The mimic joint really moves with its source: the tip depends on flex through both.
    let a = finger.fingertip(&[0.0, 0.5]).unwrap();
    let by_hand = {
        let t = Pose::from_translation([0.0, 0.0, 0.01])
            .compose(&Pose::from_translation([0.0, 0.0, 0.02]))
            .compose(&Pose::from_axis_angle([0.0, 1.0, 0.0], 0.5))
            .compose(&Pose::from_xyz_rpy([0.002, 0.0, 0.04], [0.0, 0.1, 0.0]))
            .compose(&Pose::from_axis_angle([0.0, 1.0, 0.0], 0.8 * 0.5 + 0.1));
        t.apply([0.0, 0.0, 0.03])
    };
    assert!(math::norm(math::sub(a, by_hand)) < 1e-15);
}

#[test]
fn workspace_samples_are_reachable() {
    let hand = Hand::yaskawa();
    let finger = &hand.fingers()[0];
    let grid = finger.workspace(Sampling::Grid { per_joint: 7 }).unwrap();
    assert_eq!(grid.len(), 7 * 7 * 7);
    let random = finger
        .workspace(Sampling::Random {
            count: 200,
            seed: 3,
        })
        .unwrap();
    assert_eq!(
        random,
        finger
            .workspace(Sampling::Random {
                count: 200,
                seed: 3
            })
            .unwrap()
    );
    for p in grid.iter().chain(&random).step_by(5) {
        assert!(math::norm(math::sub(*p, finger.pivot())) <= finger.reach() + 1e-9);
        assert!(finger.reaches(*p, &IkOptions::default()), "{p:?}");
    }
    // The hand's version is the same points in the object frame.
    let object = hand.workspace(0, Sampling::Grid { per_joint: 7 }).unwrap();
    assert_eq!(object[5], hand.palm().apply(grid[5]));
    let summary = fcgrasp_kinematics::WorkspaceSummary::of(&object).unwrap();
    assert_eq!(summary.count, 343);
    assert!(summary.min[2] < summary.max[2]);
    let err = finger
        .workspace(Sampling::Grid { per_joint: 1000 })
        .unwrap_err();
    assert!(matches!(
        err.kind(),
        KinematicsErrorKind::InvalidParameter {
            name: "per_joint",
            ..
        }
    ));
}

#[test]
fn writers_emit_csv_and_ply() {
    let points = [[1.0, 2.0, 3.0], [-0.5, 0.0, 1e-3]];
    let mut csv = Vec::new();
    write_csv(&mut csv, &points).unwrap();
    assert_eq!(
        String::from_utf8(csv).unwrap(),
        "x,y,z\n1,2,3\n-0.5,0,0.001\n"
    );
    let mut ply = Vec::new();
    write_ply(&mut ply, &points).unwrap();
    let ply = String::from_utf8(ply).unwrap();
    assert!(ply.starts_with("ply\nformat ascii 1.0\n"));
    assert!(ply.contains("element vertex 2\n"));
    assert!(ply.ends_with("end_header\n1 2 3\n-0.5 0 0.001\n"));
}

#[test]
fn analytic_and_numeric_reach_the_same_points() {
    use rand::{Rng, SeedableRng};
    let finger = yaskawa_finger(0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (mut both, mut only_exact, mut neither) = (0, 0, 0);
    for _ in 0..300 {
        let local = [
            rng.random_range(-100.0..100.0),
            rng.random_range(-50.0..50.0),
            rng.random_range(0.0..170.0),
        ];
        let target = finger.base().apply(local);
        let exact = !finger
            .ik_analytic(target, &IkOptions::default())
            .unwrap()
            .is_empty();
        let found = !finger.ik_numeric(target, &numeric()).is_empty();
        match (exact, found) {
            (true, true) => both += 1,
            (true, false) => only_exact += 1,
            (false, false) => neither += 1,
            (false, true) => panic!("numeric IK reached {local:?}, the closed form did not"),
        }
    }
    // Both outcomes are common, and the numeric solver misses few reachable points.
    assert!(
        both >= 40 && neither >= 40,
        "both {both}, neither {neither}"
    );
    assert!(
        only_exact * 50 <= both,
        "numeric missed {only_exact} of {}",
        both + only_exact
    );
    println!("reachable by both {both}, closed form only {only_exact}, neither {neither}");
}
