//! The Wavefront OBJ reader (`v`, `vn`, `f`).
//!
//! Hand-written rather than on `tobj`, because `tobj` re-indexes vertices in order of first
//! use per object and drops vertices no face uses (so a bare `v`/`vn` point cloud would
//! come back empty), and its errors carry no line numbers; fcgrasp needs point indices to
//! be positions in the file's `v` list and parse errors that say where. (`tobj` remains a
//! dev-dependency: the tests check this reader against it.)
//!
//! Rules:
//! - `v x y z [w]` (divided by `w` when given; extra colour columns `r g b` ignored),
//!   `vn x y z`, `f a b c ...` with corners `v`, `v/vt`, `v//vn` or `v/vt/vn`; indices are
//!   1-based, negative ones count back from the last `v` (or `vn`) defined so far.
//! - Per-vertex normals: a vertex's normal is the normalised sum of the unit `vn` of every
//!   face corner that names one for it (so corners with different normals, as at a sharp
//!   edge, average). If some vertex gets none from the faces, the file's normals are used
//!   only when there are exactly as many `vn` as `v` and no corner names one (the usual
//!   point-cloud layout, `vn` i belongs to `v` i); otherwise the mesh has no normals and
//!   they are derived from the faces.
//! - `vt`, `l`, `p`, groups, smoothing, materials and the free-form statements are skipped;
//!   any other statement is an error naming the line.

use super::{number, Source};
use crate::error::GeometryError;
use crate::math::{self, Vec3};
use crate::mesh::Mesh;

/// Statements that are valid OBJ but carry nothing fcgrasp reads.
const SKIPPED: &[&str] = &[
    "vt",
    "vp",
    "l",
    "p",
    "o",
    "g",
    "s",
    "mg",
    "usemtl",
    "mtllib",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "lod",
    "shadow_obj",
    "trace_obj",
    "ctech",
    "stech",
    "bevel",
    "c_interp",
    "d_interp",
    "call",
    "csh",
];

/// One face corner as resolved 0-based indices (normal optional) and the face's line.
struct RawFace {
    line: usize,
    corners: Vec<(i64, Option<i64>)>,
}

/// Reads an OBJ file.
pub(crate) fn read(src: &Source) -> Result<Mesh, GeometryError> {
    let text = src.text("OBJ")?;
    let mut positions: Vec<Vec3> = Vec::new();
    let mut file_normals: Vec<Vec3> = Vec::new();
    let mut faces: Vec<RawFace> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut tokens = content.split_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        let rest: Vec<&str> = tokens.collect();
        let at = format!("line {line}");
        match keyword {
            "v" => {
                let nums: Option<Vec<f64>> = rest.iter().map(|t| number(t)).collect();
                let p = match nums.as_deref() {
                    Some([x, y, z]) | Some([x, y, z, _, _, _]) => [*x, *y, *z],
                    Some([x, y, z, w]) if *w != 0.0 => [x / w, y / w, z / w],
                    _ => {
                        return Err(src.error(
                            at,
                            format!(
                                "expected 'v x y z [w]' with numbers (w non-zero), found '{}'",
                                content.trim()
                            ),
                        ))
                    }
                };
                positions.push(p);
            }
            "vn" => {
                let nums: Option<Vec<f64>> = rest.iter().map(|t| number(t)).collect();
                let Some([x, y, z]) = nums.as_deref() else {
                    return Err(src.error(
                        at,
                        format!(
                            "expected 'vn x y z' with numbers, found '{}'",
                            content.trim()
                        ),
                    ));
                };
                file_normals.push([*x, *y, *z]);
            }
            "f" => {
                if rest.len() < 3 {
                    return Err(src.error(
                        at,
                        format!(
                            "expected a face of at least 3 corners, found {}",
                            rest.len()
                        ),
                    ));
                }
                let mut corners = Vec::with_capacity(rest.len());
                for corner in &rest {
                    let c = parse_corner(corner, positions.len(), file_normals.len()).ok_or_else(
                        || {
                            src.error(
                                at.clone(),
                                format!(
                                    "expected a face corner 'v', 'v/vt', 'v//vn' or \
                                     'v/vt/vn' with non-zero integer indices, found '{corner}'"
                                ),
                            )
                        },
                    )?;
                    corners.push(c);
                }
                faces.push(RawFace { line, corners });
            }
            kw if SKIPPED.contains(&kw) => {}
            kw => {
                return Err(src.error(
                    at,
                    format!("expected an OBJ statement such as v, vn or f, found '{kw}'"),
                ))
            }
        }
    }
    let n = positions.len();
    let mut out_faces = Vec::with_capacity(faces.len());
    let mut sums = vec![[0.0; 3]; n];
    let mut has = vec![false; n];
    let mut any_corner_normal = false;
    for face in &faces {
        let mut ix = Vec::with_capacity(face.corners.len());
        for &(v, vn) in &face.corners {
            let vi = usize::try_from(v).ok().filter(|&v| v < n).ok_or_else(|| {
                src.error(
                    format!("line {}", face.line),
                    format!(
                        "expected vertex indices 1..={n}, found one that resolves to {}",
                        v + 1
                    ),
                )
            })?;
            if let Some(vn) = vn {
                let nn = usize::try_from(vn)
                    .ok()
                    .and_then(|i| file_normals.get(i))
                    .ok_or_else(|| {
                        src.error(
                            format!("line {}", face.line),
                            format!(
                                "expected normal indices 1..={}, found one that resolves to {}",
                                file_normals.len(),
                                vn + 1
                            ),
                        )
                    })?;
                any_corner_normal = true;
                if let (Some(u), Some(slot)) = (math::normalize(*nn), sums.get_mut(vi)) {
                    *slot = math::add(*slot, u);
                }
                if let Some(h) = has.get_mut(vi) {
                    *h = true;
                }
            }
            ix.push(vi as u32);
        }
        out_faces.push(ix);
    }
    let normals = if n > 0 && has.iter().all(|&h| h) {
        Some(sums)
    } else if !any_corner_normal && !file_normals.is_empty() && file_normals.len() == n {
        Some(file_normals)
    } else {
        None
    };
    Mesh::new(positions, normals, out_faces)
}

/// One corner `v[/vt[/vn]]` as 0-based (vertex, normal) indices, resolving negative
/// (relative) ones against the counts defined so far. Out-of-range positive indices are
/// returned as they are and checked once the whole file is read.
fn parse_corner(s: &str, nv: usize, nn: usize) -> Option<(i64, Option<i64>)> {
    let mut parts = s.split('/');
    let v = resolve(parts.next()?, nv)?;
    let _vt = parts.next();
    let vn = match parts.next() {
        None | Some("") => None,
        Some(t) => Some(resolve(t, nn)?),
    };
    if parts.next().is_some() {
        return None;
    }
    Some((v, vn))
}

fn resolve(t: &str, count: usize) -> Option<i64> {
    let i: i64 = t.parse().ok()?;
    match i {
        0 => None,
        i if i > 0 => Some(i - 1),
        i => Some(i64::try_from(count).ok()? + i),
    }
}
