//! Polygon meshes as read from a file or built by a generator.
//!
//! A [`Mesh`] is the raw input: positions in the input's coordinates, optional per-vertex
//! normals as given, and polygon faces of any arity. Polygons are triangulated by a *fan*
//! from their first vertex wherever triangles are needed (`[v0, v1, v2, v3]` becomes
//! `[v0, v1, v2]`, `[v0, v2, v3]`); the fan's diagonals are interior to the polygon, so they
//! never change whether the mesh is closed or consistently oriented.
//!
//! Orientation convention: a face's *winding normal* is the right-handed normal of its
//! vertex order, `(v1 - v0) x (v2 - v0)` for a triangle. On a closed, consistently oriented
//! mesh the winding normals all point out of the solid exactly when the signed volume
//! [`Mesh::signed_volume`] is positive.

use crate::error::{GeometryError, GeometryErrorKind};
use crate::graph;
use crate::math::{self, Vec3};
use crate::neighbors::Neighbors;

/// A polygon mesh: positions, optional per-vertex normals and faces (indices into
/// `positions`). A mesh with no faces is a bare point cloud.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions in the input's coordinates.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals as given (not necessarily unit), or `None`.
    pub normals: Option<Vec<Vec3>>,
    /// Polygon faces, each at least 3 distinct vertex indices.
    pub faces: Vec<Vec<u32>>,
}

/// One undirected triangle edge `(lo, hi)` with the direction a face traverses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct EdgeUse {
    lo: u32,
    hi: u32,
    /// True when the face goes `lo -> hi`.
    forward: bool,
    /// The (polygon) face.
    face: u32,
}

impl Mesh {
    /// Builds and validates a mesh; see [`Mesh::validate`].
    pub fn new(
        positions: Vec<Vec3>,
        normals: Option<Vec<Vec3>>,
        faces: Vec<Vec<u32>>,
    ) -> Result<Self, GeometryError> {
        let mesh = Mesh {
            positions,
            normals,
            faces,
        };
        mesh.validate()?;
        Ok(mesh)
    }

    /// Checks the mesh, naming the first offending vertex or face:
    /// [`GeometryErrorKind::Empty`] (no vertices),
    /// [`GeometryErrorKind::TooManyPoints`],
    /// [`GeometryErrorKind::NonFinitePosition`],
    /// [`GeometryErrorKind::LengthMismatch`] (normals),
    /// [`GeometryErrorKind::BadNormal`] (zero or non-finite given normal),
    /// [`GeometryErrorKind::BadFace`] (fewer than 3 vertices, an index out of range, or a
    /// repeated index).
    pub fn validate(&self) -> Result<(), GeometryError> {
        let n = self.positions.len();
        if n == 0 {
            return Err(GeometryErrorKind::Empty.into());
        }
        let max = u32::MAX as usize - 1;
        if n > max {
            return Err(GeometryErrorKind::TooManyPoints { len: n, max }.into());
        }
        for (index, &p) in self.positions.iter().enumerate() {
            if !math::is_finite(p) {
                return Err(GeometryErrorKind::NonFinitePosition { index, value: p }.into());
            }
        }
        if let Some(normals) = &self.normals {
            if normals.len() != n {
                return Err(GeometryErrorKind::LengthMismatch {
                    what: "normals",
                    expected: n,
                    found: normals.len(),
                }
                .into());
            }
            for (index, &v) in normals.iter().enumerate() {
                if math::normalize(v).is_none() {
                    return Err(GeometryErrorKind::BadNormal { index, value: v }.into());
                }
            }
        }
        for (face, f) in self.faces.iter().enumerate() {
            graph::check_face(face, f, n)?;
        }
        Ok(())
    }

    /// The number of vertices.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The fan triangles of every face, in face order. Faces are assumed valid.
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.faces.iter().flat_map(|f| fan(f))
    }

    /// Every triangle edge use, sorted by `(lo, hi, forward, face)`.
    fn edge_uses(&self) -> Vec<EdgeUse> {
        let mut uses = Vec::new();
        for (face, f) in self.faces.iter().enumerate() {
            for t in fan(f) {
                for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    uses.push(EdgeUse {
                        lo: a.min(b),
                        hi: a.max(b),
                        forward: a < b,
                        face: face as u32,
                    });
                }
            }
        }
        uses.sort_unstable();
        uses
    }

    /// True when the mesh has faces and every edge (after fan triangulation) is shared by
    /// exactly two triangles.
    pub fn is_closed(&self) -> bool {
        self.check_closed().is_ok()
    }

    /// Like [`Mesh::is_closed`], but says why not: [`GeometryErrorKind::NotClosed`] naming
    /// the first edge `(lo, hi)` (in sorted order) that has other than two faces.
    pub fn check_closed(&self) -> Result<(), GeometryError> {
        if self.faces.is_empty() {
            return Err(GeometryErrorKind::NotClosed {
                reason: "it has no faces".into(),
            }
            .into());
        }
        let uses = self.edge_uses();
        for group in uses.chunk_by(|a, b| (a.lo, a.hi) == (b.lo, b.hi)) {
            if group.len() != 2 {
                let e = group[0];
                return Err(GeometryErrorKind::NotClosed {
                    reason: format!(
                        "edge ({}, {}) has {} face(s), a closed mesh has 2 on every edge",
                        e.lo,
                        e.hi,
                        group.len()
                    ),
                }
                .into());
            }
        }
        Ok(())
    }

    /// Checks that a closed mesh is consistently oriented: each edge is traversed once in
    /// each direction. Errors: [`GeometryErrorKind::NotClosed`] first, then
    /// [`GeometryErrorKind::InconsistentOrientation`] naming two faces that traverse an
    /// edge the same way.
    pub fn check_orientation(&self) -> Result<(), GeometryError> {
        self.check_closed()?;
        let uses = self.edge_uses();
        for pair in uses.chunks_exact(2) {
            let (a, b) = (pair[0], pair[1]);
            if a.forward == b.forward {
                let (from, to) = if a.forward {
                    (a.lo, a.hi)
                } else {
                    (a.hi, a.lo)
                };
                return Err(GeometryErrorKind::InconsistentOrientation {
                    reason: format!(
                        "faces {} and {} both traverse edge {from} -> {to}",
                        a.face, b.face
                    ),
                }
                .into());
            }
        }
        Ok(())
    }

    /// Position of vertex `i`; an index out of range (only possible on a mesh that fails
    /// [`Mesh::validate`]) reads as the origin rather than panicking.
    fn vertex(&self, i: u32) -> Vec3 {
        self.positions.get(i as usize).copied().unwrap_or([0.0; 3])
    }

    /// For an open mesh: the first pair of faces that traverse a shared edge the same way
    /// (so their windings, and the normals derived from them, disagree), as
    /// [`GeometryErrorKind::InconsistentOrientation`]. Boundary edges (one face) and
    /// non-manifold ones (three or more) say nothing.
    pub fn check_open_orientation(&self) -> Result<(), GeometryError> {
        let uses = self.edge_uses();
        for group in uses.chunk_by(|a, b| (a.lo, a.hi) == (b.lo, b.hi)) {
            if let [a, b] = group {
                if a.forward == b.forward {
                    return Err(GeometryErrorKind::InconsistentOrientation {
                        reason: format!(
                            "faces {} and {} both traverse the edge between vertices {} and {}",
                            a.face, b.face, a.lo, a.hi
                        ),
                    }
                    .into());
                }
            }
        }
        Ok(())
    }

    /// The signed volume of the cone from the vertices' centroid over the faces (as
    /// [`signed_volume`](Self::signed_volume), but about the centroid, which an open mesh
    /// needs: its value depends on the apex), coordinates divided by the largest one so it
    /// neither overflows nor underflows. Positive when the faces wind outward about the
    /// centroid.
    pub fn signed_volume_about_centroid(&self) -> f64 {
        let scale = math::max_norm(&self.positions);
        if !(scale > 0.0 && scale.is_finite()) || self.positions.is_empty() {
            return 0.0;
        }
        let c = math::scaled_centroid(&self.positions, scale);
        self.triangles()
            .map(|t| {
                let [a, b, d] = t.map(|i| math::sub(math::scale(self.vertex(i), 1.0 / scale), c));
                math::dot(a, math::cross(b, d)) / 6.0
            })
            .sum()
    }

    /// The signed volume enclosed by the faces, by the divergence theorem:
    /// ```text
    /// V = sum over fan triangles (a, b, c) of ((a - o) . ((b - o) x (c - o))) / 6
    /// ```
    /// with `o` the first vertex (which cancels on a closed mesh and keeps the sums small).
    /// Positive when the winding normals of a closed, consistently oriented mesh point out.
    /// Meaningless on an open mesh.
    pub fn signed_volume(&self) -> f64 {
        let o = self.positions.first().copied().unwrap_or([0.0; 3]);
        self.triangles()
            .map(|t| {
                let [a, b, c] = t.map(|i| math::sub(self.vertex(i), o));
                math::dot(a, math::cross(b, c)) / 6.0
            })
            .sum()
    }

    /// The vector area of face `f`, `sum over fan triangles (b - a) x (c - a) / 2`: its
    /// length is the polygon's area (for planar polygons), its direction the winding normal.
    pub fn face_vector_area(&self, f: &[u32]) -> Vec3 {
        fan(f).fold([0.0; 3], |acc, t| {
            let [a, b, c] = t.map(|i| self.vertex(i));
            math::add(
                acc,
                math::scale(math::cross(math::sub(b, a), math::sub(c, a)), 0.5),
            )
        })
    }

    /// Area-weighted vertex normals from the winding: vertex `i` gets the sum of the vector
    /// areas of the faces around it, `sum_f A_f n_f` (not normalised). A vertex touched by
    /// no face of non-zero area gets `[0, 0, 0]`.
    pub fn area_weighted_normals(&self) -> Vec<Vec3> {
        let mut out = vec![[0.0; 3]; self.positions.len()];
        for f in &self.faces {
            let a = self.face_vector_area(f);
            for &v in f {
                if let Some(slot) = out.get_mut(v as usize) {
                    *slot = math::add(*slot, a);
                }
            }
        }
        out
    }

    /// The mesh's polygon edges (consecutive vertices of each face, not the fan diagonals)
    /// as a neighbour graph over all vertices; see [`graph::from_faces`].
    pub fn edge_graph(&self) -> Result<Neighbors, GeometryError> {
        graph::from_faces(self.positions.len(), &self.faces)
    }
}

/// The fan triangles of one polygon.
fn fan(f: &[u32]) -> impl Iterator<Item = [u32; 3]> + '_ {
    let first = f.first().copied().unwrap_or(0);
    f.windows(2).skip(1).map(move |w| [first, w[0], w[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube as 6 outward quads.
    pub(crate) fn cube() -> Mesh {
        let p = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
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

    #[test]
    fn cube_is_closed_and_outward() {
        let m = cube();
        assert!(m.is_closed());
        m.check_orientation().unwrap();
        assert!((m.signed_volume() - 1.0).abs() < 1e-15);
        let n = m.area_weighted_normals();
        // Corner 7 = (1, 1, 1): sum of three outward unit quads.
        assert_eq!(n[7], [1.0, 1.0, 1.0]);
        assert_eq!(m.edge_graph().unwrap().degree(0), 3);
        assert_eq!(m.triangles().count(), 12);
    }

    #[test]
    fn open_and_flipped() {
        let mut m = cube();
        m.faces.pop();
        let e = m.check_closed().unwrap_err();
        assert!(
            matches!(e.kind(), GeometryErrorKind::NotClosed { .. }),
            "{e}"
        );
        let mut m = cube();
        m.faces[0].reverse();
        assert!(m.is_closed());
        let e = m.check_orientation().unwrap_err();
        assert!(
            matches!(e.kind(), GeometryErrorKind::InconsistentOrientation { .. }),
            "{e}"
        );
    }

    #[test]
    fn validation_names_the_face() {
        let check = |faces: Vec<Vec<u32>>, face: usize| {
            let e = Mesh::new(vec![[0.0; 3]; 4], None, faces).unwrap_err();
            match e.kind() {
                GeometryErrorKind::BadFace { face: f, .. } => assert_eq!(*f, face, "{e}"),
                k => panic!("unexpected {k:?}"),
            }
        };
        check(vec![vec![0, 1, 2], vec![0, 1]], 1);
        check(vec![vec![0, 1, 4]], 0);
        check(vec![vec![0, 1, 2], vec![3, 1, 3]], 1);
    }
}
