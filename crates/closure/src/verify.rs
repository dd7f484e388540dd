//! [`verify`]: checks a [`Verdict`] against its wrenches without any LP.

use crate::linalg::{dot, norm};
use crate::prepare::prepare;
use crate::{Certificate, ClosureError, Tolerances, Verdict, Wrench};

/// Why a [`Verdict`] does not check out against its wrenches.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VerifyError {
    /// The wrenches themselves are unusable (empty or non-finite).
    #[error("bad wrenches: {0}")]
    BadInput(String),
    /// The verdict's rank differs from the recomputed one.
    #[error("the verdict says rank {claimed}, the wrenches have rank {computed}")]
    Rank {
        /// The verdict's rank.
        claimed: usize,
        /// The recomputed rank.
        computed: usize,
    },
    /// `form_closure` does not match the kind of certificate, or claims form-closure with
    /// rank below 6.
    #[error("form_closure = {form_closure} does not match its certificate or rank")]
    Inconsistent {
        /// The verdict's flag.
        form_closure: bool,
    },
    /// `alpha` has the wrong length.
    #[error("alpha has {got} entries for {expected} wrenches")]
    AlphaLength {
        /// The number of wrenches.
        expected: usize,
        /// The length of `alpha`.
        got: usize,
    },
    /// Some `alpha_i` is not strictly positive.
    #[error("alpha[{index}] = {value} is not > 0")]
    AlphaNotPositive {
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// `sum_i alpha_i` is not 1.
    #[error("sum of alpha is {sum}, not 1")]
    AlphaNotNormalised {
        /// The sum.
        sum: f64,
    },
    /// `||W alpha||` exceeds the certificate tolerance, or differs from the reported one.
    #[error("residual ||W alpha|| = {residual} exceeds {limit}")]
    Residual {
        /// The (recomputed or offending) residual, caller's units.
        residual: f64,
        /// The allowed residual.
        limit: f64,
    },
    /// The separating direction is not a unit vector.
    #[error("the separating direction has norm {norm}")]
    NotUnit {
        /// Its norm.
        norm: f64,
    },
    /// A wrench lies too far on the positive side of the separating hyperplane, or the
    /// reported `max_dot` is wrong.
    #[error("e.w = {dot} exceeds {limit} (wrench {index:?})")]
    Separation {
        /// The wrench (`None` for the reported `max_dot`).
        index: Option<usize>,
        /// `e.w_i`, caller's units.
        dot: f64,
        /// The allowed value.
        limit: f64,
    },
    /// `separating_hyperplane` differs from the not-form-closure certificate's direction.
    #[error("separating_hyperplane is not the certificate's direction")]
    SeparatingHyperplane,
    /// `po` is not `||P||`.
    #[error("po = {reported}, but ||P|| = {computed}")]
    Po {
        /// The verdict's value.
        reported: f64,
        /// The recomputed value.
        computed: f64,
    },
    /// The facet is infeasible for some wrench (see [`verify`]).
    #[error("facet violated by wrench {index}: (w - P).e = {value}")]
    FacetInfeasible {
        /// The wrench.
        index: usize,
        /// `(w_i - P).e`.
        value: f64,
    },
    /// `pq` is not `po / z` for the facet's `z = -P.e`, or the facet's `z` contradicts the
    /// verdict.
    #[error("pq = {reported:?} does not match the facet (z = {z})")]
    Pq {
        /// The verdict's `pq`.
        reported: Option<f64>,
        /// `z = -P.e` of the facet.
        z: f64,
    },
}

/// Checks `verdict` against `wrenches`, recomputing everything from the wrenches and never
/// calling an LP:
///
/// - the rank (the same pivoted factorisation as the tester), and `po = ||P||`;
/// - form-closure: rank 6, `alpha_i > 0`, `|sum_i alpha_i - 1| <= certificate`,
///   `||W alpha|| <= certificate ||W||_F` and the reported residual;
/// - not form-closure: `||e|| = 1`, `e.w_i <= separation ||W||_F` for every `i`, the reported
///   `max_dot`, and `separating_hyperplane = e`;
/// - the facet `e` (when present): `(w_i - P).e <= 1 + active max(1, ||w_i - P|| ||e||)`
///   for every `i` (feasible up to the rounding of the dot product), and with `z = -P.e`,
///   `pq = po / z`, and `z < 1 - boundary` when form-closure.
pub fn verify(
    wrenches: &[Wrench],
    verdict: &Verdict,
    tolerances: &Tolerances,
) -> Result<(), VerifyError> {
    let prep = prepare(wrenches, tolerances).map_err(|e| match e {
        ClosureError::Empty | ClosureError::NonFinite { .. } => {
            VerifyError::BadInput(e.to_string())
        }
        other => VerifyError::BadInput(other.to_string()),
    })?;
    let s = prep.s;
    let frob = prep.frob / s;
    if verdict.rank != prep.rank() {
        return Err(VerifyError::Rank {
            claimed: verdict.rank,
            computed: prep.rank(),
        });
    }
    let po = norm(&prep.p) / s;
    if !((verdict.po - po).abs() <= tolerances.recompute * po) {
        return Err(VerifyError::Po {
            reported: verdict.po,
            computed: po,
        });
    }
    let scaled = |w: &Wrench| w.map(|x| x * s);
    match &verdict.certificate {
        Certificate::FormClosure { alpha, residual } => {
            if !verdict.form_closure || prep.rank() < 6 {
                return Err(VerifyError::Inconsistent {
                    form_closure: verdict.form_closure,
                });
            }
            if alpha.len() != wrenches.len() {
                return Err(VerifyError::AlphaLength {
                    expected: wrenches.len(),
                    got: alpha.len(),
                });
            }
            if let Some((index, &value)) = alpha.iter().enumerate().find(|(_, &a)| !(a > 0.0)) {
                return Err(VerifyError::AlphaNotPositive { index, value });
            }
            let sum: f64 = alpha.iter().sum();
            if !((sum - 1.0).abs() <= tolerances.certificate) {
                return Err(VerifyError::AlphaNotNormalised { sum });
            }
            let mut r = [0.0; 6];
            for (w, &a) in wrenches.iter().zip(alpha) {
                let w = scaled(w);
                for j in 0..6 {
                    r[j] += a * w[j];
                }
            }
            let computed = norm(&r) / s;
            let limit = tolerances.certificate * frob;
            if !(computed <= limit) {
                return Err(VerifyError::Residual {
                    residual: computed,
                    limit,
                });
            }
            if !((residual - computed).abs() <= limit) {
                return Err(VerifyError::Residual {
                    residual: *residual,
                    limit: computed + limit,
                });
            }
        }
        Certificate::NotFormClosure { direction, max_dot } => {
            if verdict.form_closure {
                return Err(VerifyError::Inconsistent { form_closure: true });
            }
            let n = norm(direction);
            if !((n - 1.0).abs() <= tolerances.recompute) {
                return Err(VerifyError::NotUnit { norm: n });
            }
            let limit = tolerances.separation * frob;
            let mut computed = f64::NEG_INFINITY;
            for (index, w) in wrenches.iter().enumerate() {
                let d = dot(direction, &scaled(w)) / s;
                if !(d <= limit) {
                    return Err(VerifyError::Separation {
                        index: Some(index),
                        dot: d,
                        limit,
                    });
                }
                computed = computed.max(d);
            }
            if !((max_dot - computed).abs() <= tolerances.certificate * frob) {
                return Err(VerifyError::Separation {
                    index: None,
                    dot: *max_dot,
                    limit: computed,
                });
            }
            let diff: Wrench =
                std::array::from_fn(|j| verdict.separating_hyperplane[j] - direction[j]);
            if !(norm(&diff) <= tolerances.recompute) {
                return Err(VerifyError::SeparatingHyperplane);
            }
        }
    }
    let n = norm(&verdict.separating_hyperplane);
    if !((n - 1.0).abs() <= tolerances.recompute) {
        return Err(VerifyError::NotUnit { norm: n });
    }
    if let Some(e) = &verdict.facet {
        // In scaled units the facet is e / s.
        let e = e.map(|x| x / s);
        let e_norm = norm(&e);
        for (index, w) in wrenches.iter().enumerate() {
            let w = scaled(w);
            let r: Wrench = std::array::from_fn(|j| w[j] - prep.p[j]);
            let value = dot(&r, &e);
            if !(value <= 1.0 + tolerances.active * (norm(&r) * e_norm).max(1.0)) {
                return Err(VerifyError::FacetInfeasible { index, value });
            }
        }
        let z = -dot(&prep.p, &e);
        let pq_ok = match verdict.pq {
            Some(pq) if z > 0.0 => (pq - po / z).abs() <= tolerances.recompute * pq,
            _ => false,
        };
        // Form-closure needs z < 1 - boundary; the converse need not hold (a backend's z
        // just below the threshold without a certificate gives "not form-closure").
        let side_ok = !verdict.form_closure || z < 1.0 - tolerances.boundary;
        if !pq_ok || !side_ok {
            return Err(VerifyError::Pq {
                reported: verdict.pq,
                z,
            });
        }
    }
    Ok(())
}
