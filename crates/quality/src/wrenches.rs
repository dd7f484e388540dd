//! The primitive wrenches of a grasp in the quality convention, which differs from the
//! closure test's table: cone edges are **not** normalised.

use fcgrasp_math::vec3::{self, Vec3};
use fcgrasp_wrench::{cone_edges, wrench_of, ContactModel, Wrench};

use crate::QualityError;

/// The primitive wrenches of one contact at `position` (object frame, origin at the centre
/// of mass) with outward normal `outward` (normalised here), in the quality convention:
///
/// ```text
///     v = -outward / ||outward||                         the inward unit normal
///     frictionless:  f = v                                one wrench
///     frictional:    f_j = v + mu (cos(2 pi j/m) t1 + sin(2 pi j/m) t2),  j = 0 .. m-1
///     w = (f, (r x f) / rho)
/// ```
///
/// with `(t1, t2)` the tangent frame of [`fcgrasp_wrench::tangent_frame`]. Each edge has
/// normal component exactly 1 and length `sqrt(1 + mu^2)`: the unit normal force and the
/// friction it can carry, the convention of Ferrari and Canny's and Dex-Net's metrics.
pub fn contact_wrenches(
    position: Vec3,
    outward: Vec3,
    model: ContactModel,
    rho: f64,
) -> Result<Vec<Wrench>, QualityError> {
    if !(rho > 0.0 && rho.is_finite() && vec3::is_finite(position)) {
        return Err(QualityError::NotFinite);
    }
    let n = vec3::normalize(outward).ok_or(QualityError::NotFinite)?;
    let v = vec3::scale(n, -1.0);
    Ok(match model {
        ContactModel::Frictionless => vec![wrench_of(position, v, rho)],
        ContactModel::Frictional { mu, cone_sides } => cone_edges(v, mu, cone_sides)
            .map(|f| wrench_of(position, f, rho))
            .collect(),
    })
}
