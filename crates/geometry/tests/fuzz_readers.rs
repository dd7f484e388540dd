#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Bounded fuzzing inside `cargo test`: random bytes and mutated valid files go to every
//! reader (and through `from_mesh`); each must return a typed error or a valid result,
//! never panic. The same harness suits a cargo-fuzz target (`read_mesh_bytes` on the
//! input with each `Format`).

use std::path::Path;

use fcgrasp_geometry::io::read_mesh_bytes;
use fcgrasp_geometry::{from_mesh, Format, LoadOptions, NeighborChoice, Resample};
use proptest::prelude::*;

/// The harness: every format plus sniffing; a valid mesh also goes through `from_mesh`.
fn harness(bytes: &[u8]) {
    let formats = [
        None,
        Some(Format::Ply),
        Some(Format::Obj),
        Some(Format::Stl),
        Some(Format::Off),
        Some(Format::Text),
    ];
    for f in formats {
        if let Ok(m) = read_mesh_bytes(bytes, f, Path::new("fuzz")) {
            assert!(m.mesh.validate().is_ok());
            for opts in [
                LoadOptions::default(),
                LoadOptions {
                    neighbors: NeighborChoice::Knn(3),
                    resample: Some(Resample {
                        points: 16,
                        seed: 0,
                    }),
                    ..LoadOptions::default()
                },
            ] {
                if let Ok(l) = from_mesh(m.mesh.clone(), &opts) {
                    assert!(!l.set.is_empty());
                }
            }
        }
    }
}

fn seeds() -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let mut out: Vec<Vec<u8>> = [
        "cube.ply",
        "cube.obj",
        "cube.off",
        "cube_ascii.stl",
        "points.txt",
    ]
    .iter()
    .map(|n| std::fs::read(dir.join(n)).unwrap())
    .collect();
    // A binary little-endian PLY triangle and a binary STL triangle.
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n\
end_header\n"
        .to_vec();
    for v in [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        v.iter().for_each(|x| ply.extend(x.to_le_bytes()));
    }
    ply.push(3);
    [0i32, 1, 2]
        .iter()
        .for_each(|i| ply.extend(i.to_le_bytes()));
    out.push(ply);
    let mut stl = vec![0u8; 80];
    stl.extend(1u32.to_le_bytes());
    stl.extend([0u8; 12]);
    for v in [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        v.iter().for_each(|x| stl.extend(x.to_le_bytes()));
    }
    stl.extend([0u8; 2]);
    out.push(stl);
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        harness(&bytes);
    }

    #[test]
    fn mutated_files_never_panic(
        which in 0usize..7,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let mut bytes = seeds()[which].clone();
        for (at, b) in edits {
            let i = at.index(bytes.len());
            bytes[i] = b;
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len() + 1));
        }
        harness(&bytes);
    }
}

#[test]
fn seeds_are_valid() {
    for (i, s) in seeds().iter().enumerate() {
        assert!(
            read_mesh_bytes(s, None, Path::new("seed")).is_ok(),
            "seed {i}"
        );
    }
}
