//! The ASCII PLY writer.
//!
//! Output is deterministic: the same [`PointSet`] and faces give byte-identical files on
//! every platform. Every float is written with Rust's `{:e}` formatting, the *shortest*
//! decimal in scientific notation that parses back to exactly the same `f64` (e.g. `1.5e0`,
//! `-2.5e-7`, `0e0`), so a write followed by a read loses nothing beyond the one rounding of
//! `r_i + c` below.
//!
//! Layout:
//! ```text
//! ply
//! format ascii 1.0
//! comment fcgrasp-geometry
//! element vertex N
//! property double x            positions in input coordinates: p_i = r_i + c
//! property double y            (c = PointSet::center_of_mass)
//! property double z
//! property double nx           outward unit normals
//! property double ny
//! property double nz
//! element face F               only when there are faces
//! property list uchar uint vertex_indices   (`uint uint` if a face has > 255 vertices)
//! end_header
//! ```
//! The neighbour graph is not written (PLY has no standard element for it); a reader
//! rebuilds it from the faces.

use std::io::{self, Write};
use std::path::Path;

use crate::error::{GeometryError, GeometryErrorKind};
use crate::math;
use crate::point_set::PointSet;

/// Writes `set` (positions in input coordinates `r_i + center_of_mass`, normals) and
/// `faces` (indices into the set's points) as ASCII PLY to `w`.
///
/// A face with fewer than 3 vertices or an index `>= set.len()` is an
/// [`io::ErrorKind::InvalidInput`] error, reported before anything is written.
pub fn write_ply_to(w: &mut dyn Write, set: &PointSet, faces: &[Vec<u32>]) -> io::Result<()> {
    let n = set.len();
    let mut max_arity = 0usize;
    for (f, face) in faces.iter().enumerate() {
        if face.len() < 3 {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("face {f} has {} vertices, at least 3 needed", face.len()),
            ));
        }
        if let Some(&bad) = face.iter().find(|&&v| v as usize >= n) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("face {f} refers to vertex {bad}, but there are only {n} points"),
            ));
        }
        max_arity = max_arity.max(face.len());
    }
    let mut out = io::BufWriter::new(w);
    writeln!(out, "ply")?;
    writeln!(out, "format ascii 1.0")?;
    writeln!(out, "comment fcgrasp-geometry")?;
    writeln!(out, "element vertex {n}")?;
    for p in ["x", "y", "z", "nx", "ny", "nz"] {
        writeln!(out, "property double {p}")?;
    }
    if !faces.is_empty() {
        let count_type = if max_arity <= u8::MAX as usize {
            "uchar"
        } else {
            "uint"
        };
        writeln!(out, "element face {}", faces.len())?;
        writeln!(out, "property list {count_type} uint vertex_indices")?;
    }
    writeln!(out, "end_header")?;
    let c = set.center_of_mass();
    for (r, nrm) in set.positions().iter().zip(set.normals()) {
        let p = math::add(*r, c);
        writeln!(
            out,
            "{:e} {:e} {:e} {:e} {:e} {:e}",
            p[0], p[1], p[2], nrm[0], nrm[1], nrm[2]
        )?;
    }
    for face in faces {
        write!(out, "{}", face.len())?;
        for v in face {
            write!(out, " {v}")?;
        }
        writeln!(out)?;
    }
    out.flush()
}

/// Writes `set` and `faces` as ASCII PLY to the file at `path` (created or truncated); see
/// [`write_ply_to`]. Errors are [`GeometryErrorKind::Io`] naming the file.
pub fn write_ply(path: &Path, set: &PointSet, faces: &[Vec<u32>]) -> Result<(), GeometryError> {
    let io_err = |source| GeometryErrorKind::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::create(path).map_err(io_err)?;
    write_ply_to(&mut file, set, faces).map_err(io_err)?;
    file.sync_all().map_err(io_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbors::Neighbors;

    fn two_points() -> PointSet {
        PointSet::with_center_of_mass(
            vec![[1.5, 0.0, -2.5e-7], [0.1, 2.0, 3.0]],
            vec![[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
            Neighbors::empty(2).unwrap(),
            [1.0, 0.0, 0.0],
        )
        .unwrap()
    }

    #[test]
    fn header_and_shortest_floats() {
        let mut buf = Vec::new();
        write_ply_to(&mut buf, &two_points(), &[]).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[3], "element vertex 2");
        assert_eq!(lines[10], "end_header");
        // 1.5 - 1 + 1 round-trips exactly; -2.5e-7 is written in its shortest form.
        assert_eq!(lines[11], "1.5e0 0e0 -2.5e-7 0e0 0e0 1e0");
        assert!(!text.contains("element face"));
    }

    #[test]
    fn bad_faces_are_rejected_before_writing() {
        let mut buf = Vec::new();
        let e = write_ply_to(&mut buf, &two_points(), &[vec![0, 1, 2]]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        let e = write_ply_to(&mut buf, &two_points(), &[vec![0, 1]]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(buf.is_empty());
    }
}
