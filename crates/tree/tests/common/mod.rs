//! Helpers shared by the tree's integration tests.
#![allow(dead_code, clippy::unwrap_used)]

use fcgrasp_geometry::{Neighbors, PointSet};
use fcgrasp_search::FeasibilityFilter;

/// A point set whose graph is the ring 0 - 1 - ... - (n-1) - 0.
pub fn ring(positions: Vec<[f64; 3]>, normals: Vec<[f64; 3]>) -> PointSet {
    let n = positions.len();
    let edges: Vec<(usize, usize)> = (0..n)
        .map(|i| (i, (i + 1) % n))
        .filter(|(a, b)| a != b)
        .collect();
    PointSet::new(positions, normals, Neighbors::from_edges(n, edges).unwrap()).unwrap()
}

/// A kinematic filter given as one mask of allowed points per finger.
#[derive(Debug)]
pub struct MaskFilter(pub Vec<Vec<bool>>);

impl FeasibilityFilter for MaskFilter {
    fn allows(&self, finger: usize, point: usize) -> bool {
        self.0[finger][point]
    }
}
