#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Several views of one object merged into one point set (`from_views`, `load_views`):
//! each normal faces its own view's sensor, the estimate sees every view's points, and
//! the merge refuses what it cannot do.

use fcgrasp_geometry::generators::fibonacci_sphere;
use fcgrasp_geometry::math::{dot, scale, sub};
use fcgrasp_geometry::{
    from_mesh, from_views, load_views, CenterOfMass, GeometryErrorKind, LoadOptions, Mesh,
    NormalPolicy, Resample, Vec3, View, Viewpoint,
};

const R: f64 = 40.0;

/// What a sensor at `v` sees of the sphere of radius [`R`] about the origin: the points of
/// a Fibonacci sphere facing it, without normals.
fn sphere_view(n: usize, v: Vec3) -> Mesh {
    let positions: Vec<Vec3> = fibonacci_sphere(n)
        .into_iter()
        .filter(|&u| dot(u, sub(v, scale(u, R))) > 0.0)
        .map(|u| scale(u, R))
        .collect();
    Mesh::new(positions, None, Vec::new()).unwrap()
}

fn estimate() -> LoadOptions {
    LoadOptions {
        normals: NormalPolicy::Estimate { k: 16 },
        center_of_mass: CenterOfMass::SurfacePoints,
        ..LoadOptions::default()
    }
}

/// The largest angle, in degrees, between a loaded normal and the sphere's outward one.
fn worst_angle(positions: &[Vec3], normals: &[Vec3], com: Vec3) -> f64 {
    positions
        .iter()
        .zip(normals)
        .map(|(&p, &n)| {
            let out =
                fcgrasp_geometry::math::normalize(fcgrasp_geometry::math::add(p, com)).unwrap();
            dot(out, n).clamp(-1.0, 1.0).acos().to_degrees()
        })
        .fold(0.0, f64::max)
}

#[test]
fn two_opposite_views_give_outward_normals_everywhere() {
    let (top, bottom) = ([0.0, 0.0, 400.0], [0.0, 0.0, -400.0]);
    let views = vec![
        View {
            mesh: sphere_view(3000, top),
            viewpoint: top,
        },
        View {
            mesh: sphere_view(3000, bottom),
            viewpoint: bottom,
        },
    ];
    let sizes: Vec<usize> = views.iter().map(|v| v.mesh.positions.len()).collect();
    let loaded = from_views(views, &estimate()).unwrap();
    assert_eq!(loaded.views, sizes);
    let set = &loaded.set;
    assert_eq!(set.len(), sizes.iter().sum::<usize>());
    // Both caps reach past the equator, so the merged cloud is the whole sphere.
    let worst = worst_angle(set.positions(), set.normals(), set.center_of_mass());
    assert!(
        worst < 5.0,
        "worst normal {worst} degrees from the outward one"
    );
}

#[test]
fn each_point_faces_the_sensor_that_saw_it() {
    // Normals given inward; each view's sensor turns its own points' normals outward.
    let (a, b) = ([300.0, 0.0, 0.0], [-300.0, 0.0, 0.0]);
    let inward = |mut m: Mesh| {
        m.normals = Some(m.positions.iter().map(|&p| scale(p, -1.0 / R)).collect());
        m
    };
    let views = vec![
        View {
            mesh: inward(sphere_view(800, a)),
            viewpoint: a,
        },
        View {
            mesh: inward(sphere_view(800, b)),
            viewpoint: b,
        },
    ];
    let opts = LoadOptions {
        normals: NormalPolicy::Trust,
        ..LoadOptions::default()
    };
    let loaded = from_views(views, &opts).unwrap();
    assert_eq!(loaded.normals_flipped, loaded.set.len());
    let worst = worst_angle(loaded.set.positions(), loaded.set.normals(), [0.0; 3]);
    assert!(worst < 1e-5, "{worst}");
    // One viewpoint for both (the first sensor's) would leave the far side inward: the
    // per-view rule is what makes the difference.
    let one = from_mesh(
        {
            let mut m = inward(sphere_view(800, a));
            let far = inward(sphere_view(800, b));
            m.positions.extend(far.positions);
            m.normals.as_mut().unwrap().extend(far.normals.unwrap());
            m
        },
        &LoadOptions {
            viewpoint: Some(Viewpoint::At(a)),
            ..opts
        },
    )
    .unwrap();
    assert!(worst_angle(one.set.positions(), one.set.normals(), [0.0; 3]) > 170.0);
}

#[test]
fn a_single_view_is_from_mesh_with_its_viewpoint() {
    let v = [0.0, 250.0, 100.0];
    let mesh = sphere_view(1500, v);
    let merged = from_views(
        vec![View {
            mesh: mesh.clone(),
            viewpoint: v,
        }],
        &estimate(),
    )
    .unwrap();
    let single = from_mesh(
        mesh,
        &LoadOptions {
            viewpoint: Some(Viewpoint::At(v)),
            ..estimate()
        },
    )
    .unwrap();
    assert_eq!(merged.set, single.set);
    assert_eq!(merged.planarity, single.planarity);
    for (p, n) in merged.set.positions().iter().zip(merged.set.normals()) {
        let p = fcgrasp_geometry::math::add(*p, merged.set.center_of_mass());
        assert!(dot(*n, sub(v, p)) >= 0.0);
    }
}

#[test]
fn faces_keep_their_vertices() {
    let tri = |z: f64| {
        Mesh::new(
            vec![[0.0, 0.0, z], [1.0, 0.0, z], [0.0, 1.0, z]],
            Some(vec![[0.0, 0.0, 1.0]; 3]),
            vec![vec![0, 1, 2]],
        )
        .unwrap()
    };
    let views = vec![
        View {
            mesh: tri(0.0),
            viewpoint: [0.0, 0.0, 5.0],
        },
        View {
            mesh: tri(1.0),
            viewpoint: [0.0, 0.0, -5.0],
        },
    ];
    let loaded = from_views(
        views,
        &LoadOptions {
            normals: NormalPolicy::Trust,
            ..LoadOptions::default()
        },
    )
    .unwrap();
    assert_eq!(loaded.mesh.faces, vec![vec![0, 1, 2], vec![3, 4, 5]]);
    // The second view's sensor is below it: its normals turn down.
    assert_eq!(loaded.normals_flipped, 3);
    assert_eq!(loaded.set.normals()[4], [0.0, 0.0, -1.0]);
}

#[test]
fn what_cannot_be_merged_is_refused() {
    let v = [0.0, 0.0, 400.0];
    let view = || View {
        mesh: sphere_view(500, v),
        viewpoint: v,
    };
    let views_refused = |r: Result<_, fcgrasp_geometry::GeometryError>| {
        matches!(
            r.unwrap_err().kind(),
            GeometryErrorKind::InvalidParameter { name: "views", .. }
        )
    };
    assert!(views_refused(from_views(Vec::new(), &estimate())));
    let resample = LoadOptions {
        resample: Some(Resample {
            points: 10,
            seed: 0,
        }),
        ..estimate()
    };
    assert!(views_refused(from_views(vec![view()], &resample)));
    assert!(matches!(
        from_views(vec![view()], &LoadOptions::default())
            .unwrap_err()
            .kind(),
        GeometryErrorKind::MissingNormals { .. }
    ));
}

#[test]
fn views_load_from_files_with_their_own_viewpoints() {
    let dir = std::env::temp_dir().join(format!("fcgrasp-views-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (top, bottom) = ([0.0, 0.0, 400.0], [0.0, 0.0, -400.0]);
    let mut paths = Vec::new();
    for (i, v) in [top, bottom].into_iter().enumerate() {
        let mesh = sphere_view(2000, v);
        // A PCD with its sensor in the VIEWPOINT line for the first, a text file for the
        // second (its viewpoint given by the caller).
        let path = if i == 0 {
            let p = dir.join("top.pcd");
            let mut text = format!(
                "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\n\
                 HEIGHT 1\nVIEWPOINT {} {} {} 1 0 0 0\nPOINTS {n}\nDATA ascii\n",
                v[0],
                v[1],
                v[2],
                n = mesh.positions.len()
            );
            for p in &mesh.positions {
                text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
            }
            std::fs::write(&p, text).unwrap();
            p
        } else {
            let p = dir.join("bottom.xyz");
            let text: String = mesh
                .positions
                .iter()
                .map(|p| format!("{} {} {}\n", p[0], p[1], p[2]))
                .collect();
            std::fs::write(&p, text).unwrap();
            p
        };
        paths.push(path);
    }
    let views = [
        (paths[0].as_path(), Viewpoint::File),
        (paths[1].as_path(), Viewpoint::At(bottom)),
    ];
    let loaded = load_views(&views, &estimate()).unwrap();
    assert_eq!(loaded.views.len(), 2);
    let set = &loaded.set;
    let worst = worst_angle(set.positions(), set.normals(), set.center_of_mass());
    assert!(worst < 5.0, "{worst}");
    // A text file states no viewpoint.
    let e = load_views(&[(paths[1].as_path(), Viewpoint::File)], &estimate()).unwrap_err();
    assert!(matches!(e.kind(), GeometryErrorKind::NoViewpoint), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
