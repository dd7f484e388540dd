//! [`WrenchTable`]: every point's primitive wrenches, with the per-point sums, balls and
//! extreme wrenches the searches read.

#[cfg(feature = "point-set")]
use fcgrasp_geometry::PointSet;
use fcgrasp_math::vec3::{self as math, Vec3};

use crate::{
    check_conditioning, cone_angles, cone_edges_at, wrench_of, ContactModel, TorqueScale, Wrench,
    WrenchError,
};

/// See [`WrenchTable::extremes`].
pub(crate) fn extremes(wrenches: &[Wrench]) -> [usize; 12] {
    let mut best = [0usize; 12];
    let Some(first) = wrenches.first() else {
        return best;
    };
    let mut value: [f64; 12] = std::array::from_fn(|k| first[k / 2]);
    for (i, w) in wrenches.iter().enumerate().skip(1) {
        for a in 0..6 {
            if w[a] > value[2 * a] {
                value[2 * a] = w[a];
                best[2 * a] = i;
            }
            if w[a] < value[2 * a + 1] {
                value[2 * a + 1] = w[a];
                best[2 * a + 1] = i;
            }
        }
    }
    best
}

/// Every point's primitive wrenches, computed once per object and contact model.
///
/// Layout: the `m` wrenches of point `i` are `wrenches[i m .. (i + 1) m]`, contiguous; the
/// per-point sums `sum_j w_ij` sit in a second array so the search can update the centroid
/// `P` of a grasp incrementally when one finger moves.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchTable {
    model: ContactModel,
    rho: f64,
    per_point: usize,
    wrenches: Vec<Wrench>,
    sums: Vec<Wrench>,
    radii: Vec<f64>,
    extremes: [usize; 12],
}

impl WrenchTable {
    /// Computes the table for `set` under `model` and torque scale `scale`.
    #[cfg(feature = "point-set")]
    pub fn new(
        set: &PointSet,
        model: ContactModel,
        scale: TorqueScale,
    ) -> Result<Self, WrenchError> {
        model.validate()?;
        let rho = scale.resolve(set)?;
        Self::build(set.positions(), set.normals(), model, rho)
    }

    /// Computes the table for contacts at `positions` (object frame, about the centre of
    /// mass) with outward `normals` (normalised here; a zero or non-finite one is refused),
    /// under `model` and torque scale `scale`. From the positions and normals of a point
    /// set it is the same table as [`new`](Self::new)'s.
    pub fn from_contacts(
        positions: &[Vec3],
        normals: &[Vec3],
        model: ContactModel,
        scale: TorqueScale,
    ) -> Result<Self, WrenchError> {
        model.validate()?;
        if positions.len() != normals.len() {
            return Err(WrenchError::LengthMismatch {
                positions: positions.len(),
                normals: normals.len(),
            });
        }
        if let Some(index) = positions.iter().position(|&p| !math::is_finite(p)) {
            return Err(WrenchError::BadContact {
                index,
                what: "position",
                value: positions[index],
            });
        }
        let unit = normals
            .iter()
            .enumerate()
            .map(|(index, &n)| {
                math::normalize(n).ok_or(WrenchError::BadContact {
                    index,
                    what: "normal",
                    value: n,
                })
            })
            .collect::<Result<Vec<Vec3>, _>>()?;
        let rho = scale.resolve_for(positions)?;
        Self::build(positions, &unit, model, rho)
    }

    /// The table from checked positions, unit normals and a valid model.
    fn build(
        positions: &[Vec3],
        normals: &[Vec3],
        model: ContactModel,
        rho: f64,
    ) -> Result<Self, WrenchError> {
        check_conditioning(positions, rho)?;
        let m = model.wrenches_per_contact();
        let total = positions
            .len()
            .checked_mul(m)
            .filter(|&t| t <= (1usize << 34));
        let total = total.ok_or(WrenchError::TooLarge {
            points: positions.len(),
            per_point: m,
        })?;
        let mut wrenches = Vec::with_capacity(total);
        let mut sums = Vec::with_capacity(positions.len());
        let mut radii = Vec::with_capacity(positions.len());
        let angles = match model {
            ContactModel::Frictionless => Vec::new(),
            ContactModel::Frictional { cone_sides, .. } => cone_angles(cone_sides),
        };
        for (&r, &n) in positions.iter().zip(normals) {
            let v = math::scale(n, -1.0);
            let start = wrenches.len();
            match model {
                ContactModel::Frictionless => wrenches.push(wrench_of(r, v, rho)),
                ContactModel::Frictional { mu, .. } => {
                    for s in cone_edges_at(v, mu, &angles) {
                        let u = wrench_of(r, s, rho);
                        let len = u.iter().map(|x| x * x).sum::<f64>().sqrt();
                        // |u| >= |s| >= 1 because s = v + (a vector orthogonal to v).
                        wrenches.push(u.map(|x| x / len));
                    }
                }
            }
            let mut sum = [0.0; 6];
            for w in &wrenches[start..] {
                for k in 0..6 {
                    sum[k] += w[k];
                }
            }
            let mean = sum.map(|x| x / m as f64);
            let radius = wrenches[start..].iter().fold(0.0f64, |r, w| {
                let d2: f64 = (0..6).map(|k| (w[k] - mean[k]) * (w[k] - mean[k])).sum();
                r.max(d2.sqrt())
            });
            sums.push(sum);
            radii.push(radius);
        }
        let extremes = extremes(&wrenches);
        Ok(WrenchTable {
            model,
            rho,
            per_point: m,
            wrenches,
            sums,
            radii,
            extremes,
        })
    }

    /// Per coordinate axis `a` of the wrench frame, the indices into [`all`](Self::all) of a
    /// wrench with the largest and of one with the smallest `w[a]` (the first on ties):
    /// `[max_0, min_0, max_1, min_1, .., max_5, min_5]`. All zero for an empty table.
    ///
    /// They seed the portfolio's union test (`fcgrasp-tree`): when these 12 wrenches
    /// positively span R^6 so does the whole table, which one closure test of at most 12
    /// wrenches shows without a pass over the points.
    pub fn extremes(&self) -> &[usize; 12] {
        &self.extremes
    }

    /// The contact model the table was built for.
    pub fn model(&self) -> ContactModel {
        self.model
    }

    /// The torque scale `rho` used.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// Wrenches per point (1 frictionless, `m` frictional).
    #[inline]
    pub fn per_point(&self) -> usize {
        self.per_point
    }

    /// The number of points.
    #[inline]
    pub fn len(&self) -> usize {
        self.sums.len()
    }

    /// True when the table has no points.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.sums.is_empty()
    }

    /// The primitive wrenches of point `i`.
    #[inline]
    pub fn point(&self, i: usize) -> &[Wrench] {
        &self.wrenches[i * self.per_point..(i + 1) * self.per_point]
    }

    /// `sum_j w_ij` over the primitive wrenches of point `i`.
    #[inline]
    pub fn sum(&self, i: usize) -> &Wrench {
        &self.sums[i]
    }

    /// The radius of the ball about point `i`'s mean wrench `sum(i) / per_point()` that
    /// holds all its primitive wrenches: `max_j ||w_ij - sum(i) / m||` (0 frictionless).
    ///
    /// For a unit direction `u` the support of the point's wrenches is then at most
    /// `(sum(i) / m) . u + radius(i)`, one dot product instead of `m`: the local search
    /// bounds a candidate grasp's `||PQ||` by it (`fcgrasp-search`, module `bound`). The
    /// value is rounded like any other, so such bounds need a relative slack of a few ulps.
    #[inline]
    pub fn radius(&self, i: usize) -> f64 {
        self.radii[i]
    }

    /// All primitive wrenches, point by point.
    pub fn all(&self) -> &[Wrench] {
        &self.wrenches
    }

    /// Appends the primitive wrenches of the points of `grasp` to `out` (cleared first).
    pub fn gather(&self, grasp: &[usize], out: &mut Vec<Wrench>) {
        out.clear();
        for &i in grasp {
            out.extend_from_slice(self.point(i));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_wrench_lies_in_its_points_ball_and_one_on_its_boundary() {
        let positions = [[0.3, -0.2, 1.0], [0.0, 0.5, -1.0]];
        let normals = [[0.0, 0.2, 1.0], [0.1, 0.0, -1.0]];
        for model in [
            ContactModel::Frictionless,
            ContactModel::frictional(0.4, 7).unwrap(),
        ] {
            let t =
                WrenchTable::from_contacts(&positions, &normals, model, TorqueScale::Auto).unwrap();
            for i in 0..t.len() {
                let mean = t.sum(i).map(|x| x / t.per_point() as f64);
                let far = t
                    .point(i)
                    .iter()
                    .map(|w| (0..6).map(|k| (w[k] - mean[k]).powi(2)).sum::<f64>().sqrt())
                    .fold(0.0f64, f64::max);
                assert_eq!(far, t.radius(i));
                if model == ContactModel::Frictionless {
                    assert_eq!(t.radius(i), 0.0);
                } else {
                    assert!(t.radius(i) > 0.1, "{}", t.radius(i));
                }
            }
        }
    }
}
