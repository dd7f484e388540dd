//! The degenerate family of `bench tail`: prisms whose points share a few face normals,
//! on face grids kept off the edges.

use anyhow::Context;
use fcgrasp_geometry::{graph, PointSet};

use super::Instance;

/// A prism: the polygon `poly` (counter-clockwise, mm) extruded from `z = -h/2` to `h/2`,
/// points on a grid of spacing `s` on every face, each at least `margin` from the face's
/// edges, normals the face normals, the centre of mass the solid's centroid, and the kNN
/// graph.
fn prism(poly: &[[f64; 2]], h: f64, s: f64, margin: f64) -> anyhow::Result<PointSet> {
    let mut pos = Vec::new();
    let mut nor = Vec::new();
    let k = poly.len();
    // Side faces.
    for i in 0..k {
        let (a, b) = (poly[i], poly[(i + 1) % k]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        let n = [dy / len, -dx / len, 0.0];
        let us = grid(margin, len - margin, s);
        for &u in &us {
            for &z in &grid(-h / 2.0 + margin, h / 2.0 - margin, s) {
                let t = u / len;
                pos.push([a[0] + t * dx, a[1] + t * dy, z]);
                nor.push(n);
            }
        }
    }
    // Caps: grid points inside the polygon, at least `margin` from its boundary.
    let (x0, x1) = extent(poly, 0);
    let (y0, y1) = extent(poly, 1);
    for &x in &grid(x0, x1, s) {
        for &y in &grid(y0, y1, s) {
            if inside(poly, x, y) && boundary_distance(poly, x, y) >= margin {
                for z in [-h / 2.0, h / 2.0] {
                    pos.push([x, y, z]);
                    nor.push([0.0, 0.0, z.signum()]);
                }
            }
        }
    }
    let c = centroid(poly);
    for p in &mut pos {
        p[0] -= c[0];
        p[1] -= c[1];
    }
    let g = graph::knn(&pos, fcgrasp_geometry::DEFAULT_KNN).context("kNN graph")?;
    PointSet::new(pos, nor, g).context("prism point set")
}

/// Grid coordinates from `a` to `b` with spacing close to `s`, centred.
fn grid(a: f64, b: f64, s: f64) -> Vec<f64> {
    if b < a {
        return Vec::new();
    }
    let n = ((b - a) / s).floor() as usize + 1;
    let off = a + ((b - a) - (n - 1) as f64 * s) / 2.0;
    (0..n).map(|i| off + i as f64 * s).collect()
}

fn extent(poly: &[[f64; 2]], axis: usize) -> (f64, f64) {
    poly.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[axis]), hi.max(p[axis]))
        })
}

fn inside(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut c = false;
    let k = poly.len();
    for i in 0..k {
        let (a, b) = (poly[i], poly[(i + 1) % k]);
        if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]) {
            c = !c;
        }
    }
    c
}

fn boundary_distance(poly: &[[f64; 2]], x: f64, y: f64) -> f64 {
    let k = poly.len();
    (0..k)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % k]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let t = (((x - a[0]) * dx + (y - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            let (px, py) = (a[0] + t * dx - x, a[1] + t * dy - y);
            (px * px + py * py).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The area centroid of a simple polygon.
fn centroid(poly: &[[f64; 2]]) -> [f64; 2] {
    let k = poly.len();
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..k {
        let (p, q) = (poly[i], poly[(i + 1) % k]);
        let cr = p[0] * q[1] - q[0] * p[1];
        a += cr;
        cx += (p[0] + q[0]) * cr;
        cy += (p[1] + q[1]) * cr;
    }
    [cx / (3.0 * a), cy / (3.0 * a)]
}

fn regular(k: usize, r: f64) -> Vec<[f64; 2]> {
    (0..k)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / k as f64;
            [r * t.cos(), r * t.sin()]
        })
        .collect()
}

/// The degenerate family.
pub(in crate::bench) fn degenerate() -> anyhow::Result<Vec<Instance>> {
    let rect = [[-50.0, -30.0], [50.0, -30.0], [50.0, 30.0], [-50.0, 30.0]];
    let bracket = [
        [0.0, 0.0],
        [80.0, 0.0],
        [80.0, 15.0],
        [15.0, 15.0],
        [15.0, 60.0],
        [0.0, 60.0],
    ];
    Ok(vec![
        Instance {
            label: "box 100 x 60 x 40 mm".into(),
            set: prism(&rect, 40.0, 3.7, 3.0)?,
            only: None,
        },
        Instance {
            label: "hexagonal prism r 30, h 40 mm".into(),
            set: prism(&regular(6, 30.0), 40.0, 3.0, 3.0)?,
            only: None,
        },
        Instance {
            label: "triangular prism r 35, h 30 mm".into(),
            set: prism(&regular(3, 35.0), 30.0, 3.0, 3.0)?,
            only: None,
        },
        Instance {
            label: "L bracket 80 x 60 x 20 mm".into(),
            set: prism(&bracket, 20.0, 3.0, 2.0)?,
            only: None,
        },
    ])
}
