//! Per-finger allowed point sets: the tree's cells as the search sees them.

use std::sync::Arc;

/// A set of point indices over `0..universe`, stored both as a sorted list (for drawing and
/// for the `cell` neighbourhood) and as a bit mask (for O(1) membership).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PointMask {
    universe: usize,
    points: Vec<u32>,
    bits: Vec<u64>,
}

impl PointMask {
    /// Every point of `0..universe`.
    pub fn all(universe: usize) -> Self {
        Self::from_sorted_unchecked(universe, (0..universe as u32).collect())
    }

    /// The given points; indices `>= universe` are dropped and duplicates merged.
    pub fn from_points(universe: usize, points: impl IntoIterator<Item = usize>) -> Self {
        let mut list: Vec<u32> = points
            .into_iter()
            .filter(|&p| p < universe)
            .map(|p| p as u32)
            .collect();
        list.sort_unstable();
        list.dedup();
        Self::from_sorted_unchecked(universe, list)
    }

    /// The given points, already strictly ascending (as the points of a mask filtered in
    /// order are): no sort. Falls back to [`from_points`](Self::from_points) when they are
    /// not strictly ascending or not all below `universe`.
    pub fn from_ascending(universe: usize, points: Vec<u32>) -> Self {
        let ascending = points.windows(2).all(|w| w[0] < w[1]);
        let inside = points.last().is_none_or(|&p| (p as usize) < universe);
        if ascending && inside {
            Self::from_sorted_unchecked(universe, points)
        } else {
            Self::from_points(universe, points.into_iter().map(|p| p as usize))
        }
    }

    fn from_sorted_unchecked(universe: usize, points: Vec<u32>) -> Self {
        let mut bits = vec![0u64; universe.div_ceil(64)];
        for &p in &points {
            bits[p as usize / 64] |= 1 << (p % 64);
        }
        PointMask {
            universe,
            points,
            bits,
        }
    }

    /// The points `p` of `self` with `keep(p)`.
    pub fn filter(&self, mut keep: impl FnMut(usize) -> bool) -> Self {
        let list = self
            .points
            .iter()
            .copied()
            .filter(|&p| keep(p as usize))
            .collect();
        Self::from_sorted_unchecked(self.universe, list)
    }

    /// Is `p` in the set? False for `p` outside the universe.
    #[inline]
    pub fn contains(&self, p: usize) -> bool {
        p < self.universe && self.bits[p / 64] & (1 << (p % 64)) != 0
    }

    /// The points, ascending.
    #[inline]
    pub fn points(&self) -> &[u32] {
        &self.points
    }

    /// The number of points in the set.
    #[inline]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the set has no points.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The size of the universe `0..universe` the set lives in.
    pub fn universe(&self) -> usize {
        self.universe
    }
}

/// The points each finger may take: finger `f` must stay in `mask(f)`.
///
/// Masks are shared (`Arc`): the divide-and-conquer tree hands the same refined cell to
/// every finger drawn from it and to every child that uses it, without copying.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AllowedSets {
    masks: Vec<Arc<PointMask>>,
}

impl AllowedSets {
    /// Every finger may take every point of `0..universe`.
    pub fn all(universe: usize, fingers: usize) -> Self {
        let mask = Arc::new(PointMask::all(universe));
        AllowedSets {
            masks: vec![mask; fingers],
        }
    }

    /// One mask per finger.
    pub fn per_finger(masks: Vec<Arc<PointMask>>) -> Self {
        AllowedSets { masks }
    }

    /// The number of fingers.
    #[inline]
    pub fn fingers(&self) -> usize {
        self.masks.len()
    }

    /// The mask of finger `f`.
    #[inline]
    pub fn mask(&self, f: usize) -> &PointMask {
        &self.masks[f]
    }

    /// The shared masks.
    pub fn masks(&self) -> &[Arc<PointMask>] {
        &self.masks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mask_membership() {
        let m = PointMask::from_points(130, [129, 3, 3, 64, 500]);
        assert_eq!(m.points(), &[3, 64, 129]);
        for p in 0..140 {
            assert_eq!(m.contains(p), [3, 64, 129].contains(&p), "point {p}");
        }
        let f = m.filter(|p| p > 3);
        assert_eq!(f.points(), &[64, 129]);
        assert_eq!(PointMask::from_ascending(130, vec![3, 64, 129]), m);
        // Not ascending, or outside the universe: sorted and filtered like from_points.
        assert_eq!(PointMask::from_ascending(130, vec![129, 3, 64, 3]), m);
        assert_eq!(PointMask::from_ascending(130, vec![3, 64, 129, 500]), m);
        assert!(PointMask::all(0).is_empty());
    }
}
