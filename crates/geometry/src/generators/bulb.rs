//! `bulb` (thesis Examples 8-9).

use std::f64::consts::{FRAC_PI_2, PI};

use super::quadrature::integrate;
use super::{finish_poles, positive, start_poles, Generated, Phase};
use crate::error::{GeometryError, GeometryErrorKind};

/// Parameters of [`bulb`], in millimetres.
///
/// A solid of revolution about z. Its meridian curve `(rho(s), z(s))`, parametrised by arc
/// length `s` from the bottom pole to the top pole, is tangent-continuous and made of, in
/// the modelling frame (base bottom at `z = 0`):
///
/// ```text
///     1. the flat bottom:        z = 0, rho from 0 to base_radius - base_fillet
///     2. a convex quarter arc:   radius base_fillet, centre (base_radius - base_fillet, base_fillet)
///     3. the cylindrical base:   rho = base_radius, z from base_fillet to base_height
///     4. the concave neck arc:   radius neck_fillet, centre (base_radius + neck_fillet, base_height),
///                                tangent to the base and to the glass
///     5. the glass sphere arc:   radius glass_radius, centre (0, z_g), up to the top pole, where
///                                z_g = base_height + sqrt((glass_radius + neck_fillet)^2
///                                                         - (base_radius + neck_fillet)^2)
/// ```
///
/// Grid: `theta_i = 2 pi (i + phase) / columns`, `s_j = L (j + 1/2) / rows` (`L` the
/// curve's length); the end rows ring the poles ([`Caps::Poles`](super::Caps::Poles)).
/// Normals are exact: the meridian tangent `(t_rho, t_z)` turned outward,
/// `(t_z cos theta, t_z sin theta, -t_rho)`.
///
/// The defaults give an A60-like bulb: a 60 mm glass on an E27-like 27 mm base, 93.1 mm
/// tall.
#[derive(Debug, Clone, PartialEq)]
pub struct BulbParams {
    /// Points per ring. Even, at least 4. Default 48.
    pub columns: usize,
    /// Rings along the meridian. At least 2. Default 32.
    pub rows: usize,
    /// Radius of the cylindrical base. Default 13.5.
    pub base_radius: f64,
    /// Height of the cylindrical base (where the neck starts). Default 26.
    pub base_height: f64,
    /// Radius of the rounded bottom edge, less than `base_radius` and `base_height`.
    /// Default 2.
    pub base_fillet: f64,
    /// Radius of the concave neck between base and glass. Default 20.
    pub neck_fillet: f64,
    /// Radius of the glass sphere, greater than `base_radius`. Default 30.
    pub glass_radius: f64,
    /// The grid's phase round the axis. Default [`Phase::Seeded`].
    pub phase: Phase,
}

impl Default for BulbParams {
    fn default() -> Self {
        BulbParams {
            columns: 48,
            rows: 32,
            base_radius: 13.5,
            base_height: 26.0,
            base_fillet: 2.0,
            neck_fillet: 20.0,
            glass_radius: 30.0,
            phase: Phase::Seeded,
        }
    }
}

/// A piece of the meridian curve in the `(rho, z)` half-plane.
#[derive(Debug, Clone, Copy)]
enum Piece {
    /// From `a` to `b`.
    Line { a: [f64; 2], b: [f64; 2] },
    /// Centre `c`, radius `r`, from angle `start` turning by `sweep` (counter-clockwise > 0).
    Arc {
        c: [f64; 2],
        r: f64,
        start: f64,
        sweep: f64,
    },
}

impl Piece {
    fn length(&self) -> f64 {
        match *self {
            Piece::Line { a, b } => (b[0] - a[0]).hypot(b[1] - a[1]),
            Piece::Arc { r, sweep, .. } => r * sweep.abs(),
        }
    }

    /// The point and unit tangent at arc length `s` from the piece's start.
    fn at(&self, s: f64) -> ([f64; 2], [f64; 2]) {
        match *self {
            Piece::Line { a, b } => {
                let len = self.length();
                let t = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
                ([a[0] + s * t[0], a[1] + s * t[1]], t)
            }
            Piece::Arc { c, r, start, sweep } => {
                let sign = sweep.signum();
                let angle = start + sign * s / r;
                let (sa, ca) = angle.sin_cos();
                ([c[0] + r * ca, c[1] + r * sa], [-sign * sa, sign * ca])
            }
        }
    }
}

/// The validated meridian curve.
fn meridian(p: &BulbParams) -> Result<Vec<Piece>, GeometryError> {
    let rb = positive("base_radius", p.base_radius)?;
    let zb = positive("base_height", p.base_height)?;
    let f1 = positive("base_fillet", p.base_fillet)?;
    let f2 = positive("neck_fillet", p.neck_fillet)?;
    let rg = positive("glass_radius", p.glass_radius)?;
    if !(f1 < rb && f1 < zb) {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "base_fillet",
            message: format!("must be less than base_radius {rb} and base_height {zb}, got {f1}"),
        }
        .into());
    }
    if rg <= rb {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "glass_radius",
            message: format!("must be greater than base_radius {rb}, got {rg}"),
        }
        .into());
    }
    let zg = zb + ((rg + f2).powi(2) - (rb + f2).powi(2)).sqrt();
    // The neck arc ends where it touches the glass: on the line between the two centres.
    let neck_end = (zg - zb).atan2(-(rb + f2));
    let glass_start = (zb - zg).atan2(rb + f2);
    Ok(vec![
        Piece::Line {
            a: [0.0, 0.0],
            b: [rb - f1, 0.0],
        },
        Piece::Arc {
            c: [rb - f1, f1],
            r: f1,
            start: -FRAC_PI_2,
            sweep: FRAC_PI_2,
        },
        Piece::Line {
            a: [rb, f1],
            b: [rb, zb],
        },
        Piece::Arc {
            c: [rb + f2, zb],
            r: f2,
            start: PI,
            sweep: neck_end - PI,
        },
        Piece::Arc {
            c: [0.0, zg],
            r: rg,
            start: glass_start,
            sweep: FRAC_PI_2 - glass_start,
        },
    ])
}

/// The point and unit tangent at arc length `s` along the whole curve.
fn curve_at(pieces: &[Piece], mut s: f64) -> ([f64; 2], [f64; 2]) {
    let mut last = ([0.0, 0.0], [1.0, 0.0]);
    for piece in pieces {
        let len = piece.length();
        if s <= len {
            return piece.at(s);
        }
        s -= len;
        last = piece.at(len);
    }
    last
}

/// The light-bulb-shaped solid of thesis Examples 8 and 9: a sphere-like glass on a
/// narrower cylindrical base, `columns x rows` points (48 x 32 = 1536 by default), every
/// point with four neighbours. See [`BulbParams`].
///
/// Frame: the origin is the solid's centroid, z the bulb's axis pointing from the base to
/// the glass, units millimetres. With the defaults the centroid is 56.106 mm above the base
/// bottom, so the base bottom is at z = -56.106, the neck starts at z = -30.106, the glass
/// centre (its equator) is at z = 7.012 and the top at z = 37.012 (for other parameters,
/// subtract [`Generated::model_center_of_mass`] from the modelling-frame heights above): a
/// palm frame translated along -z from the object frame sits below the base, and fingers
/// reach up past the base to the glass. Being a surface of revolution, the bulb admits frictional form-closure grasps
/// only (Examples 8 and 9 use mu = 0.3).
pub fn bulb(params: &BulbParams, seed: u64) -> Result<Generated, GeometryError> {
    let pieces = meridian(params)?;
    let (columns, rows) = (params.columns, params.rows);
    let (phase, mut positions, mut normals) = start_poles(columns, rows, params.phase, seed)?;
    let total: f64 = pieces.iter().map(Piece::length).sum();
    for j in 0..rows {
        let ([rho, z], [tr, tz]) = curve_at(&pieces, total * (j as f64 + 0.5) / rows as f64);
        for i in 0..columns {
            let (st, ct) = (2.0 * PI * (i as f64 + phase) / columns as f64).sin_cos();
            positions.push([rho * ct, rho * st, z]);
            normals.push([tz * ct, tz * st, -tr]);
        }
    }
    // V = int pi rho^2 dz and M_z = int pi rho^2 z dz along the meridian (the pi cancels).
    let (mut volume, mut moment) = (0.0, 0.0);
    for piece in &pieces {
        volume += integrate(0.0, piece.length(), 4, |s| {
            let ([rho, _], [_, tz]) = piece.at(s);
            rho * rho * tz
        });
        moment += integrate(0.0, piece.length(), 4, |s| {
            let ([rho, z], [_, tz]) = piece.at(s);
            rho * rho * z * tz
        });
    }
    finish_poles(
        positions,
        normals,
        columns,
        rows,
        [0.0, 0.0, moment / volume],
    )
}
