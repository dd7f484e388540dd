//! Hand-picked boundary cases, one `check` helper for all of them: form-closure and not,
//! `P = O`, `O` on the boundary, rank-deficient sets, an unbounded LP, duplicated
//! contacts, tiny and huge scales, and bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use fcgrasp_closure::{
    verify, Certificate, ClosureError, ClosureOptions, ClosureTester, Verdict, Wrench,
};
use fcgrasp_lp::builtin::Builtin;
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};

/// What a case must produce.
#[derive(Debug, Clone, Copy)]
struct Expect {
    form_closure: bool,
    rank: usize,
    /// `Some(true)`: `pq` is `None`; `Some(false)`: `pq` is `Some`; `None`: either.
    pq_none: Option<bool>,
    /// Whether a facet is reported (`None`: either).
    facet: Option<bool>,
}

const FC: Expect = Expect {
    form_closure: true,
    rank: 6,
    pq_none: Some(false),
    facet: Some(true),
};

fn not_fc(rank: usize) -> Expect {
    Expect {
        form_closure: false,
        rank,
        pq_none: None,
        facet: None,
    }
}

/// Runs the case with the fast path on and off, at scales 1, 2^-20 ~ 1e-6 (exact), 1e-6
/// and 1e6, through `test` and `summary`, verifies every verdict and checks `expect`.
/// Returns the unscaled verdict with the fast path on.
fn check(wrenches: &[Wrench], expect: Expect) -> Verdict {
    let mut first = None;
    for fast_path in [true, false] {
        let options = ClosureOptions {
            fast_path,
            ..ClosureOptions::default()
        };
        let mut tester = ClosureTester::with_options(Builtin, options);
        for scale in [1.0, 2f64.powi(-20), 1e-6, 1e6] {
            let ws: Vec<Wrench> = wrenches.iter().map(|w| w.map(|x| x * scale)).collect();
            let v = tester.test(&ws).unwrap();
            let ctx = format!("fast_path {fast_path}, scale {scale}: {v:?}");
            verify(&ws, &v, &options.tolerances).unwrap_or_else(|e| panic!("{e}: {ctx}"));
            assert_eq!(v.form_closure, expect.form_closure, "{ctx}");
            assert_eq!(v.rank, expect.rank, "{ctx}");
            if let Some(none) = expect.pq_none {
                assert_eq!(v.pq.is_none(), none, "{ctx}");
            }
            if let Some(facet) = expect.facet {
                assert_eq!(v.facet.is_some(), facet, "{ctx}");
            }
            assert_eq!(
                matches!(v.certificate, Certificate::FormClosure { .. }),
                v.form_closure
            );
            if v.form_closure {
                assert!(v.po_minus_pq() < 0.0, "{ctx}");
            }
            let s = tester.summary(&ws).unwrap();
            assert_eq!(s.form_closure, v.form_closure, "{ctx}");
            assert_eq!(s.rank, v.rank, "{ctx}");
            assert!((s.po - v.po).abs() <= 1e-12 * v.po, "{ctx}");
            match (s.pq, v.pq) {
                (Some(a), Some(b)) if a.is_finite() => {
                    assert!((a - b).abs() <= 1e-6 * b, "{ctx}: summary pq {a}")
                }
                (a, b) => assert_eq!(a, b, "{ctx}"),
            }
            let reference = first.get_or_insert_with(|| (v.clone(), scale));
            assert!(
                (v.po / scale - reference.0.po / reference.1).abs() <= 1e-9 * reference.0.po,
                "{ctx}"
            );
        }
    }
    let mut tester = ClosureTester::new(Builtin);
    tester.test(wrenches).unwrap()
}

fn e(k: usize, x: f64) -> Wrench {
    let mut w = [0.0; 6];
    w[k] = x;
    w
}

fn signed_axes() -> Vec<Wrench> {
    (0..6).flat_map(|k| [e(k, 1.0), e(k, -1.0)]).collect()
}

#[test]
fn signed_axes_are_form_closure_once_shifted() {
    let mut ws = signed_axes();
    ws.push(e(0, 0.5));
    let v = check(&ws, FC);
    assert!(v.pq.unwrap() > v.po);
    // P = (0.5 / 13) e_0, so z = t.e = -P.e and ||PQ|| = ||PO|| / z.
    let facet = v.facet.unwrap();
    let p0 = 0.5 / 13.0;
    let z = p0 * -facet[0];
    assert!((v.pq.unwrap() - v.po / z).abs() < 1e-12);
}

#[test]
fn dropping_one_direction_loses_form_closure() {
    let mut ws = signed_axes();
    ws.push(e(0, 0.5));
    ws.retain(|w| w[0] >= 0.0);
    let v = check(&ws, not_fc(6));
    let Certificate::NotFormClosure { direction, max_dot } = v.certificate else {
        panic!()
    };
    assert!(max_dot <= 1e-12);
    // The only separating direction is -e_0.
    assert!((direction[0] + 1.0).abs() < 1e-9, "{direction:?}");
}

#[test]
fn centroid_at_origin() {
    let v = check(
        &signed_axes(),
        Expect {
            pq_none: Some(false),
            facet: Some(false),
            ..FC
        },
    );
    assert_eq!(v.po, 0.0);
    assert_eq!(v.pq, Some(f64::INFINITY));
    assert_eq!(v.po_minus_pq(), f64::NEG_INFINITY);
    let Certificate::FormClosure { alpha, residual } = v.certificate else {
        panic!()
    };
    assert!(alpha.iter().all(|&a| a == 1.0 / 12.0));
    assert_eq!(residual, 0.0);
    // Rank-deficient at the origin: not form-closure, no pq.
    let ws: Vec<Wrench> = signed_axes().into_iter().filter(|w| w[5] == 0.0).collect();
    let v = check(
        &ws,
        Expect {
            pq_none: Some(true),
            facet: Some(false),
            ..not_fc(5)
        },
    );
    assert_eq!(v.po_minus_pq(), 0.0);
}

/// The 7 vertices e_1 .. e_6, -(1, .., 1) + b (a simplex) with `b` moving `O` around.
fn simplex(shift: f64) -> Vec<Wrench> {
    let mut ws: Vec<Wrench> = (0..6).map(|k| e(k, 1.0)).collect();
    ws.push([-1.0 + shift, -1.0, -1.0, -1.0, -1.0, -1.0]);
    ws
}

#[test]
fn seven_wrench_simplex_inside_on_and_outside() {
    // c = (1 - shift, 1, 1, 1, 1, 1, 1): inside for shift < 1, boundary at 1, outside > 1.
    // shift = 0 puts P at O (no facet).
    for (shift, fc) in [
        (0.0, true),
        (0.5, true),
        (0.999, true),
        (1.0, false),
        (1.5, false),
    ] {
        let v = check(
            &simplex(shift),
            Expect {
                form_closure: fc,
                rank: 6,
                pq_none: Some(false),
                facet: Some(shift != 0.0),
            },
        );
        // z = 1 - 7 lambda_min with lambda = c / sum(c).
        let c_min = (1.0f64 - shift).min(1.0);
        let z = 1.0 - 7.0 * c_min / (7.0 - shift);
        assert!(
            (v.po / v.pq.unwrap() - z).abs() < 1e-12,
            "shift {shift}: {v:?}"
        );
    }
}

#[test]
fn rank_deficient_sets_are_never_form_closure() {
    // +-e_1 .. +-e_5 with a shift: the LP alone would say "inside" (within the span).
    let mut ws: Vec<Wrench> = signed_axes().into_iter().filter(|w| w[5] == 0.0).collect();
    ws.push(e(1, 0.25));
    let v = check(&ws, not_fc(5));
    assert!(v.separating_hyperplane[5].abs() > 1.0 - 1e-12);
    // Six frictionless contacts cannot span R^6 positively.
    check(&simplex(0.5)[..6], not_fc(6));
    // Fewer than 7 frictionless contacts on a box.
    check(&[e(0, 1.0), e(0, -1.0), e(1, 1.0)], not_fc(2));
    // A single wrench, and an all-zero set.
    check(&[e(3, -2.0)], not_fc(1));
    check(&[[0.0; 6]; 4], not_fc(0));
}

#[test]
fn affinely_flat_full_rank_set_is_unbounded() {
    // Seven wrenches on the hyperplane w_0 = 1, spanning R^6 linearly: O is off their
    // affine hull, the ray never leaves.
    let ws: Vec<Wrench> = (0..7)
        .map(|i| {
            let mut w = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            if (1..6).contains(&i) {
                w[i] = 1.0;
            } else if i == 6 {
                w[1..].iter_mut().for_each(|x| *x = -1.0);
            }
            w
        })
        .collect();
    let v = check(
        &ws,
        Expect {
            pq_none: Some(true),
            facet: Some(false),
            ..not_fc(6)
        },
    );
    assert!((v.separating_hyperplane[0] + 1.0).abs() < 1e-9, "{v:?}");
}

#[test]
fn duplicated_contacts() {
    let mut ws = signed_axes();
    ws.push(e(0, 0.5));
    let dup: Vec<Wrench> = ws.iter().chain(ws.iter()).copied().collect();
    check(&dup, FC);
    let mut s = simplex(0.5);
    s.push(s[6]);
    check(&s, FC);
    // All seven the same wrench.
    check(&[e(2, 1.0); 7], not_fc(1));
}

fn table(points: &[([f64; 3], [f64; 3])], model: ContactModel) -> WrenchTable {
    let positions: Vec<_> = points.iter().map(|p| p.0).collect();
    let normals: Vec<_> = points.iter().map(|p| p.1).collect();
    WrenchTable::from_contacts(&positions, &normals, model, TorqueScale::Auto).unwrap()
}

/// Points on the cube `[-1, 1]^3` with outward normals: two per face, `(1, 0.5, 0)` and
/// `(1, 0, 0.5)` on `+x`, their negatives on `-x`, and the cyclic permutations of the
/// coordinates on the other faces, so every torque component takes both signs.
fn cube_points() -> Vec<([f64; 3], [f64; 3])> {
    let cyc =
        |p: [f64; 3], k: usize| -> [f64; 3] { [p[(3 - k) % 3], p[(4 - k) % 3], p[(5 - k) % 3]] };
    let mut out = Vec::new();
    for k in 0..3 {
        for sign in [1.0, -1.0] {
            for p in [[1.0, 0.5, 0.0], [1.0, 0.0, 0.5]] {
                let p = p.map(|x: f64| x * sign);
                out.push((cyc(p, k), cyc([sign, 0.0, 0.0], k)));
            }
        }
    }
    out
}

fn check_grasp(table: &WrenchTable, grasp: &[usize], expect: Expect) {
    let mut ws = Vec::new();
    table.gather(grasp, &mut ws);
    let direct = check(&ws, expect);
    let mut tester = ClosureTester::new(Builtin);
    let v = tester.test_grasp(table, grasp).unwrap();
    assert_eq!(v, direct);
    assert_eq!(
        tester.summary_grasp(table, grasp).unwrap(),
        direct.summary()
    );
}

#[test]
fn grasps_from_wrench_tables() {
    let pts = cube_points();
    let frictionless = table(&pts, ContactModel::Frictionless);
    let all: Vec<usize> = (0..pts.len()).collect();
    // Symmetric: P = O.
    check_grasp(
        &frictionless,
        &all,
        Expect {
            facet: Some(false),
            ..FC
        },
    );
    let mut shifted = all.clone();
    shifted.push(5);
    check_grasp(&frictionless, &shifted, FC);
    // One contact per face: six frictionless contacts never suffice.
    check_grasp(&frictionless, &[0, 2, 4, 6, 8, 10], not_fc(6));
    // Leaving out the -x face (whose fingers push along +x): e = +e_0 separates, and O is
    // on the boundary, so the LP's optimal face is not one vertex and the reported
    // hyperplane may be another separating one (`check` verifies it).
    let no_minus_x: Vec<usize> = all.iter().copied().filter(|&i| i != 2 && i != 3).collect();
    let ws = gather(&frictionless, &no_minus_x);
    let v = check(&ws, not_fc(6));
    assert!(ws.iter().all(|w| w[0] <= 0.0), "{ws:?}");
    let pq = v.pq.unwrap_or(f64::NAN);
    assert!((v.po - pq).abs() <= 1e-12 * v.po, "{v:?}");
    // A repeated point does not help, and changes P.
    let mut repeated = no_minus_x.clone();
    repeated.push(0);
    check_grasp(&frictionless, &repeated, not_fc(6));
    let frictional = table(&pts, ContactModel::frictional(0.5, 8).unwrap());
    // Two frictional contacts: the wrenches of forces at two points span only 5 dimensions
    // (the pure torque about the line through them is missing).
    check_grasp(&frictional, &[0, 2], not_fc(5));
    // Four frictional contacts on the four side faces hold the cube...
    check_grasp(&frictional, &[0, 3, 4, 7], FC);
    // ...but two antipodal pairs leave O exactly on the boundary (||PQ|| = ||PO||).
    let v = check(&gather(&frictional, &[0, 2, 4, 6]), not_fc(6));
    assert!((v.pq.unwrap() - v.po).abs() < 1e-12 * v.po);
    // Three contacts on three faces around a corner cannot push back from the others.
    check_grasp(&frictional, &[0, 4, 8], not_fc(6));
}

fn gather(table: &WrenchTable, grasp: &[usize]) -> Vec<Wrench> {
    let mut ws = Vec::new();
    table.gather(grasp, &mut ws);
    ws
}

#[test]
fn sphere_contacts_do_not_span_torque() {
    // Normals through the centre: every torque r x (-n) vanishes (up to rounding).
    let dirs: [[f64; 3]; 8] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [0.6, 0.0, 0.8],
        [-0.36, 0.48, -0.8],
    ];
    let pts: Vec<([f64; 3], [f64; 3])> = dirs.iter().map(|&d| (d, d)).collect();
    let frictionless = table(&pts, ContactModel::Frictionless);
    check_grasp(&frictionless, &[0, 1, 2, 3, 4, 5, 6, 7], not_fc(3));
    check_grasp(&frictionless, &[0, 1, 2, 3, 4, 5, 6], not_fc(3));
}

#[test]
fn bad_input_is_an_error() {
    let mut tester = ClosureTester::new(Builtin);
    assert!(matches!(tester.test(&[]), Err(ClosureError::Empty)));
    let bad = [e(0, 1.0), e(1, f64::NAN)];
    assert!(matches!(
        tester.test(&bad),
        Err(ClosureError::NonFinite { index: 1 })
    ));
    let bad = [e(0, f64::INFINITY)];
    assert!(matches!(
        tester.summary(&bad),
        Err(ClosureError::NonFinite { index: 0 })
    ));
    let t = table(&cube_points(), ContactModel::Frictionless);
    assert!(matches!(
        tester.test_grasp(&t, &[0, 12]),
        Err(ClosureError::PointOutOfRange { index: 12, len: 12 })
    ));
}

#[test]
fn verify_rejects_tampered_verdicts() {
    let tol = ClosureOptions::default().tolerances;
    let mut ws = signed_axes();
    ws.push(e(0, 0.5));
    let mut tester = ClosureTester::new(Builtin);
    let v = tester.test(&ws).unwrap();
    verify(&ws, &v, &tol).unwrap();
    let mut bad = v.clone();
    bad.rank = 5;
    assert!(verify(&ws, &bad, &tol).is_err());
    let mut bad = v.clone();
    bad.form_closure = false;
    assert!(verify(&ws, &bad, &tol).is_err());
    let mut bad = v.clone();
    if let Certificate::FormClosure { alpha, .. } = &mut bad.certificate {
        alpha[0] = -alpha[0];
    }
    assert!(verify(&ws, &bad, &tol).is_err());
    let mut bad = v.clone();
    bad.po *= 1.5;
    assert!(verify(&ws, &bad, &tol).is_err());
    // A verdict for other wrenches.
    let mut other = ws.clone();
    other.retain(|w| w[0] >= 0.0);
    assert!(verify(&other, &v, &tol).is_err());
    let nv = tester.test(&other).unwrap();
    assert!(verify(&ws, &nv, &tol).is_err());
    let mut bad = nv.clone();
    if let Certificate::NotFormClosure { direction, .. } = &mut bad.certificate {
        *direction = direction.map(|x| -x);
    }
    assert!(verify(&other, &bad, &tol).is_err());
}
