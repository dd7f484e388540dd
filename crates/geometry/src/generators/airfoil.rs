//! `airfoil` (thesis Examples 3-6, Figs 2.1 and 5.9).

use std::f64::consts::PI;

use super::quadrature::integrate;
use super::{check_grid, finish, finite, positive, wrapped_grid_quads, Caps, Generated, Layout};
use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::{self, Vec3};

/// Step of the one-sided second-order differences that give the side normals, in radians
/// of the section parameter `beta` and in chords along the span. Their truncation error is
/// `O(step^2) ~ 1e-10`, the rounding error `O(1e-16 / step) ~ 1e-11`.
pub const NORMAL_DIFFERENCE_STEP: f64 = 1e-5;

/// Vertices of the polygon on which the section's area and centroid are computed (its
/// error is below 1e-7 of the chord).
const SECTION_POLYGON_VERTICES: usize = 8192;

/// Parameters of [`airfoil`]; lengths in root chords.
///
/// The section is a NACA 4-digit airfoil with the closed trailing edge (coefficient
/// `-0.1036`), in chord units, walked counter-clockwise by `beta` in `[0, 2 pi)` from the
/// trailing edge over the upper surface to the leading edge and back under the lower one,
/// with `w = 1 - beta / pi` uniform in `sqrt(x)` (dense at the round leading edge, and not
/// stationary at the sharp trailing edge, so the one-sided tangents there are well defined):
///
/// ```text
///     x   = w^2,  w = 1 - beta / pi   (upper surface for w >= 0)
///     y_t = 5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - 0.1036 x^4)
///     y_c = m / p^2 (2 p x - x^2)                   x < p
///         = m / (1 - p)^2 (1 - 2 p + 2 p x - x^2)   x >= p,        theta_c = atan(y_c')
///     upper (w >= 0): (x - y_t sin theta_c, y_c + y_t cos theta_c)
///     lower (w <  0): (x + y_t sin theta_c, y_c - y_t cos theta_c)
/// ```
///
/// The blade, in the modelling frame (z along the span, root cap at z = 0, tip cap at
/// z = span, the twist axis through the section point `(twist_axis, 0)` is the z axis):
///
/// ```text
///     c(z)   = root_chord (1 - (1 - taper) z / span)       linear taper
///     phi(z) = twist z / span                               linear twist
///     p(beta, z) = ( Rot_z(phi(z)) [c(z) (x - twist_axis), c(z) y],  z )
/// ```
///
/// Grid: `beta_i = 2 pi i / columns` (column 0 the trailing edge, column `columns / 2` the
/// leading edge), `z_j = span (j + 1/2) / rows`. Each flat cap carries a ridge of
/// `columns / 2 - 1` points on the section's camber line at the chord stations of columns
/// `1 .. columns / 2 - 1` ([`Caps::Ridges`]); ridge point `m` neighbours the upper and
/// lower end-row points at its station and ridge points `m +- 1`, and the two end ridge
/// points neighbour the trailing- and leading-edge end-row points. So every point has four
/// neighbours, and the faces (side quads, then for each cap `2 (columns / 2 - 2)` quads and
/// 4 triangles) form a closed, consistently oriented manifold mesh.
///
/// Normals: on the side, `p_beta x p_z` from one-sided second-order differences of the
/// exact parametrisation (the normalised sum of the normals from either side, which at the
/// sharp trailing edge is the bisector); on the caps, `-z` and `+z` exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct AirfoilParams {
    /// Points round each section. Even, at least 4. Default 36.
    pub columns: usize,
    /// Sections along the span. At least 2. Default 42.
    pub rows: usize,
    /// The span (blade length). Default 2.5.
    pub span: f64,
    /// The chord at the root. Default 1.
    pub root_chord: f64,
    /// Tip chord / root chord, `> 0`. Default 0.75.
    pub taper: f64,
    /// Twist from root to tip, radians. Default 35 degrees.
    pub twist: f64,
    /// Maximum camber `m`, in chords. Default 0.06.
    pub camber: f64,
    /// Chordwise position `p` of the maximum camber, in `(0, 1)`. Default 0.4.
    pub camber_position: f64,
    /// Maximum thickness `t`, in chords. Default 0.15.
    pub thickness: f64,
    /// Chordwise position of the twist axis. Default 0.25 (the quarter chord).
    pub twist_axis: f64,
}

impl Default for AirfoilParams {
    fn default() -> Self {
        AirfoilParams {
            columns: 36,
            rows: 42,
            span: 2.5,
            root_chord: 1.0,
            taper: 0.75,
            twist: 35f64.to_radians(),
            camber: 0.06,
            camber_position: 0.4,
            thickness: 0.15,
            twist_axis: 0.25,
        }
    }
}

/// The validated blade.
struct Blade {
    span: f64,
    root_chord: f64,
    taper: f64,
    twist: f64,
    m: f64,
    p: f64,
    t: f64,
    axis: f64,
}

impl Blade {
    fn new(params: &AirfoilParams) -> Result<Self, GeometryError> {
        let camber = finite("camber", params.camber)?;
        let p = finite("camber_position", params.camber_position)?;
        if !(p > 0.0 && p < 1.0) {
            return Err(GeometryErrorKind::InvalidParameter {
                name: "camber_position",
                message: format!("must be in (0, 1), got {p}"),
            }
            .into());
        }
        if camber.abs() >= 0.5 {
            return Err(GeometryErrorKind::InvalidParameter {
                name: "camber",
                message: format!("must be less than 0.5 chords in absolute value, got {camber}"),
            }
            .into());
        }
        let t = positive("thickness", params.thickness)?;
        if t >= 0.5 {
            return Err(GeometryErrorKind::InvalidParameter {
                name: "thickness",
                message: format!("must be less than 0.5 chords, got {t}"),
            }
            .into());
        }
        Ok(Blade {
            span: positive("span", params.span)?,
            root_chord: positive("root_chord", params.root_chord)?,
            taper: positive("taper", params.taper)?,
            twist: finite("twist", params.twist)?,
            m: camber,
            p,
            t,
            axis: finite("twist_axis", params.twist_axis)?,
        })
    }

    /// `(y_c, theta_c)` of the camber line at `x`.
    fn camber_line(&self, x: f64) -> (f64, f64) {
        let (m, p) = (self.m, self.p);
        let (yc, slope) = if x < p {
            (
                m / (p * p) * (2.0 * p * x - x * x),
                2.0 * m / (p * p) * (p - x),
            )
        } else {
            let q = (1.0 - p) * (1.0 - p);
            (
                m / q * (1.0 - 2.0 * p + 2.0 * p * x - x * x),
                2.0 * m / q * (p - x),
            )
        };
        (yc, slope.atan())
    }

    /// The section point at `beta` (any real), chord units.
    fn section(&self, beta: f64) -> [f64; 2] {
        let w = 1.0 - beta.rem_euclid(2.0 * PI) / PI;
        let x = w * w;
        let yt = 5.0
            * self.t
            * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x
                - 0.1036 * x * x * x * x);
        let (yc, theta) = self.camber_line(x);
        let (s, c) = theta.sin_cos();
        if w >= 0.0 {
            [x - yt * s, yc + yt * c]
        } else {
            [x + yt * s, yc - yt * c]
        }
    }

    /// Maps a section point (chord units) at span position `z` to the modelling frame.
    fn place(&self, q: [f64; 2], z: f64) -> Vec3 {
        let f = z / self.span;
        let chord = self.root_chord * (1.0 - (1.0 - self.taper) * f);
        let (s, c) = (self.twist * f).sin_cos();
        let (x, y) = (chord * (q[0] - self.axis), chord * q[1]);
        [c * x - s * y, s * x + c * y, z]
    }

    fn point(&self, beta: f64, z: f64) -> Vec3 {
        self.place(self.section(beta), z)
    }

    /// The outward unit side normal at `(beta, z)`; see [`AirfoilParams`].
    fn normal(&self, beta: f64, z: f64) -> Vec3 {
        let h = NORMAL_DIFFERENCE_STEP;
        let p0 = self.point(beta, z);
        let one_sided = |sign: f64| {
            let p1 = self.point(beta + sign * h, z);
            let p2 = self.point(beta + 2.0 * sign * h, z);
            // (-3 p0 + 4 p1 - p2) / (2 h) approximates sign * p_beta.
            math::scale(
                math::sub(math::scale(p1, 4.0), math::add(math::scale(p0, 3.0), p2)),
                sign / (2.0 * h),
            )
        };
        let pz = math::scale(
            math::sub(self.point(beta, z + h), self.point(beta, z - h)),
            0.5 / h,
        );
        let unit = |v: Vec3| math::normalize(v).unwrap_or([0.0; 3]);
        let right = unit(math::cross(one_sided(1.0), pz));
        let left = unit(math::cross(one_sided(-1.0), pz));
        math::add(right, left)
    }

    /// The solid's centroid in the modelling frame: the section's area `A_0` and centroid
    /// `g` (chord units, by the shoelace formula on a fine polygon) are scaled by `c(z)` and
    /// turned by `phi(z)`, then integrated over the span by Gauss-Legendre.
    fn centroid(&self) -> Vec3 {
        let n = SECTION_POLYGON_VERTICES;
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|k| self.section(2.0 * PI * k as f64 / n as f64))
            .collect();
        let (mut area2, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            let cross = a[0] * b[1] - b[0] * a[1];
            area2 += cross;
            gx += (a[0] + b[0]) * cross;
            gy += (a[1] + b[1]) * cross;
        }
        let g = [gx / (3.0 * area2), gy / (3.0 * area2)];
        let chord = |z: f64| self.root_chord * (1.0 - (1.0 - self.taper) * z / self.span);
        // With A(z) = c(z)^2 A_0 and centroid place(g, z), the factor A_0 cancels.
        let volume = integrate(0.0, self.span, 4, |z| chord(z).powi(2));
        let mut m = [0.0; 3];
        for (k, mk) in m.iter_mut().enumerate() {
            *mk = integrate(0.0, self.span, 4, |z| {
                chord(z).powi(2) * self.place(g, z)[k]
            });
        }
        m.map(|x| x / volume)
    }
}

/// The twisted, tapered turbine blade of thesis Examples 3 to 6 (Figs 2.1 and 5.9): a
/// cambered NACA 4-digit section swept along the span with linear twist and taper, closed by
/// flat caps at both ends. `columns x rows + 2 (columns / 2 - 1)` points (36 x 42 + 34 = 1546
/// by default), every point with four neighbours. See [`AirfoilParams`].
///
/// Frame: the origin is the solid's centroid; z runs along the span from root to tip. The
/// blade has no random element: `seed` is accepted for uniformity and ignored.
pub fn airfoil(params: &AirfoilParams, seed: u64) -> Result<Generated, GeometryError> {
    let _ = seed;
    let blade = Blade::new(params)?;
    let (columns, rows) = (params.columns, params.rows);
    let ridge = columns / 2 - 1;
    let len = check_grid(columns, rows, 2 * ridge)?;
    let mut positions = Vec::with_capacity(len);
    let mut normals = Vec::with_capacity(len);
    let beta = |i: usize| 2.0 * PI * i as f64 / columns as f64;
    for j in 0..rows {
        let z = blade.span * (j as f64 + 0.5) / rows as f64;
        for i in 0..columns {
            positions.push(blade.point(beta(i), z));
            normals.push(blade.normal(beta(i), z));
        }
    }
    for (z, nz) in [(0.0, -1.0), (blade.span, 1.0)] {
        for m in 1..=ridge {
            let w = 1.0 - beta(m) / PI;
            let x = w * w;
            positions.push(blade.place([x, blade.camber_line(x).0], z));
            normals.push([0.0, 0.0, nz]);
        }
    }
    let mut faces = wrapped_grid_quads(columns, rows);
    let root = ridge_cap(columns, 0, columns * rows);
    let tip = ridge_cap(columns, rows - 1, columns * rows + ridge);
    faces.extend(root);
    faces.extend(tip.into_iter().map(|mut f| {
        f.reverse();
        f
    }));
    let layout = Layout {
        columns,
        rows,
        wrap: true,
        caps: Caps::Ridges { points: ridge },
    };
    finish(positions, normals, faces, layout, blade.centroid())
}

/// The faces of a ridge cap on end row `row` with ridge points `base ..`, oriented for the
/// row-0 cap (reverse them for the last row). Ring point `i` of the row is `g(i)`, ridge
/// point `m` (1-based, at the chord station of columns `m` and `columns - m`) is `r(m)`.
fn ridge_cap(columns: usize, row: usize, base: usize) -> Vec<Vec<u32>> {
    let g = |i: usize| (row * columns + i % columns) as u32;
    let r = |m: usize| (base + m - 1) as u32;
    let k = columns / 2 - 1;
    let le = columns / 2;
    let mut faces = Vec::with_capacity(2 * k + 2);
    faces.push(vec![g(1), g(0), r(1)]);
    faces.push(vec![g(0), g(columns - 1), r(1)]);
    for m in 1..k {
        faces.push(vec![g(m + 1), g(m), r(m), r(m + 1)]);
        faces.push(vec![g(columns - m), g(columns - m - 1), r(m + 1), r(m)]);
    }
    faces.push(vec![g(le), g(k), r(k)]);
    faces.push(vec![g(columns - k), g(le), r(k)]);
    faces
}
