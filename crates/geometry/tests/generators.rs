#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The thesis objects: counts, outward unit normals, degree-4 grids, the face-edge graph,
//! centroids, seeds and parameter validation.

use std::collections::BTreeSet;

use fcgrasp_geometry::generators::{
    self, airfoil, bulb, patch, revolved, sphere, AirfoilParams, BulbParams, Caps, Generated,
    PatchParams, Phase, RevolvedParams, SphereParams, NAMES, PATCH_MIN_UPWARD_NORMAL,
};
use fcgrasp_geometry::math::{self, Vec3};
use fcgrasp_geometry::GeometryErrorKind;

/// Normals must be unit to this.
const UNIT_TOLERANCE: f64 = 1e-12;

/// What a default object must look like.
struct Expect {
    name: &'static str,
    points: usize,
    /// `(min, max)` neighbour degree.
    degree: (usize, usize),
    /// Whether the seed changes the points.
    seeded: bool,
}

const OBJECTS: &[Expect] = &[
    Expect {
        name: "revolved",
        points: 5130,
        degree: (4, 4),
        seeded: true,
    },
    Expect {
        name: "patch",
        points: 1066,
        degree: (2, 4),
        seeded: true,
    },
    Expect {
        name: "airfoil",
        points: 1546,
        degree: (4, 4),
        seeded: false,
    },
    Expect {
        name: "sphere",
        points: 800,
        degree: (4, 4),
        seeded: true,
    },
    Expect {
        name: "bulb",
        points: 1536,
        degree: (4, 4),
        seeded: true,
    },
];

/// The one place that checks a generated object's invariants.
fn check(g: &Generated, points: usize, degree: (usize, usize)) {
    let set = &g.set;
    assert_eq!(set.len(), points, "point count");
    let (lo, hi, _) = set.neighbors().degree_stats().unwrap();
    assert_eq!((lo, hi), degree, "neighbour degree (min, max)");
    for i in 0..set.len() {
        assert!(math::is_finite(set.position(i)), "point {i} is not finite");
        let n = set.normal(i);
        assert!(
            (math::norm(n) - 1.0).abs() < UNIT_TOLERANCE,
            "normal {i} = {n:?} is not unit"
        );
    }
    // The face edges are exactly the neighbour graph (what a PLY reader recovers).
    let mut from_faces = BTreeSet::new();
    for f in &g.faces {
        assert!(f.len() >= 3, "face {f:?}");
        for k in 0..f.len() {
            let (a, b) = (f[k] as usize, f[(k + 1) % f.len()] as usize);
            assert!(a < points && b < points && a != b, "face {f:?}");
            from_faces.insert((a.min(b), a.max(b)));
        }
    }
    let graph: BTreeSet<(usize, usize)> = set.neighbors().edges().collect();
    assert_eq!(
        from_faces, graph,
        "face edges differ from the neighbour graph"
    );
    assert_eq!(g.layout.grid_points(), g.layout.columns * g.layout.rows);
}

#[test]
fn default_objects() {
    for e in OBJECTS {
        let g = generators::by_name(e.name, 0).unwrap();
        check(&g, e.points, e.degree);
    }
    assert_eq!(
        NAMES,
        OBJECTS
            .iter()
            .map(|e| e.name)
            .collect::<Vec<_>>()
            .as_slice()
    );
}

#[test]
fn seeds_are_deterministic() {
    for e in OBJECTS {
        let a = generators::by_name(e.name, 7).unwrap();
        let b = generators::by_name(e.name, 7).unwrap();
        assert_eq!(a, b, "{}: same seed, different objects", e.name);
        let c = generators::by_name(e.name, 8).unwrap();
        assert_eq!(
            a.set.positions() != c.set.positions(),
            e.seeded,
            "{}: does the seed change the points?",
            e.name
        );
        assert_eq!(a.faces, c.faces, "{}: the seed changed the faces", e.name);
    }
}

#[test]
fn unknown_name_lists_the_valid_ones() {
    let e = generators::by_name("teapot", 0).unwrap_err();
    assert!(matches!(
        e.kind(),
        GeometryErrorKind::InvalidParameter { name: "name", .. }
    ));
    assert!(e
        .to_string()
        .contains("revolved, patch, airfoil, sphere, bulb"));
}

/// The solid angle of triangle `abc` seen from `p` (Van Oosterom and Strackee).
fn solid_angle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (a, b, c) = (math::sub(a, p), math::sub(b, p), math::sub(c, p));
    let (la, lb, lc) = (math::norm(a), math::norm(b), math::norm(c));
    let num = math::dot(a, math::cross(b, c));
    let den = la * lb * lc + math::dot(a, b) * lc + math::dot(a, c) * lb + math::dot(b, c) * la;
    2.0 * num.atan2(den)
}

/// A closed, outward-oriented triangulation of the object: its surface faces, with each
/// pole ring closed by a fan to the ring's mean point instead of the graph-only pole quads.
fn closed_triangles(g: &Generated) -> (Vec<Vec3>, Vec<[usize; 3]>) {
    let mut points = g.set.positions().to_vec();
    let mut tris = Vec::new();
    let fan = |f: &[u32], tris: &mut Vec<[usize; 3]>| {
        for k in 1..f.len() - 1 {
            tris.push([f[0] as usize, f[k] as usize, f[k + 1] as usize]);
        }
    };
    let l = g.layout;
    match l.caps {
        Caps::Poles => {
            let tube = (l.rows - 1) * l.columns;
            for f in &g.faces[..tube] {
                fan(f, &mut tris);
            }
            for (row, bottom) in [(0, true), (l.rows - 1, false)] {
                let ring: Vec<usize> = (0..l.columns).map(|i| l.index(i, row)).collect();
                let mut c = [0.0; 3];
                for &i in &ring {
                    c = math::add(c, points[i]);
                }
                points.push(math::scale(c, 1.0 / ring.len() as f64));
                let centre = points.len() - 1;
                for i in 0..l.columns {
                    let (a, b) = (ring[i], ring[(i + 1) % l.columns]);
                    tris.push(if bottom {
                        [centre, b, a]
                    } else {
                        [centre, a, b]
                    });
                }
            }
        }
        _ => {
            for f in &g.faces {
                fan(f, &mut tris);
            }
        }
    }
    (points, tris)
}

fn winding_number(p: Vec3, points: &[Vec3], tris: &[[usize; 3]]) -> f64 {
    let total: f64 = tris
        .iter()
        .map(|t| solid_angle(p, points[t[0]], points[t[1]], points[t[2]]))
        .sum();
    total / (4.0 * std::f64::consts::PI)
}

/// `p + eps n` is outside the closed triangulation and `p - eps n` inside, for every
/// `stride`-th point, with `eps` a thousandth of the distance to the nearest neighbour.
fn check_outward(g: &Generated, stride: usize) {
    let (points, tris) = closed_triangles(g);
    let set = &g.set;
    for i in (0..set.len()).step_by(stride) {
        let p = set.position(i);
        let n = set.normal(i);
        let h = set
            .neighbors()
            .of(i)
            .iter()
            .map(|&j| math::norm(math::sub(set.position(j as usize), p)))
            .fold(f64::INFINITY, f64::min);
        let eps = 1e-3 * h;
        let outside = winding_number(math::add(p, math::scale(n, eps)), &points, &tris);
        let inside = winding_number(math::sub(p, math::scale(n, eps)), &points, &tris);
        assert!(
            outside.abs() < 0.5 && (inside - 1.0).abs() < 0.5,
            "point {i}: winding {outside} outside, {inside} inside"
        );
    }
}

/// The centroid of the closed triangulation (divergence theorem).
fn polyhedron_centroid(points: &[Vec3], tris: &[[usize; 3]]) -> (f64, Vec3) {
    let mut volume = 0.0;
    let mut m = [0.0; 3];
    for t in tris {
        let (a, b, c) = (points[t[0]], points[t[1]], points[t[2]]);
        let v6 = math::dot(a, math::cross(b, c));
        volume += v6 / 6.0;
        m = math::add(m, math::scale(math::add(a, math::add(b, c)), v6 / 24.0));
    }
    (volume, math::scale(m, 1.0 / volume))
}

#[test]
fn normals_point_outward() {
    for name in ["revolved", "airfoil", "sphere", "bulb"] {
        check_outward(&generators::by_name(name, 0).unwrap(), 5);
    }
}

#[test]
fn patch_is_the_revolved_grid_region() {
    let params = PatchParams::default();
    let whole = revolved(&params.object, 3).unwrap();
    let part = patch(&params, 3).unwrap();
    for r in 0..params.rows {
        for c in 0..params.columns {
            let k = r * params.columns + c;
            let i = whole
                .layout
                .index(params.first_column + c, params.first_row + r);
            assert_eq!(part.set.position(k), whole.set.position(i));
            assert_eq!(part.set.normal(k), whole.set.normal(i));
            assert!(part.set.normal(k)[2] >= PATCH_MIN_UPWARD_NORMAL);
        }
    }
    assert_eq!(part.model_center_of_mass, whole.model_center_of_mass);
}

/// The centroid of a closed triangulation of `g`, relative to the object's radius.
fn relative_centroid(g: &Generated) -> Vec3 {
    let (points, tris) = closed_triangles(g);
    let (volume, c) = polyhedron_centroid(&points, &tris);
    assert!(volume > 0.0, "the triangulation is inside out");
    math::scale(c, 1.0 / g.set.radius())
}

/// The polyhedron's centroid is the origin (the generator's quadrature centroid) to within
/// `tolerance` of the radius.
fn check_centroid(g: &Generated, tolerance: f64) {
    let c = relative_centroid(g);
    assert!(math::norm(c) < tolerance, "relative centroid error {c:?}");
}

#[test]
fn origin_is_the_solids_centroid() {
    // Fine grids: the polyhedron's O(h^2) error is small.
    let fine_revolved = RevolvedParams {
        columns: 360,
        rows: 240,
        ..RevolvedParams::default()
    };
    check_centroid(&revolved(&fine_revolved, 0).unwrap(), 5e-5);
    let fine_bulb = BulbParams {
        columns: 240,
        rows: 240,
        ..BulbParams::default()
    };
    check_centroid(&bulb(&fine_bulb, 0).unwrap(), 2e-5);
    // The airfoil's ridge caps cut a roof of height span / (2 rows) off each flat cap, an
    // O(1 / rows) error that does not cancel (the root is wider than the tip): extrapolate
    // it away from rows = 50 and 100 (Richardson).
    let blade = |rows| {
        let p = AirfoilParams {
            columns: 400,
            rows,
            ..AirfoilParams::default()
        };
        relative_centroid(&airfoil(&p, 0).unwrap())
    };
    let (c50, c100) = (blade(50), blade(100));
    let extrapolated = math::sub(math::scale(c100, 2.0), c50);
    assert!(
        math::norm(c100) > 1e-4,
        "the roof error is visible: {c100:?}"
    );
    assert!(
        math::norm(extrapolated) < 5e-5,
        "extrapolated relative centroid error {extrapolated:?}"
    );
    // The default grids are coarse, but still close.
    for (name, tolerance) in [
        ("revolved", 1e-3),
        ("airfoil", 5e-3),
        ("bulb", 1e-3),
        ("sphere", 1e-12),
    ] {
        check_centroid(&generators::by_name(name, 0).unwrap(), tolerance);
    }
}

#[test]
fn revolved_has_no_rotational_symmetry_and_the_bulb_has() {
    // The torque about z of a frictionless contact force, (r x n)_z / |r|, takes both signs
    // on `revolved` and vanishes on the surface of revolution `bulb`.
    let torques = |name: &str| {
        let g = generators::by_name(name, 0).unwrap();
        let s = &g.set;
        let t: Vec<f64> = (0..s.len())
            .map(|i| math::cross(s.position(i), s.normal(i))[2] / s.radius())
            .collect();
        let lo = t.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = t.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let (lo, hi) = torques("revolved");
    assert!(lo < -0.05 && hi > 0.05, "revolved: {lo}..{hi}");
    let (lo, hi) = torques("bulb");
    assert!(lo.abs() < 1e-8 && hi.abs() < 1e-8, "bulb: {lo}..{hi}");
}

#[test]
fn sphere_points_lie_on_the_sphere() {
    let g = sphere(
        &SphereParams {
            radius: 2.5,
            ..SphereParams::default()
        },
        1,
    )
    .unwrap();
    for i in 0..g.set.len() {
        let p = g.set.position(i);
        assert!((math::norm(p) - 2.5).abs() < 1e-8);
        assert!(math::norm(math::sub(math::scale(p, 1.0 / 2.5), g.set.normal(i))) < 1e-8);
    }
}

#[test]
fn bulb_placement_matches_the_docs() {
    // docs/objects.md and `bulb`'s docs give these heights in the object frame.
    let g = generators::by_name("bulb", 0).unwrap();
    let c = g.model_center_of_mass;
    assert!(
        c[0] == 0.0 && c[1] == 0.0 && (c[2] - 56.106).abs() < 5e-4,
        "{c:?}"
    );
    let lowest = g
        .set
        .positions()
        .iter()
        .map(|p| p[2])
        .fold(f64::INFINITY, f64::min);
    assert!(
        (lowest + 56.106).abs() < 5e-4,
        "the flat bottom is at {lowest}"
    );
    let p = BulbParams::default();
    let glass_centre = p.base_height
        + ((p.glass_radius + p.neck_fillet).powi(2) - (p.base_radius + p.neck_fillet).powi(2))
            .sqrt()
        - c[2];
    assert!((glass_centre - 7.012).abs() < 5e-4, "{glass_centre}");
    // The widest ring is the glass's equator, at most 60 mm across.
    let widest = g
        .set
        .positions()
        .iter()
        .map(|p| p[0].hypot(p[1]))
        .fold(0.0, f64::max);
    assert!(widest <= 30.0 && widest > 29.9, "{widest}");
}

#[test]
fn airfoil_caps() {
    let p = AirfoilParams::default();
    let g = airfoil(&p, 0).unwrap();
    let grid = g.layout.grid_points();
    assert_eq!(g.layout.caps, Caps::Ridges { points: 17 });
    let z0 = -g.model_center_of_mass[2];
    for (k, (z, nz)) in [(z0, -1.0), (z0 + p.span, 1.0)].into_iter().enumerate() {
        for m in 0..17 {
            let i = grid + 17 * k + m;
            assert!((g.set.position(i)[2] - z).abs() < 1e-9);
            assert_eq!(g.set.normal(i), [0.0, 0.0, nz]);
        }
    }
    // Every side point lies strictly between the caps.
    for i in 0..grid {
        let z = g.set.position(i)[2];
        assert!(z > z0 && z < z0 + p.span);
    }
}

/// The one place that checks a parameter error: `result` fails naming `name`.
fn check_err(result: Result<Generated, fcgrasp_geometry::GeometryError>, name: &str) {
    match result {
        Ok(_) => panic!("expected an error naming {name}"),
        Err(e) => match e.kind() {
            GeometryErrorKind::InvalidParameter { name: got, .. } => {
                assert_eq!(*got, name, "{e}")
            }
            other => panic!("expected InvalidParameter {name}, got {other:?}"),
        },
    }
}

#[test]
fn bad_parameters_are_errors() {
    let rev = RevolvedParams::default;
    check_err(
        revolved(
            &RevolvedParams {
                columns: 89,
                ..rev()
            },
            0,
        ),
        "columns",
    );
    check_err(revolved(&RevolvedParams { rows: 1, ..rev() }, 0), "rows");
    check_err(
        revolved(
            &RevolvedParams {
                height: f64::NAN,
                ..rev()
            },
            0,
        ),
        "height",
    );
    check_err(
        revolved(
            &RevolvedParams {
                profile: vec![[0.0, 0.0], [0.5, -0.1], [1.0, 0.0]],
                ..rev()
            },
            0,
        ),
        "profile",
    );
    check_err(
        revolved(
            &RevolvedParams {
                profile: vec![[0.0, 0.1], [0.5, 0.3], [1.0, 0.0]],
                ..rev()
            },
            0,
        ),
        "profile",
    );
    check_err(
        revolved(
            &RevolvedParams {
                harmonics: vec![[0.6, 0.0], [0.5, 0.0]],
                ..rev()
            },
            0,
        ),
        "harmonics",
    );
    check_err(
        revolved(
            &RevolvedParams {
                phase: Phase::Fixed(1.5),
                ..rev()
            },
            0,
        ),
        "phase",
    );
    // A region reaching the downward-facing belly could hold a form-closure grasp.
    check_err(
        patch(
            &PatchParams {
                first_row: 5,
                ..PatchParams::default()
            },
            0,
        ),
        "first_row",
    );
    check_err(
        patch(
            &PatchParams {
                rows: 40,
                ..PatchParams::default()
            },
            0,
        ),
        "rows",
    );
    check_err(
        patch(
            &PatchParams {
                columns: 90,
                ..PatchParams::default()
            },
            0,
        ),
        "columns",
    );
    check_err(
        airfoil(
            &AirfoilParams {
                camber_position: 1.0,
                ..AirfoilParams::default()
            },
            0,
        ),
        "camber_position",
    );
    check_err(
        airfoil(
            &AirfoilParams {
                taper: 0.0,
                ..AirfoilParams::default()
            },
            0,
        ),
        "taper",
    );
    check_err(
        airfoil(
            &AirfoilParams {
                columns: 2,
                ..AirfoilParams::default()
            },
            0,
        ),
        "columns",
    );
    check_err(
        bulb(
            &BulbParams {
                glass_radius: 10.0,
                ..BulbParams::default()
            },
            0,
        ),
        "glass_radius",
    );
    check_err(
        bulb(
            &BulbParams {
                base_fillet: 20.0,
                ..BulbParams::default()
            },
            0,
        ),
        "base_fillet",
    );
    check_err(
        sphere(
            &SphereParams {
                radius: -1.0,
                ..SphereParams::default()
            },
            0,
        ),
        "radius",
    );
}

#[test]
fn custom_grids_keep_degree_four() {
    let g = sphere(
        &SphereParams {
            columns: 4,
            rows: 2,
            ..SphereParams::default()
        },
        0,
    )
    .unwrap();
    check(&g, 8, (4, 4));
    let g = airfoil(
        &AirfoilParams {
            columns: 4,
            rows: 2,
            ..AirfoilParams::default()
        },
        0,
    )
    .unwrap();
    check(&g, 10, (4, 4));
    let g = revolved(
        &RevolvedParams {
            columns: 12,
            rows: 15,
            phase: Phase::Fixed(0.0),
            ..RevolvedParams::default()
        },
        0,
    )
    .unwrap();
    check(&g, 180, (4, 4));
}

#[test]
fn every_closed_generator_has_a_closed_outward_solid() {
    use fcgrasp_geometry::generators::{by_name, NAMES};
    use fcgrasp_geometry::Mesh;
    for &name in NAMES {
        for seed in [0, 3] {
            let g = by_name(name, seed).unwrap();
            let Some((positions, triangles)) = g.solid() else {
                assert_eq!(name, "patch", "only the open patch has no solid");
                continue;
            };
            let mesh = Mesh {
                positions: positions.clone(),
                normals: None,
                faces: triangles.iter().map(|t| t.to_vec()).collect(),
            };
            assert!(
                mesh.is_closed(),
                "{name} seed {seed}: the solid is not closed"
            );
            // Outward: positive signed volume, close to the enclosed volume the points'
            // own normals imply (divergence theorem over the triangles).
            let volume: f64 = triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| positions[i as usize]);
                    fcgrasp_geometry::math::dot(a, fcgrasp_geometry::math::cross(b, c)) / 6.0
                })
                .sum();
            assert!(volume > 0.0, "{name}: volume {volume}");
            // Every triangle faces the way the points' normals do, on average.
            let agree = triangles
                .iter()
                .filter(|t| t.iter().all(|&i| (i as usize) < g.set.len()))
                .filter(|t| {
                    let [a, b, c] = t.map(|i| positions[i as usize]);
                    let n = fcgrasp_geometry::math::cross(
                        fcgrasp_geometry::math::sub(b, a),
                        fcgrasp_geometry::math::sub(c, a),
                    );
                    fcgrasp_geometry::math::dot(n, g.set.normal(t[0] as usize)) > 0.0
                })
                .count();
            let grid = triangles
                .iter()
                .filter(|t| t.iter().all(|&i| (i as usize) < g.set.len()))
                .count();
            assert!(
                agree * 100 >= 99 * grid,
                "{name}: {agree} of {grid} faces agree"
            );
        }
    }
}
