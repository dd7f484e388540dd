//! The monotone cubic spline of the `revolved` radius profile.

use crate::error::{GeometryError, GeometryErrorKind};

/// A monotone piecewise-cubic Hermite interpolant (Fritsch and Carlson 1980, with the
/// Fritsch-Butland harmonic-mean slopes and the three-point end slopes that SciPy's
/// `PchipInterpolator` uses).
///
/// Between two knots the spline is monotone, so its extrema lie exactly at knots: a profile
/// whose knot values decrease from `v_a` to `v_b` has a non-increasing spline on `[v_a, v_b]`
/// (and strictly decreasing inside it unless two knots are equal). It is C1, not C2.
#[derive(Debug, Clone)]
pub(crate) struct MonotoneCubic {
    x: Vec<f64>,
    y: Vec<f64>,
    d: Vec<f64>,
}

impl MonotoneCubic {
    /// The interpolant through `knots` (`[x, y]` pairs, `x` strictly increasing, all finite,
    /// at least two). `name` is the parameter named in errors.
    pub(crate) fn new(knots: &[[f64; 2]], name: &'static str) -> Result<Self, GeometryError> {
        let bad = |message: String| GeometryErrorKind::InvalidParameter { name, message };
        if knots.len() < 2 {
            return Err(bad(format!("needs at least 2 knots, got {}", knots.len())).into());
        }
        if let Some(k) = knots
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(bad(format!("knot {k} is not finite")).into());
        }
        for (k, pair) in knots.windows(2).enumerate() {
            if let [a, b] = pair {
                if a[0] >= b[0] {
                    return Err(bad(format!(
                        "knot positions must increase strictly, but knot {} is at {} and knot {} at {}",
                        k,
                        a[0],
                        k + 1,
                        b[0]
                    ))
                    .into());
                }
            }
        }
        let x: Vec<f64> = knots.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = knots.iter().map(|p| p[1]).collect();
        let n = x.len();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
        let mut d = vec![0.0; n];
        if n == 2 {
            d[0] = delta[0];
            d[1] = delta[0];
        } else {
            for k in 1..n - 1 {
                let (d0, d1) = (delta[k - 1], delta[k]);
                if d0 * d1 > 0.0 {
                    let w1 = 2.0 * h[k] + h[k - 1];
                    let w2 = h[k] + 2.0 * h[k - 1];
                    d[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
                }
            }
            d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
            d[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
        }
        Ok(MonotoneCubic { x, y, d })
    }

    /// The value and the derivative at `t`, clamped to the knot range.
    pub(crate) fn eval(&self, t: f64) -> (f64, f64) {
        let n = self.x.len();
        let lo = self.x[0];
        let hi = self.x[n - 1];
        let t = t.clamp(lo, hi);
        // The interval [x_k, x_{k+1}] holding t.
        let k = self.x.partition_point(|&xk| xk <= t).clamp(1, n - 1) - 1;
        let h = self.x[k + 1] - self.x[k];
        let s = (t - self.x[k]) / h;
        let (y0, y1, m0, m1) = (self.y[k], self.y[k + 1], self.d[k] * h, self.d[k + 1] * h);
        let s2 = s * s;
        let s3 = s2 * s;
        let value = (2.0 * s3 - 3.0 * s2 + 1.0) * y0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * y1
            + (s3 - s2) * m1;
        let slope = ((6.0 * s2 - 6.0 * s) * y0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * y1
            + (3.0 * s2 - 2.0 * s) * m1)
            / h;
        (value, slope)
    }

    /// The knot positions.
    pub(crate) fn knots(&self) -> &[f64] {
        &self.x
    }
}

/// The three-point end slope, limited so that the end interval stays monotone.
fn end_slope(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if d.signum() != m0.signum() || m0 == 0.0 {
        0.0
    } else if m0.signum() != m1.signum() && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_stays_monotone_between_knots() {
        let knots = [[0.0, 0.0], [0.2, 1.0], [0.5, 0.3], [0.7, 0.25], [1.0, 0.0]];
        let s = MonotoneCubic::new(&knots, "profile").unwrap();
        for k in knots {
            let (v, _) = s.eval(k[0]);
            assert!((v - k[1]).abs() < 1e-15);
        }
        // Strictly decreasing on (0.2, 0.7): values decrease there.
        let mut prev = f64::INFINITY;
        for i in 1..100 {
            let t = 0.2 + 0.5 * i as f64 / 100.0;
            let (v, dv) = s.eval(t);
            assert!(v < prev && dv < 0.0, "t = {t}: {v} {dv}");
            prev = v;
        }
        // The derivative matches a central difference.
        let (_, dv) = s.eval(0.33);
        let fd = (s.eval(0.33 + 1e-6).0 - s.eval(0.33 - 1e-6).0) / 2e-6;
        assert!((dv - fd).abs() < 1e-6);
    }

    #[test]
    fn rejects_bad_knots() {
        assert!(MonotoneCubic::new(&[[0.0, 1.0]], "p").is_err());
        assert!(MonotoneCubic::new(&[[0.0, 1.0], [0.0, 2.0]], "p").is_err());
        assert!(MonotoneCubic::new(&[[0.0, 1.0], [f64::NAN, 2.0]], "p").is_err());
        assert!(MonotoneCubic::new(&[[0.0, f64::INFINITY], [1.0, 2.0]], "p").is_err());
    }
}
