#![allow(clippy::unwrap_used, clippy::expect_used)]
//! `load`/`from_mesh`, the centre of mass against closed forms, resampling, the graph
//! builders and the PLY round trip.

use std::f64::consts::PI;

use fcgrasp_geometry::com::{points_centroid, solid_volume_centroid};
use fcgrasp_geometry::graph;
use fcgrasp_geometry::math::{dot, norm, sub};
use fcgrasp_geometry::{
    from_mesh, load, write_ply, write_ply_to, CenterOfMass, GeometryErrorKind, LoadOptions, Mesh,
    NeighborChoice, Resample, Vec3,
};

/// An axis-aligned box `[lo, hi]` as 6 outward quads.
fn cuboid(lo: Vec3, hi: Vec3) -> Mesh {
    let p = (0..8)
        .map(|i: usize| [0, 1, 2].map(|k| if (i >> k) & 1 == 1 { hi[k] } else { lo[k] }))
        .collect();
    let faces = vec![
        vec![0, 2, 3, 1],
        vec![4, 5, 7, 6],
        vec![0, 1, 5, 4],
        vec![2, 6, 7, 3],
        vec![0, 4, 6, 2],
        vec![1, 3, 7, 5],
    ];
    Mesh::new(p, None, faces).unwrap()
}

/// A UV sphere (or upper hemisphere closed by a flat disk) of radius `r` about `c`:
/// `nu` longitudes, `nv` latitude bands, poles as single vertices, outward winding.
fn uv_sphere(c: Vec3, r: f64, nu: usize, nv: usize, hemisphere: bool) -> Mesh {
    let theta_max = if hemisphere { PI / 2.0 } else { PI };
    let mut p = vec![[c[0], c[1], c[2] + r]]; // north pole, index 0
    for j in 1..=nv {
        if j == nv && !hemisphere {
            break;
        }
        let th = theta_max * j as f64 / nv as f64;
        for i in 0..nu {
            let ph = 2.0 * PI * i as f64 / nu as f64;
            p.push([
                c[0] + r * th.sin() * ph.cos(),
                c[1] + r * th.sin() * ph.sin(),
                c[2] + r * th.cos(),
            ]);
        }
    }
    let rings = if hemisphere { nv } else { nv - 1 };
    let ring = |j: usize, i: usize| (1 + (j - 1) * nu + i % nu) as u32;
    let mut faces = Vec::new();
    for i in 0..nu {
        faces.push(vec![0, ring(1, i), ring(1, i + 1)]);
    }
    for j in 1..rings {
        for i in 0..nu {
            faces.push(vec![
                ring(j, i),
                ring(j + 1, i),
                ring(j + 1, i + 1),
                ring(j, i + 1),
            ]);
        }
    }
    if hemisphere {
        // The equator disk, seen from below (outward = -z): one polygon.
        faces.push((0..nu).rev().map(|i| ring(rings, i)).collect());
    } else {
        let south = p.len() as u32;
        p.push([c[0], c[1], c[2] - r]);
        for i in 0..nu {
            faces.push(vec![south, ring(rings, i + 1), ring(rings, i)]);
        }
    }
    Mesh::new(p, None, faces).unwrap()
}

fn close(a: Vec3, b: Vec3, tol: f64) -> bool {
    norm(sub(a, b)) <= tol
}

#[test]
fn solid_centroid_closed_forms() {
    // Box: volume and centre exactly.
    let (v, c) = solid_volume_centroid(&cuboid([1.0, -2.0, 3.0], [4.0, 0.0, 3.5])).unwrap();
    assert!((v - 3.0).abs() < 1e-12, "{v}");
    assert!(close(c, [2.5, -1.0, 3.25], 1e-12), "{c:?}");
    // Sphere: centre by symmetry; volume within the inscribed polyhedron's deficit.
    let centre = [0.3, -1.2, 2.0];
    let (v, c) = solid_volume_centroid(&uv_sphere(centre, 2.0, 128, 64, false)).unwrap();
    let exact = 4.0 / 3.0 * PI * 8.0;
    assert!(v < exact && (exact - v) / exact < 2e-3, "{v} vs {exact}");
    assert!(close(c, centre, 1e-9), "{c:?}");
    // Hemisphere: the centroid is 3r/8 above the flat face.
    let (_, c) = solid_volume_centroid(&uv_sphere(centre, 2.0, 128, 64, true)).unwrap();
    let want = [centre[0], centre[1], centre[2] + 3.0 * 2.0 / 8.0];
    assert!(close(c, want, 2e-3 * 2.0), "{c:?} vs {want:?}");
    // Inward winding gives the same centroid.
    let mut inv = cuboid([0.0; 3], [2.0, 2.0, 2.0]);
    inv.faces.iter_mut().for_each(|f| f.reverse());
    assert!(close(
        solid_volume_centroid(&inv).unwrap().1,
        [1.0; 3],
        1e-12
    ));
}

#[test]
fn solid_centroid_errors() {
    let mut open = cuboid([0.0; 3], [1.0; 3]);
    open.faces.pop();
    let e = solid_volume_centroid(&open).unwrap_err();
    assert!(
        matches!(e.kind(), GeometryErrorKind::NotClosed { .. }),
        "{e}"
    );
    // Two triangles back to back: closed, oriented, no volume.
    let flat = Mesh::new(
        vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        None,
        vec![vec![0, 1, 2], vec![0, 2, 1]],
    )
    .unwrap();
    let e = solid_volume_centroid(&flat).unwrap_err();
    assert!(
        matches!(e.kind(), GeometryErrorKind::DegenerateSolid { .. }),
        "{e}"
    );
    assert!(points_centroid(&[]).is_err());
}

#[test]
fn neighbor_choice_parses() {
    let check = |s: &str, want: Option<NeighborChoice>| {
        let got = s.parse::<NeighborChoice>();
        match (got, want) {
            (Ok(g), Some(w)) => assert_eq!(g, w, "{s}"),
            (Err(e), None) => assert!(
                matches!(e.kind(), GeometryErrorKind::InvalidParameter { .. }),
                "{s}: {e}"
            ),
            (g, w) => panic!("{s}: {g:?} vs {w:?}"),
        }
    };
    check("faces", Some(NeighborChoice::Faces));
    check("auto", Some(NeighborChoice::Auto));
    check("knn:4", Some(NeighborChoice::Knn(4)));
    check("knn:12", Some(NeighborChoice::Knn(12)));
    check("knn:0", None);
    check("knn:-1", None);
    check("knn:", None);
    check("knn", None);
    check("grid", None);
}

#[test]
fn graph_builders() {
    let g = graph::grid(90, 57, true).unwrap();
    assert_eq!(g.len(), 5130);
    let (lo, hi, _) = g.degree_stats().unwrap();
    assert_eq!((lo, hi), (3, 4));
    let g = graph::from_faces(4, &[vec![0, 1, 2, 3]]).unwrap();
    assert_eq!(g.of(0), &[1, 3], "a quad's diagonal is not an edge");
    let e = graph::from_faces(3, &[vec![0, 1, 2], vec![0, 1, 3]]).unwrap_err();
    assert!(matches!(
        e.kind(),
        GeometryErrorKind::BadFace { face: 1, .. }
    ));
    // kNN on a 5 x 5 planar grid with k = 4: interior points get their 4 grid neighbours.
    let p: Vec<Vec3> = (0..25)
        .map(|i| [(i % 5) as f64, (i / 5) as f64, 0.0])
        .collect();
    let g = graph::knn(&p, 4).unwrap();
    assert_eq!(g.of(12), &[7, 11, 13, 17]);
    assert!((0..25).all(|i| g.degree(i) >= 4));
}

fn opts(com: CenterOfMass, nb: NeighborChoice, resample: Option<Resample>) -> LoadOptions {
    LoadOptions {
        center_of_mass: com,
        neighbors: nb,
        resample,
        ..LoadOptions::default()
    }
}

#[test]
fn from_mesh_rules() {
    use CenterOfMass as C;
    use NeighborChoice as N;
    let cube = cuboid([0.0; 3], [2.0, 2.0, 2.0]);
    // Closed mesh, no normals: outward area-weighted normals, face-edge graph.
    let l = from_mesh(cube.clone(), &LoadOptions::default()).unwrap();
    assert!(l.closed && !l.winding_flipped);
    let s = 1.0 / 3f64.sqrt();
    assert!(close(l.set.normal(7), [s, s, s], 1e-15));
    assert_eq!(l.set.neighbors().degree(0), 3);
    // Mesh centroid as the origin.
    let l = from_mesh(cube.clone(), &opts(C::MeshSolid, N::Auto, None)).unwrap();
    assert!(close(l.set.center_of_mass(), [1.0; 3], 1e-12));
    assert!(close(l.set.position(0), [-1.0; 3], 1e-12));
    let l = from_mesh(cube.clone(), &opts(C::SurfacePoints, N::Knn(3), None)).unwrap();
    assert!(close(l.set.center_of_mass(), [1.0; 3], 1e-12));
    let l = from_mesh(
        cube.clone(),
        &opts(C::Point([5.0, 0.0, 0.0]), N::Faces, None),
    )
    .unwrap();
    assert!(close(l.set.position(0), [-5.0, 0.0, 0.0], 0.0));
    // Inward winding: flagged, normals still outward.
    let mut inv = cube.clone();
    inv.faces.iter_mut().for_each(|f| f.reverse());
    let l = from_mesh(inv, &LoadOptions::default()).unwrap();
    assert!(l.winding_flipped);
    assert!(close(l.set.normal(7), [s, s, s], 1e-15));
    // A bare point cloud: knn:4.
    let cloud = Mesh::new(
        (0..10).map(|i| [i as f64, 0.0, 0.0]).collect(),
        Some(vec![[0.0, 0.0, 1.0]; 10]),
        vec![],
    )
    .unwrap();
    let l = from_mesh(cloud.clone(), &LoadOptions::default()).unwrap();
    assert!(!l.closed);
    assert!((0..10).all(|i| l.set.neighbors().degree(i) >= 4));
    assert_eq!(l.set.neighbors().of(0), &[1, 2, 3, 4]);
}

#[test]
fn from_mesh_errors() {
    use CenterOfMass as C;
    use NeighborChoice as N;
    let check = |mesh: Mesh, o: LoadOptions, kind: fn(&GeometryErrorKind) -> bool| {
        let e = from_mesh(mesh, &o).unwrap_err();
        assert!(kind(e.kind()), "unexpected {e}");
    };
    let cube = cuboid([0.0; 3], [1.0; 3]);
    let d = LoadOptions::default();
    // Inconsistent winding on a closed mesh.
    let mut bad = cube.clone();
    bad.faces[2].reverse();
    check(bad, d, |k| {
        matches!(k, GeometryErrorKind::InconsistentOrientation { .. })
    });
    // Given normals pointing in (all of them, and just one).
    let mut inward = cube.clone();
    inward.normals = Some(inward.positions.iter().map(|p| sub([0.5; 3], *p)).collect());
    check(inward.clone(), d, |k| {
        matches!(
            k,
            GeometryErrorKind::InwardNormals {
                inward: 8,
                total: 8,
                first: 0
            }
        )
    });
    let mut one = cube.clone();
    one.normals = Some(one.positions.iter().map(|p| sub(*p, [0.5; 3])).collect());
    one.normals.as_mut().unwrap()[5] = [0.0, 0.0, -1.0];
    check(one, d, |k| {
        matches!(
            k,
            GeometryErrorKind::InwardNormals {
                inward: 1,
                first: 5,
                ..
            }
        )
    });
    // A vertex no face touches, without normals.
    let mut iso = cube.clone();
    iso.positions.push([9.0; 3]);
    check(iso, d, |k| {
        matches!(k, GeometryErrorKind::UndeterminedNormal { index: 8 })
    });
    // Mesh centroid of an open mesh.
    let mut open = cube.clone();
    open.faces.pop();
    check(open, opts(C::MeshSolid, N::Auto, None), |k| {
        matches!(k, GeometryErrorKind::NotClosed { .. })
    });
    // Faces asked of a point cloud, or of a resampled mesh; resampling a point cloud.
    let cloud = Mesh::new(
        vec![[0.0; 3], [1.0; 3]],
        Some(vec![[1.0, 0.0, 0.0]; 2]),
        vec![],
    )
    .unwrap();
    let param = |k: &GeometryErrorKind| matches!(k, GeometryErrorKind::InvalidParameter { .. });
    check(cloud.clone(), opts(C::Origin, N::Faces, None), param);
    let r = Some(Resample {
        points: 10,
        seed: 1,
    });
    check(cube.clone(), opts(C::Origin, N::Faces, r), param);
    check(cloud, opts(C::Origin, N::Auto, r), param);
    check(
        cube.clone(),
        opts(C::Origin, N::Auto, Some(Resample { points: 0, seed: 1 })),
        param,
    );
    // A face out of range in a hand-built mesh (fields are public).
    let mut broken = cube;
    broken.faces[0][0] = 99;
    check(broken, d, |k| {
        matches!(k, GeometryErrorKind::BadFace { face: 0, .. })
    });
}

/// Resampling counts beyond the cap are refused before anything is allocated (1e7 points
/// took 3 GB, 1e9 aborted and 2^64 - 1 exited with "capacity overflow").
#[test]
fn huge_resample_counts_are_refused() {
    let cube = cuboid([0.0; 3], [1.0; 3]);
    for points in [
        fcgrasp_geometry::MAX_RESAMPLE + 1,
        1_000_000_000,
        usize::MAX,
    ] {
        let err = from_mesh(
            cube.clone(),
            &opts(
                CenterOfMass::MeshSolid,
                NeighborChoice::Auto,
                Some(Resample { points, seed: 0 }),
            ),
        )
        .unwrap_err();
        assert!(
            matches!(
                err.kind(),
                GeometryErrorKind::InvalidParameter {
                    name: "resample",
                    ..
                }
            ),
            "{points}: {err}"
        );
        assert!(err.to_string().contains("more than"), "{err}");
    }
}

#[test]
fn resample_is_uniform_outward_and_seeded() {
    let cube = cuboid([0.0; 3], [1.0; 3]);
    let r = |seed| {
        from_mesh(
            cube.clone(),
            &opts(
                CenterOfMass::MeshSolid,
                NeighborChoice::Auto,
                Some(Resample { points: 3000, seed }),
            ),
        )
        .unwrap()
    };
    let a = r(7);
    assert_eq!(a.set.len(), 3000);
    assert_eq!(a.set, r(7).set, "same seed, same points");
    assert_ne!(a.set.positions(), r(8).set.positions());
    let mut per_face = [0usize; 6];
    for i in 0..a.set.len() {
        let (p, n) = (a.set.position(i), a.set.normal(i));
        assert!((norm(n) - 1.0).abs() < 1e-12);
        assert!(dot(p, n) > 0.0, "outward: {p:?} {n:?}");
        // Which face: the axis of the normal and its sign.
        let k = (0..3).find(|&k| n[k].abs() > 0.5).unwrap();
        per_face[2 * k + usize::from(n[k] > 0.0)] += 1;
    }
    // Equal areas: each face gets 500 +- 5 sigma (sigma ~ 20).
    assert!(
        per_face.iter().all(|&c| (400..=600).contains(&c)),
        "{per_face:?}"
    );
    assert!((0..3000).all(|i| a.set.neighbors().degree(i) >= 4));
    // Inward winding still resamples outward.
    let mut inv = cube.clone();
    inv.faces.iter_mut().for_each(|f| f.reverse());
    let b = from_mesh(
        inv,
        &opts(
            CenterOfMass::MeshSolid,
            NeighborChoice::Knn(6),
            Some(Resample {
                points: 200,
                seed: 1,
            }),
        ),
    )
    .unwrap();
    assert!((0..200).all(|i| dot(b.set.position(i), b.set.normal(i)) > 0.0));
    assert!((0..200).all(|i| b.set.neighbors().degree(i) >= 6));
}

#[test]
fn ply_round_trip() {
    let sphere = uv_sphere([1.0, 2.0, 3.0], 0.5, 16, 8, false);
    let loaded = from_mesh(
        sphere,
        &opts(CenterOfMass::MeshSolid, NeighborChoice::Auto, None),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.ply");
    write_ply(&path, &loaded.set, &loaded.mesh.faces).unwrap();
    let back = load(
        &path,
        &opts(CenterOfMass::MeshSolid, NeighborChoice::Auto, None),
    )
    .unwrap();
    assert_eq!(back.mesh.faces, loaded.mesh.faces);
    assert_eq!(back.set.neighbors(), loaded.set.neighbors());
    assert!(back.closed);
    for i in 0..loaded.set.len() {
        assert!(close(back.set.position(i), loaded.set.position(i), 1e-12));
        assert!(close(back.set.normal(i), loaded.set.normal(i), 1e-15));
    }
    // Deterministic bytes.
    let (mut x, mut y) = (Vec::new(), Vec::new());
    write_ply_to(&mut x, &loaded.set, &loaded.mesh.faces).unwrap();
    write_ply_to(&mut y, &loaded.set, &loaded.mesh.faces).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), x);
    assert_eq!(x, y);
}

/// An open mesh's derived normals are checked by its winding: outward passes, inward is
/// refused (or flipped, or reoriented, on request), inconsistent is refused (or reoriented);
/// a thin-walled open mesh (an open box inside an open box) passes although its inner
/// wall faces the centroid.
#[test]
fn open_meshes_are_checked_by_their_winding() {
    use fcgrasp_geometry::NormalPolicy;
    let policy = |normals| LoadOptions {
        normals,
        ..LoadOptions::default()
    };
    let mut open = cuboid([-1.0; 3], [1.0; 3]);
    open.faces.remove(1); // the top, z = 1
    let outward = from_mesh(open.clone(), &policy(NormalPolicy::Check)).unwrap();
    assert_eq!(outward.normals_flipped, 0);
    let mut inward = open.clone();
    inward.faces.iter_mut().for_each(|f| f.reverse());
    let e = from_mesh(inward.clone(), &policy(NormalPolicy::Check)).unwrap_err();
    assert!(
        matches!(e.kind(), GeometryErrorKind::InwardWinding { volume } if *volume < 0.0),
        "{e}"
    );
    for p in [NormalPolicy::Flip, NormalPolicy::Reorient] {
        let l = from_mesh(inward.clone(), &policy(p)).unwrap();
        assert_eq!(l.normals_flipped, 8, "{p:?}");
        assert_eq!(l.set.normals(), outward.set.normals(), "{p:?}");
    }
    assert!(from_mesh(inward, &policy(NormalPolicy::Trust)).is_ok());
    let mut mixed = open.clone();
    mixed.faces[0].reverse();
    let e = from_mesh(mixed.clone(), &policy(NormalPolicy::Check)).unwrap_err();
    assert!(
        matches!(e.kind(), GeometryErrorKind::InconsistentOrientation { .. }),
        "{e}"
    );
    assert!(from_mesh(mixed, &policy(NormalPolicy::Reorient)).is_ok());
    // A cup: the open box, and inside it a smaller one wound to face the cavity.
    let mut cup = open.clone();
    let mut inner = cuboid([-0.9, -0.9, -0.9], [0.9, 0.9, 1.0]);
    inner.faces.remove(1);
    inner.faces.iter_mut().for_each(|f| f.reverse());
    let base = cup.positions.len() as u32;
    cup.positions.extend(inner.positions);
    cup.faces.extend(
        inner
            .faces
            .into_iter()
            .map(|f| f.into_iter().map(|i| i + base).collect()),
    );
    assert!(from_mesh(cup, &policy(NormalPolicy::Check)).is_ok());
}
