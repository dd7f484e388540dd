//! The expanding inner polytope that computes an epsilon exactly (see the crate docs,
//! *Method*): a convex polytope `Q` whose vertices are points of the set `K` (given by its
//! support function only), grown by the support point beyond its nearest facet until
//! that facet supports `K` too.
//!
//! Frames: everything here is in wrench space `R^6`, with the origin the object's centre of
//! mass (the wrench of zero force). A facet is stored as its unit outward normal `a` and
//! offset `b`, `Q` lying in `a.x <= b`; `b` is then the signed distance from the origin to
//! the facet's hyperplane (negative when the origin is beyond it).

use std::collections::HashSet;
use std::hash::Hash;

use fcgrasp_math::vec6::dot;
use fcgrasp_wrench::Wrench;

/// A set given by its support function.
pub(crate) trait Support {
    /// How the set names one of its points (a wrench's index, a choice per contact).
    type Key: Clone + Eq + Hash;
    /// A point of the set maximising `u.x`, and its key.
    fn support(&self, u: &Wrench) -> (Wrench, Self::Key);
    /// `max(||x||)` over the set, or a bound on it: the scale of the tolerances.
    fn radius(&self) -> f64;
}

/// Facet hyperplanes whose 6 points leave a Householder pivot below this fraction of
/// their largest difference are degenerate (the points are not affinely independent).
pub(crate) const DEGENERATE_PIVOT: f64 = 1e-12;

/// The search stops when the support point lies within `max(STOP_RELATIVE h, STOP_ABSOLUTE
/// R)` of the nearest facet's hyperplane (`h` the support value, `R` the set's radius):
/// the epsilon is then known to about 1e-12 relative, or 1e-14 of the set's size when it is
/// that small.
pub(crate) const STOP_RELATIVE: f64 = 1e-12;
/// See [`STOP_RELATIVE`].
pub(crate) const STOP_ABSOLUTE: f64 = 1e-14;

/// The visibility tolerance of [`expand`]'s careful mode, times the set's radius.
pub(crate) const CAREFUL_VISIBILITY: f64 = 1e-11;

/// Iterations (support points added) before the search gives up with the bounds it has
/// (reached by the L1 epsilon only beyond 20 000 wrenches, since it adds each at most
/// once). Vertex indices then fit in 16 bits, which the facet pairing packs.
pub(crate) const MAX_ITERATIONS: usize = 20_000;

/// Facets of the inner polytope before the search gives up with the bounds it has.
pub(crate) const MAX_FACETS: usize = 2_000_000;

/// The unit normal `a` and offset `b` of the hyperplane `a.x = b` through 6 points, or
/// `None` when they are affinely dependent. The sign of `a` is arbitrary.
///
/// Householder QR of the 6 x 5 matrix of differences `p_i - p_0`: the last column of `Q`
/// is orthogonal to all of them. `b` is the mean of `a.p_i`.
pub(crate) fn hyperplane(points: [&Wrench; 6]) -> Option<(Wrench, f64)> {
    let mut cols = [[0.0f64; 6]; 5];
    let mut scale = 0.0f64;
    for (c, p) in cols.iter_mut().zip(&points[1..]) {
        for i in 0..6 {
            c[i] = p[i] - points[0][i];
        }
        scale = scale.max(dot(c, c).sqrt());
    }
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let mut vs = [[0.0f64; 6]; 5];
    let mut betas = [0.0f64; 5];
    for k in 0..5 {
        let x = &cols[k];
        let norm_x = (k..6).map(|i| x[i] * x[i]).sum::<f64>().sqrt();
        if !(norm_x > DEGENERATE_PIVOT * scale) {
            return None;
        }
        let alpha = if x[k] > 0.0 { -norm_x } else { norm_x };
        let mut v = [0.0f64; 6];
        v[k..6].copy_from_slice(&x[k..6]);
        v[k] -= alpha;
        let vv: f64 = (k..6).map(|i| v[i] * v[i]).sum();
        if !(vv > 0.0) {
            return None;
        }
        let beta = 2.0 / vv;
        for c in cols.iter_mut().skip(k + 1) {
            let s: f64 = (k..6).map(|i| v[i] * c[i]).sum();
            for i in k..6 {
                c[i] -= beta * s * v[i];
            }
        }
        vs[k] = v;
        betas[k] = beta;
    }
    // a = H_0 H_1 ... H_4 e_5.
    let mut a = [0.0f64; 6];
    a[5] = 1.0;
    for k in (0..5).rev() {
        let v = &vs[k];
        let s: f64 = (k..6).map(|i| v[i] * a[i]).sum();
        for i in k..6 {
            a[i] -= betas[k] * s * v[i];
        }
    }
    let len = dot(&a, &a).sqrt();
    if !(len > 0.0 && len.is_finite()) {
        return None;
    }
    let a = a.map(|x| x / len);
    let b = points.iter().map(|p| dot(&a, p)).sum::<f64>() / 6.0;
    Some((a, b))
}

/// A facet of the inner polytope: 6 vertex indices (ascending), the facet across the ridge
/// opposite each of them, the unit outward normal and the offset.
#[derive(Debug, Clone)]
struct Facet {
    vertices: [u32; 6],
    neighbors: [u32; 6],
    normal: Wrench,
    offset: f64,
    alive: bool,
    /// The last iteration whose visibility search reached this facet.
    visit: u32,
}

/// How the search ended.
#[derive(Debug, Clone)]
pub(crate) enum Outcome<K> {
    /// The set is flat: every point has `u.x = c` for the unit `u` given (`c = u.x_0`), so
    /// its interior is empty. `u` is signed so that `c <= 0`.
    Flat { direction: Wrench, value: f64 },
    /// The nearest facet of the final polytope: `lower` its offset, `direction` its normal
    /// and `upper = h(direction)` (the set's support value there). The polytope (its
    /// vertices' keys and facets) proves that the ball of radius `lower` lies in the set
    /// when `lower > 0`. `converged` is false when an iteration or facet cap stopped the
    /// search first (the bounds still hold).
    Polytope {
        lower: f64,
        upper: f64,
        direction: Wrench,
        keys: Vec<K>,
        facets: Vec<[u32; 6]>,
        /// Each facet's unit outward normal and offset, in the order of `facets`.
        planes: Vec<(Wrench, f64)>,
        converged: bool,
    },
    /// Rounding broke the polytope (a degenerate new facet, or a horizon that does not close
    /// up): no bound is claimed. The callers retry once in careful mode, then report it.
    GaveUp,
    /// The search was asked only whether the epsilon reaches a floor, and it does not: the
    /// set's support value in the unit `direction` is `upper`, below the floor. `planes`
    /// are the polytope's facets when it stopped.
    Below {
        upper: f64,
        direction: Wrench,
        planes: Vec<(Wrench, f64)>,
    },
}

/// A facet offset ordered for the min-heap of facets by offset.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ByOffset(f64, u32);

impl Eq for ByOffset {}

impl PartialOrd for ByOffset {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for ByOffset {
    /// Reversed (the heap is a max-heap), then the lower id first on equal offsets.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// A new facet's hyperplane residual (the largest `|a.x - b|` over its 6 points, relative
/// to the set's radius) above which the pencil formula of [`expand`] is replaced by a
/// Householder solve from the vertices.
const PENCIL_RESIDUAL: f64 = 1e-13;

/// Runs the search on `set`.
///
/// Beneath-beyond with the facet adjacency kept (as in quickhull): the facets a new point
/// `p` sees are found by a walk from the nearest facet over neighbours, and each horizon
/// ridge `R` (between a visible facet `F` and a hidden one `G`) gets the facet `R + p`,
/// whose hyperplane is the one of the pencil through `R` that contains `p`: with
/// `s_F = a_F.p - b_F > 0` and `s_G = a_G.p - b_G <= 0`, `a = -s_G a_F + s_F a_G`,
/// `b = -s_G b_F + s_F b_G`, normalised (six multiply-adds instead of a 6 x 6 solve). The
/// result is checked on its 6 points and recomputed from them where rounding has grown.
///
/// With a finite `floor`, the search stops as soon as some direction's support value (an
/// upper bound on the epsilon) is below it ([`Outcome::Below`]): the caller only needs the
/// epsilons that reach the floor.
///
/// `careful` computes every new facet from its vertices (no pencil) and takes a wider
/// visibility tolerance ([`CAREFUL_VISIBILITY`] of the radius): slower, for the rare set on
/// which the fast mode gives up.
///
/// At most `max_points` support points are added (and never more than [`MAX_ITERATIONS`]):
/// a capped search returns the bounds it has, unconverged.
pub(crate) fn expand<S: Support>(
    set: &S,
    floor: f64,
    careful: bool,
    max_points: usize,
) -> Outcome<S::Key> {
    let max_points = max_points.min(MAX_ITERATIONS);
    let radius = set.radius();
    let flat_tol = STOP_ABSOLUTE * radius;
    // The initial simplex: 7 affinely independent support points, each the farthest from
    // the affine hull of the others in a direction orthogonal to it.
    let mut points: Vec<Wrench> = Vec::with_capacity(64);
    let mut keys: Vec<S::Key> = Vec::with_capacity(64);
    let (p0, k0) = set.support(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    points.push(p0);
    keys.push(k0);
    let mut basis: Vec<Wrench> = Vec::with_capacity(6);
    for _ in 0..6 {
        let u = complement_direction(&basis);
        let (a, ka) = set.support(&u);
        let (b, kb) = set.support(&u.map(|x| -x));
        let up = dot(&u, &a) - dot(&u, &points[0]);
        let down = dot(&u, &points[0]) - dot(&u, &b);
        if up.max(down) <= flat_tol {
            // Every point lies in the hyperplane u.x = u.p0 (to the tolerance).
            return flat(u, &points[0]);
        }
        let (p, k) = if up >= down { (a, ka) } else { (b, kb) };
        let mut d: Wrench = std::array::from_fn(|i| p[i] - points[0][i]);
        for e in &basis {
            let s = dot(e, &d);
            for i in 0..6 {
                d[i] -= s * e[i];
            }
        }
        let n = dot(&d, &d).sqrt();
        basis.push(d.map(|x| x / n));
        points.push(p);
        keys.push(k);
    }
    let interior: Wrench = std::array::from_fn(|i| points.iter().map(|p| p[i]).sum::<f64>() / 7.0);
    let mut facets: Vec<Facet> = Vec::with_capacity(256);
    for skip in 0..7u32 {
        let mut v = [0u32; 6];
        let mut nb = [0u32; 6];
        let mut n = 0;
        for i in 0..7u32 {
            if i != skip {
                v[n] = i;
                // The facet across the ridge without vertex i is the one skipping i.
                nb[n] = i;
                n += 1;
            }
        }
        let Some((normal, offset)) = plane_from_points(&points, &v, &interior) else {
            // Every pivot of the simplex was above the flatness tolerance, so this is a
            // set too ill-conditioned to resolve: call it flat along the last direction.
            return flat(basis[5], &points[0]);
        };
        facets.push(Facet {
            vertices: v,
            neighbors: nb,
            normal,
            offset,
            alive: true,
            visit: 0,
        });
    }
    let mut heap: std::collections::BinaryHeap<ByOffset> = facets
        .iter()
        .enumerate()
        .map(|(i, f)| ByOffset(f.offset, i as u32))
        .collect();
    let mut seen: HashSet<S::Key> = keys.iter().cloned().collect();
    let mut alive = facets.len();
    let mut iteration = 0u32;
    let mut stack: Vec<u32> = Vec::new();
    let mut visible: Vec<u32> = Vec::new();
    // Horizon entries: (visible facet, slot in it, hidden neighbour).
    let mut horizon: Vec<(u32, usize, u32)> = Vec::new();
    // Sub-ridges of the new facets (their 4 vertices other than p, 16 bits each,
    // ascending), with the facet and slot, pairing the new facets that meet.
    let mut links: Vec<(u64, u32, u8)> = Vec::new();
    let mut table = LinkTable::default();
    loop {
        let nearest = loop {
            match heap.peek() {
                Some(&ByOffset(_, i)) if !facets[i as usize].alive => {
                    heap.pop();
                }
                Some(&ByOffset(_, i)) => break i,
                None => break 0,
            }
        };
        let (u, d) = (
            facets[nearest as usize].normal,
            facets[nearest as usize].offset,
        );
        let (p, key) = set.support(&u);
        let h = dot(&u, &p);
        if h < floor {
            return Outcome::Below {
                upper: h,
                direction: u,
                planes: facets
                    .iter()
                    .filter(|f| f.alive)
                    .map(|f| (f.normal, f.offset))
                    .collect(),
            };
        }
        let stop = (STOP_RELATIVE * h.abs()).max(STOP_ABSOLUTE * radius);
        // Done when the facet supports the set, or when the set's support value is not
        // positive (the origin is not inside: epsilon is 0, `u` proves it).
        let done = h - d <= stop || h <= 0.0;
        let capped = !done
            && (seen.contains(&key) || iteration as usize >= max_points || alive >= MAX_FACETS);
        if done || capped {
            return Outcome::Polytope {
                lower: d,
                upper: h.max(d),
                direction: u,
                keys,
                facets: facets
                    .iter()
                    .filter(|f| f.alive)
                    .map(|f| f.vertices)
                    .collect(),
                planes: facets
                    .iter()
                    .filter(|f| f.alive)
                    .map(|f| (f.normal, f.offset))
                    .collect(),
                converged: !capped,
            };
        }
        iteration += 1;
        let index = points.len() as u32;
        points.push(p);
        keys.push(key.clone());
        seen.insert(key);
        // The visible region: a walk from the nearest facet (which p is beyond by more
        // than `stop`) over neighbours beyond whose hyperplane p lies.
        let vis_tol = if careful {
            (0.5 * stop).max(CAREFUL_VISIBILITY * radius)
        } else {
            0.5 * stop
        };
        visible.clear();
        horizon.clear();
        stack.clear();
        stack.push(nearest);
        facets[nearest as usize].visit = iteration;
        while let Some(f) = stack.pop() {
            visible.push(f);
            for slot in 0..6 {
                let g = facets[f as usize].neighbors[slot];
                let fg = &facets[g as usize];
                if fg.visit == iteration {
                    // Already visible (a hidden neighbour is never marked).
                    continue;
                }
                if dot(&fg.normal, &p) > fg.offset + vis_tol {
                    facets[g as usize].visit = iteration;
                    stack.push(g);
                } else {
                    horizon.push((f, slot, g));
                }
            }
        }
        for &f in &visible {
            facets[f as usize].alive = false;
        }
        alive -= visible.len();
        // One new facet per horizon ridge.
        links.clear();
        let first_new = facets.len() as u32;
        for &(f, slot, g) in &horizon {
            let ff = &facets[f as usize];
            let mut v = [0u32; 6];
            let mut n = 0;
            for (i, &x) in ff.vertices.iter().enumerate() {
                if i != slot {
                    v[n] = x;
                    n += 1;
                }
            }
            v[5] = index;
            let gg = &facets[g as usize];
            let s_f = dot(&ff.normal, &p) - ff.offset;
            let s_g = dot(&gg.normal, &p) - gg.offset;
            let a: Wrench = std::array::from_fn(|i| -s_g * ff.normal[i] + s_f * gg.normal[i]);
            let b = -s_g * ff.offset + s_f * gg.offset;
            let len = dot(&a, &a).sqrt();
            let mut plane =
                (!careful && len > 0.0 && len.is_finite()).then(|| (a.map(|x| x / len), b / len));
            if let Some((a, b)) = plane {
                let worst = v
                    .iter()
                    .map(|&i| (dot(&a, &points[i as usize]) - b).abs())
                    .fold(0.0, f64::max);
                if !(worst <= PENCIL_RESIDUAL * radius) || dot(&a, &interior) > b {
                    plane = None;
                }
            }
            let Some((normal, offset)) =
                plane.or_else(|| plane_from_points(&points, &v, &interior))
            else {
                // A degenerate new facet would leave a hole.
                return Outcome::GaveUp;
            };
            let id = facets.len() as u32;
            let mut neighbors = [u32::MAX; 6];
            neighbors[5] = g;
            // g's slot opposite its vertex outside the ridge now faces the new facet.
            let gslot = facets[g as usize]
                .vertices
                .iter()
                .position(|x| !v[..5].contains(x))
                .unwrap_or(0);
            facets[g as usize].neighbors[gslot] = id;
            for drop in 0..5u8 {
                let mut sub = 0u64;
                for (i, &x) in v[..5].iter().enumerate() {
                    if i != drop as usize {
                        sub = (sub << 16) | u64::from(x);
                    }
                }
                links.push((sub, id, drop));
            }
            facets.push(Facet {
                vertices: v,
                neighbors,
                normal,
                offset,
                alive: true,
                visit: 0,
            });
            heap.push(ByOffset(offset, id));
        }
        alive += facets.len() - first_new as usize;
        // New facets meet across the ridges through p: pair them by their 4 other vertices.
        if !pair_links(&links, &mut table, &mut facets) {
            // The horizon is not a closed cycle (rounding made the visible region odd).
            return Outcome::GaveUp;
        }
    }
}

/// The open-addressing table of [`pair_links`], kept across a search's iterations: an
/// entry belongs to the current pairing only when its stamp is the current one, so a new
/// pairing needs no clearing.
#[derive(Debug, Default)]
struct LinkTable {
    /// (sub-ridge key, facet or `u32::MAX` once paired, slot, stamp).
    entries: Vec<(u64, u32, u8, u32)>,
    stamp: u32,
}

/// Makes the new facets that share a sub-ridge neighbours, by an open-addressing table of
/// the sub-ridges (each must occur exactly twice). False when one does not.
fn pair_links(links: &[(u64, u32, u8)], table: &mut LinkTable, facets: &mut [Facet]) -> bool {
    if links.len() % 2 == 1 {
        return false;
    }
    let need = (2 * links.len()).next_power_of_two().max(8);
    if table.entries.len() < need {
        table.entries = vec![(0, 0, 0, 0); need];
        table.stamp = 0;
    }
    table.stamp += 1;
    let stamp = table.stamp;
    let mask = table.entries.len() - 1;
    let mut open = 0usize;
    for &(key, id, slot) in links {
        // Fibonacci hashing of the packed key.
        let mut i = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize & mask;
        loop {
            let (k, other, other_slot, s) = table.entries[i];
            if s != stamp {
                table.entries[i] = (key, id, slot, stamp);
                open += 1;
                break;
            }
            if k == key && other != u32::MAX {
                facets[id as usize].neighbors[slot as usize] = other;
                facets[other as usize].neighbors[other_slot as usize] = id;
                // Tombstone: a third occurrence finds the key already paired.
                table.entries[i].1 = u32::MAX;
                open -= 1;
                break;
            }
            if k == key {
                return false;
            }
            i = (i + 1) & mask;
        }
    }
    open == 0
}

fn flat<K>(u: Wrench, p0: &Wrench) -> Outcome<K> {
    let c = dot(&u, p0);
    let (direction, value) = if c <= 0.0 {
        (u, c)
    } else {
        (u.map(|x| -x), -c)
    };
    Outcome::Flat { direction, value }
}

/// The hyperplane through `points[v]` by [`hyperplane`], its normal pointing away from
/// `interior`.
fn plane_from_points(points: &[Wrench], v: &[u32; 6], interior: &Wrench) -> Option<(Wrench, f64)> {
    let (a, b) = hyperplane(v.map(|i| &points[i as usize]))?;
    Some(if dot(&a, interior) <= b {
        (a, b)
    } else {
        (a.map(|x| -x), -b)
    })
}

/// A unit vector orthogonal to the orthonormal `basis`: the coordinate axis with the
/// largest residual, projected and normalised.
fn complement_direction(basis: &[Wrench]) -> Wrench {
    let mut best = [0.0; 6];
    let mut best_len = -1.0;
    for axis in 0..6 {
        let mut d = [0.0; 6];
        d[axis] = 1.0;
        for e in basis {
            let s = dot(e, &d);
            for i in 0..6 {
                d[i] -= s * e[i];
            }
        }
        let len = dot(&d, &d).sqrt();
        if len > best_len + 1e-12 {
            best_len = len;
            best = d;
        }
    }
    // Re-orthogonalise once (Gram-Schmidt twice is enough) and normalise.
    for e in basis {
        let s = dot(e, &best);
        for i in 0..6 {
            best[i] -= s * e[i];
        }
    }
    let len = dot(&best, &best).sqrt();
    best.map(|x| x / len)
}

/// A Gauss-Jordan pivot below this fraction of the matrix's largest entry makes the
/// 7-wrench simplex degenerate: [`simplex`] declines and the search takes over.
const SIMPLEX_PIVOT: f64 = 1e-12;

/// The L1 epsilon of exactly 7 wrenches, without a search: when they are affinely
/// independent their hull is a simplex, whose 7 facets are known. With `M = [w_1 .. w_7;
/// 1 .. 1]` (7 x 7) and `R = M^-1`, row `j` of `R` is the barycentric coordinate
/// `lambda_j(x) = r_j.x + rho_j`, which is 0 on the facet opposite `w_j` and 1 at `w_j`:
/// that facet's outward unit normal is `-r_j / ||r_j||` and its signed distance from the
/// origin `rho_j / ||r_j||`. The answer has the same form (and certificate) as the
/// search's; `None` for a degenerate simplex.
pub(crate) fn simplex(ws: &[Wrench]) -> Option<Outcome<u32>> {
    if ws.len() != 7 {
        return None;
    }
    // [M | I], Gauss-Jordan with partial pivoting.
    let mut a = [[0.0f64; 14]; 7];
    let mut largest = 0.0f64;
    for (i, row) in a.iter_mut().enumerate() {
        for j in 0..7 {
            row[j] = if i < 6 { ws[j][i] } else { 1.0 };
            largest = largest.max(row[j].abs());
        }
        row[7 + i] = 1.0;
    }
    for k in 0..7 {
        let p = (k..7).max_by(|&x, &y| a[x][k].abs().total_cmp(&a[y][k].abs()))?;
        if !(a[p][k].abs() > SIMPLEX_PIVOT * largest) {
            return None;
        }
        a.swap(p, k);
        let inv = 1.0 / a[k][k];
        for x in a[k].iter_mut() {
            *x *= inv;
        }
        let pivot_row = a[k];
        for (i, row) in a.iter_mut().enumerate() {
            if i != k {
                let f = row[k];
                if f != 0.0 {
                    for (x, &y) in row.iter_mut().zip(&pivot_row) {
                        *x -= f * y;
                    }
                }
            }
        }
    }
    // Row j of R = M^-1 is a[j][7..14]: r_j = its first 6 entries, rho_j the last.
    let mut best = (0usize, f64::INFINITY, [0.0; 6]);
    let mut planes = Vec::with_capacity(7);
    for (j, row) in a.iter().enumerate() {
        let r = &row[7..13];
        let len = r.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let offset = row[13] / len;
        let normal: Wrench = std::array::from_fn(|i| -r[i] / len);
        planes.push((normal, offset));
        if offset < best.1 {
            best = (j, offset, normal);
        }
    }
    let (_, lower, direction) = best;
    let upper = ws
        .iter()
        .map(|w| dot(&direction, w))
        .fold(f64::NEG_INFINITY, f64::max);
    let facets = (0..7u32)
        .map(|skip| {
            let mut v = [0u32; 6];
            let mut n = 0;
            for i in 0..7u32 {
                if i != skip {
                    v[n] = i;
                    n += 1;
                }
            }
            v
        })
        .collect();
    Some(Outcome::Polytope {
        lower,
        upper: upper.max(lower),
        direction,
        keys: (0..7).collect(),
        facets,
        planes,
        converged: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Points(Vec<Wrench>);

    impl Support for Points {
        type Key = u32;
        fn support(&self, u: &Wrench) -> (Wrench, u32) {
            let mut best = (0usize, f64::NEG_INFINITY);
            for (i, w) in self.0.iter().enumerate() {
                let d = dot(u, w);
                if d > best.1 {
                    best = (i, d);
                }
            }
            (self.0[best.0], best.0 as u32)
        }
        fn radius(&self) -> f64 {
            self.0.iter().map(|w| dot(w, w).sqrt()).fold(0.0, f64::max)
        }
    }

    /// The careful mode (every facet from its vertices, a wider visibility tolerance), the
    /// fallback when the fast mode gives up, finds the same epsilons.
    #[test]
    fn the_careful_mode_agrees_with_the_fast_one() {
        // A small deterministic generator (no rand dependency in the library's tests).
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut compared = 0;
        for k in [8, 12, 20, 40] {
            for _ in 0..10 {
                let set = Points((0..k).map(|_| std::array::from_fn(|_| next())).collect());
                let lower = |o: Outcome<u32>| match o {
                    Outcome::Polytope { lower, .. } => Some(lower),
                    _ => None,
                };
                let (a, b) = (
                    lower(expand(&set, f64::NEG_INFINITY, false, MAX_ITERATIONS)),
                    lower(expand(&set, f64::NEG_INFINITY, true, MAX_ITERATIONS)),
                );
                if let (Some(a), Some(b)) = (a, b) {
                    if a > 0.0 || b > 0.0 {
                        assert!((a - b).abs() <= 1e-9 * a.abs().max(b.abs()), "{a} vs {b}");
                        compared += 1;
                    }
                }
            }
        }
        assert!(compared > 5, "{compared} sets with the origin inside");
    }
}
