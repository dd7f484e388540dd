#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Collision-aware reachability: hand geometry from files, and the filter's checks on a
//! ball, where every distance has a closed form.

use std::sync::Arc;

use fcgrasp_geometry::generators::fibonacci_sphere;
use fcgrasp_geometry::math::{self, Vec3};
use fcgrasp_geometry::{FeasibilityFilter, Neighbors, PointSet};
use fcgrasp_kinematics::{
    yaskawa, Collider, CollisionOptions, FilterOptions, Geometry, Hand, HandFilter,
    KinematicsErrorKind, Solid, SolidKind, UrdfOptions,
};

const R: f64 = 30.0;

/// `n` points on a ball of radius `R` about the origin, outward normals.
fn ball(n: usize) -> PointSet {
    let normals = fibonacci_sphere(n);
    let positions = normals.iter().map(|&d| math::scale(d, R)).collect();
    PointSet::new(positions, normals, Neighbors::empty(n).unwrap()).unwrap()
}

/// The ball as a closed mesh: the convex hull is not needed, a UV sphere of fine
/// triangles inscribed in it does (its faces lie within `R (1 - cos(step / 2))` of it).
fn ball_solid() -> Solid {
    let (rings, columns) = (90, 180);
    let mut v = vec![[0.0, 0.0, -R]];
    for i in 1..rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..columns {
            let phi = std::f64::consts::TAU * j as f64 / columns as f64;
            v.push([
                R * theta.sin() * phi.cos(),
                R * theta.sin() * phi.sin(),
                -R * theta.cos(),
            ]);
        }
    }
    v.push([0.0, 0.0, R]);
    let at = |i: usize, j: usize| (1 + (i - 1) * columns + j % columns) as u32;
    let top = (v.len() - 1) as u32;
    let mut t = Vec::new();
    for j in 0..columns {
        t.push([0, at(1, j + 1), at(1, j)]);
        t.push([top, at(rings - 1, j), at(rings - 1, j + 1)]);
    }
    for i in 1..rings - 1 {
        for j in 0..columns {
            t.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            t.push([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
        }
    }
    Solid::from_mesh(&v, &t, true).unwrap()
}

fn reach_only() -> FilterOptions {
    FilterOptions {
        collision: None,
        ..FilterOptions::default()
    }
}

/// Points every `step` along a polyline, the last segment stopping `cut` short.
fn samples(line: &[Vec3], step: f64, cut: f64) -> Vec<Vec3> {
    let mut out = Vec::new();
    let n = line.len() - 1;
    for (k, w) in line.windows(2).enumerate() {
        let d = math::sub(w[1], w[0]);
        let len = math::norm(d) - if k + 1 == n { cut } else { 0.0 };
        if len <= 0.0 {
            continue;
        }
        let unit = math::scale(d, 1.0 / math::norm(d));
        let count = (len / step).ceil() as usize;
        out.extend(
            (0..=count).map(|i| math::add(w[0], math::scale(unit, len * i as f64 / count as f64))),
        );
    }
    out
}

#[test]
fn collision_checks_only_remove_points_and_keep_the_links_clear_of_the_ball() {
    let set = ball(400);
    let hand = Hand::yaskawa().with_palm_offset(110.0).unwrap();
    let reach = HandFilter::new(hand.clone(), &set, reach_only()).unwrap();
    let solid = Arc::new(ball_solid());
    assert_eq!(solid.kind(), SolidKind::ClosedMesh);
    let checked =
        HandFilter::with_solid(hand.clone(), &set, solid, FilterOptions::default()).unwrap();
    assert!(checked.palm_is_clear());
    assert_eq!(checked.clearance(), Some(1.0), "the default: 1 mm");
    let (mut kept, mut removed) = (0, 0);
    for f in 0..5 {
        for p in 0..set.len() {
            if !checked.allows(f, p) {
                removed += usize::from(reach.allows(f, p));
                continue;
            }
            kept += 1;
            // The fingertip ball touches at the contact.
            let lines = checked.link_points(&[p]).unwrap_or_default();
            let Some(line) = lines.first().filter(|_| f == 0) else {
                continue;
            };
            let tip = *line.last().unwrap();
            let want = math::add(
                set.position(p),
                math::scale(set.normal(p), yaskawa::TIP_RADIUS),
            );
            assert!(math::norm(math::sub(tip, want)) < 1e-9);
            // Every link point outside the contact patch is R + r + C from the centre.
            for x in samples(line, 0.5, yaskawa::TIP_RADIUS + 1.0) {
                let d = math::norm(x);
                assert!(
                    d >= R + yaskawa::LINK_RADIUS + 1.0 - 1e-6,
                    "finger 0 point {p}: link point {d} from the centre"
                );
            }
        }
    }
    assert!(kept >= 20 && removed > 50, "kept {kept}, removed {removed}");
}

#[test]
fn without_a_solid_the_points_become_balls() {
    let set = ball(400);
    let hand = Hand::yaskawa().with_palm_offset(110.0).unwrap();
    let reach = HandFilter::new(hand.clone(), &set, reach_only()).unwrap();
    let proxy = HandFilter::new(hand, &set, FilterOptions::default()).unwrap();
    let mut kept = 0;
    for f in 0..5 {
        for p in 0..set.len() {
            assert!(!proxy.allows(f, p) || reach.allows(f, p));
            kept += usize::from(proxy.allows(f, p));
        }
    }
    assert!(kept > 0);
    let r = Solid::spacing_radius(set.positions());
    // 400 points on a ball of radius 30: about 28 mm^2 each, neighbours about 5 mm apart.
    assert!(r > 3.0 && r < 8.0, "{r}");
    match Solid::from_points(set.positions(), None).unwrap().kind() {
        SolidKind::Balls { radius } => assert_eq!(radius, r),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_palm_inside_the_object_allows_nothing() {
    let set = ball(200);
    let hand = Hand::yaskawa().with_palm_offset(0.0).unwrap();
    let filter =
        HandFilter::with_solid(hand, &set, Arc::new(ball_solid()), FilterOptions::default())
            .unwrap();
    assert!(!filter.palm_is_clear());
    assert!((0..5).all(|f| (0..set.len()).all(|p| !filter.allows(f, p))));
}

#[test]
fn fingers_at_one_point_collide_and_the_pair_cache_agrees() {
    // Two copies of one Yaskawa finger, the second turned 0.35 rad about the palm axis
    // (bases 12 mm apart, more than two link radii): they share points, and two fingertips
    // at one point overlap.
    let set = ball(800);
    let y = Hand::yaskawa();
    let f0 = y.fingers()[0].clone();
    let twin = fcgrasp_kinematics::Finger::new(
        "twin",
        fcgrasp_kinematics::Pose::from_axis_angle([0.0, 0.0, 1.0], 0.35).compose(f0.base()),
        f0.joint_specs(),
        f0.tip(),
        None,
    )
    .unwrap()
    .with_body(f0.body().clone())
    .unwrap();
    let hand = Hand::new("twins", y.units(), *y.palm(), vec![f0, twin])
        .unwrap()
        .with_palm_offset(110.0)
        .unwrap();
    let filter =
        HandFilter::with_solid(hand, &set, Arc::new(ball_solid()), FilterOptions::default())
            .unwrap();
    let grasp_filter = filter.grasp_filter().expect("fingers are checked pairwise");
    let both = (0..set.len())
        .find(|&p| filter.allows(0, p) && filter.allows(1, p))
        .expect("a point both fingers take");
    assert!(!filter.fingers_apart(0, both, 1, both));
    assert!(!grasp_filter.allows_grasp(&[both, both]));
    // Symmetric, and the same from the cache.
    let mut pairs = 0;
    for p in (0..set.len()).filter(|&p| filter.allows(0, p)).take(20) {
        for q in (0..set.len()).filter(|&q| filter.allows(1, q)).take(20) {
            let a = filter.fingers_apart(0, p, 1, q);
            assert_eq!(a, filter.fingers_apart(1, q, 0, p));
            assert_eq!(a, filter.fingers_apart(0, p, 1, q));
            assert_eq!(a, grasp_filter.allows_grasp(&[p, q]));
            pairs += usize::from(a);
        }
    }
    assert!(pairs > 0);
    // Without finger checks there is no whole-grasp filter.
    let loose = HandFilter::new(
        Hand::yaskawa(),
        &set,
        FilterOptions {
            collision: Some(CollisionOptions {
                fingers: false,
                ..CollisionOptions::default()
            }),
            ..FilterOptions::default()
        },
    )
    .unwrap();
    assert!(loose.grasp_filter().is_none());
}

#[test]
fn bad_clearances_are_refused() {
    let set = ball(50);
    for c in [-1.0, f64::NAN, f64::INFINITY] {
        let err = HandFilter::new(
            Hand::yaskawa(),
            &set,
            FilterOptions {
                collision: Some(CollisionOptions {
                    clearance: Some(c),
                    ..CollisionOptions::default()
                }),
                ..FilterOptions::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(
                err.kind(),
                KinematicsErrorKind::InvalidParameter {
                    name: "clearance",
                    ..
                }
            ),
            "{err}"
        );
    }
}

#[test]
fn hand_files_carry_link_radii_tips_and_palm_shapes() {
    // The built-in hand round-trips with its body (written as explicit shapes).
    let hand = Hand::yaskawa();
    let text = hand.to_toml_string().unwrap();
    let back = Hand::from_toml_str(&text).unwrap();
    for (a, b) in hand.fingers().iter().zip(back.fingers()) {
        assert_eq!(a.body(), b.body());
    }
    assert_eq!(hand.palm_body(), back.palm_body());
    assert_eq!(hand.fingers()[0].body().tip_radius, yaskawa::TIP_RADIUS);
    // A joint's radius overrides the finger's for the link after it.
    let file = r#"
name = "one"
units = "mm"
[palm]
[[palm.collision]]
type = "box"
size = [10.0, 10.0, 2.0]
[[finger]]
name = "f"
tip = [0.0, 0.0, 30.0]
radius = 4.0
tip_radius = 3.0
[[finger.joint]]
name = "a"
type = "revolute"
origin = { translation = [0.0, 0.0, 10.0] }
axis = [0.0, 1.0, 0.0]
lower = -1.0
upper = 1.0
radius = 6.0
"#;
    let h = Hand::from_toml_str(file).unwrap();
    let body = h.fingers()[0].body();
    let radii: Vec<(usize, f64)> = body
        .colliders
        .iter()
        .map(|c| match c.geometry {
            Geometry::Segment { radius, .. } => (c.link, radius),
            ref g => panic!("{g:?}"),
        })
        .collect();
    assert_eq!(radii, vec![(0, 4.0), (1, 6.0)]);
    assert_eq!(body.tip_radius, 3.0);
    assert_eq!(
        h.palm_body(),
        &[Collider {
            link: 0,
            pose: fcgrasp_kinematics::Pose::IDENTITY,
            geometry: Geometry::Box {
                size: [10.0, 10.0, 2.0]
            },
        }]
    );
    // A hand file without radii still has its links, as segments.
    let bare = Hand::from_toml_str(
        &file
            .replace("radius = 4.0\n", "")
            .replace("radius = 6.0\n", "")
            .replace("tip_radius = 3.0\n", ""),
    )
    .unwrap();
    assert!(bare.fingers()[0]
        .body()
        .colliders
        .iter()
        .all(|c| matches!(c.geometry, Geometry::Segment { radius, .. } if radius == 0.0)));
    // Errors name the shape.
    for (bad, needle) in [
        (
            file.replace("type = \"box\"", "type = \"cone\""),
            "unknown shape type `cone`",
        ),
        (file.replace("size = [10.0, 10.0, 2.0]", ""), "needs `size`"),
        (
            file.replace("size = [10.0, 10.0, 2.0]", "size = [10.0, -1.0, 2.0]"),
            "invalid shape",
        ),
        (
            file.replace("tip_radius = 3.0", "tip_radius = -3.0"),
            "tip_radius",
        ),
        (
            format!("{file}[[finger.collision]]\ntype = \"sphere\"\nradius = 1.0\n"),
            "not both",
        ),
        (
            file.replace(
                "[[finger.joint]]",
                "[[finger.collision]]\nlink = 5\ntype = \"sphere\"\nradius = 1.0\n[[finger.joint]]",
            )
            .replace("radius = 4.0\n", "")
            .replace("radius = 6.0\n", ""),
            "link 5 does not exist",
        ),
    ] {
        let err = Hand::from_toml_str(&bad).unwrap_err().to_string();
        assert!(err.contains(needle), "{needle:?} not in {err:?}");
    }
}

const URDF: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="palm">
    <collision><origin xyz="0 0 -0.005"/><geometry><box size="0.08 0.08 0.01"/></geometry></collision>
  </link>
  <link name="a1">
    <collision><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.008" length="0.04"/></geometry></collision>
  </link>
  <link name="a_tip">
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="ja" type="revolute">
    <parent link="palm"/><child link="a1"/><origin xyz="0.02 0 0.01"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="ja_tip" type="fixed">
    <parent link="a1"/><child link="a_tip"/><origin xyz="0 0 0.05"/>
  </joint>
</robot>"#;

#[test]
fn urdf_collisions_become_link_shapes_and_the_tip_ball() {
    let options = UrdfOptions {
        fingertips: vec!["a_tip".into()],
        ..UrdfOptions::default()
    };
    let hand = Hand::from_urdf_str(URDF, &options).unwrap();
    let body = hand.fingers()[0].body();
    let links: Vec<usize> = body.colliders.iter().map(|c| c.link).collect();
    assert_eq!(links, vec![1, 2], "a1 after joint 0, a_tip after joint 1");
    assert!(matches!(
        body.colliders[0].geometry,
        Geometry::Cylinder { .. }
    ));
    assert!(body.tip_link_is_patch);
    assert!(
        (body.tip_radius - 0.01).abs() < 1e-12,
        "{}",
        body.tip_radius
    );
    assert_eq!(hand.palm_body().len(), 1);
    // The radius can be given instead.
    let given = Hand::from_urdf_str(
        URDF,
        &UrdfOptions {
            tip_radius: Some(0.004),
            ..options.clone()
        },
    )
    .unwrap();
    assert_eq!(given.fingers()[0].body().tip_radius, 0.004);
    // Millimetres scale the shapes too.
    let mm = hand.in_units(fcgrasp_kinematics::LengthUnit::Millimetre);
    assert!((mm.fingers()[0].body().tip_radius - 10.0).abs() < 1e-9);
    // A mesh collision is read beside the URDF and used as its convex hull.
    let dir = tempfile_dir();
    std::fs::write(
        dir.join("tip.obj"),
        "v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nv 0 0 0.01\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let with_mesh = URDF.replace(
        r#"<sphere radius="0.01"/>"#,
        r#"<mesh filename="package://two/tip.obj" scale="2 2 2"/>"#,
    );
    let path = dir.join("two.urdf");
    std::fs::write(&path, with_mesh).unwrap();
    let hand = Hand::from_urdf_file(&path, &options).unwrap();
    match &hand.fingers()[0].body().colliders[1].geometry {
        Geometry::Hull { vertices } => assert_eq!(vertices[1], [0.02, 0.0, 0.0]),
        g => panic!("{g:?}"),
    }
    // A missing mesh is an error naming it.
    std::fs::remove_file(dir.join("tip.obj")).unwrap();
    let err = Hand::from_urdf_file(&path, &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("tip.obj"), "{err}");
}

fn tempfile_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fcgrasp-collision-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
