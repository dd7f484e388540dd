#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Hand plans are collision-free by default, checked independently of the planner's
//! collision library: points sampled along every link's axis are tested against the
//! object's closed triangle mesh with a winding-number point-in-solid test and a brute-force
//! point-to-triangle distance (`fcgrasp_geometry::triangles`, not parry).

use std::sync::Arc;

use fcgrasp::geometry::generators::by_name;
use fcgrasp::geometry::math::{self, Vec3};
use fcgrasp::geometry::triangles;
use fcgrasp::geometry::LoadOptions;
use fcgrasp::kinematics::{yaskawa, FilterOptions, Hand};
use fcgrasp::search::Neighborhood;
use fcgrasp::wrench::ContactModel;
use fcgrasp::{Method, ObjectSource, Plan, PlanStatus, Planner};

/// The object's closed mesh in the plan's object frame, queried with the plain
/// O(triangles) reference queries of `fcgrasp_geometry::triangles`, not parry.
struct Mesh {
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

impl Mesh {
    fn inside(&self, x: Vec3) -> bool {
        triangles::contains(&self.vertices, &self.triangles, x)
    }

    fn distance(&self, x: Vec3) -> f64 {
        triangles::distance(&self.vertices, &self.triangles, x)
    }
}

/// Points every `step` along the polyline's segments, the last segment stopping `cut`
/// short of its end.
fn samples(line: &[Vec3], step: f64, cut: f64) -> Vec<Vec3> {
    let mut out = Vec::new();
    let n = line.len().saturating_sub(1);
    for (k, w) in line.windows(2).enumerate() {
        let d = math::sub(w[1], w[0]);
        let mut len = math::norm(d);
        if k + 1 == n {
            len -= cut;
        }
        if len <= 0.0 {
            continue;
        }
        let count = (len / step).ceil() as usize;
        let unit = math::scale(d, 1.0 / math::norm(d));
        out.extend(
            (0..=count).map(|i| math::add(w[0], math::scale(unit, len * i as f64 / count as f64))),
        );
    }
    out
}

/// The bulb, its planner for the Yaskawa hand, and its closed mesh in the plan's frame.
fn bulb(seed: u64) -> (Planner, Mesh) {
    let source: ObjectSource = "builtin:bulb".parse().unwrap();
    let loaded = source.load(&LoadOptions::default(), seed).unwrap();
    let solid = source.collision_solid(&loaded, seed).unwrap().map(Arc::new);
    let g = by_name("bulb", seed).unwrap();
    let (vertices, triangles) = g.solid().unwrap();
    let offset = math::sub(g.set.center_of_mass(), loaded.set.center_of_mass());
    let mesh = Mesh {
        vertices: vertices.iter().map(|&v| math::add(v, offset)).collect(),
        triangles,
    };
    let planner = Planner::new(loaded.set)
        .contact_model(ContactModel::frictional(0.3, 20).unwrap())
        .collision_solid(solid)
        .seed(seed);
    (planner, mesh)
}

/// Every violation of the plan's collision-freedom, as messages: links (outside the
/// fingertip's last `cut`) inside the mesh or closer than
/// `radius + clearance` to it, fingertips sunk in, fingers closer than `2 radius`, links
/// beyond the first moving joint inside the palm disc inflated by `radius`.
fn violations(plan: &Plan, mesh: &Mesh, radius: f64, clearance: f64, cut: f64) -> Vec<String> {
    let step = 0.5;
    let hand = plan.hand.as_ref().unwrap();
    let mut out = Vec::new();
    let lines = &hand.link_points;
    for (f, line) in lines.iter().enumerate() {
        for x in samples(line, step, cut) {
            if mesh.inside(x) {
                out.push(format!("finger {f}: link point {x:?} inside the object"));
            } else if radius + clearance > 0.0 {
                let d = mesh.distance(x);
                if d < radius + clearance - 1e-6 {
                    out.push(format!(
                        "finger {f}: link point {x:?} at {d} from the object"
                    ));
                }
            }
        }
        let tip = *line.last().unwrap();
        if radius > 0.0 && (mesh.inside(tip) || mesh.distance(tip) < 0.9 * radius) {
            out.push(format!("finger {f}: fingertip {tip:?} sunk in"));
        }
        // The palm disc (palm at its pose: identity rotation here).
        let palm = hand.palm.translation;
        for x in samples(&line[2..], step, 0.0) {
            let [px, py, pz] = math::sub(x, palm);
            let dz = (pz).max(-yaskawa::PALM_THICKNESS - pz).max(0.0);
            let dr = ((px * px + py * py).sqrt() - yaskawa::PALM_RADIUS).max(0.0);
            if (dz * dz + dr * dr).sqrt() < radius - 1e-6 && radius > 0.0 {
                out.push(format!("finger {f}: link point {x:?} in the palm"));
            }
        }
    }
    for f in 0..lines.len() {
        for g in f + 1..lines.len() {
            let (a, b) = (samples(&lines[f], step, 0.0), samples(&lines[g], step, 0.0));
            let d = a
                .iter()
                .flat_map(|p| b.iter().map(move |q| math::norm(math::sub(*p, *q))))
                .fold(f64::INFINITY, f64::min);
            if radius > 0.0 && d < 2.0 * radius - step {
                out.push(format!("fingers {f} and {g}: axes {d} apart"));
            }
        }
    }
    out
}

fn plan_and_check(planner: Planner, mesh: &Mesh) -> Plan {
    let plan = planner.hand(Hand::yaskawa()).plan().unwrap();
    assert_eq!(plan.status, PlanStatus::FormClosure, "{:?}", plan.reason);
    let hand = plan.hand.as_ref().unwrap();
    assert!(hand.collisions);
    assert_eq!(hand.link_points.len(), 5);
    // The fingertip point is the contact plus the radius along the normal.
    for (line, c) in hand.link_points.iter().zip(&plan.contacts) {
        let want = math::add(c.position, math::scale(c.normal, yaskawa::TIP_RADIUS));
        let err = math::norm(math::sub(*line.last().unwrap(), want));
        assert!(err < 1e-6, "fingertip {err} from contact + r n");
    }
    let bad = violations(
        &plan,
        mesh,
        yaskawa::LINK_RADIUS,
        1.0,
        yaskawa::TIP_RADIUS + 1.0,
    );
    assert!(
        bad.is_empty(),
        "{} violations: {:#?}",
        bad.len(),
        &bad[..bad.len().min(10)]
    );
    plan
}

#[test]
fn examples_8_and_9_are_collision_free() {
    for (seed, neighborhood) in [(8, Neighborhood::Graph), (9, Neighborhood::Cell)] {
        let (planner, mesh) = bulb(0);
        plan_and_check(
            planner
                .method(Method::Tree)
                .neighborhood(neighborhood)
                .seed(seed),
            &mesh,
        );
    }
}

#[test]
fn default_bulb_plans_are_collision_free() {
    for seed in 0..4 {
        let (planner, mesh) = bulb(seed);
        plan_and_check(planner, &mesh);
    }
}

#[test]
fn without_collision_checks_the_independent_check_finds_penetrations() {
    // The control: the thesis's filter (reachability only) gives plans whose zero-radius
    // links pass through the bulb, and the check above sees it.
    let mut found = 0;
    for seed in 0..3 {
        let (planner, mesh) = bulb(seed);
        let plan = planner
            .hand_with(
                Hand::yaskawa(),
                FilterOptions {
                    collision: None,
                    ..FilterOptions::default()
                },
            )
            .plan()
            .unwrap();
        assert!(!plan.hand.as_ref().unwrap().collisions);
        found += usize::from(!violations(&plan, &mesh, 0.0, 0.0, 5.0).is_empty());
    }
    assert!(
        found >= 2,
        "only {found} of 3 unchecked plans pass through the bulb"
    );
}

#[test]
fn a_palm_pose_with_an_unreachable_finger_is_answered() {
    // Sampled pose 19 of 32 (seed 0) leaves finger 0 no feasible point and no extreme
    // wrench in the union of the others': the portfolio's union test once failed there
    // with "the grasp has no wrenches" instead of answering.
    let (planner, _) = bulb(0);
    let set = planner.object().clone();
    let pose =
        fcgrasp::kinematics::palm::sample_poses(&Hand::yaskawa(), set.positions(), 32, 0)[19];
    let plan = planner
        .hand(Hand::yaskawa())
        .palm_placement(fcgrasp::PalmPlacement::Pose(pose))
        .record_trace(false)
        .plan()
        .unwrap();
    assert_eq!(plan.status, PlanStatus::NoSolution, "{:?}", plan.reason);
}
