//! Pictures of a plan: SVG plots (`fcgrasp plan --plot DIR`) and a self-contained HTML
//! viewer (`fcgrasp plan --html FILE`).
//!
//! The input is neutral ([`Scene`], [`Convergence`]): plain coordinates and numbers, no
//! planner types, so the pictures can be drawn and tested on their own.
//!
//! # The pictures
//!
//! [`write_plots`] writes into a folder:
//!
//! - `convergence.svg`: `||PO||` (blue) and `||PO|| - ||PQ||` (red) against the iteration,
//!   a dashed zero line, and every local minimum as a grey vertical line with a marker on
//!   the `||PO||` curve (the thesis's Figs 5.4, 5.12, 5.24). A grasp is form-closure where
//!   the red curve is below zero. Iterations without a finite `||PQ||` leave a gap.
//! - `view_front.svg`, `view_top.svg`, `view_iso.svg`: orthographic views of the object
//!   (Figs 5.2, 5.3, 5.20). Points are small grey dots, darker where their normal faces the
//!   viewer; contacts are large markers in their finger's colour, filled when their normal
//!   faces the viewer and hollow when it faces away; each finger's trajectory is a polyline
//!   in its colour; a hand's fingers, when given, are dark polylines with a dot per joint.
//!   The force at a contact is drawn where it is applied, outside the object:
//!   frictionless, an arrow from `p + L n` to `p` (along `v = -n`); frictional, the `m`
//!   edges `s_j` of the cone (the convention of `fcgrasp_wrench::cone_edges`) as segments
//!   from `p - L s_j / |s_j|` to `p` and the rim joining their outer ends, so the cone opens
//!   outwards with its apex on the contact. `L` is [`GLYPH_FRACTION`] of the scene's radius.
//!
//! [`write_html`] writes one HTML file with no external resource (inline CSS and
//! JavaScript, the scene as JSON): a canvas that draws the same things, rotated by dragging
//! with the mouse and zoomed with the wheel, checkboxes to hide each layer, buttons for the
//! three views, and the convergence plot as inline SVG.
//!
//! # Frames
//!
//! Every position is in the object frame (the planner's: origin at the centre of mass).
//! A view looks from the direction `toward(az, el) = (cos el sin az, -cos el cos az, sin el)`
//! at the centre of the scene's bounding box; the screen's right is `(cos az, sin az, 0)`
//! and its up is `toward x right`, so `z` is up in every view but the top one, where `y`
//! is. The front view is `az = el = 0` (looking along `+y`), the top view `el = 90 deg`,
//! the isometric view `az = 45 deg`, `el = atan(1 / sqrt 2)` (looking along `-(1, -1, 1)`).

pub mod html;
pub mod plot;

use std::path::PathBuf;

use fcgrasp::wrench::{cone_edges, MAX_CONE_SIDES, MIN_CONE_SIDES};

pub use html::write_html;
pub use plot::write_plots;

/// The length `L` of force arrows and friction cones, as a fraction of the scene's radius.
pub const GLYPH_FRACTION: f64 = 0.25;

/// At most this many object points are drawn; larger clouds are thinned by taking every
/// k-th point (deterministically), so that pictures stay small and quick to open.
pub const MAX_DRAWN_POINTS: usize = 20_000;

/// What to draw in 3-D.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scene {
    /// The object's points, object frame.
    pub points: Vec<[f64; 3]>,
    /// Their outward unit normals: one per point, or empty (then every dot is one grey).
    pub normals: Vec<[f64; 3]>,
    /// The grasp's contacts; contact `f` is finger `f` and has finger `f`'s colour.
    pub contacts: Vec<Contact>,
    /// The contacts' paths during the search; a finger may have several (one per tree
    /// node search, say), all in its colour.
    pub trajectories: Vec<Trajectory>,
    /// A hand, optional: per finger its joint positions from base to tip (object frame).
    pub fingers: Vec<Vec<[f64; 3]>>,
    /// Per finger, the radius its links are drawn with: capsules of it through the joint
    /// positions (0 or absent: a thin line).
    pub finger_radius: Vec<f64>,
    /// The pictures' title.
    pub title: String,
}

/// One contact of the grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The contact point, object frame.
    pub position: [f64; 3],
    /// The object's outward unit normal there.
    pub normal: [f64; 3],
    /// The friction cone `(mu, m)`, or `None` for a frictionless contact (a force arrow).
    pub cone: Option<(f64, usize)>,
}

/// One finger's path over the object.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The finger (the colour); contact `finger` is where it ends up.
    pub finger: usize,
    /// The contact positions along the search, in order.
    pub path: Vec<[f64; 3]>,
}

/// The search's convergence: one entry per step of the trace.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Convergence {
    /// `||PO||` at every step.
    pub po: Vec<f64>,
    /// `||PO|| - ||PQ||` at every step (`None` where `||PQ||` is unbounded), same length.
    pub po_minus_pq: Vec<Option<f64>>,
    /// The steps (indices into `po`) that are local minima.
    pub local_minima: Vec<usize>,
    /// The plot's title.
    pub title: String,
    /// The epsilon of each grasp of the epsilon search's path, from the first form-closure
    /// grasp (empty without an improvement).
    pub epsilon: Vec<f64>,
    /// The objective the epsilon is of (`epsilon-l1`, `epsilon-linf`).
    pub objective: String,
}

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The scene or the convergence data is inconsistent or not finite.
    #[error("cannot draw: {0}")]
    InvalidInput(String),
    /// Writing a file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The plotting library failed.
    #[error("plotting failed: {0}")]
    Plot(String),
    /// Encoding the scene as JSON failed.
    #[error("cannot encode the scene: {0}")]
    Encode(#[from] serde_json::Error),
}

/// Finger colours (Tableau 10) as `(r, g, b)`, cycled for more fingers.
pub(crate) const FINGER_COLOURS: [(u8, u8, u8); 10] = [
    (0x1f, 0x77, 0xb4),
    (0xd6, 0x27, 0x28),
    (0x2c, 0xa0, 0x2c),
    (0xff, 0x7f, 0x0e),
    (0x94, 0x67, 0xbd),
    (0x8c, 0x56, 0x4b),
    (0xe3, 0x77, 0xc2),
    (0x17, 0xbe, 0xcf),
    (0xbc, 0xbd, 0x22),
    (0x7f, 0x7f, 0x7f),
];

/// The colour of finger `f`.
pub(crate) fn finger_colour(f: usize) -> (u8, u8, u8) {
    FINGER_COLOURS[f % FINGER_COLOURS.len()]
}

/// A viewpoint: azimuth and elevation in radians (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The file-name stem's suffix and the caption's name: `front`, `top`, `iso`.
    pub name: &'static str,
    /// Azimuth about `z`.
    pub azimuth: f64,
    /// Elevation above the `xy` plane.
    pub elevation: f64,
}

/// The three views of [`write_plots`], in file order.
pub const VIEWS: [View; 3] = [
    View {
        name: "front",
        azimuth: 0.0,
        elevation: 0.0,
    },
    View {
        name: "top",
        azimuth: 0.0,
        elevation: std::f64::consts::FRAC_PI_2,
    },
    View {
        name: "iso",
        azimuth: std::f64::consts::FRAC_PI_4,
        // atan(1 / sqrt 2): the direction (1, -1, 1) / sqrt 3.
        elevation: 0.615_479_708_670_387_3,
    },
];

/// A view's screen frame: `(right, up, toward)`, orthonormal and right-handed
/// (`right x up = toward`).
pub(crate) fn camera(view: &View) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let (sa, ca) = view.azimuth.sin_cos();
    let (se, ce) = view.elevation.sin_cos();
    let toward = [ce * sa, -ce * ca, se];
    let right = [ca, sa, 0.0];
    let up = [-se * sa, se * ca, ce];
    (right, up, toward)
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn axpy(p: [f64; 3], s: f64, d: [f64; 3]) -> [f64; 3] {
    [p[0] + s * d[0], p[1] + s * d[1], p[2] + s * d[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The force glyph of one contact, object frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Glyph {
    /// The contact point (the arrow's head, the cone's apex).
    pub apex: [f64; 3],
    /// Frictionless: the arrow's tail `p + L n`.
    pub tail: Option<[f64; 3]>,
    /// Frictional: the outer ends `p - L s_j / |s_j|` of the cone's edges, in edge order.
    pub rim: Vec<[f64; 3]>,
}

/// The glyph of `contact` with length `length` (see the module docs).
pub(crate) fn glyph(contact: &Contact, length: f64) -> Glyph {
    let p = contact.position;
    let n = contact.normal;
    match contact.cone {
        None => Glyph {
            apex: p,
            tail: Some(axpy(p, length, n)),
            rim: Vec::new(),
        },
        Some((mu, m)) => {
            let v = [-n[0], -n[1], -n[2]];
            let rim = cone_edges(v, mu, m)
                .map(|s| {
                    // |s| >= |v| = 1: s is v plus a vector orthogonal to it.
                    let len = norm(s);
                    axpy(p, -length / len, s)
                })
                .collect();
            Glyph {
                apex: p,
                tail: None,
                rim,
            }
        }
    }
}

/// Centre (of the bounding box) and radius (largest distance from it, 1 when zero) of
/// everything in the scene.
pub(crate) fn extent(scene: &Scene) -> ([f64; 3], f64) {
    let all = || {
        scene
            .points
            .iter()
            .chain(scene.contacts.iter().map(|c| &c.position))
            .chain(scene.trajectories.iter().flat_map(|t| t.path.iter()))
            .chain(scene.fingers.iter().flatten())
    };
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in all() {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if lo[0] > hi[0] {
        return ([0.0; 3], 1.0);
    }
    let c = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    let r = all()
        .map(|p| norm([p[0] - c[0], p[1] - c[1], p[2] - c[2]]))
        .fold(0.0, f64::max);
    (c, if r > 0.0 { r } else { 1.0 })
}

/// The indices of the points that are drawn: all, or every k-th beyond
/// [`MAX_DRAWN_POINTS`].
pub(crate) fn drawn_points(scene: &Scene) -> impl Iterator<Item = usize> {
    let n = scene.points.len();
    let step = n.div_ceil(MAX_DRAWN_POINTS).max(1);
    (0..n).step_by(step)
}

fn finite(p: &[f64; 3]) -> bool {
    p.iter().all(|x| x.is_finite())
}

fn invalid(msg: impl Into<String>) -> RenderError {
    RenderError::InvalidInput(msg.into())
}

impl Scene {
    /// Checks that every coordinate is finite, that there is one normal per point (or
    /// none), and that every cone is valid (`mu > 0` finite, `m` in the wrench crate's
    /// range).
    pub fn validate(&self) -> Result<(), RenderError> {
        if !self.normals.is_empty() && self.normals.len() != self.points.len() {
            return Err(invalid(format!(
                "{} normals for {} points",
                self.normals.len(),
                self.points.len()
            )));
        }
        if let Some(i) = self.points.iter().position(|p| !finite(p)) {
            return Err(invalid(format!("point {i} is not finite")));
        }
        if let Some(i) = self.normals.iter().position(|p| !finite(p)) {
            return Err(invalid(format!("normal {i} is not finite")));
        }
        for (f, c) in self.contacts.iter().enumerate() {
            if !finite(&c.position) || !finite(&c.normal) {
                return Err(invalid(format!("contact {f} is not finite")));
            }
            if let Some((mu, m)) = c.cone {
                let sides = MIN_CONE_SIDES..=MAX_CONE_SIDES;
                if !(mu.is_finite() && mu > 0.0 && sides.contains(&m)) {
                    return Err(invalid(format!(
                        "contact {f}: friction cone mu = {mu}, m = {m} is not valid"
                    )));
                }
            }
        }
        if self
            .trajectories
            .iter()
            .any(|t| t.path.iter().any(|p| !finite(p)))
        {
            return Err(invalid("a trajectory has a non-finite position"));
        }
        if self.fingers.iter().flatten().any(|p| !finite(p)) {
            return Err(invalid("a hand finger has a non-finite joint position"));
        }
        Ok(())
    }
}

impl Convergence {
    /// Checks that the series have one entry per step, that every value is finite and that
    /// every local minimum is a step.
    pub fn validate(&self) -> Result<(), RenderError> {
        if self.po_minus_pq.len() != self.po.len() {
            return Err(invalid(format!(
                "{} values of ||PO|| - ||PQ|| for {} of ||PO||",
                self.po_minus_pq.len(),
                self.po.len()
            )));
        }
        if self.po.iter().any(|x| !x.is_finite())
            || self.po_minus_pq.iter().flatten().any(|x| !x.is_finite())
        {
            return Err(invalid("a convergence value is not finite"));
        }
        if self.epsilon.iter().any(|x| !x.is_finite()) {
            return Err(invalid("an epsilon of the improvement path is not finite"));
        }
        if let Some(&k) = self.local_minima.iter().find(|&&k| k >= self.po.len()) {
            return Err(invalid(format!(
                "local minimum at step {k} of a {}-step trace",
                self.po.len()
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cameras_are_orthonormal_right_handed() {
        for v in VIEWS {
            let (r, u, t) = camera(&v);
            for (a, b) in [(r, u), (u, t), (r, t)] {
                assert!(dot(a, b).abs() < 1e-12);
            }
            let cross = [
                r[1] * u[2] - r[2] * u[1],
                r[2] * u[0] - r[0] * u[2],
                r[0] * u[1] - r[1] * u[0],
            ];
            for k in 0..3 {
                assert!((cross[k] - t[k]).abs() < 1e-12, "{}", v.name);
            }
        }
        let (_, _, iso) = camera(&VIEWS[2]);
        let s = 1.0 / 3f64.sqrt();
        for (a, b) in iso.iter().zip([s, -s, s]) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn cone_rim_lies_outside_at_the_friction_angle() {
        let c = Contact {
            position: [1.0, 0.0, 0.0],
            normal: [1.0, 0.0, 0.0],
            cone: Some((0.5, 8)),
        };
        let g = glyph(&c, 2.0);
        assert_eq!(g.rim.len(), 8);
        for q in &g.rim {
            let d = [q[0] - 1.0, q[1], q[2]];
            assert!((norm(d) - 2.0).abs() < 1e-12);
            // Outside (along +n) at the angle atan(mu) from the normal.
            assert!(((d[0] / norm(d)).acos() - 0.5f64.atan()).abs() < 1e-12);
        }
        let arrow = glyph(&Contact { cone: None, ..c }, 2.0);
        assert_eq!(arrow.tail, Some([3.0, 0.0, 0.0]));
    }
}
