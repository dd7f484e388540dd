//! Exact queries on triangle soups, written out plainly: the generalised winding number
//! (a point-in-solid test for closed meshes) and the distance to the nearest triangle.
//!
//! They cost O(triangles) per query and serve as a reference: the collision checks of
//! `fcgrasp-kinematics` use parry3d's accelerated queries, and tests and benches check
//! their answers against these.

use crate::math::{self, Vec3};

/// The generalised winding number of the triangles about `x`: the sum of their signed
/// solid angles over `4 pi` (Van Oosterom and Strackee, IEEE Trans. Biomed. Eng. 30, 1983).
/// For a closed, outward-oriented mesh it is 1 inside and 0 outside (and about 1/2 on the
/// surface).
pub fn winding_number(vertices: &[Vec3], triangles: &[[u32; 3]], x: Vec3) -> f64 {
    let mut total = 0.0;
    for t in triangles {
        let [a, b, c] = t.map(|i| math::sub(vertices[i as usize], x));
        let (la, lb, lc) = (math::norm(a), math::norm(b), math::norm(c));
        let num = math::dot(a, math::cross(b, c));
        let den = la * lb * lc + math::dot(a, b) * lc + math::dot(b, c) * la + math::dot(c, a) * lb;
        total += 2.0 * num.atan2(den);
    }
    total / (4.0 * std::f64::consts::PI)
}

/// True when `x` lies inside the closed, outward-oriented mesh: winding number above 1/2.
pub fn contains(vertices: &[Vec3], triangles: &[[u32; 3]], x: Vec3) -> bool {
    winding_number(vertices, triangles, x) > 0.5
}

/// The distance from `x` to the nearest of the triangles (infinite when there are none).
pub fn distance(vertices: &[Vec3], triangles: &[[u32; 3]], x: Vec3) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            math::norm(math::sub(x, closest_point(x, a, b, c)))
        })
        .fold(f64::INFINITY, f64::min)
}

/// The point of triangle `abc` nearest `p` (Ericson, Real-Time Collision Detection, 5.1.5:
/// the Voronoi regions of the vertices, the edges and the face in turn).
pub fn closest_point(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    use math::{add, dot, scale, sub};
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return add(a, scale(ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return add(a, scale(ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return add(b, scale(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = 1.0 / (va + vb + vc);
    add(a, add(scale(ab, vb * denom), scale(ac, vc * denom)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube [0, 1]^3, outward.
    fn cube() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let v: Vec<Vec3> = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let t = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        (v, t)
    }

    #[test]
    fn the_cube_contains_its_inside_only() {
        let (v, t) = cube();
        assert!((winding_number(&v, &t, [0.5, 0.5, 0.5]) - 1.0).abs() < 1e-12);
        assert!(contains(&v, &t, [0.1, 0.9, 0.2]));
        assert!(winding_number(&v, &t, [1.5, 0.5, 0.5]).abs() < 1e-12);
        assert!(!contains(&v, &t, [-0.1, 0.5, 0.5]));
    }

    #[test]
    fn distances_to_faces_edges_and_vertices() {
        let (v, t) = cube();
        assert!((distance(&v, &t, [0.5, 0.5, 2.0]) - 1.0).abs() < 1e-12);
        assert!((distance(&v, &t, [2.0, 2.0, 0.5]) - 2f64.sqrt()).abs() < 1e-12);
        assert!((distance(&v, &t, [2.0, 2.0, 2.0]) - 3f64.sqrt()).abs() < 1e-12);
        assert!((distance(&v, &t, [0.5, 0.5, 0.25]) - 0.25).abs() < 1e-12);
    }
}
