#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Every reader on small files, valid and malformed, through one `check` helper per
//! boundary.

use std::path::Path;

use fcgrasp_geometry::io::{read_mesh_bytes, sniff};
use fcgrasp_geometry::{read_mesh, Format, GeometryError, GeometryErrorKind, MeshFile};

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// Reads `bytes` as if from a file called `name` (format from its extension, else sniffed).
fn read(name: &str, bytes: &[u8]) -> Result<MeshFile, GeometryError> {
    let path = Path::new(name);
    read_mesh_bytes(bytes, Format::from_extension(path), path)
}

/// What a valid file must read as.
struct Want {
    vertices: usize,
    faces: usize,
    normals: bool,
    merged: usize,
    format: Format,
}

fn check_ok(name: &str, bytes: &[u8], want: Want) -> MeshFile {
    let m = read(name, bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(m.mesh.positions.len(), want.vertices, "{name}: vertices");
    assert_eq!(m.mesh.faces.len(), want.faces, "{name}: faces");
    assert_eq!(m.mesh.normals.is_some(), want.normals, "{name}: normals");
    assert_eq!(m.merged_vertices, want.merged, "{name}: merged");
    assert_eq!(m.format, want.format, "{name}: format");
    m
}

/// A malformed file must give an error of the expected kind whose message contains
/// `needle` (the place, or what was expected).
fn check_err(name: &str, bytes: &[u8], kind: Kind, needle: &str) {
    match read(name, bytes) {
        Ok(m) => panic!("{name}: expected an error, read {:?}", m.mesh),
        Err(e) => {
            assert!(kind(e.kind()), "{name}: unexpected kind: {e}");
            let text = e.to_string();
            assert!(text.contains(needle), "{name}: '{text}' lacks '{needle}'");
        }
    }
}

/// Which error kind a malformed case must give.
type Kind = fn(&GeometryErrorKind) -> bool;

fn parse(k: &GeometryErrorKind) -> bool {
    matches!(k, GeometryErrorKind::Parse { .. })
}
fn bad_face(k: &GeometryErrorKind) -> bool {
    matches!(k, GeometryErrorKind::BadFace { .. })
}
fn non_finite(k: &GeometryErrorKind) -> bool {
    matches!(k, GeometryErrorKind::NonFinitePosition { index: 1, .. })
}
fn bad_normal(k: &GeometryErrorKind) -> bool {
    matches!(k, GeometryErrorKind::BadNormal { index: 1, .. })
}
fn empty(k: &GeometryErrorKind) -> bool {
    matches!(k, GeometryErrorKind::Empty)
}
fn unknown(k: &GeometryErrorKind) -> bool {
    matches!(k, GeometryErrorKind::UnknownFormat { .. })
}

const CUBE_V: [[f32; 3]; 8] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [1.0, 1.0, 1.0],
];
const CUBE_F: [[u32; 4]; 6] = [
    [0, 2, 3, 1],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 4, 6, 2],
    [1, 3, 7, 5],
];

/// A binary PLY of the cube with float x y z nx ny nz and uchar/int faces.
fn cube_ply_binary(big_endian: bool) -> Vec<u8> {
    let enc = if big_endian {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut b = format!(
        "ply\nformat {enc} 1.0\nelement vertex 8\nproperty float x\nproperty float y\n\
         property float z\nproperty float nx\nproperty float ny\nproperty float nz\n\
         element face 6\nproperty list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    let f32b = |x: f32| {
        if big_endian {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    for v in CUBE_V {
        for x in v {
            b.extend(f32b(x));
        }
        for x in v {
            b.extend(f32b(2.0 * x - 1.0));
        }
    }
    for f in CUBE_F {
        b.push(4);
        for i in f {
            let i = i as i32;
            b.extend(if big_endian {
                i.to_be_bytes()
            } else {
                i.to_le_bytes()
            });
        }
    }
    b
}

/// A binary STL of the cube (two triangles per quad), header text `head`.
fn cube_stl_binary(head: &[u8]) -> Vec<u8> {
    let mut b = vec![b' '; 80];
    b[..head.len()].copy_from_slice(head);
    b.extend(12u32.to_le_bytes());
    for f in CUBE_F {
        for t in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
            b.extend([0u8; 12]);
            for i in t {
                for x in CUBE_V[i as usize] {
                    b.extend(x.to_le_bytes());
                }
            }
            b.extend([0u8; 2]);
        }
    }
    b
}

#[test]
fn valid_files_read() {
    let file = |n: &str| std::fs::read(data(n)).unwrap();
    let want = |vertices, faces, normals, merged, format| Want {
        vertices,
        faces,
        normals,
        merged,
        format,
    };
    let m = check_ok(
        "cube.ply",
        &file("cube.ply"),
        want(8, 6, false, 0, Format::Ply),
    );
    assert_eq!(m.mesh.faces[5], vec![1, 3, 7, 5]);
    for be in [false, true] {
        let m = check_ok(
            "b.ply",
            &cube_ply_binary(be),
            want(8, 6, true, 0, Format::Ply),
        );
        assert_eq!(m.mesh.positions[7], [1.0, 1.0, 1.0]);
        assert_eq!(m.mesh.normals.as_ref().unwrap()[0], [-1.0, -1.0, -1.0]);
    }
    let m = check_ok(
        "cube.obj",
        &file("cube.obj"),
        want(8, 6, true, 0, Format::Obj),
    );
    assert_eq!(m.mesh.faces[4], vec![0, 4, 6, 2], "negative indices");
    // Vertex 0 is on three faces with normals -z, -y, -x: their normalised sum.
    let n0 = m.mesh.normals.as_ref().unwrap()[0];
    assert_eq!(n0, [-1.0, -1.0, -1.0]);
    let m = check_ok(
        "cube.off",
        &file("cube.off"),
        want(8, 6, false, 0, Format::Off),
    );
    assert_eq!(m.mesh.faces[0], vec![0, 2, 3, 1]);
    let m = check_ok(
        "cube_ascii.stl",
        &file("cube_ascii.stl"),
        want(8, 12, false, 28, Format::Stl),
    );
    assert!(m.mesh.is_closed());
    check_ok(
        "cube.stl",
        &cube_stl_binary(b"binary"),
        want(8, 12, false, 28, Format::Stl),
    );
    // Many exporters start a binary header with "solid": the size decides.
    check_ok(
        "cube.stl",
        &cube_stl_binary(b"solid exported"),
        want(8, 12, false, 28, Format::Stl),
    );
    let m = check_ok(
        "points.txt",
        &file("points.txt"),
        want(5, 0, true, 0, Format::Text),
    );
    assert_eq!(m.mesh.normals.as_ref().unwrap()[1], [-2.0, 0.0, 0.0]);
    // A bare point cloud in OBJ: vn i belongs to v i.
    check_ok(
        "cloud.obj",
        b"v 0 0 0\nv 1 0 0\nvn 0 0 1\nvn 0 0 1\n",
        want(2, 0, true, 0, Format::Obj),
    );
    check_ok(
        "n.off",
        b"NOFF 2 0 0\n0 0 0 0 0 1\n1 0 0 0 0 1 # comment\n",
        want(2, 0, true, 0, Format::Off),
    );
    // A bare "solid" line is ascii STL too.
    check_ok(
        "t.stl",
        b"solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n",
        want(3, 1, false, 0, Format::Stl),
    );
}

#[test]
fn committed_files_load_by_path_and_sniff() {
    for (name, format) in [
        ("cube.ply", Format::Ply),
        ("cube.obj", Format::Obj),
        ("cube.off", Format::Off),
        ("cube_ascii.stl", Format::Stl),
        ("points.txt", Format::Text),
    ] {
        let m = read_mesh(&data(name)).unwrap();
        assert_eq!(m.format, format);
        let bytes = std::fs::read(data(name)).unwrap();
        assert_eq!(sniff(&bytes), Some(format), "{name}");
        // No extension: the content decides.
        assert_eq!(read("noext", &bytes).unwrap().mesh, m.mesh, "{name}");
    }
    assert_eq!(sniff(&cube_ply_binary(false)), Some(Format::Ply));
    assert_eq!(sniff(&cube_stl_binary(b"x")), Some(Format::Stl));
    let e = read_mesh(&data("does-not-exist.ply")).unwrap_err();
    assert!(matches!(e.kind(), GeometryErrorKind::Io { .. }));
    assert!(e.to_string().contains("does-not-exist.ply"));
}

#[test]
fn malformed_ply() {
    let head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\n";
    let normals = "property double nx\nproperty double ny\nproperty double nz\n";
    let faces = "element face 1\nproperty list uchar int vertex_indices\n";
    let cases: Vec<(String, Kind, &str)> = vec![
        (String::new(), parse, "a.ply: header"),
        ("plx\n".into(), parse, "magic"),
        (format!("{head}end_header\n0 0 0\n"), parse, "only 6 bytes follow"),
        (format!("{head}end_header\n0 0 0\n1 x 0\n"), parse, "line 9"),
        (format!("{head}end_header\n0.0 0.0 0.0\n1.0 0.0\n"), parse, "line 9"),
        (head.to_string(), parse, "end_header"),
        ("ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nend_header\n0\n".into(), parse, "'y'"),
        // ply-rs's ascii grammar has no NaN or infinity: a parse error on the line.
        (format!("{head}end_header\n0 0 0\nnan 0 0\n"), parse, "line 9"),
        (format!("{head}end_header\n0 0 0\n1e999 0 0\n"), non_finite, "point 1"),
        (format!("{head}{normals}end_header\n0 0 0 0 0 1\n1 0 0 0 0 0\n"), bad_normal, "point 1"),
        (format!("{head}{faces}end_header\n0 0 0\n1 0 0\n3 0 1 2\n"), bad_face, "face 0"),
        (format!("{head}{faces}end_header\n0 0 0\n1 0 0\n3 0 1 1\n"), bad_face, "repeated"),
        (format!("{head}{faces}end_header\n0 0 0\n1 0 0\n3 0 1 -1\n"), bad_face, "negative"),
        (format!("{head}{faces}end_header\n0 0 0\n1 0 0\n2 0 1\n"), bad_face, "at least 3"),
        ("ply\nformat ascii 1.0\nelement vertex 0\nproperty double x\nproperty double y\nproperty double z\nend_header\n".into(), empty, "empty"),
    ];
    for (text, kind, needle) in &cases {
        check_err("a.ply", text.as_bytes(), *kind, needle);
    }
    // Binary: truncated payload names a byte offset.
    let mut b = cube_ply_binary(false);
    b.truncate(b.len() - 3);
    check_err("b.ply", &b, parse, "b.ply: byte");
    let mut nan = cube_ply_binary(false);
    let start = nan.len() - 6 * 17 - 8 * 24;
    nan[start + 24..start + 28].copy_from_slice(&f32::NAN.to_le_bytes());
    check_err("b.ply", &nan, non_finite, "point 1");
    let full = cube_ply_binary(true);
    let body = full.len() - 6 * 17; // drop the faces: the size check catches it
    check_err("b.ply", &full[..body], parse, "bytes");
    let mut garbage = b"ply\n".to_vec();
    garbage.extend((0..200u8).map(|i| i.wrapping_mul(151)));
    check_err("g.ply", &garbage, parse, "header");
}

#[test]
fn huge_ply_header_fails_fast() {
    for enc in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let text = format!(
            "ply\nformat {enc} 1.0\nelement vertex 1000000000000\nproperty float x\n\
             property float y\nproperty float z\nelement face 1000000000000\n\
             property list uchar int vertex_indices\nend_header\n0 0 0\n"
        );
        // Refused from the header, before any allocation (the message comes from the
        // header's count check; reading 1e12 vertices would run for hours or exhaust memory).
        check_err("huge.ply", text.as_bytes(), parse, "1000000000000 vertex");
    }
}

#[test]
fn malformed_obj() {
    let cases: [(&str, Kind, &str); 11] = [
        ("", empty, "empty"),
        ("v 0 0 0\nv 1 0\n", parse, "line 2"),
        ("v 0 0 0\nv 1 0 zero\n", parse, "line 2"),
        ("v 0 0 0\nvn 1 0\n", parse, "line 2"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", parse, "line 4"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", parse, "line 4"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", parse, "line 4"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n", bad_face, "face 0"),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n",
            parse,
            "normal indices",
        ),
        ("v 0 0 0\nbogus 1 2 3\n", parse, "line 2"),
        ("v 0 0 0\nv nan 0 0\n", non_finite, "point 1"),
    ];
    for (text, kind, needle) in cases {
        check_err("a.obj", text.as_bytes(), kind, needle);
    }
    check_err("a.obj", &[b'v', b' ', 0xff, 0xfe], parse, "UTF-8");
}

#[test]
fn malformed_stl() {
    let good = std::fs::read(data("cube_ascii.stl")).unwrap();
    let text = String::from_utf8(good).unwrap();
    // Break the second facet's first vertex (line 10).
    let broken = text.replacen("vertex 0 0 0", "vertex 0 0", 2);
    let broken = broken.replacen("vertex 0 0\n", "vertex 0 0 0\n", 1);
    check_err("a.stl", broken.as_bytes(), parse, "line 9");
    check_err("a.stl", b"solid x\nendsolid x\n", empty, "empty");
    check_err(
        "a.stl",
        b"solid x\nfacet normal 0 0 1\nouter loop\n",
        parse,
        "line 2",
    );
    let mut b = cube_stl_binary(b"bin");
    b.truncate(b.len() - 1);
    check_err("b.stl", &b, parse, "12 triangles");
    check_err("b.stl", &[1u8; 40], parse, "84 bytes");
    let mut huge = vec![0u8; 84];
    huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    check_err("b.stl", &huge, parse, "4294967295 triangles");
    let mut nan = cube_stl_binary(b"bin");
    // Triangle 0, vertex 1 (the second distinct vertex), x coordinate.
    nan[84 + 12 + 12..84 + 12 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
    check_err("b.stl", &nan, non_finite, "point 1");
}

#[test]
fn malformed_off_and_text() {
    let off: [(&str, Kind, &str); 8] = [
        ("", parse, "empty"),
        ("OFX\n3 1 0\n", parse, "line 1"),
        ("OFF\n3 x 0\n", parse, "line 2"),
        (
            "OFF\n1000000000000 1 0\n0 0 0\n",
            parse,
            "1000000000000 vertices",
        ),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n", parse, "line 5"),
        (
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n",
            parse,
            "line 6",
        ),
        (
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
            bad_face,
            "face 0",
        ),
        (
            "NOFF\n2 0 0\n0 0 0 0 0 1\n1 0 0 0 0 0\n",
            bad_normal,
            "point 1",
        ),
    ];
    for (text, kind, needle) in off {
        check_err("a.off", text.as_bytes(), kind, needle);
    }
    let txt: [(&str, Kind, &str); 5] = [
        ("", empty, "empty"),
        ("# only a comment\n", empty, "empty"),
        ("0 0 0 0 0 1\n1 0 0 0 0\n", parse, "line 2"),
        ("0 0 0 0 0 1\n1 0 0 0 0 0\n", bad_normal, "point 1"),
        ("0 0 0 0 0 1\nNaN 0 0 0 0 1\n", non_finite, "point 1"),
    ];
    for (text, kind, needle) in txt {
        check_err("a.txt", text.as_bytes(), kind, needle);
    }
    check_err("noext", b"", unknown, "empty");
    check_err("noext", b"\x00\x01garbage", unknown, "unknown file format");
    check_err("a.unknown", b"hello world\n", unknown, "a.unknown");
}

/// A UTF-8 byte-order mark before a text format is dropped (it gave "expected six numbers
/// ... found '1 0 0 1 0 0' (6 fields)"), with or without an extension to say the format.
#[test]
fn a_byte_order_mark_is_dropped() {
    let bom = |t: &str| [b"\xEF\xBB\xBF".as_slice(), t.as_bytes()].concat();
    let text = bom("1 0 0 1 0 0\n0 1 0 0 1 0\n0 0 1 0 0 1\n");
    for name in ["bom.txt", "bom"] {
        let m = read(name, &text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.mesh.positions.len(), 3, "{name}");
        assert_eq!(m.format, Format::Text, "{name}");
    }
    let obj = bom("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(read("bom.obj", &obj).unwrap().mesh.faces.len(), 1);
    let off = bom("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    assert_eq!(read("bom.off", &off).unwrap().mesh.faces.len(), 1);
}

#[test]
fn obj_agrees_with_tobj() {
    let bytes = std::fs::read(data("cube.obj")).unwrap();
    let ours = read("cube.obj", &bytes).unwrap().mesh;
    let opts = tobj::LoadOptions {
        triangulate: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut bytes.as_slice(), &opts, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .unwrap();
    // tobj re-indexes, so compare triangles by their corner positions.
    let mut theirs: Vec<[[u32; 3]; 3]> = Vec::new();
    for m in &models {
        let p = &m.mesh.positions;
        for t in m.mesh.indices.chunks(3) {
            theirs.push([0, 1, 2].map(|k| {
                let i = t[k] as usize * 3;
                [p[i], p[i + 1], p[i + 2]].map(|x| x.to_bits())
            }));
        }
    }
    let mut mine: Vec<[[u32; 3]; 3]> = ours
        .triangles()
        .map(|t| t.map(|i| ours.positions[i as usize].map(|x| (x as f32).to_bits())))
        .collect();
    theirs.sort();
    mine.sort();
    assert_eq!(mine, theirs);
}

/// A PCD file of `points` (x y z normal_x normal_y normal_z, then an `rgb` field that is
/// skipped) in `data` layout; binary_compressed uses literal LZF runs, and a run of
/// repeated bytes as a back reference.
fn pcd(points: &[[f32; 6]], data: &str) -> Vec<u8> {
    let n = points.len();
    let mut out = format!(
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n\
         FIELDS x y z normal_x normal_y normal_z rgb\nSIZE 4 4 4 4 4 4 4\nTYPE F F F F F F U\n\
         COUNT 1 1 1 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
    )
    .into_bytes();
    match data {
        "ascii" => {
            for p in points {
                let line: Vec<String> = p.iter().map(|v| v.to_string()).collect();
                out.extend(format!("{} 4278190080\n", line.join(" ")).bytes());
            }
        }
        "binary" => {
            for p in points {
                p.iter().for_each(|v| out.extend(v.to_le_bytes()));
                out.extend(7u32.to_le_bytes());
            }
        }
        _ => {
            // Column by column, then LZF.
            let mut raw = Vec::new();
            for f in 0..6 {
                points.iter().for_each(|p| raw.extend(p[f].to_le_bytes()));
            }
            let rgb_start = raw.len();
            points.iter().for_each(|_| raw.extend(7u32.to_le_bytes()));
            let mut packed = Vec::new();
            for chunk in raw[..rgb_start].chunks(32) {
                packed.push((chunk.len() - 1) as u8);
                packed.extend_from_slice(chunk);
            }
            // The rgb column: the first 4 bytes literally, the rest as one back reference
            // (4 bytes back) of length up to 264 per control, as LZF does.
            let mut left = raw.len() - rgb_start;
            packed.push(3);
            packed.extend_from_slice(&raw[rgb_start..rgb_start + 4]);
            left -= 4;
            while left > 0 {
                // 264 (the longest LZF match) and every remainder are multiples of 4.
                let len = left.min(264);
                let l = len - 2;
                if l < 7 {
                    packed.push((l as u8) << 5);
                } else {
                    packed.push(7 << 5);
                    packed.push((l - 7) as u8);
                }
                packed.push(3); // 4 bytes back
                left -= len;
            }
            out.extend((packed.len() as u32).to_le_bytes());
            out.extend((raw.len() as u32).to_le_bytes());
            out.extend(packed);
        }
    }
    out
}

/// PCD in its three layouts reads the same points and normals; invalid (NaN) points are
/// left out; bad headers and short data are errors, never panics.
#[test]
fn pcd_round_trips() {
    let points: Vec<[f32; 6]> = (0..50)
        .map(|i| {
            let a = i as f32 * 0.37;
            [a.cos(), a.sin(), 0.1 * i as f32, a.cos(), a.sin(), 0.0]
        })
        .collect();
    let path = Path::new("cloud.pcd");
    for data in ["ascii", "binary", "binary_compressed"] {
        let bytes = pcd(&points, data);
        assert_eq!(sniff(&bytes), Some(Format::Pcd));
        let m = read_mesh_bytes(&bytes, Format::from_extension(path), path)
            .unwrap_or_else(|e| panic!("{data}: {e}"));
        assert_eq!(m.format, Format::Pcd);
        assert_eq!(m.mesh.positions.len(), 50, "{data}");
        let normals = m.mesh.normals.as_ref().unwrap();
        // Binary layouts hold the f32 values; ascii their shortest decimal, read as f64.
        let exact = |v: f32| {
            if data == "ascii" {
                v.to_string().parse::<f64>().unwrap()
            } else {
                v as f64
            }
        };
        for (i, p) in points.iter().enumerate() {
            let want = [exact(p[0]), exact(p[1]), exact(p[2])];
            assert_eq!(m.mesh.positions[i], want, "{data} point {i}");
            assert_eq!(normals[i], [exact(p[3]), exact(p[4]), exact(p[5])]);
        }
    }
    // An invalid point (NaN) is left out.
    let mut with_nan = points.clone();
    with_nan[3][0] = f32::NAN;
    let m = read_mesh_bytes(&pcd(&with_nan, "binary"), Some(Format::Pcd), path).unwrap();
    assert_eq!(m.mesh.positions.len(), 49);
    // Short data, wrong counts, an unknown layout: errors.
    let full = pcd(&points, "binary");
    assert!(read_mesh_bytes(&full[..full.len() - 1], Some(Format::Pcd), path).is_err());
    let compressed = pcd(&points, "binary_compressed");
    assert!(read_mesh_bytes(&compressed[..compressed.len() - 1], Some(Format::Pcd), path).is_err());
    let text = String::from_utf8(pcd(&points, "ascii")).unwrap();
    for (from, to) in [
        ("POINTS 50", "POINTS 51"),
        ("DATA ascii", "DATA lzma"),
        ("SIZE 4 4 4 4 4 4 4", "SIZE 4 4 4"),
    ] {
        let e = read_mesh_bytes(text.replace(from, to).as_bytes(), Some(Format::Pcd), path);
        assert!(e.is_err(), "{to}");
    }
    let huge = text
        .replace("POINTS 50", "POINTS 99999999999999")
        .replace("DATA ascii", "DATA binary");
    assert!(read_mesh_bytes(huge.as_bytes(), Some(Format::Pcd), path).is_err());
}
