//! The STL reader (ascii and binary), on `stl_io`.
//!
//! STL stores every triangle with its own three vertices, so a vertex shared by six
//! triangles appears six times. This reader **merges exactly equal positions**: vertices
//! whose `f32` coordinates are bit-identical (with `-0.0` read as `0.0`) become one, in
//! order of first appearance, and faces index that merged list. The number merged is
//! returned (and reported as [`super::MeshFile::merged_vertices`]). The facet normals in
//! the file are ignored (they are often zero or stale); normals come from the winding.
//! A facet with two bit-identical corners (zero area, no proper edges) is dropped; the
//! vertices it introduced stay in the list.
//!
//! Binary or ascii: a file whose length is exactly `84 + 50 n` bytes, `n` being the
//! little-endian count at byte 80, is binary, even if its 80-byte header starts with
//! `solid` (many exporters write that); otherwise a file starting with `solid` is ascii,
//! and anything else is binary, which must then hold at least `84 + 50 n` bytes (checked
//! before reading, so a wrong count cannot make the reader allocate or loop).

use std::collections::HashMap;
use std::io::Cursor;

use super::Source;
use crate::error::GeometryError;
use crate::math::Vec3;
use crate::mesh::Mesh;

const BINARY_HEADER: usize = 84;
const BINARY_TRIANGLE: usize = 50;

/// The triangle count a binary header claims, if the file has a header.
fn binary_count(bytes: &[u8]) -> Option<u64> {
    let c: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u32::from_le_bytes(c).into())
}

/// True when the file is exactly as long as a binary STL with its claimed count.
pub(crate) fn is_binary_size(bytes: &[u8]) -> bool {
    binary_count(bytes)
        .is_some_and(|n| bytes.len() as u64 == BINARY_HEADER as u64 + BINARY_TRIANGLE as u64 * n)
}

/// Reads an STL file: the mesh, the number of merged vertices and of dropped facets.
pub(crate) fn read(src: &Source) -> Result<(Mesh, usize, usize), GeometryError> {
    let bytes = src.bytes;
    let starts_solid = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .is_some_and(|i| bytes[i..].starts_with(b"solid"));
    if !is_binary_size(bytes) && starts_solid {
        return read_ascii(src);
    }
    let Some(n) = binary_count(bytes) else {
        return Err(src.error(
            format!("byte {}", bytes.len()),
            format!(
                "expected a binary STL header of {BINARY_HEADER} bytes (or an ascii STL \
                 starting with 'solid'), the file has {} bytes",
                bytes.len()
            ),
        ));
    };
    let needed = BINARY_HEADER as u64 + BINARY_TRIANGLE as u64 * n;
    if (bytes.len() as u64) < needed {
        return Err(src.error(
            format!("byte {}", bytes.len()),
            format!(
                "the binary STL header announces {n} triangles, which need {needed} bytes, \
                 but the file has {} (truncated, or not an STL file)",
                bytes.len()
            ),
        ));
    }
    // stl_io sniffs ascii by a leading "solid "; hide it so a binary file is read as one.
    let mut data = bytes.get(..needed as usize).unwrap_or(bytes).to_vec();
    if let Some(head) = data.get_mut(..5) {
        head.copy_from_slice(b"fcgrs");
    }
    let mut cursor = Cursor::new(data);
    let iter = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| src.error("byte 0", format!("expected a binary STL: {e}")))?;
    let mut merger = Merger::default();
    for (t, tri) in iter.enumerate() {
        let tri = tri.map_err(|e| {
            src.error(
                format!("byte {}", BINARY_HEADER + BINARY_TRIANGLE * t),
                format!("expected triangle {t}: {e}"),
            )
        })?;
        merger.push(&tri);
    }
    merger.finish()
}

/// Reads an ascii STL; an error names the line where the failing facet starts.
fn read_ascii(src: &Source) -> Result<(Mesh, usize, usize), GeometryError> {
    let text = src.text("an ascii STL")?;
    let trimmed = text.trim_start();
    let leading_lines = text
        .get(..text.len() - trimmed.len())
        .unwrap_or("")
        .matches('\n')
        .count();
    // stl_io wants "solid <name>" on the first line; a bare "solid" is valid STL too.
    let first_end = trimmed.find('\n').unwrap_or(trimmed.len());
    let owned;
    let body: &str = if trimmed.get(..first_end).unwrap_or("").trim() == "solid" {
        owned = format!("solid unnamed{}", trimmed.get(first_end..).unwrap_or(""));
        &owned
    } else {
        trimmed
    };
    let mut cursor = Cursor::new(body.as_bytes());
    let iter = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| src.error("line 1", format!("expected 'solid NAME': {e}")))?;
    let mut merger = Merger::default();
    for (t, tri) in iter.enumerate() {
        let tri = tri.map_err(|e| {
            let line = facet_line(body, t) + leading_lines;
            src.error(
                format!("line {line}"),
                format!("expected facet {t} ('facet normal ... endfacet') or 'endsolid': {e}"),
            )
        })?;
        merger.push(&tri);
    }
    merger.finish()
}

/// The 1-based line where facet `t` starts: stl_io skips blank lines and reads 7 per facet
/// after the `solid` line.
fn facet_line(text: &str, t: usize) -> usize {
    let target = 1 + 7 * t; // 0-based index among non-blank lines
    let mut seen = 0;
    for (k, l) in text.lines().enumerate() {
        if !l.trim().is_empty() {
            if seen == target {
                return k + 1;
            }
            seen += 1;
        }
    }
    text.lines().count() + 1
}

/// Merges bit-identical vertices.
#[derive(Default)]
struct Merger {
    index: HashMap<[u32; 3], u32>,
    positions: Vec<Vec3>,
    faces: Vec<Vec<u32>>,
    seen: usize,
    degenerate: usize,
}

impl Merger {
    fn push(&mut self, tri: &stl_io::Triangle) {
        let mut face = Vec::with_capacity(3);
        for v in &tri.vertices {
            // -0.0 + 0.0 = 0.0: one key for both zeros.
            let c = v.0.map(|x| x + 0.0);
            let key = c.map(f32::to_bits);
            let next = self.positions.len() as u32;
            let i = *self.index.entry(key).or_insert(next);
            if i == next {
                self.positions.push(c.map(f64::from));
            }
            face.push(i);
            self.seen += 1;
        }
        // A facet with two equal corners has no area and no proper edges: dropped.
        if face[0] != face[1] && face[1] != face[2] && face[2] != face[0] {
            self.faces.push(face);
        } else {
            self.degenerate += 1;
        }
    }

    fn finish(self) -> Result<(Mesh, usize, usize), GeometryError> {
        let merged = self.seen - self.positions.len();
        let mesh = Mesh::new(self.positions, None, self.faces)?;
        Ok((mesh, merged, self.degenerate))
    }
}
