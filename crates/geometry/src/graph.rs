//! Neighbour-graph builders: a parametric (u, v) grid, mesh face edges, and the k nearest
//! neighbours of a raw point cloud.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::num::NonZero;

use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::{self, Vec3};
use crate::neighbors::{Asymmetry, Neighbors};

/// The 4-neighbour graph of an `nu x nv` grid of points.
///
/// Point `(u, v)` has index `u + nu * v` (u varies fastest). Its neighbours are
/// `(u +- 1, v)` and `(u, v +- 1)` where those exist; with `wrap_u`, `u = nu - 1` and
/// `u = 0` are neighbours too (a closed loop in u, as for a surface of revolution). There
/// is no wrap in v, so rows `v = 0` and `v = nv - 1` have degree 3 (2 at unwrapped corners).
///
/// Errors: [`GeometryErrorKind::InvalidParameter`] when `nu` or `nv` is 0, or when
/// `wrap_u` is asked with `nu < 3` (the wrap edge would repeat or loop onto itself);
/// [`GeometryErrorKind::TooManyPoints`] when `nu * nv` overflows the index type.
pub fn grid(nu: usize, nv: usize, wrap_u: bool) -> Result<Neighbors, GeometryError> {
    if nu == 0 || nv == 0 {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "grid",
            message: format!("a {nu} x {nv} grid has no points"),
        }
        .into());
    }
    if wrap_u && nu < 3 {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "wrap_u",
            message: format!("wrapping in u needs nu >= 3, got {nu}"),
        }
        .into());
    }
    let len = nu.checked_mul(nv).ok_or(GeometryErrorKind::TooManyPoints {
        len: usize::MAX,
        max: u32::MAX as usize - 1,
    })?;
    let index = |u: usize, v: usize| u + nu * v;
    let mut edges = Vec::with_capacity(2 * len);
    for v in 0..nv {
        for u in 0..nu {
            if u + 1 < nu {
                edges.push((index(u, v), index(u + 1, v)));
            } else if wrap_u {
                edges.push((index(u, v), index(0, v)));
            }
            if v + 1 < nv {
                edges.push((index(u, v), index(u, v + 1)));
            }
        }
    }
    Neighbors::from_edges(len, edges)
}

/// Checks one polygon face over `n` vertices: at least 3 vertices, all `< n`, none
/// repeated. The error is [`GeometryErrorKind::BadFace`] naming `face`.
pub(crate) fn check_face(face: usize, f: &[u32], n: usize) -> Result<(), GeometryError> {
    let bad = |message: String| GeometryErrorKind::BadFace { face, message };
    if f.len() < 3 {
        return Err(bad(format!("it has {} vertices, at least 3 needed", f.len())).into());
    }
    for (k, &v) in f.iter().enumerate() {
        if v as usize >= n {
            return Err(bad(format!("vertex index {v} is out of range for {n} vertices")).into());
        }
        if f[..k].contains(&v) {
            return Err(bad(format!("vertex index {v} is repeated")).into());
        }
    }
    Ok(())
}

/// The graph of polygon edges over `n` vertices: consecutive vertices of each face
/// (including last to first) are neighbours. Fan diagonals are not edges.
///
/// Every face is checked first ([`GeometryErrorKind::BadFace`]: fewer than 3 vertices,
/// an index `>= n`, a repeated index).
pub fn from_faces(n: usize, faces: &[Vec<u32>]) -> Result<Neighbors, GeometryError> {
    for (face, f) in faces.iter().enumerate() {
        check_face(face, f, n)?;
    }
    let edges = faces.iter().flat_map(|f| {
        f.iter()
            .zip(f.iter().cycle().skip(1))
            .map(|(&a, &b)| (a as usize, b as usize))
    });
    Neighbors::from_edges(n, edges)
}

/// The symmetrised k-nearest-neighbour graph of a point cloud (a kd-tree from `kiddo`).
///
/// For each point `i` its `k' = min(k, n - 1)` nearest *other* points are found by
/// Euclidean distance, ties broken by the lower index (so the graph is a function of the
/// positions alone). Then `j` is a neighbour of `i` when `j` is among the `k'` nearest of
/// `i` **or** `i` is among the `k'` nearest of `j`: every degree is at least `k'`, and it
/// can be larger. Coincident points are each other's nearest neighbours (distance 0).
///
/// Errors: [`GeometryErrorKind::InvalidParameter`] for `k = 0`,
/// [`GeometryErrorKind::Empty`] for no points, [`GeometryErrorKind::NonFinitePosition`]
/// for a NaN or infinite coordinate, [`GeometryErrorKind::TooManyPoints`].
pub fn knn(positions: &[Vec3], k: usize) -> Result<Neighbors, GeometryError> {
    if k == 0 {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "k",
            message: "the number of nearest neighbours must be at least 1".into(),
        }
        .into());
    }
    let n = positions.len();
    if n == 0 {
        return Err(GeometryErrorKind::Empty.into());
    }
    let max = u32::MAX as usize - 1;
    if n > max {
        return Err(GeometryErrorKind::TooManyPoints { len: n, max }.into());
    }
    if let Some(index) = positions.iter().position(|&p| !math::is_finite(p)) {
        return Err(GeometryErrorKind::NonFinitePosition {
            index,
            value: positions[index],
        }
        .into());
    }
    let k = k.min(n - 1);
    if k == 0 {
        return Neighbors::empty(n);
    }
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(positions);
    let copies = coincident_groups(positions, k);
    let mut lists: Vec<Vec<usize>> = Vec::with_capacity(n);
    for (i, p) in positions.iter().enumerate() {
        let list = match copies.get(&key(p)) {
            // At least k other copies at distance 0: the k lowest-index ones, without
            // asking the tree (whose tie query would list the whole group for every member,
            // O(g^2) for a group of g copies).
            Some(group) => group.iter().copied().filter(|&j| j != i).take(k).collect(),
            None => nearest_others(&tree, p, i, k),
        };
        lists.push(list);
    }
    Neighbors::from_lists(&lists, Asymmetry::Symmetrize)
}

/// A position as exact bits (`-0.0` as `0.0`), for grouping coincident points.
fn key(p: &Vec3) -> [u64; 3] {
    p.map(|x| (x + 0.0).to_bits())
}

/// The groups of more than `k` points at one position (exact coordinates): position ->
/// the group's `k + 1` lowest indices, ascending (enough for every member's `k` nearest).
fn coincident_groups(
    positions: &[Vec3],
    k: usize,
) -> std::collections::HashMap<[u64; 3], Vec<usize>> {
    let mut order: Vec<usize> = (0..positions.len()).collect();
    order.sort_by(|&a, &b| key(&positions[a]).cmp(&key(&positions[b])).then(a.cmp(&b)));
    let mut groups = std::collections::HashMap::new();
    let mut start = 0;
    while start < order.len() {
        let here = key(&positions[order[start]]);
        let mut end = start + 1;
        while end < order.len() && key(&positions[order[end]]) == here {
            end += 1;
        }
        if end - start > k {
            groups.insert(
                here,
                order[start..end].iter().copied().take(k + 1).collect(),
            );
        }
        start = end;
    }
    groups
}

/// The `k` nearest points to `p` other than `i`, sorted by (distance, index).
fn nearest_others(tree: &ImmutableKdTree<f64, 3>, p: &Vec3, i: usize, k: usize) -> Vec<usize> {
    let by_distance_then_index = |found: Vec<kiddo::NearestNeighbour<f64, u64>>| {
        let mut v: Vec<(f64, usize)> = found
            .into_iter()
            .map(|nb| (nb.distance, nb.item as usize))
            .filter(|&(_, j)| j != i)
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        v
    };
    // k + 2 = self + k + one more to see whether the k-th distance is tied.
    let want = NonZero::new(k + 2).unwrap_or(NonZero::<usize>::MIN);
    let found = by_distance_then_index(tree.nearest_n::<SquaredEuclidean>(p, want));
    let tied = match (found.get(k - 1), found.get(k)) {
        (Some(a), Some(b)) => a.0 == b.0,
        _ => false,
    };
    let found = match (tied, found.get(k - 1)) {
        // Everything at or within the k-th distance, so the lower indices win the tie.
        (true, Some(&(dk, _))) => by_distance_then_index(tree.within::<SquaredEuclidean>(p, dk)),
        _ => found,
    };
    found.into_iter().take(k).map(|(_, j)| j).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_degrees() {
        let g = grid(4, 3, false).unwrap();
        assert_eq!(g.len(), 12);
        assert_eq!(g.of(0), &[1, 4]);
        assert_eq!(g.of(5), &[1, 4, 6, 9]);
        let g = grid(4, 3, true).unwrap();
        assert_eq!(g.of(0), &[1, 3, 4]);
        assert_eq!(g.of(7), &[3, 4, 6, 11]);
        assert_eq!(g.degree_stats().unwrap().1, 4);
        assert!(grid(0, 3, false).is_err());
        assert!(grid(2, 3, true).is_err());
        assert!(grid(usize::MAX, 3, false).is_err());
    }

    #[test]
    fn coincident_points_keep_the_graph_linear() {
        // 2000 copies of one point among others: the edge count is O(n k), not O(n^2).
        let mut p: Vec<Vec3> = vec![[0.5, 0.5, 0.5]; 2000];
        p.extend((0..10).map(|i| [i as f64, 2.0, 0.0]));
        let g = knn(&p, 4).unwrap();
        assert_eq!(g.len(), 2010);
        assert!(g.edge_count() <= 2010 * 4, "{} edges", g.edge_count());
        // The shortcut gives exactly the tree's lists (distance, then index): groups of
        // k + 1 and 40 copies (one at -0.0) among scattered points.
        let mut p: Vec<Vec3> = (0..30)
            .map(|i| {
                [
                    (i * 7 % 11) as f64 * 0.3,
                    (i * 5 % 13) as f64 * 0.2,
                    i as f64 * 0.01,
                ]
            })
            .collect();
        p.extend(vec![[0.0, 0.0, 0.0]; 39]);
        p.push([-0.0, 0.0, 0.0]);
        p.extend(vec![[1.0, 1.0, 1.0]; 5]);
        let k = 4;
        let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(&p);
        let groups = coincident_groups(&p, k);
        assert_eq!(groups.len(), 2);
        for (i, q) in p.iter().enumerate() {
            if let Some(group) = groups.get(&key(q)) {
                let short: Vec<usize> = group.iter().copied().filter(|&j| j != i).take(k).collect();
                assert_eq!(short, nearest_others(&tree, q, i, k), "point {i}");
            }
        }
    }

    #[test]
    fn knn_on_a_line_breaks_ties_by_index() {
        let p: Vec<Vec3> = (0..5).map(|i| [i as f64, 0.0, 0.0]).collect();
        // Point 2 has 1 and 3 at distance 1: with k = 1 the lower index (1) wins.
        let g = knn(&p, 1).unwrap();
        assert_eq!(g.of(0), &[1]);
        // 1 is the nearest of 0 and of 2 (tie with 3 -> 1); 3 is nearest of 4; 2's nearest is 1.
        assert_eq!(g.of(2), &[1, 3]); // 3's nearest is 2 (tie 2/4 -> 2): symmetrised.
        assert_eq!(g.of(4), &[3]);
        let all = knn(&p, 10).unwrap();
        assert_eq!(all.of(0), &[1, 2, 3, 4]);
        assert!(knn(&p, 0).is_err());
        assert!(knn(&[], 3).is_err());
        assert!(knn(&[[f64::NAN, 0.0, 0.0]], 3).is_err());
        assert_eq!(knn(&[[0.0; 3]], 3).unwrap().edge_count(), 0);
    }
}
