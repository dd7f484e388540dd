//! 6-vector arithmetic in wrench space: `w = (f, tau / rho)`, force first.
//!
//! Sums run left to right over the coordinates (`a_0 b_0 + a_1 b_1 + ..`), except
//! [`squared_norm_paired`], whose two-chain order the local search relies on.

/// A wrench, or any vector of wrench space.
pub type Vec6 = [f64; 6];

/// `a . b`, summed left to right.
#[inline]
pub fn dot(a: &Vec6, b: &Vec6) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// `||a||`.
#[inline]
pub fn norm(a: &Vec6) -> f64 {
    dot(a, a).sqrt()
}

/// `||v||^2` summed as `((v0^2 + v2^2) + v4^2) + ((v1^2 + v3^2) + v5^2)`: two independent
/// chains (a 2-wide vector sum), in one fixed order everywhere, so that a local-search
/// candidate's index and the index of the grasp it becomes are bit-identical.
#[inline]
pub fn squared_norm_paired(v: &Vec6) -> f64 {
    let even = (v[0] * v[0] + v[2] * v[2]) + v[4] * v[4];
    let odd = (v[1] * v[1] + v[3] * v[3]) + v[5] * v[5];
    even + odd
}

/// `acc += w`.
#[inline]
pub fn add_into(acc: &mut Vec6, w: &Vec6) {
    for i in 0..6 {
        acc[i] += w[i];
    }
}

/// `acc -= w`.
#[inline]
pub fn sub_into(acc: &mut Vec6, w: &Vec6) {
    for i in 0..6 {
        acc[i] -= w[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_sums_left_to_right_and_the_paired_norm_in_two_chains() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(dot(&a, &a), 91.0);
        assert_eq!(squared_norm_paired(&a), 91.0);
        assert_eq!(norm(&[3.0, 4.0, 0.0, 0.0, 0.0, 0.0]), 5.0);
        // `dot` is the left-to-right fold.
        let v = [1e-16, 1.0, 1e-16, 1e-16, 1e-16, 1e-16];
        let left: f64 = v.iter().map(|x| x * x).fold(0.0, |s, x| s + x);
        assert_eq!(dot(&v, &v), left);
        let mut acc = a;
        add_into(&mut acc, &a);
        sub_into(&mut acc, &[1.0; 6]);
        assert_eq!(acc, [1.0, 3.0, 5.0, 7.0, 9.0, 11.0]);
    }
}
