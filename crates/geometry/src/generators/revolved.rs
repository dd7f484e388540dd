//! `revolved` (thesis Examples 1-2, Figs 2.2 and 5.1) and its `patch` (Example 2, Fig. 5.5).

use std::f64::consts::PI;

use super::quadrature::integrate;
use super::spline::MonotoneCubic;
use super::{finish_poles, positive, start_poles, Caps, Generated, Layout, Phase};
use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::{self, Vec3};

/// Parameters of [`revolved`].
///
/// The surface, in the modelling frame (the axis of revolution is the z axis):
///
/// ```text
///     A(theta) = 1 + sum_k a_k cos(k theta + phi_k)        k = 1, 2, ...   (harmonics)
///     R(v)     = the monotone cubic spline through `profile`, v in [0, 1]
///     Z(v)     = -(height / 2) cos(pi v)
///     p(theta, v) = ( A(theta) R(v) cos theta,  A(theta) R(v) sin theta,  Z(v) )
/// ```
///
/// `R(0) = R(1) = 0` and `Z'(0) = Z'(1) = 0`, so both ends close smoothly on the z axis
/// (the surface is a closed, smooth solid). Because `A` varies with the angle, the object
/// has no rotational symmetry: on a true surface of revolution every normal meets the axis
/// and no frictionless grasp resists a torque about it.
///
/// Grid: `theta_i = 2 pi (i + phase) / columns`, `v_j = (j + 1/2) / rows`; the end rows ring
/// the poles ([`Caps::Poles`]). Normals are `p_theta x p_v` from the exact derivatives
/// (the spline's own derivative), normalised.
#[derive(Debug, Clone, PartialEq)]
pub struct RevolvedParams {
    /// Points per ring (u direction, round the axis). Even, at least 4. Default 90.
    pub columns: usize,
    /// Rings (v direction, along the axis). At least 2. Default 57.
    pub rows: usize,
    /// The height of the solid along z. Default 2.
    pub height: f64,
    /// Radius-profile knots `[v, R]`: `v` strictly increasing from 0 to 1, `R = 0` at both
    /// ends and `> 0` between them. Default: `[0, 0], [0.10, 0.50], [0.28, 0.62],
    /// [0.60, 0.32], [0.84, 0.20], [0.94, 0.30], [1, 0]` (a bottom, a belly, a narrowing
    /// neck, a lip and a lid).
    pub profile: Vec<[f64; 2]>,
    /// Angular harmonics `[a_k, phi_k]` for `k = 1, 2, ...`, with `sum |a_k| < 1` so that
    /// `A > 0`. Default `[0.10, 0], [0.12, 0.7], [0.06, 2.1]`.
    pub harmonics: Vec<[f64; 2]>,
    /// The grid's phase in u. Default [`Phase::Seeded`].
    pub phase: Phase,
}

impl Default for RevolvedParams {
    fn default() -> Self {
        RevolvedParams {
            columns: 90,
            rows: 57,
            height: 2.0,
            profile: vec![
                [0.0, 0.0],
                [0.10, 0.50],
                [0.28, 0.62],
                [0.60, 0.32],
                [0.84, 0.20],
                [0.94, 0.30],
                [1.0, 0.0],
            ],
            harmonics: vec![[0.10, 0.0], [0.12, 0.7], [0.06, 2.1]],
            phase: Phase::Seeded,
        }
    }
}

/// The validated surface of a [`RevolvedParams`].
struct Surface {
    profile: MonotoneCubic,
    harmonics: Vec<[f64; 2]>,
    half_height: f64,
}

impl Surface {
    fn new(params: &RevolvedParams) -> Result<Self, GeometryError> {
        let half_height = positive("height", params.height)? / 2.0;
        let profile = MonotoneCubic::new(&params.profile, "profile")?;
        let bad = |message: String| GeometryErrorKind::InvalidParameter {
            name: "profile",
            message,
        };
        let knots = &params.profile;
        let (first, last) = match (knots.first(), knots.last()) {
            (Some(f), Some(l)) if knots.len() >= 3 => (*f, *l),
            _ => {
                return Err(bad(format!(
                    "needs at least 3 knots (two ends and a radius), got {}",
                    knots.len()
                ))
                .into())
            }
        };
        if first != [0.0, 0.0] || last != [1.0, 0.0] {
            return Err(bad(format!(
                "must start at [0, 0] and end at [1, 0], got {first:?} and {last:?}"
            ))
            .into());
        }
        if let Some(k) = (1..knots.len() - 1).find(|&k| knots[k][1] <= 0.0) {
            return Err(bad(format!("the radius of knot {k} must be > 0")).into());
        }
        let mut total = 0.0;
        for (k, h) in params.harmonics.iter().enumerate() {
            if !(h[0].is_finite() && h[1].is_finite()) {
                return Err(GeometryErrorKind::InvalidParameter {
                    name: "harmonics",
                    message: format!("harmonic {} is not finite", k + 1),
                }
                .into());
            }
            total += h[0].abs();
        }
        if total >= 1.0 {
            return Err(GeometryErrorKind::InvalidParameter {
                name: "harmonics",
                message: format!("the amplitudes must sum to < 1 in absolute value, got {total}"),
            }
            .into());
        }
        Ok(Surface {
            profile,
            harmonics: params.harmonics.clone(),
            half_height,
        })
    }

    /// `(A(theta), A'(theta))`.
    fn angular(&self, theta: f64) -> (f64, f64) {
        let mut a = 1.0;
        let mut da = 0.0;
        for (k, h) in self.harmonics.iter().enumerate() {
            let k = (k + 1) as f64;
            let (s, c) = (k * theta + h[1]).sin_cos();
            a += h[0] * c;
            da -= h[0] * k * s;
        }
        (a, da)
    }

    /// `(Z(v), Z'(v))`.
    fn axial(&self, v: f64) -> (f64, f64) {
        let (s, c) = (PI * v).sin_cos();
        (-self.half_height * c, self.half_height * PI * s)
    }

    /// The point and the outward (not normalised) normal at `(theta, v)`, modelling frame.
    fn point(&self, theta: f64, v: f64) -> (Vec3, Vec3) {
        let (a, da) = self.angular(theta);
        let (r, dr) = self.profile.eval(v);
        let (z, dz) = self.axial(v);
        let (s, c) = theta.sin_cos();
        let p = [a * r * c, a * r * s, z];
        // p_theta = R q with q below; R > 0 inside (0, 1), so q x p_v has the same direction.
        let q = [da * c - a * s, da * s + a * c, 0.0];
        let pv = [a * dr * c, a * dr * s, dz];
        (p, math::cross(q, pv))
    }

    /// The solid's centroid in the modelling frame:
    ///
    /// ```text
    ///     V   = 1/2 int A^2 dtheta  int R^2 Z' dv
    ///     M_x = 1/3 int A^3 cos(theta) dtheta  int R^3 Z' dv     (M_y with sin)
    ///     M_z = 1/2 int A^2 dtheta  int R^2 Z Z' dv
    /// ```
    /// theta integrals by the trapezoid rule (exact for these trigonometric polynomials),
    /// v integrals by Gauss-Legendre on each spline interval.
    fn centroid(&self) -> Vec3 {
        let n = 64 + 16 * self.harmonics.len();
        let (mut ia2, mut ia3c, mut ia3s) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let theta = 2.0 * PI * i as f64 / n as f64;
            let (a, _) = self.angular(theta);
            ia2 += a * a;
            ia3c += a * a * a * theta.cos();
            ia3s += a * a * a * theta.sin();
        }
        let w = 2.0 * PI / n as f64;
        let (ia2, ia3c, ia3s) = (ia2 * w, ia3c * w, ia3s * w);
        let (mut j2, mut j3, mut j2z) = (0.0, 0.0, 0.0);
        for pair in self.profile.knots().windows(2) {
            if let [a, b] = pair {
                j2 += integrate(*a, *b, 4, |v| {
                    let r = self.profile.eval(v).0;
                    r * r * self.axial(v).1
                });
                j3 += integrate(*a, *b, 4, |v| {
                    let r = self.profile.eval(v).0;
                    r * r * r * self.axial(v).1
                });
                j2z += integrate(*a, *b, 4, |v| {
                    let r = self.profile.eval(v).0;
                    let (z, dz) = self.axial(v);
                    r * r * z * dz
                });
            }
        }
        let volume = 0.5 * ia2 * j2;
        [
            ia3c * j3 / 3.0 / volume,
            ia3s * j3 / 3.0 / volume,
            0.5 * ia2 * j2z / volume,
        ]
    }
}

/// The curved object of thesis Examples 1 and 2 (Figs 2.2 and 5.1): a spline radius profile
/// revolved about z with a radius that also varies with the angle; `columns x rows` points
/// (5130 by default), every point with four neighbours. See [`RevolvedParams`].
///
/// Frame: the origin is the solid's centroid; z is the axis of revolution.
pub fn revolved(params: &RevolvedParams, seed: u64) -> Result<Generated, GeometryError> {
    let surface = Surface::new(params)?;
    let (columns, rows) = (params.columns, params.rows);
    let (phase, mut positions, mut normals) = start_poles(columns, rows, params.phase, seed)?;
    for j in 0..rows {
        let v = (j as f64 + 0.5) / rows as f64;
        for i in 0..columns {
            let theta = 2.0 * PI * (i as f64 + phase) / columns as f64;
            let (p, n) = surface.point(theta, v);
            positions.push(p);
            normals.push(n);
        }
    }
    finish_poles(positions, normals, columns, rows, surface.centroid())
}

/// The smallest normal z-component [`patch`] accepts on its points.
///
/// Every point of a patch faces upward (`n_z >= PATCH_MIN_UPWARD_NORMAL`), so every
/// frictionless contact force `-n` pushes down: the wrench direction `e = (0, 0, 1, 0, 0, 0)`
/// has `e . w <= -PATCH_MIN_UPWARD_NORMAL < 0` for every primitive wrench `w`, all wrenches
/// lie strictly on one side of a hyperplane through the origin, and no grasp on the patch
/// is form-closure.
pub const PATCH_MIN_UPWARD_NORMAL: f64 = 0.05;

/// Parameters of [`patch`]: a rectangle of the [`revolved`] grid.
#[derive(Debug, Clone, PartialEq)]
pub struct PatchParams {
    /// The object the patch is cut from. Default: [`RevolvedParams::default`].
    pub object: RevolvedParams,
    /// The first grid column (u). Default 0.
    pub first_column: usize,
    /// Columns in the patch, at least 2 and fewer than the object's (they wrap past the
    /// last column). Default 41.
    pub columns: usize,
    /// The first grid row (v). Default 19.
    pub first_row: usize,
    /// Rows in the patch, at least 2. Default 26.
    pub rows: usize,
}

impl Default for PatchParams {
    fn default() -> Self {
        PatchParams {
            object: RevolvedParams::default(),
            first_column: 0,
            columns: 41,
            first_row: 19,
            rows: 26,
        }
    }
}

/// The gridded region of thesis Example 2 (Fig. 5.5) that admits no form-closure grasp:
/// `columns x rows` points (41 x 26 = 1066 by default) of the [`revolved`] grid on the
/// object's narrowing shoulder, where every normal faces upward (see
/// [`PATCH_MIN_UPWARD_NORMAL`]). Positions are in the *whole object's* frame (origin at the
/// centroid of the whole solid, as for [`revolved`] with the same parameters and seed).
///
/// Patch point `(c, r)` is grid point `(first_column + c mod object columns, first_row + r)`
/// and has index `r * columns + c`. Border points have two or three neighbours.
///
/// An error names the parameter when the region leaves the grid or has a point with
/// `n_z < PATCH_MIN_UPWARD_NORMAL` (then it could hold a form-closure grasp).
pub fn patch(params: &PatchParams, seed: u64) -> Result<Generated, GeometryError> {
    let object = &params.object;
    let (pc, pr) = (params.columns, params.rows);
    if !(2..object.columns).contains(&pc) {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "columns",
            message: format!(
                "must be at least 2 and less than the object's {} columns, got {pc}",
                object.columns
            ),
        }
        .into());
    }
    let row_end = params.first_row.checked_add(pr);
    if pr < 2 || row_end.is_none_or(|end| end > object.rows) {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "rows",
            message: format!(
                "rows {}..{}+{pr} must be at least 2 and within the object's {} rows",
                params.first_row, params.first_row, object.rows
            ),
        }
        .into());
    }
    if params.first_column >= object.columns {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "first_column",
            message: format!(
                "must be less than the object's {} columns, got {}",
                object.columns, params.first_column
            ),
        }
        .into());
    }
    let whole = revolved(object, seed)?;
    let mut keep = Vec::with_capacity(pc * pr);
    for r in 0..pr {
        for c in 0..pc {
            let column = (params.first_column + c) % object.columns;
            keep.push(whole.layout.index(column, params.first_row + r));
        }
    }
    let set = whole.set.subset(&keep)?;
    if let Some(k) = (0..set.len()).find(|&k| set.normal(k)[2] < PATCH_MIN_UPWARD_NORMAL) {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "first_row",
            message: format!(
                "patch point {k} (column {}, row {}) has normal z-component {:.4} < {PATCH_MIN_UPWARD_NORMAL}: \
                 the region must face upward so that it admits no form-closure grasp",
                k % pc,
                k / pc,
                set.normal(k)[2]
            ),
        }
        .into());
    }
    let at = |c: usize, r: usize| (r * pc + c) as u32;
    let mut faces = Vec::with_capacity((pc - 1) * (pr - 1));
    for r in 0..pr - 1 {
        for c in 0..pc - 1 {
            faces.push(vec![at(c, r), at(c + 1, r), at(c + 1, r + 1), at(c, r + 1)]);
        }
    }
    Ok(Generated {
        set,
        faces,
        layout: Layout {
            columns: pc,
            rows: pr,
            wrap: false,
            caps: Caps::Open,
        },
        model_center_of_mass: whole.model_center_of_mass,
    })
}
