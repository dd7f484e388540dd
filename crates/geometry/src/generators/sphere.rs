//! `sphere` (thesis Example 7).

use std::f64::consts::PI;

use super::{finish_poles, positive, start_poles, Generated, Phase};
use crate::error::GeometryError;

/// Parameters of [`sphere`]: a latitude-longitude grid.
///
/// ```text
///     p(theta, phi) = radius (sin phi cos theta, sin phi sin theta, -cos phi)
///     theta_i = 2 pi (i + phase) / columns,   phi_j = pi (j + 1/2) / rows
/// ```
/// Row 0 rings the south pole (`-z`), the last row the north pole. Normals are `p / radius`.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereParams {
    /// Points per latitude ring. Even, at least 4. Default 40.
    pub columns: usize,
    /// Latitude rings. At least 2. Default 20.
    pub rows: usize,
    /// The radius. Default 1.
    pub radius: f64,
    /// The grid's phase in longitude. Default [`Phase::Seeded`].
    pub phase: Phase,
}

impl Default for SphereParams {
    fn default() -> Self {
        SphereParams {
            columns: 40,
            rows: 20,
            radius: 1.0,
            phase: Phase::Seeded,
        }
    }
}

/// The sphere of thesis Example 7: `columns x rows` points (40 x 20 = 800 by default) on a
/// latitude-longitude grid, every point with four neighbours (the end rings link across the
/// poles). The origin is the centre, which is the centroid. See [`SphereParams`].
pub fn sphere(params: &SphereParams, seed: u64) -> Result<Generated, GeometryError> {
    let radius = positive("radius", params.radius)?;
    let (columns, rows) = (params.columns, params.rows);
    let (phase, mut positions, mut normals) = start_poles(columns, rows, params.phase, seed)?;
    for j in 0..rows {
        let (sp, cp) = (PI * (j as f64 + 0.5) / rows as f64).sin_cos();
        for i in 0..columns {
            let (st, ct) = (2.0 * PI * (i as f64 + phase) / columns as f64).sin_cos();
            let n = [sp * ct, sp * st, -cp];
            positions.push(n.map(|x| radius * x));
            normals.push(n);
        }
    }
    finish_poles(positions, normals, columns, rows, [0.0; 3])
}
