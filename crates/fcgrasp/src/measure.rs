//! Grasp quality for `check` and `plan`: the contacts' primitive wrenches in the quality
//! convention (`fcgrasp_quality::contact_wrenches`: cone edges of normal component 1, not
//! normalised) from the object's points, with the table's torque scale.

use fcgrasp_geometry::PointSet;
use fcgrasp_quality::{contact_wrenches, quality, Quality};
use fcgrasp_wrench::{ContactModel, Wrench};
use serde::Serialize;

use crate::Error;

/// A grasp's quality as `check` and `plan` print it: the four values, and the settings
/// that change them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QualityReport {
    /// The Ferrari-Canny L1 epsilon: the radius of the largest ball about the origin in the
    /// convex hull of every primitive wrench (0 when not form-closure).
    pub epsilon_l1: f64,
    /// The L-infinity epsilon: the same for the Minkowski sum over contacts of each
    /// contact's wrenches' hull with the origin.
    pub epsilon_linf: f64,
    /// The grasp matrix's smallest (sixth) singular value.
    pub min_singular_value: f64,
    /// Its isotropy index, smallest over largest singular value.
    pub isotropy: f64,
    /// The torque scale rho of the wrenches `(f, (r x f) / rho)`.
    pub torque_scale: f64,
    /// The friction coefficient (absent when frictionless).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// The cone edges per contact (absent when frictionless).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cone_sides: Option<usize>,
}

impl QualityReport {
    /// The report of `q`, measured with `model` and torque scale `rho`.
    pub fn new(q: &Quality, model: ContactModel, rho: f64) -> Self {
        let (friction, cone_sides) = match model {
            ContactModel::Frictionless => (None, None),
            ContactModel::Frictional { mu, cone_sides } => (Some(mu), Some(cone_sides)),
        };
        QualityReport {
            epsilon_l1: q.epsilon_l1.value,
            epsilon_linf: q.epsilon_linf.value,
            min_singular_value: q.spectrum.min_singular_value,
            isotropy: q.spectrum.isotropy,
            torque_scale: rho,
            friction,
            cone_sides,
        }
    }
}

/// The primitive wrenches of each contact of `grasp` on `set` (indices must be in range).
pub fn grasp_wrenches(
    set: &PointSet,
    grasp: &[usize],
    model: ContactModel,
    rho: f64,
) -> Result<Vec<Vec<Wrench>>, Error> {
    grasp
        .iter()
        .map(|&i| {
            Ok(contact_wrenches(
                set.position(i),
                set.normal(i),
                model,
                rho,
            )?)
        })
        .collect()
}

/// Every quality of `grasp` on `set`, with certificates.
pub fn grasp_quality(
    set: &PointSet,
    grasp: &[usize],
    model: ContactModel,
    rho: f64,
) -> Result<Quality, Error> {
    Ok(quality(&grasp_wrenches(set, grasp, model, rho)?)?)
}
