//! Uniform-by-area resampling of a mesh surface.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{GeometryError, GeometryErrorKind};
use crate::math::{self, Vec3};
use crate::mesh::Mesh;

/// The most points [`resample_surface`] draws (as many as a generator makes,
/// [`crate::generators::MAX_POINTS`]): about 2.4 GB of positions, normals and the kNN graph
/// at the 240 bytes per point the loader holds, so larger counts are refused before any
/// allocation instead of running out of memory.
pub const MAX_RESAMPLE: usize = crate::generators::MAX_POINTS;

/// Draws `count` points uniformly by area on the mesh surface (polygons fan-triangulated),
/// each with the unit normal of the triangle it lies on. Returns `(positions, normals)` in
/// the input's coordinates.
///
/// Sampling (deterministic for a given mesh, `count` and `seed`; `ChaCha8Rng`):
/// ```text
/// pick triangle t with probability area_t / total area (u ~ U[0, total), binary search
///     in the cumulative areas; zero-area triangles are never picked)
/// s = sqrt(r1), r1, r2 ~ U[0, 1)
/// p = (1 - s) a + s (1 - r2) b + s r2 c
/// ```
/// Normal orientation: each triangle's winding normal, multiplied by `winding_sign`
/// (`-1` for a closed mesh whose winding points inward, else `+1`). When the mesh carries
/// given per-vertex normals, a triangle's normal is instead turned to agree with the sum
/// of its vertices' given normals (where that sum is not perpendicular to it).
///
/// Errors: [`GeometryErrorKind::InvalidParameter`] for `count = 0`, a `count` above
/// [`MAX_RESAMPLE`], or a mesh without a face of non-zero area; the errors of
/// [`Mesh::validate`].
pub fn resample_surface(
    mesh: &Mesh,
    count: usize,
    seed: u64,
    winding_sign: f64,
) -> Result<(Vec<Vec3>, Vec<Vec3>), GeometryError> {
    if count > MAX_RESAMPLE {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "resample",
            message: format!(
                "{count} points is more than the most a resampling makes, {MAX_RESAMPLE}"
            ),
        }
        .into());
    }
    mesh.validate()?;
    if count == 0 {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "resample",
            message: "the number of points must be at least 1".into(),
        }
        .into());
    }
    let tris: Vec<[Vec3; 3]> = mesh
        .triangles()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .collect();
    let given_sums: Option<Vec<Vec3>> = mesh.normals.as_ref().map(|normals| {
        mesh.triangles()
            .map(|t| {
                t.iter().fold([0.0; 3], |acc, &i| {
                    let n = math::normalize(normals[i as usize]).unwrap_or([0.0; 3]);
                    math::add(acc, n)
                })
            })
            .collect()
    });
    let mut cumulative = Vec::with_capacity(tris.len());
    let mut normals = Vec::with_capacity(tris.len());
    let mut total = 0.0;
    let mut last_positive = 0;
    for (k, [a, b, c]) in tris.iter().enumerate() {
        let w = math::cross(math::sub(*b, *a), math::sub(*c, *a));
        let area = 0.5 * math::norm(w);
        let mut n = math::normalize(w).map(|n| math::scale(n, winding_sign.signum()));
        if let (Some(nn), Some(sums)) = (n, &given_sums) {
            if math::dot(nn, sums[k]) < 0.0 {
                n = Some(math::scale(nn, -1.0));
            }
        }
        if n.is_some() && area.is_finite() {
            total += area;
            last_positive = k;
        }
        cumulative.push(total);
        normals.push(n.unwrap_or([0.0; 3]));
    }
    if !(total > 0.0 && total.is_finite()) {
        return Err(GeometryErrorKind::InvalidParameter {
            name: "resample",
            message: "the mesh has no face of non-zero area to sample".into(),
        }
        .into());
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out_p = Vec::with_capacity(count);
    let mut out_n = Vec::with_capacity(count);
    for _ in 0..count {
        // u < total, except that rounding may give u = total: then the last face with
        // area is taken, which is where u = total lies.
        let u: f64 = rng.random::<f64>() * total;
        let t = cumulative.partition_point(|&c| c <= u).min(last_positive);
        let (r1, r2): (f64, f64) = (rng.random(), rng.random());
        let s = r1.sqrt();
        let [a, b, c] = tris[t];
        let p = math::add(
            math::add(math::scale(a, 1.0 - s), math::scale(b, s * (1.0 - r2))),
            math::scale(c, s * r2),
        );
        out_p.push(p);
        out_n.push(normals[t]);
    }
    Ok((out_p, out_n))
}
