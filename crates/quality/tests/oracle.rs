//! The epsilons against an exact reference that shares no code with the search: every
//! 6-subset of the wrenches spans a hyperplane (by cofactors, not Householder or SVD); the
//! supporting ones are the hull's facet hyperplanes, and the L1 epsilon is the smallest
//! signed distance from the origin to one of them, clamped at 0. Cases: random wrenches,
//! near-degenerate and rank-deficient sets, frictionless and frictional grasps on curved
//! surfaces (m = 3 to 6 here; m up to 20 by the certificates, whose check is itself exact).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use fcgrasp_quality::{
    contact_wrenches, epsilon_l1, epsilon_linf, quality, spectrum, verify, verify_l1, verify_linf,
    verify_spectrum,
};
use fcgrasp_wrench::{ContactModel, Wrench};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The determinant of a 5 x 5 matrix by Gaussian elimination with partial pivoting.
fn det5(mut m: [[f64; 5]; 5]) -> f64 {
    let mut det = 1.0;
    for k in 0..5 {
        let p = (k..5)
            .max_by(|&a, &b| m[a][k].abs().total_cmp(&m[b][k].abs()))
            .unwrap_or(k);
        if m[p][k] == 0.0 {
            return 0.0;
        }
        if p != k {
            m.swap(p, k);
            det = -det;
        }
        det *= m[k][k];
        for i in k + 1..5 {
            let f = m[i][k] / m[k][k];
            for j in k..5 {
                m[i][j] -= f * m[k][j];
            }
        }
    }
    det
}

/// The hyperplane through 6 points by the generalised cross product of their 5 differences
/// (`a_j = (-1)^j det` of the differences without column `j`), unit normal, or `None` when
/// degenerate relative to `scale`.
fn cofactor_plane(p: [&Wrench; 6], scale: f64) -> Option<(Wrench, f64)> {
    let d: [[f64; 6]; 5] = std::array::from_fn(|i| std::array::from_fn(|j| p[i + 1][j] - p[0][j]));
    let mut a = [0.0; 6];
    for (col, slot) in a.iter_mut().enumerate() {
        let minor: [[f64; 5]; 5] =
            std::array::from_fn(|i| std::array::from_fn(|j| d[i][if j < col { j } else { j + 1 }]));
        let sign = if col % 2 == 0 { 1.0 } else { -1.0 };
        *slot = sign * det5(minor);
    }
    let len = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    if len.is_nan() || len <= 1e-10 * scale.powi(5) {
        return None;
    }
    let a = a.map(|x| x / len);
    let b = p
        .iter()
        .map(|q| a.iter().zip(q.iter()).map(|(x, y)| x * y).sum::<f64>())
        .sum::<f64>()
        / 6.0;
    Some((a, b))
}

/// The reference L1 epsilon: `max(0, min over supporting hyperplanes of the signed
/// distance)`, or 0 when no 6 points span a hyperplane (the set is flat).
fn brute_force_l1(ws: &[Wrench]) -> f64 {
    let k = ws.len();
    let scale = ws
        .iter()
        .map(|w| w.iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let tol = 1e-13 * scale;
    let mut best = f64::INFINITY;
    let mut idx = [0usize, 1, 2, 3, 4, 5];
    if k < 7 {
        return 0.0;
    }
    loop {
        if let Some((a, b)) = cofactor_plane(idx.map(|i| &ws[i]), scale) {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for w in ws {
                let d = a.iter().zip(w).map(|(x, y)| x * y).sum::<f64>() - b;
                lo = lo.min(d);
                hi = hi.max(d);
            }
            // Supporting with the set on the side `a.x <= b` (or flip).
            if hi <= tol {
                best = best.min(b);
            } else if lo >= -tol {
                best = best.min(-b);
            }
        }
        // Next 6-subset in lexicographic order.
        let mut i = 5;
        loop {
            if idx[i] < k - 6 + i {
                idx[i] += 1;
                for j in i + 1..6 {
                    idx[j] = idx[j - 1] + 1;
                }
                break;
            }
            if i == 0 {
                return if best.is_finite() { best.max(0.0) } else { 0.0 };
            }
            i -= 1;
        }
    }
}

/// Within 1e-9 relative, or 1e-13 of the set's radius for epsilons so small that the
/// reference's own rounding is larger.
fn close(ours: f64, reference: f64, scale: f64) -> bool {
    (ours - reference).abs() <= 1e-9 * reference.abs() + 1e-13 * scale
}

fn random_wrenches(rng: &mut ChaCha8Rng, k: usize, offset: f64) -> Vec<Wrench> {
    (0..k)
        .map(|_| {
            std::array::from_fn(|i| rng.random_range(-1.0..1.0) + if i == 0 { offset } else { 0.0 })
        })
        .collect()
}

fn check_l1(ws: &[Wrench], what: &str) -> f64 {
    let eps = epsilon_l1(ws).unwrap();
    verify_l1(ws, &eps).unwrap_or_else(|e| panic!("{what}: {e}"));
    let reference = brute_force_l1(ws);
    let scale = ws
        .iter()
        .map(|w| w.iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    assert!(
        close(eps.value, reference, scale),
        "{what}: ours {} (bounds {} .. {}), reference {reference}",
        eps.value,
        eps.lower,
        eps.upper
    );
    eps.value
}

#[test]
fn random_sets_agree_with_the_brute_force_hull() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (mut positive, mut zero) = (0, 0);
    for case in 0..150 {
        let k = 7 + case % 14;
        // Offsets push the origin toward and past the boundary.
        let offset = [0.0, 0.0, 0.1, 0.25, 0.5][case % 5];
        let ws = random_wrenches(&mut rng, k, offset);
        let v = check_l1(&ws, &format!("case {case} (k {k}, offset {offset})"));
        if v > 0.0 {
            positive += 1;
        } else {
            zero += 1;
        }
    }
    assert!(
        positive > 30 && zero > 30,
        "{positive} positive, {zero} zero"
    );
}

#[test]
fn near_degenerate_and_rank_deficient_sets() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for case in 0..60 {
        let k = 8 + case % 6;
        let noise = [0.0, 1e-12, 1e-9, 1e-6][case % 4];
        // A set in a 5-dimensional subspace (rank 5), lifted off it by `noise`.
        let ws: Vec<Wrench> = (0..k)
            .map(|_| {
                let mut w: Wrench = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                w[5] = noise * rng.random_range(-1.0..1.0);
                w
            })
            .collect();
        let v = check_l1(&ws, &format!("flat case {case} (noise {noise})"));
        assert!(
            v <= 2.0 * noise,
            "a nearly flat set has a tiny epsilon: {v}"
        );
        // Duplicated points and a rank-3 set.
        let mut dup = ws.clone();
        dup.extend_from_slice(&ws[..3]);
        check_l1(&dup, &format!("duplicated case {case}"));
        let low: Vec<Wrench> = ws
            .iter()
            .map(|w| [w[0], w[1], w[2], 0.0, 0.0, 0.0])
            .collect();
        assert_eq!(epsilon_l1(&low).unwrap().value, 0.0);
    }
}

/// Contacts on an ellipsoid (half-axes 50, 35, 25) with outward normals, torque scale 50.
fn ellipsoid_contacts(rng: &mut ChaCha8Rng, n: usize, model: ContactModel) -> Vec<Vec<Wrench>> {
    let half = [50.0, 35.0, 25.0];
    (0..n)
        .map(|_| {
            let d: [f64; 3] = loop {
                let d: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                let l = d.iter().map(|x| x * x).sum::<f64>().sqrt();
                if l > 0.1 && l <= 1.0 {
                    break d.map(|x| x / l);
                }
            };
            let p = [d[0] * half[0], d[1] * half[1], d[2] * half[2]];
            let n = [
                p[0] / (half[0] * half[0]),
                p[1] / (half[1] * half[1]),
                p[2] / (half[2] * half[2]),
            ];
            contact_wrenches(p, n, model, 50.0).unwrap()
        })
        .collect()
}

#[test]
fn grasps_on_an_ellipsoid_agree_and_verify() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut positive = 0;
    let cases: &[(usize, ContactModel)] = &[
        (7, ContactModel::Frictionless),
        (9, ContactModel::Frictionless),
        (12, ContactModel::Frictionless),
        (3, ContactModel::frictional(0.5, 3).unwrap()),
        (3, ContactModel::frictional(0.8, 4).unwrap()),
        (3, ContactModel::frictional(0.4, 6).unwrap()),
        (4, ContactModel::frictional(0.3, 4).unwrap()),
    ];
    for (i, &(n, model)) in cases.iter().enumerate() {
        for trial in 0..20 {
            let contacts = ellipsoid_contacts(&mut rng, n, model);
            let all: Vec<Wrench> = contacts.iter().flatten().copied().collect();
            let v = check_l1(&all, &format!("ellipsoid case {i} trial {trial}"));
            positive += usize::from(v > 0.0);
            let q = quality(&contacts).unwrap();
            verify(&contacts, &q).unwrap();
            // L-infinity is at least L1 (the L1 set lies in the sum) and at most n times it.
            let (l1, linf) = (q.epsilon_l1.value, q.epsilon_linf.value);
            assert!(linf >= l1 * (1.0 - 1e-9), "{linf} < {l1}");
            assert!(
                linf <= n as f64 * l1 * (1.0 + 1e-9) + 1e-12,
                "{linf} > {n} x {l1}"
            );
        }
    }
    assert!(positive > 20, "{positive} form-closure grasps");
}

/// The L-infinity epsilon is the L1 epsilon of the sum's explicit points (every choice of
/// the origin or one wrench per contact): the support oracle against the enumeration.
#[test]
fn linf_equals_l1_of_the_explicit_minkowski_sum() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (n, model) in [
        (3, ContactModel::frictional(0.6, 3).unwrap()),
        (3, ContactModel::frictional(0.5, 4).unwrap()),
        (7, ContactModel::Frictionless),
        (8, ContactModel::Frictionless),
    ] {
        for _ in 0..10 {
            let contacts = ellipsoid_contacts(&mut rng, n, model);
            let mut points: Vec<Wrench> = vec![[0.0; 6]];
            for ws in &contacts {
                let mut next = Vec::with_capacity(points.len() * (ws.len() + 1));
                for p in &points {
                    next.push(*p);
                    for w in ws {
                        next.push(std::array::from_fn(|i| p[i] + w[i]));
                    }
                }
                points = next;
            }
            let a = epsilon_linf(&contacts).unwrap();
            verify_linf(&contacts, &a).unwrap();
            let b = epsilon_l1(&points).unwrap();
            let scale: f64 = contacts
                .iter()
                .map(|ws| {
                    ws.iter()
                        .map(|w| w.iter().map(|x| x * x).sum::<f64>().sqrt())
                        .fold(0.0, f64::max)
                })
                .sum();
            assert!(close(a.value, b.value, scale), "{} vs {}", a.value, b.value);
        }
    }
}

/// Frictional grasps with m from 3 to 20: every value's certificate checks, and the
/// epsilons are positive exactly when the set's support function is positive in every
/// direction tried.
#[test]
fn frictional_grasps_with_up_to_20_cone_sides_verify() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for m in 3..=20 {
        for n in [3, 4] {
            let model = ContactModel::frictional(0.5, m).unwrap();
            let contacts = ellipsoid_contacts(&mut rng, n, model);
            let q = quality(&contacts).unwrap();
            verify(&contacts, &q).unwrap_or_else(|e| panic!("m {m} n {n}: {e}"));
            assert!(q.epsilon_l1.converged && q.epsilon_linf.converged);
            // No direction has a support value below the epsilon.
            let all: Vec<Wrench> = contacts.iter().flatten().copied().collect();
            for _ in 0..200 {
                let u: Wrench = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                let l = u.iter().map(|x| x * x).sum::<f64>().sqrt();
                let u = u.map(|x| x / l);
                let h = all
                    .iter()
                    .map(|w| w.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>())
                    .fold(f64::NEG_INFINITY, f64::max);
                if q.epsilon_l1.value > 0.0 {
                    assert!(
                        h >= q.epsilon_l1.value - 1e-12,
                        "m {m}: h {h} < {}",
                        q.epsilon_l1.value
                    );
                }
            }
        }
    }
}

#[test]
fn spectrum_matches_its_certificate_and_bounds() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for k in [1, 3, 6, 7, 20] {
        let ws = random_wrenches(&mut rng, k, 0.0);
        let s = spectrum(&ws).unwrap();
        verify_spectrum(&ws, &s).unwrap();
        if k < 6 {
            assert!(
                s.min_singular_value <= 1e-12,
                "k {k}: {}",
                s.min_singular_value
            );
        }
        assert!(s.isotropy >= 0.0 && s.isotropy <= 1.0);
    }
    // A tampered value is refused.
    let ws = random_wrenches(&mut rng, 10, 0.0);
    let mut s = spectrum(&ws).unwrap();
    s.min_singular_value *= 1.01;
    assert!(verify_spectrum(&ws, &s).is_err());
}

#[test]
fn tampered_epsilon_certificates_are_refused() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let contacts = loop {
        let c = ellipsoid_contacts(&mut rng, 3, ContactModel::frictional(0.6, 6).unwrap());
        let q = quality(&c).unwrap();
        if q.epsilon_l1.value > 0.0 {
            break c;
        }
    };
    let all: Vec<Wrench> = contacts.iter().flatten().copied().collect();
    let eps = epsilon_l1(&all).unwrap();
    verify_l1(&all, &eps).unwrap();
    let mut bigger = eps.clone();
    bigger.value *= 1.001;
    bigger.lower *= 1.001;
    bigger.upper *= 1.001;
    assert!(verify_l1(&all, &bigger).is_err(), "an inflated value");
    let mut open = eps.clone();
    open.certificate.facets.pop();
    assert!(verify_l1(&all, &open).is_err(), "a facet missing");
    let mut wrong = eps.clone();
    wrong.certificate.direction = wrong.certificate.direction.map(|x| -x);
    assert!(verify_l1(&all, &wrong).is_err(), "another direction");
}
