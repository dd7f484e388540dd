//! Gauss-Legendre quadrature for the centre-of-mass integrals of the generators.

/// The positive nodes of the 8-point Gauss-Legendre rule on `[-1, 1]` (Abramowitz and Stegun,
/// table 25.4); the rule is symmetric, so the negative nodes are their mirror images.
const NODES: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];

/// The weights belonging to [`NODES`].
const WEIGHTS: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_26,
];

/// `int_a^b f(x) dx` by the 8-point Gauss-Legendre rule on each of `pieces` equal
/// sub-intervals. Exact for polynomials of degree at most 15 on each piece.
pub(crate) fn integrate(a: f64, b: f64, pieces: usize, mut f: impl FnMut(f64) -> f64) -> f64 {
    let pieces = pieces.max(1);
    let h = (b - a) / pieces as f64;
    let mut total = 0.0;
    for p in 0..pieces {
        let mid = a + (p as f64 + 0.5) * h;
        let half = 0.5 * h;
        let mut s = 0.0;
        for (x, w) in NODES.iter().zip(WEIGHTS) {
            s += w * (f(mid - half * x) + f(mid + half * x));
        }
        total += s * half;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_degree_fifteen() {
        for k in 0..=15 {
            let got = integrate(0.0, 1.0, 1, |x| x.powi(k));
            let want = 1.0 / (k as f64 + 1.0);
            assert!((got - want).abs() < 1e-15, "x^{k}: {got} vs {want}");
        }
        let got = integrate(0.0, std::f64::consts::PI, 4, f64::sin);
        assert!((got - 2.0).abs() < 1e-14, "{got}");
    }
}
