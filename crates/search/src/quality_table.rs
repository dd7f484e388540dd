//! The object's wrenches in the quality convention, for the epsilon searches
//! ([`crate::polish`]) and the tree's quality floor.

use fcgrasp_geometry::PointSet;
use fcgrasp_math::vec3::{self, Vec3};
use fcgrasp_math::vec6::dot;
use fcgrasp_wrench::{cone_angles, cone_edges_at, tangent_frame, wrench_of, ContactModel, Wrench};

use crate::options::SearchError;

/// Every point's primitive wrenches in the quality convention, `per_point` each, and for
/// frictional contacts the point's frame, from which [`QualityTable::support_bound`]
/// bounds a support value without visiting every cone edge.
#[derive(Debug, Clone)]
pub struct QualityTable {
    per_point: usize,
    wrenches: Vec<Wrench>,
    /// Per point: `r / rho`, the inward normal `v`, and the tangents `t1`, `t2`.
    frames: Vec<[Vec3; 4]>,
    mu: f64,
}

/// Cone edges per contact from which [`QualityTable::support_bound`] bounds by the
/// circumscribed circular cone instead of visiting every edge.
pub const CIRCLE_BOUND_EDGES: usize = 8;

impl QualityTable {
    /// The table of `set` under `model` with torque scale `rho`.
    pub fn new(set: &PointSet, model: ContactModel, rho: f64) -> Result<Self, SearchError> {
        let per_point = model.wrenches_per_contact();
        let (mu, angles) = match model {
            ContactModel::Frictionless => (0.0, Vec::new()),
            ContactModel::Frictional { mu, cone_sides } => (mu, cone_angles(cone_sides)),
        };
        if !(rho > 0.0 && rho.is_finite()) {
            return Err(SearchError::InvalidGrasp {
                reason: format!(
                    "torque scale {rho}: {}",
                    fcgrasp_quality::QualityError::NotFinite
                ),
            });
        }
        let mut wrenches = Vec::with_capacity(set.len() * per_point);
        let mut frames = Vec::with_capacity(if per_point > CIRCLE_BOUND_EDGES {
            set.len()
        } else {
            0
        });
        for i in 0..set.len() {
            let bad = |e: String| SearchError::InvalidGrasp {
                reason: format!("point {i}: {e}"),
            };
            // `fcgrasp_quality::contact_wrenches`, with the cone's angles computed once (the
            // same wrenches bit for bit; a unit test compares them).
            let r = set.position(i);
            if !vec3::is_finite(r) {
                return Err(bad(fcgrasp_quality::QualityError::NotFinite.to_string()));
            }
            let n = vec3::normalize(set.normal(i)).ok_or_else(|| bad("zero normal".into()))?;
            let v = vec3::scale(n, -1.0);
            match model {
                ContactModel::Frictionless => wrenches.push(wrench_of(r, v, rho)),
                ContactModel::Frictional { .. } => {
                    wrenches.extend(cone_edges_at(v, mu, &angles).map(|f| wrench_of(r, f, rho)));
                }
            }
            if per_point > CIRCLE_BOUND_EDGES {
                let (t1, t2) = tangent_frame(v);
                frames.push([vec3::scale(r, 1.0 / rho), v, t1, t2]);
            }
        }
        Ok(QualityTable {
            per_point,
            wrenches,
            frames,
            mu,
        })
    }

    /// An upper bound on `max_j u.w_pj`, point `p`'s support value in direction `u`: the
    /// value itself for up to [`CIRCLE_BOUND_EDGES`] edges, else the support of the
    /// circular cone the edges are inscribed in. With `g = u_f + u_t x (r / rho)` (so that
    /// `u.w = f.g` for the wrench of force `f`), the edges `v + mu (c_j t1 + s_j t2)` give
    /// at most `v.g + mu sqrt((t1.g)^2 + (t2.g)^2)`; a relative slack of 1e-12 covers the
    /// rounding, so the bound never falls below the value.
    #[inline]
    pub fn support_bound(&self, p: usize, u: &Wrench) -> f64 {
        if self.frames.is_empty() {
            if self.per_point == 1 {
                return dot(&self.wrenches[p], u);
            }
            return support(self.point(p), u);
        }
        let [r, v, t1, t2] = &self.frames[p];
        let ut = [u[3], u[4], u[5]];
        let c = vec3::cross(ut, *r);
        let g = [u[0] + c[0], u[1] + c[1], u[2] + c[2]];
        let (a, b, t) = (vec3::dot(*v, g), vec3::dot(*t1, g), vec3::dot(*t2, g));
        let side = self.mu * (b * b + t * t).sqrt();
        let value = a + side;
        value + 1e-12 * (a.abs() + side + vec3::norm(g))
    }

    /// The wrenches of point `i`.
    #[inline]
    pub fn point(&self, i: usize) -> &[Wrench] {
        &self.wrenches[i * self.per_point..(i + 1) * self.per_point]
    }

    /// Wrenches per point.
    pub fn per_point(&self) -> usize {
        self.per_point
    }

    /// Points in the table.
    pub fn len(&self) -> usize {
        self.wrenches.len() / self.per_point.max(1)
    }

    /// True when the table has no points.
    pub fn is_empty(&self) -> bool {
        self.wrenches.is_empty()
    }
}

/// `max_j u.w_j` over `ws`.
#[inline]
pub(crate) fn support(ws: &[Wrench], u: &Wrench) -> f64 {
    ws.iter()
        .map(|w| dot(u, w))
        .fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use fcgrasp_geometry::Neighbors;
    use fcgrasp_quality::contact_wrenches;

    /// The table's wrenches are the quality convention's, bit for bit.
    #[test]
    fn the_table_holds_the_quality_conventions_wrenches() {
        let positions = vec![[0.1, 0.2, 0.3], [-1.0, 0.5, 2.0], [0.0, -3.0, 0.25]];
        let normals = vec![[0.0, 2.0, 0.0], [0.3, -0.4, 1.2], [-1.0, -1.0, 0.5]];
        let set = PointSet::new(positions, normals, Neighbors::empty(3).unwrap()).unwrap();
        for model in [
            ContactModel::Frictionless,
            ContactModel::frictional(0.5, 8).unwrap(),
            ContactModel::frictional(0.2, 20).unwrap(),
            ContactModel::frictional(1.0, 3).unwrap(),
        ] {
            let table = QualityTable::new(&set, model, 1.7).unwrap();
            for i in 0..3 {
                let want = contact_wrenches(set.position(i), set.normal(i), model, 1.7).unwrap();
                assert_eq!(table.point(i), &want[..], "{model:?} point {i}");
            }
        }
        assert!(QualityTable::new(&set, ContactModel::Frictionless, 0.0).is_err());
    }
}
