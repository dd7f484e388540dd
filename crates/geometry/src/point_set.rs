//! The validated point set.

use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::{self, Vec3};
use crate::neighbors::Neighbors;

/// A validated set of surface points with outward unit normals and a neighbour graph.
///
/// Frame: positions are relative to the object's centre of mass ([`Self::center_of_mass`],
/// given in the input's coordinates), so `r_i = p_i - c` where `p_i` is the input position.
///
/// Invariants: at least one point; every position finite; every normal finite with
/// `| ||n_i|| - 1 |` at rounding level; the graph is over exactly `len()` points (see
/// [`Neighbors`] for its own invariants). Because they are checked on construction,
/// downstream crates take a `&PointSet` and never re-validate.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    neighbors: Neighbors,
    center_of_mass: Vec3,
}

impl PointSet {
    /// Validates and builds a point set whose positions are already relative to the centre
    /// of mass (taken as the origin). Normals are normalised.
    ///
    /// Errors name the first offending index: [`GeometryErrorKind::NonFinitePosition`],
    /// [`GeometryErrorKind::BadNormal`], [`GeometryErrorKind::LengthMismatch`],
    /// [`GeometryErrorKind::Empty`].
    pub fn new(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        neighbors: Neighbors,
    ) -> Result<Self, GeometryError> {
        Self::with_center_of_mass(positions, normals, neighbors, [0.0; 3])
    }

    /// Validates and builds a point set from positions in input coordinates, subtracting
    /// `center_of_mass` from each of them.
    pub fn with_center_of_mass(
        positions: Vec<Vec3>,
        mut normals: Vec<Vec3>,
        neighbors: Neighbors,
        center_of_mass: Vec3,
    ) -> Result<Self, GeometryError> {
        let len = positions.len();
        if len == 0 {
            return Err(GeometryErrorKind::Empty.into());
        }
        if normals.len() != len {
            return Err(GeometryErrorKind::LengthMismatch {
                what: "normals",
                expected: len,
                found: normals.len(),
            }
            .into());
        }
        if neighbors.len() != len {
            return Err(GeometryErrorKind::LengthMismatch {
                what: "the neighbour graph",
                expected: len,
                found: neighbors.len(),
            }
            .into());
        }
        if !math::is_finite(center_of_mass) {
            return Err(GeometryErrorKind::InvalidParameter {
                name: "center_of_mass",
                message: format!("{center_of_mass:?} is not finite"),
            }
            .into());
        }
        let mut positions = positions;
        for (index, p) in positions.iter_mut().enumerate() {
            if !math::is_finite(*p) {
                return Err(GeometryErrorKind::NonFinitePosition { index, value: *p }.into());
            }
            let r = math::sub(*p, center_of_mass);
            if !math::is_finite(r) {
                return Err(GeometryErrorKind::NonFinitePosition { index, value: *p }.into());
            }
            *p = r;
        }
        for (index, n) in normals.iter_mut().enumerate() {
            *n = math::normalize(*n).ok_or(GeometryErrorKind::BadNormal { index, value: *n })?;
        }
        Ok(PointSet {
            positions,
            normals,
            neighbors,
            center_of_mass,
        })
    }

    /// The number of points N.
    #[inline]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Always false: a point set has at least one point.
    #[inline]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Position `r_i` of point `i` relative to the centre of mass.
    #[inline]
    pub fn position(&self, i: usize) -> Vec3 {
        self.positions[i]
    }

    /// Outward unit normal `n_i` of point `i`.
    #[inline]
    pub fn normal(&self, i: usize) -> Vec3 {
        self.normals[i]
    }

    /// All positions, relative to the centre of mass.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// All outward unit normals.
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// The neighbour graph.
    pub fn neighbors(&self) -> &Neighbors {
        &self.neighbors
    }

    /// The centre of mass in the input's coordinates (the origin of the object frame).
    pub fn center_of_mass(&self) -> Vec3 {
        self.center_of_mass
    }

    /// The object's radius about its centre of mass, `max_i ||r_i||`.
    pub fn radius(&self) -> f64 {
        math::max_norm(&self.positions)
    }

    /// The same points re-expressed about a new centre of mass `c` (input coordinates).
    pub fn recentered(&self, c: Vec3) -> Result<Self, GeometryError> {
        let absolute = self
            .positions
            .iter()
            .map(|&r| math::add(r, self.center_of_mass))
            .collect();
        Self::with_center_of_mass(absolute, self.normals.clone(), self.neighbors.clone(), c)
    }

    /// Replaces the neighbour graph (which must be over the same number of points).
    pub fn with_neighbors(mut self, neighbors: Neighbors) -> Result<Self, GeometryError> {
        if neighbors.len() != self.len() {
            return Err(GeometryErrorKind::LengthMismatch {
                what: "the neighbour graph",
                expected: self.len(),
                found: neighbors.len(),
            }
            .into());
        }
        self.neighbors = neighbors;
        Ok(self)
    }

    /// The subset of the given points (in the given order), with the graph restricted to
    /// edges between kept points. Indices out of range or repeated are errors.
    pub fn subset(&self, keep: &[usize]) -> Result<Self, GeometryError> {
        let mut new_index = vec![u32::MAX; self.len()];
        for (k, &i) in keep.iter().enumerate() {
            if i >= self.len() {
                return Err(GeometryErrorKind::InvalidParameter {
                    name: "keep",
                    message: format!("index {i} is out of range for {} points", self.len()),
                }
                .into());
            }
            if new_index[i] != u32::MAX {
                return Err(GeometryErrorKind::InvalidParameter {
                    name: "keep",
                    message: format!("index {i} is repeated"),
                }
                .into());
            }
            new_index[i] = k as u32;
        }
        let edges = self.neighbors.edges().filter_map(|(i, j)| {
            let (a, b) = (new_index[i], new_index[j]);
            (a != u32::MAX && b != u32::MAX).then_some((a as usize, b as usize))
        });
        let neighbors = Neighbors::from_edges(keep.len(), edges)?;
        Ok(PointSet {
            positions: keep.iter().map(|&i| self.positions[i]).collect(),
            normals: keep.iter().map(|&i| self.normals[i]).collect(),
            neighbors,
            center_of_mass: self.center_of_mass,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_err(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        expect: impl Fn(&GeometryErrorKind) -> bool,
    ) {
        let n = positions.len();
        let g = Neighbors::empty(n).unwrap();
        let e = PointSet::new(positions, normals, g).unwrap_err();
        assert!(expect(e.kind()), "unexpected error {e}");
    }

    #[test]
    fn validation_errors_name_the_index() {
        check_err(vec![], vec![], |k| matches!(k, GeometryErrorKind::Empty));
        check_err(vec![[0.0; 3]], vec![], |k| {
            matches!(k, GeometryErrorKind::LengthMismatch { .. })
        });
        check_err(
            vec![[0.0; 3], [f64::NAN, 0.0, 0.0]],
            vec![[1.0, 0.0, 0.0]; 2],
            |k| matches!(k, GeometryErrorKind::NonFinitePosition { index: 1, .. }),
        );
        check_err(
            vec![[0.0; 3], [f64::INFINITY, 0.0, 0.0]],
            vec![[1.0, 0.0, 0.0]; 2],
            |k| matches!(k, GeometryErrorKind::NonFinitePosition { index: 1, .. }),
        );
        check_err(vec![[0.0; 3]; 2], vec![[1.0, 0.0, 0.0], [0.0; 3]], |k| {
            matches!(k, GeometryErrorKind::BadNormal { index: 1, .. })
        });
        check_err(
            vec![[0.0; 3]; 2],
            vec![[1.0, 0.0, 0.0], [0.0, f64::NAN, 1.0]],
            |k| matches!(k, GeometryErrorKind::BadNormal { index: 1, .. }),
        );
    }

    #[test]
    fn graph_length_must_match() {
        let e = PointSet::new(
            vec![[0.0; 3]],
            vec![[1.0, 0.0, 0.0]],
            Neighbors::empty(2).unwrap(),
        )
        .unwrap_err();
        assert!(matches!(
            e.kind(),
            GeometryErrorKind::LengthMismatch {
                expected: 1,
                found: 2,
                ..
            }
        ));
    }

    #[test]
    fn center_of_mass_is_subtracted() {
        let set = PointSet::with_center_of_mass(
            vec![[1.0, 2.0, 3.0]],
            vec![[0.0, 0.0, 5.0]],
            Neighbors::empty(1).unwrap(),
            [1.0, 1.0, 1.0],
        )
        .unwrap();
        assert_eq!(set.position(0), [0.0, 1.0, 2.0]);
        assert_eq!(set.normal(0), [0.0, 0.0, 1.0]);
        assert_eq!(
            set.recentered([0.0; 3]).unwrap().position(0),
            [1.0, 2.0, 3.0]
        );
    }

    #[test]
    fn subset_keeps_inner_edges() {
        let g = Neighbors::from_edges(3, [(0, 1), (1, 2)]).unwrap();
        let set = PointSet::new(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
            vec![[0.0, 0.0, 1.0]; 3],
            g,
        )
        .unwrap();
        let sub = set.subset(&[2, 1]).unwrap();
        assert_eq!(sub.position(0), [2.0, 0.0, 0.0]);
        assert_eq!(sub.neighbors().of(0), &[1]);
        assert!(set.subset(&[0, 0]).is_err());
        assert!(set.subset(&[3]).is_err());
    }
}
