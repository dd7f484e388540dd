//! The OFF reader (Geomview Object File Format).
//!
//! Accepted: a first token `OFF`, `NOFF`, `COFF` or `CNOFF`/`NCOFF` (alone on its line or
//! followed by the counts), then `nv nf [ne]`, then one vertex per line (`x y z`, then
//! `nx ny nz` for the `N` variants, further columns such as colours ignored), then one
//! face per line (`k i_1 ... i_k`, 0-based, further columns ignored). `#` starts a comment;
//! blank lines are skipped. The counts are checked against the number of lines left before
//! anything is allocated for them.

use super::{number, Source};
use crate::error::GeometryError;
use crate::math::Vec3;
use crate::mesh::Mesh;

/// True for the header tokens this reader accepts.
pub(crate) fn is_magic(token: &str) -> bool {
    matches!(token, "OFF" | "NOFF" | "COFF" | "CNOFF" | "NCOFF")
}

/// Reads an OFF file.
pub(crate) fn read(src: &Source) -> Result<Mesh, GeometryError> {
    let text = src.text("OFF")?;
    // Data lines: (1-based line number, tokens), comments and blanks removed.
    let mut lines = text.lines().enumerate().filter_map(|(k, l)| {
        let content = l.split('#').next().unwrap_or("").trim();
        (!content.is_empty()).then(|| (k + 1, content.split_whitespace().collect::<Vec<_>>()))
    });
    let Some((line, header)) = lines.next() else {
        return Err(src.error("line 1", "expected 'OFF', found an empty file"));
    };
    let magic = header.first().copied().unwrap_or("");
    if !is_magic(magic) {
        return Err(src.error(
            format!("line {line}"),
            format!("expected 'OFF', 'NOFF', 'COFF' or 'CNOFF', found '{magic}'"),
        ));
    }
    let with_normals = magic.contains('N');
    let (line, counts) = if header.len() > 1 {
        (line, header[1..].to_vec())
    } else {
        lines.next().ok_or_else(|| {
            src.error(
                format!("line {}", line + 1),
                "expected 'nv nf ne', found the end of the file",
            )
        })?
    };
    let parse_count = |t: Option<&&str>| t.and_then(|t| t.parse::<usize>().ok());
    let (Some(nv), Some(nf)) = (parse_count(counts.first()), parse_count(counts.get(1))) else {
        return Err(src.error(
            format!("line {line}"),
            format!("expected counts 'nv nf ne', found '{}'", counts.join(" ")),
        ));
    };
    let rest: Vec<(usize, Vec<&str>)> = lines.collect();
    if nv.saturating_add(nf) > rest.len() {
        return Err(src.error(
            format!("line {line}"),
            format!(
                "the counts announce {nv} vertices and {nf} faces, but only {} data lines follow",
                rest.len()
            ),
        ));
    }
    let cols = if with_normals { 6 } else { 3 };
    let mut positions: Vec<Vec3> = Vec::with_capacity(nv);
    let mut normals: Vec<Vec3> = Vec::with_capacity(if with_normals { nv } else { 0 });
    for (line, tokens) in &rest[..nv] {
        let nums: Option<Vec<f64>> = tokens.iter().take(cols).map(|t| number(t)).collect();
        match nums.as_deref() {
            Some(v) if v.len() == cols => {
                positions.push([v[0], v[1], v[2]]);
                if with_normals {
                    normals.push([v[3], v[4], v[5]]);
                }
            }
            _ => {
                return Err(src.error(
                    format!("line {line}"),
                    format!(
                        "expected vertex {} as {cols} numbers ({}), found '{}'",
                        positions.len(),
                        if with_normals {
                            "x y z nx ny nz"
                        } else {
                            "x y z"
                        },
                        tokens.join(" ")
                    ),
                ))
            }
        }
    }
    let mut faces = Vec::with_capacity(nf);
    for (line, tokens) in &rest[nv..nv + nf] {
        let bad = || {
            src.error(
                format!("line {line}"),
                format!(
                    "expected face {} as 'k i_1 ... i_k' with k >= 3 and 0-based vertex \
                     indices, found '{}'",
                    faces.len(),
                    tokens.join(" ")
                ),
            )
        };
        let k = tokens
            .first()
            .and_then(|t| t.parse::<usize>().ok())
            .ok_or_else(bad)?;
        // `tokens.len() <= k` rather than `< k + 1`: a count of usize::MAX must not overflow.
        if tokens.len() <= k {
            return Err(bad());
        }
        let face: Option<Vec<u32>> = tokens[1..=k].iter().map(|t| t.parse().ok()).collect();
        faces.push(face.ok_or_else(bad)?);
    }
    Mesh::new(positions, with_normals.then_some(normals), faces)
}
