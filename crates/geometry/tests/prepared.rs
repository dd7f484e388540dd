//! A `PreparedMesh` builds exactly what `from_file` builds, under every load option, on
//! closed and open meshes, and fails where it fails, with the same error, every time.

use std::path::Path;

use fcgrasp_geometry::io::read_mesh;
use fcgrasp_geometry::{
    from_file, CenterOfMass, LoadOptions, NeighborChoice, NormalPolicy, PreparedMesh, Resample,
};

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/objects")
        .join(name)
}

fn options() -> Vec<LoadOptions> {
    let resample = |seed| Some(Resample { points: 300, seed });
    let mut out = Vec::new();
    for normals in [
        NormalPolicy::Check,
        NormalPolicy::Reorient,
        NormalPolicy::Trust,
        NormalPolicy::Flip,
        NormalPolicy::Estimate { k: 12 },
    ] {
        for (resample, neighbors) in [
            (None, NeighborChoice::Auto),
            (None, NeighborChoice::Knn(6)),
            (resample(1), NeighborChoice::Auto),
            (resample(2), NeighborChoice::Knn(5)),
        ] {
            for center_of_mass in [
                CenterOfMass::Origin,
                CenterOfMass::SurfacePoints,
                CenterOfMass::MeshSolid,
            ] {
                out.push(LoadOptions {
                    center_of_mass,
                    neighbors,
                    resample,
                    normals,
                    viewpoint: None,
                });
            }
        }
    }
    out
}

#[test]
fn prepared_meshes_build_what_from_file_builds() {
    // The airfoil is closed, the bulb open (holes at its poles), so both the closed mesh's
    // checks and the open mesh's winding checks are kept and reused.
    for name in ["airfoil.ply", "bulb.ply", "patch.ply"] {
        let file = read_mesh(&fixture(name)).unwrap();
        let prepared = PreparedMesh::new(file.clone());
        let (mut built, mut failed) = (0, 0);
        // Twice over: the second pass runs on the kept checks.
        for _ in 0..2 {
            for opts in options() {
                let fresh = from_file(file.clone(), &opts);
                let kept = prepared.load(&opts);
                match (fresh, kept) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!(a, b, "{name} {opts:?}");
                        built += 1;
                    }
                    (Err(a), Err(b)) => {
                        assert_eq!(a.to_string(), b.to_string(), "{name} {opts:?}");
                        failed += 1;
                    }
                    (a, b) => panic!("{name} {opts:?}: from_file {a:?}, prepared {b:?}"),
                }
            }
        }
        assert!(built > 0, "{name}: nothing built");
        if name == "bulb.ply" {
            // com=mesh needs a closed mesh: refused on the open bulb, each time.
            assert!(failed > 0, "{name}: no option failed");
        }
    }
}
