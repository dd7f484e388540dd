//! The neighbour graph in compressed sparse row form.

use crate::error::{GeometryError, GeometryErrorKind};

/// What [`Neighbors::from_lists`] does with an edge `i -> j` whose reverse `j -> i` is missing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Asymmetry {
    /// Reject the graph with [`GeometryErrorKind::AsymmetricEdge`] (the default: an
    /// asymmetric list is usually a bug in whatever wrote it).
    #[default]
    Reject,
    /// Add the missing reverse edges.
    Symmetrize,
}

/// An undirected neighbour graph over points `0..len`, stored as compressed rows.
///
/// Invariants (checked by every constructor): every neighbour index is `< len`, no point is
/// its own neighbour, each list is sorted ascending without duplicates, and `j` is in the
/// list of `i` exactly when `i` is in the list of `j`. Degrees are arbitrary; a point may
/// have no neighbours at all.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Neighbors {
    /// `offsets[i]..offsets[i + 1]` is the range of `targets` holding point `i`'s neighbours.
    offsets: Vec<u32>,
    targets: Vec<u32>,
}

impl Neighbors {
    /// A graph with `len` points and no edges.
    pub fn empty(len: usize) -> Result<Self, GeometryError> {
        check_len(len)?;
        Ok(Neighbors {
            offsets: vec![0; len + 1],
            targets: Vec::new(),
        })
    }

    /// The graph with the given undirected edges. Duplicate edges (in either direction) are
    /// merged; self loops and out-of-range indices are errors.
    pub fn from_edges(
        len: usize,
        edges: impl IntoIterator<Item = (usize, usize)>,
    ) -> Result<Self, GeometryError> {
        check_len(len)?;
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); len];
        for (a, b) in edges {
            for (i, j) in [(a, b), (b, a)] {
                if i >= len {
                    return Err(GeometryErrorKind::NeighborOutOfRange {
                        index: j,
                        neighbor: i,
                        len,
                    }
                    .into());
                }
            }
            if a == b {
                return Err(GeometryErrorKind::SelfLoop { index: a }.into());
            }
            lists[a].push(b as u32);
            lists[b].push(a as u32);
        }
        Ok(Self::from_sorted_lists(lists))
    }

    /// The graph with the given per-point neighbour lists, validated. What happens to an
    /// edge whose reverse is missing is `asymmetry`'s choice.
    pub fn from_lists(lists: &[Vec<usize>], asymmetry: Asymmetry) -> Result<Self, GeometryError> {
        let len = lists.len();
        check_len(len)?;
        let mut out: Vec<Vec<u32>> = vec![Vec::new(); len];
        for (i, list) in lists.iter().enumerate() {
            for &j in list {
                if j >= len {
                    return Err(GeometryErrorKind::NeighborOutOfRange {
                        index: i,
                        neighbor: j,
                        len,
                    }
                    .into());
                }
                if j == i {
                    return Err(GeometryErrorKind::SelfLoop { index: i }.into());
                }
                out[i].push(j as u32);
            }
        }
        for list in &mut out {
            list.sort_unstable();
            list.dedup();
        }
        for i in 0..len {
            for k in 0..out[i].len() {
                let j = out[i][k] as usize;
                if out[j].binary_search(&(i as u32)).is_err() {
                    match asymmetry {
                        Asymmetry::Reject => {
                            return Err(GeometryErrorKind::AsymmetricEdge {
                                index: i,
                                neighbor: j,
                            }
                            .into())
                        }
                        Asymmetry::Symmetrize => {
                            let pos = out[j].partition_point(|&x| x < i as u32);
                            out[j].insert(pos, i as u32);
                        }
                    }
                }
            }
        }
        Ok(Self::from_sorted_lists(out))
    }

    /// Sorts and deduplicates each list and packs them. Callers guarantee range, symmetry
    /// and the absence of self loops.
    fn from_sorted_lists(mut lists: Vec<Vec<u32>>) -> Self {
        let mut offsets = Vec::with_capacity(lists.len() + 1);
        let mut targets = Vec::new();
        offsets.push(0);
        for list in &mut lists {
            list.sort_unstable();
            list.dedup();
            targets.extend_from_slice(list);
            offsets.push(targets.len() as u32);
        }
        Neighbors { offsets, targets }
    }

    /// The number of points the graph is over.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// True when the graph is over no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The neighbours of point `i`, sorted ascending. Panics when `i >= len()`, like slice
    /// indexing.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.targets[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// The number of neighbours of point `i`.
    #[inline]
    pub fn degree(&self, i: usize) -> usize {
        (self.offsets[i + 1] - self.offsets[i]) as usize
    }

    /// The number of undirected edges.
    pub fn edge_count(&self) -> usize {
        self.targets.len() / 2
    }

    /// Iterates over the undirected edges `(i, j)` with `i < j`.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.len()).flat_map(move |i| {
            self.of(i)
                .iter()
                .map(|&j| j as usize)
                .filter(move |&j| i < j)
                .map(move |j| (i, j))
        })
    }

    /// The (min, max, mean) degree, or `None` for an empty graph.
    pub fn degree_stats(&self) -> Option<(usize, usize, f64)> {
        let n = self.len();
        if n == 0 {
            return None;
        }
        let (mut lo, mut hi) = (usize::MAX, 0);
        for i in 0..n {
            let d = self.degree(i);
            lo = lo.min(d);
            hi = hi.max(d);
        }
        Some((lo, hi, self.targets.len() as f64 / n as f64))
    }
}

/// Point indices are stored as `u32`.
fn check_len(len: usize) -> Result<(), GeometryError> {
    let max = u32::MAX as usize - 1;
    if len > max {
        return Err(GeometryErrorKind::TooManyPoints { len, max }.into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_edges_merges_and_sorts() {
        let g = Neighbors::from_edges(3, [(0, 2), (2, 0), (1, 0)]).unwrap();
        assert_eq!(g.of(0), &[1, 2]);
        assert_eq!(g.of(2), &[0]);
        assert_eq!(g.edge_count(), 2);
        assert_eq!(g.edges().collect::<Vec<_>>(), vec![(0, 1), (0, 2)]);
    }

    #[test]
    fn from_edges_rejects_bad_edges() {
        let e = Neighbors::from_edges(2, [(0, 0)]).unwrap_err();
        assert!(matches!(e.kind(), GeometryErrorKind::SelfLoop { index: 0 }));
        let e = Neighbors::from_edges(2, [(0, 5)]).unwrap_err();
        assert!(matches!(
            e.kind(),
            GeometryErrorKind::NeighborOutOfRange { neighbor: 5, .. }
        ));
    }

    #[test]
    fn from_lists_asymmetry_policy() {
        let lists = vec![vec![1], vec![]];
        let e = Neighbors::from_lists(&lists, Asymmetry::Reject).unwrap_err();
        assert!(matches!(
            e.kind(),
            GeometryErrorKind::AsymmetricEdge {
                index: 0,
                neighbor: 1
            }
        ));
        let g = Neighbors::from_lists(&lists, Asymmetry::Symmetrize).unwrap();
        assert_eq!(g.of(1), &[0]);
    }

    #[test]
    fn from_lists_rejects_range_and_loops() {
        let e = Neighbors::from_lists(&[vec![3]], Asymmetry::Reject).unwrap_err();
        assert!(matches!(
            e.kind(),
            GeometryErrorKind::NeighborOutOfRange {
                index: 0,
                neighbor: 3,
                len: 1
            }
        ));
        let e = Neighbors::from_lists(&[vec![0]], Asymmetry::Reject).unwrap_err();
        assert!(matches!(e.kind(), GeometryErrorKind::SelfLoop { index: 0 }));
    }

    #[test]
    fn degree_stats() {
        let g = Neighbors::from_edges(3, [(0, 1), (1, 2)]).unwrap();
        assert_eq!(g.degree_stats(), Some((1, 2, 4.0 / 3.0)));
    }
}
