#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The hand as the search's feasibility filter.

use fcgrasp_geometry::generators::fibonacci_sphere;
use fcgrasp_geometry::math;
use fcgrasp_geometry::FeasibilityFilter;
use fcgrasp_geometry::{Neighbors, PointSet};
use fcgrasp_kinematics::{
    FilterOptions, Hand, HandFilter, IkMethod, IkOptions, KinematicsErrorKind,
};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// `n` points on a sphere of radius `r` about `(0, 0, z)` (a Fibonacci spiral,
/// [`fibonacci_sphere`]), outward normals.
fn sphere(n: usize, r: f64, z: f64) -> PointSet {
    let normals = fibonacci_sphere(n);
    let positions = normals
        .iter()
        .map(|&d| math::add([0.0, 0.0, z], math::scale(d, r)))
        .collect();
    PointSet::new(positions, normals, Neighbors::empty(n).unwrap()).unwrap()
}

/// The thesis's filter: reachability alone, no collision checks.
fn reach_only() -> FilterOptions {
    FilterOptions {
        collision: None,
        ..FilterOptions::default()
    }
}

fn truth(hand: &Hand, set: &PointSet) -> Vec<Vec<bool>> {
    hand.fingers()
        .iter()
        .map(|f| {
            (0..set.len())
                .map(|p| f.reaches(hand.to_palm(set.position(p)), &IkOptions::default()))
                .collect()
        })
        .collect()
}

#[test]
fn answers_are_cached_and_agree_across_threads() {
    // A 60 mm ball; with the palm 120 mm below, the fingers reach part of it.
    let set = sphere(400, 30.0, 0.0);
    let hand = Hand::yaskawa().with_palm_offset(120.0).unwrap();
    let expected = truth(&hand, &set);
    let yes: usize = expected.iter().flatten().filter(|&&b| b).count();
    assert!(
        yes > 200 && yes < 5 * 400 - 200,
        "both answers must be common: {yes} of 2000"
    );
    let filter = HandFilter::new(hand.clone(), &set, reach_only()).unwrap();
    assert_eq!(filter.cached(0, 0), None);
    let pairs: Vec<(usize, usize)> = (0..5)
        .flat_map(|f| (0..set.len()).map(move |p| (f, p)))
        .collect();
    std::thread::scope(|s| {
        for t in 0..4u64 {
            let (filter, expected, mut order) = (&filter, &expected, pairs.clone());
            s.spawn(move || {
                order.shuffle(&mut ChaCha8Rng::seed_from_u64(t));
                for _round in 0..2 {
                    for &(f, p) in &order {
                        assert_eq!(filter.allows(f, p), expected[f][p], "finger {f} point {p}");
                    }
                }
            });
        }
    });
    for &(f, p) in &pairs {
        assert_eq!(filter.cached(f, p), Some(expected[f][p]));
    }
    // A fresh filter that precomputes gives the same counts.
    let fresh = HandFilter::new(hand, &set, reach_only()).unwrap();
    fresh.precompute();
    let counts: Vec<usize> = expected
        .iter()
        .map(|r| r.iter().filter(|&&b| b).count())
        .collect();
    assert_eq!(fresh.reachable_counts(), counts);
    // Out of range: no, and no panic.
    assert!(!filter.allows(5, 0));
    assert!(!filter.allows(0, set.len()));
    assert!(!filter.allows(usize::MAX, usize::MAX));
    assert_eq!(filter.cached(0, set.len()), None);
}

#[test]
fn joint_angles_put_the_fingertips_on_the_contacts() {
    let set = sphere(300, 30.0, 0.0);
    let hand = Hand::yaskawa();
    let filter = HandFilter::new(hand.clone(), &set, reach_only()).unwrap();
    // For every finger, some allowed point; and a grasp of them.
    let grasp: Vec<usize> = (0..5)
        .map(|f| {
            (0..set.len())
                .map(|k| (k * 7 + f * 31) % set.len())
                .find(|&p| filter.allows(f, p))
                .unwrap()
        })
        .collect();
    let angles = filter.joint_angles(&grasp).unwrap();
    assert_eq!(angles.len(), 5);
    for (f, (q, &p)) in angles.iter().zip(&grasp).enumerate() {
        let finger = &hand.fingers()[f];
        assert_eq!(q.len(), 3);
        assert!(finger.within_limits(q));
        let tip = hand.fingertip(f, q).unwrap();
        let err = math::norm(math::sub(tip, set.position(p)));
        assert!(
            err <= 1e-6 * set.radius(),
            "finger {f}: fingertip {err} from its contact"
        );
    }
    // A point a finger cannot take, a point out of range, too many contacts.
    let not = (0..set.len()).find(|&p| !filter.allows(2, p)).unwrap();
    let err = filter.joint_angles(&[grasp[0], grasp[1], not]).unwrap_err();
    assert!(
        matches!(
            err.kind(),
            KinematicsErrorKind::Unreachable { finger: 2, .. }
        ),
        "{err}"
    );
    let err = filter.joint_angles(&[set.len()]).unwrap_err();
    assert!(
        matches!(err.kind(), KinematicsErrorKind::PointOutOfRange { .. }),
        "{err}"
    );
    let err = filter.joint_angles(&[0; 6]).unwrap_err();
    assert!(
        matches!(err.kind(), KinematicsErrorKind::FingerOutOfRange { .. }),
        "{err}"
    );
}

#[test]
fn the_approach_cone_only_removes_points() {
    let set = sphere(300, 30.0, 0.0);
    let hand = Hand::yaskawa();
    let plain = HandFilter::new(hand.clone(), &set, reach_only()).unwrap();
    let cone = |deg: f64| {
        HandFilter::new(
            hand.clone(),
            &set,
            FilterOptions {
                approach: Some(deg.to_radians()),
                ..reach_only()
            },
        )
        .unwrap()
    };
    let (narrow, wide) = (cone(60.0), cone(180.0));
    let mut removed = 0;
    for f in 0..5 {
        for p in 0..set.len() {
            let (a, b, c) = (plain.allows(f, p), narrow.allows(f, p), wide.allows(f, p));
            assert!(!b || a, "the cone allowed what reachability did not");
            assert_eq!(a, c, "a 180 degree cone is no constraint");
            removed += usize::from(a && !b);
            if b && f == 0 {
                // The chosen solution pushes within 60 degrees of the inward normal.
                let q = narrow.joint_angles(&[p]).unwrap();
                let a = hand.fingers()[0].approach(&q[0]).unwrap().unwrap();
                assert!(math::dot(a, math::scale(set.normal(p), -1.0)) >= 0.5 - 1e-12);
            }
        }
    }
    assert!(removed > 0);
    let err = HandFilter::new(
        hand,
        &set,
        FilterOptions {
            approach: Some(-1.0),
            ..reach_only()
        },
    )
    .unwrap_err();
    assert!(matches!(
        err.kind(),
        KinematicsErrorKind::InvalidParameter {
            name: "approach",
            ..
        }
    ));
}

#[test]
fn the_numeric_filter_allows_only_what_the_closed_form_allows() {
    let set = sphere(150, 30.0, 0.0);
    let hand = Hand::yaskawa().with_palm_offset(110.0).unwrap();
    let exact = HandFilter::new(hand.clone(), &set, reach_only()).unwrap();
    let numeric = HandFilter::new(
        hand,
        &set,
        FilterOptions {
            ik: IkOptions {
                method: IkMethod::Numeric,
                ..IkOptions::default()
            },
            ..reach_only()
        },
    )
    .unwrap();
    let (mut both, mut missed) = (0, 0);
    for f in 0..5 {
        for p in 0..set.len() {
            match (exact.allows(f, p), numeric.allows(f, p)) {
                (true, true) => both += 1,
                (true, false) => missed += 1,
                (false, true) => panic!("numeric allowed finger {f} point {p}"),
                (false, false) => {}
            }
        }
    }
    assert!(
        both > 0 && missed * 50 <= both,
        "both {both}, missed {missed}"
    );
}

#[test]
fn the_yaskawa_hand_reaches_the_bulb_at_its_default_palm_offset() {
    use fcgrasp_geometry::generators::{bulb, BulbParams};
    let set = bulb(&BulbParams::default(), 0).unwrap().set;
    let n = set.len();
    let filter = HandFilter::new(Hand::yaskawa(), &set, reach_only()).unwrap();
    // Each finger reaches most of the bulb but not all of it (measured: 86 %), so the filter
    // constrains which finger goes where ...
    for (f, c) in filter.reachable_counts().into_iter().enumerate() {
        assert!(c * 100 >= 80 * n && c < n, "finger {f} reaches {c} of {n}");
    }
    // ... and together they cover it: every point by one finger, nearly all by three.
    let by = |k: usize| {
        (0..n)
            .filter(|&p| (0..5).filter(|&f| filter.allows(f, p)).count() >= k)
            .count()
    };
    assert_eq!(by(1), n);
    assert!(
        by(3) * 100 >= 95 * n,
        "{} of {n} points reachable by three fingers",
        by(3)
    );
}
