//! Cheap necessary conditions for form-closure, to skip the closure test on grasps that
//! plainly fail. [`rejects`] picks the one that fits the grasp's size.
//!
//! Wrenches `w_1 .. w_k` are form-closure only if they positively span R^6: every direction
//! `d` has some `d.w_i > 0`. A direction with `d.w_i <= 0` for every `i` therefore proves
//! the grasp is not form-closure. [`separated_by_axes`] tries 13 such directions, the 12
//! signed coordinate axes of the wrench frame and minus the wrenches' mean, in one pass
//! over the wrenches, with no tolerance (exact comparisons against zero).
//!
//! A grasp it rejects is not form-closure in exact arithmetic, and the closure test (which
//! asks the origin to lie inside the wrenches' hull by a margin) rejects it too; a grasp it
//! passes says nothing. Over 2000 random grasps on each of 20 YCB objects (every fourth; a
//! throwaway probe at 5acfc02, not kept), it rejected 64 % of the grasps of 3 contacts with
//! 20-sided cones (mu 0.2), at about a ninth of the LP's cost, but only 15 % of the
//! 7-contact frictionless grasps, whose test (the 7-wrench fast path)
//! costs only about five times as much. Those [`rejects`] screens by the fast path's own
//! factorisation instead, without the Gram matrix and rank the closure test computes first.

use fcgrasp_wrench::Wrench;

/// True when one of the 13 screening directions (module docs) has no wrench strictly on
/// its positive side, which proves the wrenches are not form-closure. False for an empty
/// slice as well (nothing is proved). Meant for finite wrenches (the closure test refuses
/// others, whatever the screen says).
pub fn separated_by_axes(wrenches: &[Wrench]) -> bool {
    if wrenches.is_empty() {
        return false;
    }
    let mut sum = [0.0; 6];
    let mut hi = [f64::NEG_INFINITY; 6];
    let mut lo = [f64::INFINITY; 6];
    for w in wrenches {
        for a in 0..6 {
            sum[a] += w[a];
            hi[a] = hi[a].max(w[a]);
            lo[a] = lo[a].min(w[a]);
        }
    }
    if (0..6).any(|a| !(hi[a] > 0.0) || !(lo[a] < 0.0)) {
        return true;
    }
    // d = -mean (its positive multiple -sum; no direction when the mean is the origin):
    // some w must have -sum.w > 0. Rounding cannot turn a form-closure grasp's positive
    // side negative: the closure test asks for a relative margin far above it.
    sum != [0.0; 6]
        && !wrenches
            .iter()
            .any(|w| (0..6).map(|a| sum[a] * w[a]).sum::<f64>() < 0.0)
}

/// True when the wrenches are plainly not form-closure: for exactly 7 wrenches, when the
/// origin lies outside their simplex by the closure test's own 7-wrench factorisation (its
/// barycentric coordinates have one below -1e-9; a singular factorisation proves nothing);
/// otherwise [`separated_by_axes`]. A rejected grasp is not form-closure by the closure test
/// either (its 7-wrench fast path decides on the same coordinates, and asks the smallest to
/// be positive); false says nothing.
pub fn rejects(wrenches: &[Wrench]) -> bool {
    if wrenches.len() == 7 {
        crate::tester::seven_outside(wrenches)
    } else {
        separated_by_axes(wrenches)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: [Wrench; 6] = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    ];

    #[test]
    fn the_signed_basis_passes_and_any_missing_sign_is_rejected() {
        let mut ws: Vec<Wrench> = E.to_vec();
        ws.extend(E.iter().map(|e| e.map(|x| -x)));
        assert!(!separated_by_axes(&ws));
        for i in 0..12 {
            let mut fewer = ws.clone();
            fewer.remove(i);
            assert!(separated_by_axes(&fewer), "without wrench {i}");
        }
    }

    #[test]
    fn the_mean_direction_rejects_what_the_axes_miss() {
        // e_1 .. e_6 and -(1, .., 1) positively span R^6 (a minimal positive basis).
        let mut ws: Vec<Wrench> = E.to_vec();
        ws.push([-1.0; 6]);
        assert!(!separated_by_axes(&ws));
        // w_i = 0.1 (1, .., 1) + e_i - 0.2 e_(i+1): every axis has both signs, but every
        // w_i has 1.w_i = 1.4 > 0, so -mean = -(1.4 / 6) (1, .., 1) separates them.
        let tilted: Vec<Wrench> = (0..6)
            .map(|i| {
                let mut w = [0.1; 6];
                w[i] += 1.0;
                w[(i + 1) % 6] -= 0.2;
                w
            })
            .collect();
        assert!(
            (0..6).all(|a| tilted.iter().any(|w| w[a] < 0.0) && tilted.iter().any(|w| w[a] > 0.0))
        );
        assert!(separated_by_axes(&tilted));
    }

    #[test]
    fn nothing_is_proved_for_no_wrenches() {
        assert!(!separated_by_axes(&[]));
        assert!(!rejects(&[]));
    }

    #[test]
    fn seven_wrenches_are_screened_by_their_simplex() {
        // e_1 .. e_6 and -(1, .., 1): the origin is inside the simplex (lambda = 1/7 each).
        let mut ws: Vec<Wrench> = E.to_vec();
        ws.push([-1.0; 6]);
        assert!(!rejects(&ws));
        // With +(1, .., 1) instead the origin is outside: e_1 .. e_6 all lie in x_1 + .. +
        // x_6 > 0, a half-space the mean direction also finds.
        ws[6] = [1.0; 6];
        assert!(rejects(&ws));
        // The same 7 wrenches with -(1, .., 1) turned into (-1, .., -1, 1), mapped by the
        // invertible M = I - 0.3 (1 1^T), which keeps (not) positively spanning: the null
        // vector has mixed signs, yet every axis is two-signed and -mean has a wrench on its
        // positive side. Only the factorisation finds it.
        let mut outside: Vec<Wrench> = E.iter().map(|e| e.map(|x| x - 0.3)).collect();
        outside.push([0.2, 0.2, 0.2, 0.2, 0.2, 2.2]);
        assert!(!separated_by_axes(&outside));
        assert!(rejects(&outside));
        // Rank 5 (a repeated wrench): the factorisation is singular and proves nothing.
        let mut flat: Vec<Wrench> = E[..5].to_vec();
        flat.push([-1.0, -1.0, -1.0, -1.0, -1.0, 0.0]);
        flat.push(E[0]);
        assert!(!rejects(&flat));
    }
}
