//! Measures how much of `bulb` each finger of the Yaskawa hand reaches, and how long IK
//! takes, for a sweep of palm offsets and base-circle radii.
//!
//! ```text
//! cargo run --release -p fcgrasp-kinematics --example bulb_reach [-- OFFSET ...]
//! cargo run --release -p fcgrasp-kinematics --example bulb_reach -- --allegro URDF OFFSET
//! ```
//!
//! Without arguments it sweeps palm offsets 60..=110 mm and base radii 30, 35, 40, 50 mm; with
//! arguments it measures the shipped layout at those offsets. For each it prints the fraction
//! of the bulb's points each finger reaches (closed-form IK), the fraction reached by at
//! least one and by at least three fingers, the same with the approach cone of 60 degrees,
//! and the IK time per finger and point (closed form and numeric). With `--allegro` it
//! loads the Allegro right hand (fingertips `link_*.0_tip`), converts it to millimetres,
//! puts its palm `OFFSET` mm below the bulb and measures the numeric filter.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Instant;

use fcgrasp_geometry::generators::{bulb, BulbParams};
use fcgrasp_geometry::FeasibilityFilter;
use fcgrasp_kinematics::{FilterOptions, Finger, Hand, HandFilter, IkMethod, IkOptions, Pose};

fn with_radius(hand: &Hand, radius: f64) -> Hand {
    let fingers = hand
        .fingers()
        .iter()
        .map(|f| {
            let t = f.base().translation;
            let r = t[0].hypot(t[1]);
            let base = Pose {
                rotation: f.base().rotation,
                translation: [t[0] * radius / r, t[1] * radius / r, t[2]],
            };
            Finger::new(f.name(), base, f.joint_specs(), f.tip(), None).unwrap()
        })
        .collect();
    Hand::new(hand.name(), hand.units(), *hand.palm(), fingers).unwrap()
}

fn measure(hand: &Hand, set: &fcgrasp_geometry::PointSet, label: &str) {
    let n = set.len() as f64;
    let filter = HandFilter::new(hand.clone(), set, FilterOptions::default()).unwrap();
    let start = Instant::now();
    let counts = filter.reachable_counts();
    let analytic_s = start.elapsed().as_secs_f64();
    let per_point = |f: &HandFilter, k: usize| {
        (0..set.len())
            .filter(|&p| {
                (0..hand.fingers().len())
                    .filter(|&g| f.allows(g, p))
                    .count()
                    >= k
            })
            .count() as f64
            / n
    };
    let cone = HandFilter::new(
        hand.clone(),
        set,
        FilterOptions {
            approach: Some(60f64.to_radians()),
            ..FilterOptions::default()
        },
    )
    .unwrap();
    let cone_counts = cone.reachable_counts();
    let fractions: Vec<String> = counts
        .iter()
        .map(|&c| format!("{:.3}", c as f64 / n))
        .collect();
    let cone_fractions: Vec<String> = cone_counts
        .iter()
        .map(|&c| format!("{:.3}", c as f64 / n))
        .collect();
    println!(
        "{label}: per finger [{}] >=1 {:.3} >=3 {:.3} | cone 60deg [{}] >=1 {:.3} >=3 {:.3} | closed-form {:.2} us/query",
        fractions.join(", "),
        per_point(&filter, 1),
        per_point(&filter, 3),
        cone_fractions.join(", "),
        per_point(&cone, 1),
        per_point(&cone, 3),
        1e6 * analytic_s / (n * hand.fingers().len() as f64),
    );
}

fn numeric_timing(hand: &Hand, set: &fcgrasp_geometry::PointSet) {
    let options = FilterOptions {
        ik: IkOptions {
            method: IkMethod::Numeric,
            ..IkOptions::default()
        },
        ..FilterOptions::default()
    };
    let numeric = HandFilter::new(hand.clone(), set, options).unwrap();
    let analytic = HandFilter::new(hand.clone(), set, FilterOptions::default()).unwrap();
    let start = Instant::now();
    let counts = numeric.reachable_counts();
    let s = start.elapsed().as_secs_f64();
    let queries = set.len() * hand.fingers().len();
    let mut disagree = 0;
    for f in 0..hand.fingers().len() {
        for p in 0..set.len() {
            if numeric.allows(f, p) != analytic.allows(f, p) {
                disagree += 1;
            }
        }
    }
    println!(
        "numeric IK: {:.1} us/query over {queries} queries, reachable counts {counts:?}, {disagree} answers differ from the closed form",
        1e6 * s / queries as f64
    );
}

fn allegro(set: &fcgrasp_geometry::PointSet, path: &str, offset: f64) {
    let options = fcgrasp_kinematics::LoadOptions {
        fingertips: [
            "link_3.0_tip",
            "link_7.0_tip",
            "link_11.0_tip",
            "link_15.0_tip",
        ]
        .map(String::from)
        .to_vec(),
        palm_offset: Some(offset),
        units: Some(fcgrasp_kinematics::LengthUnit::Millimetre),
        ..Default::default()
    };
    let hand = Hand::load(path, &options).unwrap();
    let filter = HandFilter::new(hand, set, FilterOptions::default()).unwrap();
    let start = Instant::now();
    let counts = filter.reachable_counts();
    let s = start.elapsed().as_secs_f64();
    let queries = set.len() * counts.len();
    let fractions: Vec<String> = counts
        .iter()
        .map(|&c| format!("{:.3}", c as f64 / set.len() as f64))
        .collect();
    println!(
        "allegro, offset {offset} mm: per finger [{}], numeric IK {:.1} us/query over {queries} queries",
        fractions.join(", "),
        1e6 * s / queries as f64
    );
}

fn main() {
    let set = bulb(&BulbParams::default(), 0).unwrap().set;
    println!("bulb: {} points, radius {:.2} mm", set.len(), set.radius());
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let [flag, path, offset] = args.as_slice() {
        if flag == "--allegro" {
            allegro(&set, path, offset.parse().unwrap());
            return;
        }
    }
    let offsets: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    if offsets.is_empty() {
        for radius in [30.0, 35.0, 40.0, 50.0] {
            for offset in (60..=110).step_by(10) {
                let hand = with_radius(&Hand::yaskawa(), radius)
                    .with_palm_offset(offset as f64)
                    .unwrap();
                measure(&hand, &set, &format!("radius {radius} offset {offset}"));
            }
        }
    } else {
        for offset in offsets {
            let hand = Hand::yaskawa().with_palm_offset(offset).unwrap();
            measure(&hand, &set, &format!("shipped layout, offset {offset}"));
            numeric_timing(&hand, &set);
        }
    }
}
