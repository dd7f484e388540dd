//! The orientation of normals without an inside: open meshes and point clouds.
//!
//! A closed mesh says which side is out (its winding and signed volume, rule 4 of
//! [`from_mesh`](crate::from_mesh)); an open mesh or a cloud of points with normals does
//! not, and a grasp planned on inverted normals is silently wrong: every contact pushes the
//! wrong way. Two statistics over the loaded points and their neighbour graph catch it:
//!
//! - **inconsistency**: the fraction of neighbour edges `(i, j)` with `n_i . n_j <
//!   -`[`OPPOSED_COSINE`] (normals more than 120 degrees apart). A smooth surface sampled
//!   densely enough has almost none; a cloud with a share of its normals flipped has about
//!   twice that share times one minus it. Above [`MAX_INCONSISTENT`], with more than
//!   [`MAX_INCONSISTENT`] of the points also facing the centroid (below), the normals are
//!   called inconsistent. (A coarse cloud links points across a thin or flat object, whose
//!   outward normals are opposed: every one of them faces away from the centroid.)
//! - **inwardness**: with `c` the points' centroid, how many points have `n . (p - c) < 0`
//!   against how many have it `> 0` (each beyond a relative `1e-9` of the radius). Outward
//!   normals of anything roughly convex mostly point away from the centroid; more inward
//!   than outward points call the normals inward.
//!
//! [`NormalPolicy`] says what loading does about it: refuse (the default), trust the file,
//! flip every normal, or reorient (propagate one orientation over the neighbour graph,
//! each component started outward at its point farthest from the centroid).
//!
//! A concave scan (the inside of a bowl seen from above) or a surface whose sampling is
//! coarser than its thickness can trip the check; `trust` takes such input as given.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::str::FromStr;

use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::{self, Vec3};
use crate::mesh::Mesh;
use crate::neighbors::Neighbors;

/// Neighbour normals with a cosine below minus this (more than 120 degrees apart) count as
/// opposed.
pub const OPPOSED_COSINE: f64 = 0.5;

/// The most neighbours `estimate:K` takes (the PCA's cost grows with it).
pub const MAX_ESTIMATE_K: usize = 256;

/// More than this fraction of opposed neighbour edges makes the normals inconsistent.
pub const MAX_INCONSISTENT: f64 = 0.1;

/// What loading does with the normals of an open mesh or a point cloud.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalPolicy {
    /// Refuse normals that look inconsistent or inward ([`GeometryErrorKind::SuspectNormals`]).
    #[default]
    Check,
    /// Take them as given.
    Trust,
    /// Negate every normal (the file's point inward), then take them as given.
    Flip,
    /// Make them consistent over the neighbour graph and outward ([`reorient`]).
    Reorient,
    /// Estimate them from the points, by local PCA over each point's `k` nearest neighbours,
    /// oriented consistently and outward ([`crate::estimate`]); the file's normals, if any,
    /// are ignored.
    Estimate {
        /// Neighbours per point (at least 3).
        k: usize,
    },
}

impl FromStr for NormalPolicy {
    type Err = GeometryError;

    /// `check`, `trust`, `flip` or `reorient`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "check" => Ok(NormalPolicy::Check),
            "trust" => Ok(NormalPolicy::Trust),
            "flip" => Ok(NormalPolicy::Flip),
            "reorient" => Ok(NormalPolicy::Reorient),
            "estimate" => Ok(NormalPolicy::Estimate {
                k: crate::estimate::DEFAULT_ESTIMATE_K,
            }),
            other => {
                let bad = || -> GeometryError {
                    GeometryErrorKind::InvalidParameter {
                        name: "normals",
                        message: format!(
                            "'{other}': expected check, trust, flip, reorient, estimate or \
                             estimate:K (K at least 3)"
                        ),
                    }
                    .into()
                };
                let k = other
                    .strip_prefix("estimate:")
                    .ok_or_else(bad)?
                    .parse::<usize>()
                    .ok()
                    .filter(|&k| (3..=MAX_ESTIMATE_K).contains(&k))
                    .ok_or_else(bad)?;
                Ok(NormalPolicy::Estimate { k })
            }
        }
    }
}

/// The two statistics of the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orientation {
    /// Neighbour edges (each counted once) whose normals are opposed.
    pub opposed_edges: usize,
    /// Neighbour edges.
    pub edges: usize,
    /// Points whose normal points toward the centroid.
    pub inward: usize,
    /// Points whose normal points away from it.
    pub outward: usize,
}

impl Orientation {
    /// Whether the normals look inconsistent: over [`MAX_INCONSISTENT`] of the neighbour
    /// edges opposed, and over that fraction of the points facing the centroid.
    pub fn inconsistent(&self) -> bool {
        let signed = (self.inward + self.outward) as f64;
        self.opposed_edges as f64 > MAX_INCONSISTENT * self.edges as f64
            && self.inward as f64 > MAX_INCONSISTENT * signed
    }

    /// Whether the normals look inward (more inward points than outward ones).
    pub fn inward(&self) -> bool {
        self.inward > self.outward
    }
}

/// The statistics of `normals` at `positions` over `neighbors`.
pub fn orientation(positions: &[Vec3], normals: &[Vec3], neighbors: &Neighbors) -> Orientation {
    let mut opposed_edges = 0;
    let mut edges = 0;
    for i in 0..positions.len().min(neighbors.len()) {
        for &j in neighbors.of(i) {
            let j = j as usize;
            if j <= i || j >= normals.len() {
                continue;
            }
            edges += 1;
            if math::dot(unit(normals[i]), unit(normals[j])) < -OPPOSED_COSINE {
                opposed_edges += 1;
            }
        }
    }
    let (c, radius) = centroid_and_radius(positions);
    // Relative to the coordinates' magnitude as well, so that points which coincide up to
    // rounding count neither way.
    let scale = math::max_norm(positions).max(radius);
    let tol = 1e-9 * scale;
    let (mut inward, mut outward) = (0, 0);
    for (p, n) in positions.iter().zip(normals) {
        let d = math::dot(unit(*n), math::sub(*p, c));
        if d < -tol {
            inward += 1;
        } else if d > tol {
            outward += 1;
        }
    }
    Orientation {
        opposed_edges,
        edges,
        inward,
        outward,
    }
}

/// Orients `normals` consistently over `neighbors` and outward (Hoppe et al. 1992): edge
/// `(i, j)` costs `1 - |n_i . n_j|` (0 between parallel normals); per connected component,
/// Prim's algorithm starts at the point farthest from the centroid, whose normal is first
/// turned to face away from it, visits every point through the cheapest edges, and turns
/// each normal to agree with the one it was reached from (`n_i . n_j >= 0`). Returns how
/// many normals were negated.
pub fn reorient(positions: &[Vec3], normals: &mut [Vec3], neighbors: &Neighbors) -> usize {
    let n = positions.len().min(normals.len()).min(neighbors.len());
    let (c, _) = centroid_and_radius(positions);
    let far = |i: usize| math::norm_robust(math::sub(positions[i], c));
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| far(b).total_cmp(&far(a)).then(a.cmp(&b)));
    // Costs as ordered integers ((1 - |cos|) in [0, 1] scaled), ties by point index.
    let cost = |a: Vec3, b: Vec3| ((1.0 - math::dot(a, b).abs()).clamp(0.0, 1.0) * 1e15) as u64;
    let mut done = vec![false; n];
    let mut flipped = 0;
    let mut flip = |v: &mut Vec3| {
        *v = math::scale(*v, -1.0);
        flipped += 1;
    };
    for &start in &order {
        if done[start] {
            continue;
        }
        if math::dot(normals[start], math::sub(positions[start], c)) < 0.0 {
            flip(&mut normals[start]);
        }
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((0u64, start, start)));
        while let Some(Reverse((_, i, from))) = heap.pop() {
            if done[i] {
                continue;
            }
            done[i] = true;
            if i != from && math::dot(normals[i], normals[from]) < 0.0 {
                flip(&mut normals[i]);
            }
            for &j in neighbors.of(i) {
                let j = j as usize;
                if j < n && !done[j] {
                    heap.push(Reverse((cost(normals[i], normals[j]), j, i)));
                }
            }
        }
    }
    flipped
}

/// Turns every normal to face the viewpoint `v` (`n . (v - p) >= 0`, positions and `v` in
/// one frame): the orientation of a single camera view. Returns how many it negated.
pub fn toward(v: Vec3, positions: &[Vec3], normals: &mut [Vec3]) -> usize {
    let mut flipped = 0;
    for (p, n) in positions.iter().zip(normals.iter_mut()) {
        if math::dot(*n, math::sub(v, *p)) < 0.0 {
            *n = math::scale(*n, -1.0);
            flipped += 1;
        }
    }
    flipped
}

/// [`toward`] with a viewpoint per point (several views, each point facing the sensor that
/// saw it). Returns how many normals it negated.
pub fn toward_each(viewpoints: &[Vec3], positions: &[Vec3], normals: &mut [Vec3]) -> usize {
    let mut flipped = 0;
    for ((&v, &p), n) in viewpoints.iter().zip(positions).zip(normals.iter_mut()) {
        if math::dot(*n, math::sub(v, p)) < 0.0 {
            *n = math::scale(*n, -1.0);
            flipped += 1;
        }
    }
    flipped
}

/// Applies `policy` to `normals` (unit normals of an open mesh or a point cloud). Returns
/// how many normals it negated.
pub fn apply(
    policy: NormalPolicy,
    positions: &[Vec3],
    normals: &mut [Vec3],
    neighbors: &Neighbors,
) -> Result<usize, GeometryError> {
    match policy {
        // Estimated normals come oriented (`crate::estimate`).
        NormalPolicy::Trust | NormalPolicy::Estimate { .. } => Ok(0),
        NormalPolicy::Flip => {
            normals.iter_mut().for_each(|v| *v = math::scale(*v, -1.0));
            Ok(normals.len())
        }
        NormalPolicy::Reorient => Ok(reorient(positions, normals, neighbors)),
        NormalPolicy::Check => {
            let o = orientation(positions, normals, neighbors);
            if o.inconsistent() || o.inward() {
                return Err(GeometryErrorKind::SuspectNormals {
                    opposed_edges: o.opposed_edges,
                    edges: o.edges,
                    inward: o.inward,
                    outward: o.outward,
                }
                .into());
            }
            Ok(0)
        }
    }
}

/// `v` normalised (or as is when it cannot be: loading refuses such normals anyway).
fn unit(v: Vec3) -> Vec3 {
    math::normalize(v).unwrap_or(v)
}

/// [`apply`] for an open mesh whose normals come from its faces' winding (derived at the
/// vertices, or the faces' own when resampling): the winding must be consistent
/// ([`Mesh::check_open_orientation`]) and outward about the vertices' centroid
/// ([`Mesh::signed_volume_about_centroid`] not below `-`[`MIN_OPEN_VOLUME`]). No
/// neighbour statistics: a thin-walled mesh (a cup) links points across its wall whose
/// outward normals are opposed, and its inner wall faces the centroid, both rightly.
pub fn apply_winding(
    policy: NormalPolicy,
    mesh: &Mesh,
    positions: &[Vec3],
    normals: &mut [Vec3],
    neighbors: &Neighbors,
) -> Result<usize, GeometryError> {
    apply_winding_memo(
        policy,
        mesh,
        &std::sync::OnceLock::new(),
        positions,
        normals,
        neighbors,
    )
}

/// What [`apply_winding`] asks of an open mesh's faces, which depends on the mesh alone:
/// whether their winding is consistent (the message when not) and the signed volume about
/// the vertices' centroid. Kept with a mesh that many point sets are built from.
#[derive(Debug, Clone)]
pub(crate) struct OpenWinding {
    consistent: Result<(), String>,
    volume: f64,
}

impl OpenWinding {
    fn of(mesh: &Mesh) -> Self {
        OpenWinding {
            consistent: mesh.check_open_orientation().map_err(|e| e.to_string()),
            volume: mesh.signed_volume_about_centroid(),
        }
    }
}

/// [`apply_winding`] with the mesh's [`OpenWinding`] taken from `memo` (computed into it
/// the first time it is needed).
pub(crate) fn apply_winding_memo(
    policy: NormalPolicy,
    mesh: &Mesh,
    memo: &std::sync::OnceLock<OpenWinding>,
    positions: &[Vec3],
    normals: &mut [Vec3],
    neighbors: &Neighbors,
) -> Result<usize, GeometryError> {
    let hint = "use --normals reorient to make them consistent and outward, --normals flip to \
                negate them all, or --normals trust to take them as given";
    let winding = || memo.get_or_init(|| OpenWinding::of(mesh));
    match policy {
        NormalPolicy::Trust | NormalPolicy::Flip | NormalPolicy::Estimate { .. } => {
            apply(policy, positions, normals, neighbors)
        }
        NormalPolicy::Check => {
            let w = winding();
            if let Err(e) = &w.consistent {
                return Err(GeometryErrorKind::InconsistentOrientation {
                    reason: format!("{e}; the normals derived from it disagree ({hint})"),
                }
                .into());
            }
            let volume = w.volume;
            if volume < -MIN_OPEN_VOLUME {
                return Err(GeometryErrorKind::InwardWinding { volume }.into());
            }
            Ok(0)
        }
        NormalPolicy::Reorient => {
            let w = winding();
            if w.consistent.is_err() {
                return Ok(reorient(positions, normals, neighbors));
            }
            if w.volume < -MIN_OPEN_VOLUME {
                normals.iter_mut().for_each(|v| *v = math::scale(*v, -1.0));
                return Ok(normals.len());
            }
            Ok(0)
        }
    }
}

/// An open mesh winds inward when its signed volume about the vertices' centroid (in
/// coordinates divided by the largest one) is below minus this; a nearly flat sheet, whose
/// volume is about 0, says nothing.
pub const MIN_OPEN_VOLUME: f64 = 1e-9;

/// The points' centroid and their largest distance from it (scaled so neither overflows).
fn centroid_and_radius(positions: &[Vec3]) -> (Vec3, f64) {
    let scale = math::max_norm(positions);
    if positions.is_empty() || !(scale > 0.0 && scale.is_finite()) {
        return ([0.0; 3], 0.0);
    }
    let c = math::scale(math::scaled_centroid(positions, scale), scale);
    let radius = positions
        .iter()
        .map(|&p| math::norm_robust(math::sub(p, c)))
        .fold(0.0, f64::max);
    (c, radius)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::fibonacci_sphere;
    use crate::graph::knn;

    /// A sphere cloud of `n` points with outward normals, offset from the origin, and its
    /// `knn:6` graph.
    fn sphere(n: usize) -> (Vec<Vec3>, Vec<Vec3>, Neighbors) {
        let d = fibonacci_sphere(n);
        let positions: Vec<Vec3> = d
            .iter()
            .map(|&v| math::add(math::scale(v, 30.0), [5.0, -2.0, 7.0]))
            .collect();
        let g = knn(&positions, 6).unwrap();
        (positions, d, g)
    }

    #[test]
    fn outward_normals_pass_and_inverted_ones_are_refused() {
        let (p, n, g) = sphere(400);
        let mut ok = n.clone();
        assert_eq!(apply(NormalPolicy::Check, &p, &mut ok, &g).unwrap(), 0);
        let o = orientation(&p, &n, &g);
        assert_eq!((o.opposed_edges, o.inward), (0, 0));
        // Every normal inverted: consistent, but inward.
        let mut inverted: Vec<Vec3> = n.iter().map(|&v| math::scale(v, -1.0)).collect();
        let e = apply(NormalPolicy::Check, &p, &mut inverted.clone(), &g).unwrap_err();
        assert!(e.to_string().contains("inward"), "{e}");
        assert_eq!(
            apply(NormalPolicy::Flip, &p, &mut inverted, &g).unwrap(),
            400
        );
        assert_eq!(inverted, n);
        // Every other normal inverted: inconsistent.
        let mut half: Vec<Vec3> = n
            .iter()
            .enumerate()
            .map(|(i, &v)| if i % 2 == 0 { v } else { math::scale(v, -1.0) })
            .collect();
        let e = apply(NormalPolicy::Check, &p, &mut half.clone(), &g).unwrap_err();
        assert!(e.to_string().contains("inconsistent"), "{e}");
        // Trust takes them as given; reorient makes them all outward again.
        let mut trusted = half.clone();
        assert_eq!(apply(NormalPolicy::Trust, &p, &mut trusted, &g).unwrap(), 0);
        assert_eq!(trusted, half);
        assert_eq!(
            apply(NormalPolicy::Reorient, &p, &mut half, &g).unwrap(),
            200
        );
        assert_eq!(half, n);
        let mut all_in: Vec<Vec3> = n.iter().map(|&v| math::scale(v, -1.0)).collect();
        assert_eq!(reorient(&p, &mut all_in, &g), 400);
        assert_eq!(all_in, n);
    }

    #[test]
    fn normals_turn_toward_a_viewpoint() {
        let (p, n, _) = sphere(200);
        let mut all_in: Vec<Vec3> = n.iter().map(|&v| math::scale(v, -1.0)).collect();
        // A viewpoint far along +z: the upper half faces it outward, the lower inward.
        let v = [5.0, -2.0, 1e6];
        let flipped = toward(v, &p, &mut all_in);
        assert!(flipped > 80 && flipped < 120, "{flipped}");
        for (q, m) in p.iter().zip(&all_in) {
            assert!(math::dot(*m, math::sub(v, *q)) >= 0.0);
        }
    }

    #[test]
    fn policies_parse() {
        assert_eq!(
            "reorient".parse::<NormalPolicy>().unwrap(),
            NormalPolicy::Reorient
        );
        assert_eq!(
            " trust ".parse::<NormalPolicy>().unwrap(),
            NormalPolicy::Trust
        );
        assert!("inward".parse::<NormalPolicy>().is_err());
        assert_eq!(
            "estimate:20".parse::<NormalPolicy>().unwrap(),
            NormalPolicy::Estimate { k: 20 }
        );
        assert_eq!(
            "estimate".parse::<NormalPolicy>().unwrap(),
            NormalPolicy::Estimate {
                k: crate::estimate::DEFAULT_ESTIMATE_K
            }
        );
        assert!("estimate:2".parse::<NormalPolicy>().is_err());
        assert!("estimate:x".parse::<NormalPolicy>().is_err());
    }
}
