//! Seeded random point clouds for property tests: points in the cube `[-1, 1]^3` whose
//! outward normals lie in a cone about +z.
//!
//! An aperture below 90 degrees makes form-closure impossible (no contact pushes the object
//! up), one of 180 degrees allows every direction, so a sweep of apertures gives instances
//! on both sides of the question (the tree's exhaustive-baseline tests use it).

use rand::Rng;

use crate::math::Vec3;

/// `n` points uniform in the cube `[-1, 1]^3`, each with a unit normal uniform (in `z` and
/// azimuth) within `aperture_deg` degrees of +z; per point, its position is drawn first,
/// then `z`, then the azimuth. No graph: callers pick one.
pub fn cone_cloud<R: Rng>(n: usize, aperture_deg: f64, rng: &mut R) -> (Vec<Vec3>, Vec<Vec3>) {
    let cos_max = aperture_deg.to_radians().cos();
    let mut positions = Vec::with_capacity(n);
    let mut normals = Vec::with_capacity(n);
    for _ in 0..n {
        positions.push([
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ]);
        let z: f64 = rng.random_range(cos_max..1.0);
        let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let s = (1.0 - z * z).max(0.0).sqrt();
        normals.push([s * phi.cos(), s * phi.sin(), z]);
    }
    (positions, normals)
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn normals_stay_in_their_cone_and_points_in_the_cube() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for aperture in [30.0, 90.0, 180.0] {
            let (p, n) = super::cone_cloud(200, aperture, &mut rng);
            assert_eq!((p.len(), n.len()), (200, 200));
            let cos_max = f64::cos(f64::to_radians(aperture));
            for (x, v) in p.iter().zip(&n) {
                assert!(x.iter().all(|c| c.abs() <= 1.0));
                let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                assert!((len - 1.0).abs() < 1e-12);
                assert!(v[2] >= cos_max - 1e-12);
            }
        }
    }
}
