//! Property tests: every enabled LP backend, with the 7-wrench fast path on and off, agrees
//! with the independent oracles of `oracles/` on random and adversarial wrench sets, and
//! every verdict verifies.
//!
//! **Cases run by `cargo test -p fcgrasp-closure`: 5300** (2000 seven-wrench, 1500 any-size,
//! 1000 frictional, 800 adversarial), each at a random scale of 1, 1e-6 or 1e6, and each
//! run through every backend compiled in (`--features minilp,good_lp,highs` adds them) with
//! the fast path on and off. Inputs are seeded (fixed proptest seed, then `ChaCha8Rng`).
//!
//! A case is compared with an oracle only outside the tolerance band around the boundary:
//!
//! - rank: `sigma_6 / ||W||_F` (one-sided Jacobi) below `rank / RANK_BAND` means
//!   rank-deficient (expected: not form-closure, rank < 6), above `rank * RANK_BAND` full
//!   rank (expected: rank 6), in between skipped;
//! - exact oracle (7 wrenches): skipped when `0 < 7 |lambda_min| < EXACT_BAND`; `O` exactly
//!   on the boundary (a zero minor) must be "not form-closure";
//! - LP oracle: skipped when `k |s*| < LP_BAND`.
//!
//! Each property prints how many cases it decided and skipped, and fails if it skipped more
//! than a quarter of them (so it cannot pass vacuously) or saw too few form-closure cases.
//! `FCGRASP_TRACE_CASES=1` prints every case's generator, seed and scale before it runs
//! (to find a case that hangs a backend); `FCGRASP_SKIP_BACKENDS=minilp,clarabel` leaves
//! the named backends out. microlp is left out unless `FCGRASP_PROPTEST_MICROLP=1`: it
//! loops forever on some degenerate LPs here (a known limitation of that backend, which has
//! no iteration cap), and the workspace's test build enables it through the CLI.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod oracles;

use std::cell::RefCell;

use fcgrasp_closure::{screen, verify, ClosureOptions, ClosureTester, LpStart, Tolerances, Wrench};
use fcgrasp_lp::{AnySolver, Backend};
use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
use oracles::{exact_seven, lp_margin, sigma_ratio};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Rank band factor around `Tolerances::rank` (see the module docs).
const RANK_BAND: f64 = 30.0;
/// Exact-oracle band on `7 |lambda_min| = |1 - z|`.
const EXACT_BAND: f64 = 1e-5;
/// LP-oracle band on `k |s*|` (a lower bound on `1 - z` when positive).
const LP_BAND: f64 = 1e-6;
/// Relative agreement of `||PQ||` on decided cases between the built-in backend with and
/// without the fast path.
const PQ_AGREEMENT_BUILTIN: f64 = 1e-6;
/// Relative agreement of `||PQ||` on decided cases across backends (interior-point solvers
/// are accurate to about 1e-8 in the LP, amplified on nearly rank-deficient sets).
const PQ_AGREEMENT: f64 = 1e-4;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Uniform7,
    Planted7,
    NearBoundary7,
    DuplicateIn7,
    Contacts7,
    PlantedK,
    ShiftedK,
    ContactsK,
    Frictional,
    NearRank,
    ZeroedCoordinates,
    Sphere,
    Cylinder,
    Duplicated,
}

#[derive(Debug, Clone)]
struct Case {
    kind: Kind,
    wrenches: Vec<Wrench>,
    /// Rank-deficient by construction (exactly, or up to rounding).
    deficient: bool,
}

fn rand_wrench(rng: &mut ChaCha8Rng) -> Wrench {
    std::array::from_fn(|_| rng.random_range(-1.0..1.0))
}

/// `k` wrenches with `O = sum_i alpha_i w_i` for the drawn `alpha` (the last wrench solves
/// for it): all `alpha > 0` (form-closure) half of the time, else one or two negative.
fn planted(k: usize, rng: &mut ChaCha8Rng) -> Vec<Wrench> {
    let mut alpha: Vec<f64> = (0..k).map(|_| rng.random_range(0.05..1.0)).collect();
    if rng.random_bool(0.5) {
        for _ in 0..rng.random_range(1..=2) {
            let i = rng.random_range(0..k);
            alpha[i] = -alpha[i];
        }
    }
    planted_with(&alpha, rng)
}

fn planted_with(alpha: &[f64], rng: &mut ChaCha8Rng) -> Vec<Wrench> {
    let k = alpha.len();
    // The solved-for wrench takes a random slot whose alpha is not tiny.
    let slots: Vec<usize> = (0..k).filter(|&i| alpha[i].abs() > 1e-3).collect();
    let last = slots[rng.random_range(0..slots.len())];
    let mut ws: Vec<Wrench> = (0..k).map(|_| rand_wrench(rng)).collect();
    let mut sum = [0.0; 6];
    for (i, w) in ws.iter().enumerate() {
        if i != last {
            for j in 0..6 {
                sum[j] += alpha[i] * w[j];
            }
        }
    }
    ws[last] = sum.map(|x| -x / alpha[last]);
    ws
}

fn ellipsoid_point(axes: [f64; 3], rng: &mut ChaCha8Rng) -> ([f64; 3], [f64; 3]) {
    let u: f64 = rng.random_range(-1.0..1.0);
    let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let s = (1.0 - u * u).sqrt();
    let p = [
        axes[0] * s * phi.cos(),
        axes[1] * s * phi.sin(),
        axes[2] * u,
    ];
    let n = [
        p[0] / (axes[0] * axes[0]),
        p[1] / (axes[1] * axes[1]),
        p[2] / (axes[2] * axes[2]),
    ];
    (p, n)
}

fn box_point(half: [f64; 3], rng: &mut ChaCha8Rng) -> ([f64; 3], [f64; 3]) {
    let face = rng.random_range(0..6);
    let axis = face / 2;
    let sign = if face % 2 == 0 { 1.0 } else { -1.0 };
    let mut p: [f64; 3] = std::array::from_fn(|i| rng.random_range(-half[i]..half[i]));
    p[axis] = sign * half[axis];
    let mut n = [0.0; 3];
    n[axis] = sign;
    (p, n)
}

/// Random contacts on a random ellipsoid or box.
fn contacts(count: usize, rng: &mut ChaCha8Rng) -> Vec<([f64; 3], [f64; 3])> {
    let dims: [f64; 3] = std::array::from_fn(|_| rng.random_range(0.3..1.5));
    let on_box = rng.random_bool(0.3);
    (0..count)
        .map(|_| {
            if on_box {
                box_point(dims, rng)
            } else {
                ellipsoid_point(dims, rng)
            }
        })
        .collect()
}

fn table_wrenches(points: &[([f64; 3], [f64; 3])], model: ContactModel) -> Vec<Wrench> {
    let positions: Vec<_> = points.iter().map(|p| p.0).collect();
    let normals: Vec<_> = points.iter().map(|p| p.1).collect();
    let table = WrenchTable::from_contacts(&positions, &normals, model, TorqueScale::Auto).unwrap();
    table.all().to_vec()
}

/// A random orthogonal 6 x 6 matrix (Gram-Schmidt on random rows).
fn rotation(rng: &mut ChaCha8Rng) -> [Wrench; 6] {
    let mut q = [[0.0; 6]; 6];
    let mut i = 0;
    while i < 6 {
        let mut v = rand_wrench(rng);
        for row in q.iter().take(i) {
            let d: f64 = (0..6).map(|j| v[j] * row[j]).sum();
            for j in 0..6 {
                v[j] -= d * row[j];
            }
        }
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 1e-3 {
            q[i] = v.map(|x| x / n);
            i += 1;
        }
    }
    q
}

fn generate(kind: Kind, seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rng = &mut rng;
    let mut deficient = false;
    let wrenches = match kind {
        Kind::Uniform7 => (0..7).map(|_| rand_wrench(rng)).collect(),
        Kind::Planted7 => planted(7, rng),
        Kind::NearBoundary7 => {
            let mut alpha: Vec<f64> = (0..7).map(|_| rng.random_range(0.05..1.0)).collect();
            let j = rng.random_range(0..7);
            let exponent: f64 = rng.random_range(2.0..14.0);
            let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            alpha[j] = sign * 10f64.powf(-exponent);
            planted_with(&alpha, rng)
        }
        Kind::DuplicateIn7 => {
            let mut ws: Vec<Wrench> = planted(6, rng);
            let i = rng.random_range(0..6);
            ws.insert(rng.random_range(0..7), ws[i]);
            ws
        }
        Kind::Contacts7 => table_wrenches(&contacts(7, rng), ContactModel::Frictionless),
        Kind::PlantedK => planted(rng.random_range(8..=12), rng),
        Kind::ShiftedK => {
            let k = rng.random_range(8..=40);
            let shift = rand_wrench(rng).map(|x| x * rng.random_range(0.0..0.8));
            (0..k)
                .map(|_| {
                    let w = rand_wrench(rng);
                    std::array::from_fn(|j| w[j] + shift[j])
                })
                .collect()
        }
        Kind::ContactsK => {
            let n = rng.random_range(7..=12);
            table_wrenches(&contacts(n, rng), ContactModel::Frictionless)
        }
        Kind::Frictional => {
            let n = rng.random_range(2..=5);
            let m = rng.random_range(3..=20);
            let mu = rng.random_range(0.2..1.0);
            table_wrenches(&contacts(n, rng), ContactModel::frictional(mu, m).unwrap())
        }
        Kind::NearRank => {
            let k = rng.random_range(7..=12);
            let base = planted(k, rng);
            let q = rotation(rng);
            let exponents = [1, 3, 5, 7, 9, 12, 16, 400];
            let e = exponents[rng.random_range(0..exponents.len())];
            let eps = if e == 400 { 0.0 } else { 10f64.powi(-e) };
            deficient = eps == 0.0;
            base.iter()
                .map(|w| {
                    let mut v = *w;
                    v[5] *= eps;
                    std::array::from_fn(|r| (0..6).map(|j| q[j][r] * v[j]).sum())
                })
                .collect()
        }
        Kind::ZeroedCoordinates => {
            let k = rng.random_range(7..=14);
            let mut ws = planted(k, rng);
            for _ in 0..rng.random_range(1..=3) {
                let j = rng.random_range(0..6);
                ws.iter_mut().for_each(|w| w[j] = 0.0);
            }
            deficient = true;
            ws
        }
        Kind::Sphere => {
            let n = rng.random_range(7..=12);
            let r = rng.random_range(0.1..3.0);
            let pts: Vec<([f64; 3], [f64; 3])> = (0..n)
                .map(|_| {
                    let (p, _) = ellipsoid_point([r, r, r], rng);
                    (p, p)
                })
                .collect();
            // Frictionless: every normal passes through the centre, no torque at all.
            deficient = true;
            table_wrenches(&pts, ContactModel::Frictionless)
        }
        Kind::Cylinder => {
            // Frictionless contacts on a cylinder's side: every normal meets the z axis, so
            // no wrench has a torque about it.
            let n = rng.random_range(7..=12);
            let pts: Vec<([f64; 3], [f64; 3])> = (0..n)
                .map(|_| {
                    let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                    let z = rng.random_range(-1.0..1.0);
                    ([phi.cos(), phi.sin(), z], [phi.cos(), phi.sin(), 0.0])
                })
                .collect();
            deficient = true;
            table_wrenches(&pts, ContactModel::Frictionless)
        }
        Kind::Duplicated => {
            let mut ws = if rng.random_bool(0.5) {
                planted(rng.random_range(7..=10), rng)
            } else {
                let n = rng.random_range(3..=4);
                table_wrenches(&contacts(n, rng), ContactModel::frictional(0.6, 6).unwrap())
            };
            for _ in 0..rng.random_range(1..=ws.len()) {
                let i = rng.random_range(0..ws.len());
                ws.push(ws[i]);
            }
            ws
        }
    };
    Case {
        kind,
        wrenches,
        deficient,
    }
}

/// Counters of one property.
#[derive(Debug, Default)]
struct Stats {
    cases: usize,
    decided: usize,
    form_closure: usize,
    skipped_rank: usize,
    skipped_band: usize,
    exact_decided: usize,
    lp_decided: usize,
    /// Tester runs on cases the screen rejected.
    screened: usize,
}

/// One tester per backend and fast-path setting.
fn testers() -> Vec<(String, ClosureTester<AnySolver>)> {
    let mut out = Vec::new();
    for &backend in Backend::available() {
        let skip = std::env::var("FCGRASP_SKIP_BACKENDS").unwrap_or_default();
        if skip.split(',').any(|s| s.trim() == backend.name()) {
            continue;
        }
        // microlp (through good_lp) loops forever on some degenerate LPs of these families
        // (7 wrenches with a duplicate, at scale 1e-6), and `cargo test --workspace` enables
        // good_lp through the CLI's default features; so it runs here only on request.
        if backend == Backend::Microlp && std::env::var_os("FCGRASP_PROPTEST_MICROLP").is_none() {
            continue;
        }
        for fast_path in [true, false] {
            let options = ClosureOptions {
                fast_path,
                ..ClosureOptions::default()
            };
            out.push((
                format!(
                    "{}{}",
                    backend.name(),
                    if fast_path { "" } else { "/no-fast" }
                ),
                ClosureTester::with_options(AnySolver::new(backend).unwrap(), options),
            ));
        }
    }
    out
}

/// The oracles' expected verdict, `None` inside the band; updates `stats`.
fn expected(
    ws: &[Wrench],
    deficient: bool,
    tol: &Tolerances,
    stats: &mut Stats,
) -> (Option<bool>, Option<usize>) {
    let sigma = sigma_ratio(ws);
    if deficient || sigma < tol.rank / RANK_BAND {
        return (Some(false), None);
    }
    if sigma <= tol.rank * RANK_BAND {
        stats.skipped_rank += 1;
        return (None, None);
    }
    let exact = <&[Wrench; 7]>::try_from(ws).ok().map(exact_seven);
    let exact_says = exact.and_then(|e| {
        if e.on_boundary || e.margin == f64::INFINITY {
            Some(false)
        } else if e.margin >= EXACT_BAND {
            Some(e.form_closure)
        } else {
            None
        }
    });
    let lp_says = match lp_margin(ws) {
        None => Some(false),
        Some(s) if (ws.len() as f64 * s).abs() >= LP_BAND => Some(s > 0.0),
        Some(_) => None,
    };
    if let (Some(a), Some(b)) = (exact_says, lp_says) {
        assert_eq!(a, b, "the oracles disagree on {ws:?}");
    }
    stats.exact_decided += usize::from(exact_says.is_some());
    stats.lp_decided += usize::from(lp_says.is_some());
    let says = exact_says.or(lp_says);
    if says.is_none() {
        stats.skipped_band += 1;
    }
    (says, Some(6))
}

fn check_case(
    case: &Case,
    testers: &mut [(String, ClosureTester<AnySolver>)],
    stats: &mut Stats,
) -> Result<(), TestCaseError> {
    let ws = &case.wrenches;
    let tol = Tolerances::default();
    stats.cases += 1;
    let (expect, full_rank) = expected(ws, case.deficient, &tol, stats);
    if let Some(fc) = expect {
        stats.decided += 1;
        stats.form_closure += usize::from(fc);
    }
    let mut reference: Option<(String, Option<f64>)> = None;
    for (name, tester) in testers.iter_mut() {
        let ctx = || format!("{name} on {:?} ({} wrenches): {ws:?}", case.kind, ws.len());
        let v = tester
            .test(ws)
            .map_err(|e| TestCaseError::fail(format!("{e} from {}", ctx())))?;
        verify(ws, &v, &tol)
            .map_err(|e| TestCaseError::fail(format!("{e}: {v:?} from {}", ctx())))?;
        let s = tester
            .summary(ws)
            .map_err(|e| TestCaseError::fail(format!("{e} from {}", ctx())))?;
        if expect.is_some() {
            prop_assert_eq!(s.form_closure, v.form_closure, "summary vs test, {}", ctx());
        }
        prop_assert_eq!(s.rank, v.rank, "{}", ctx());
        // One solve for both: the summary is `summary`'s, the verdict `test`'s.
        let (s2, v2) = tester
            .summary_and_verdict(ws)
            .map_err(|e| TestCaseError::fail(format!("{e} from {}", ctx())))?;
        prop_assert_eq!(s2, s, "summary_and_verdict's summary, {}", ctx());
        prop_assert_eq!(v2.is_some(), s.form_closure, "{}", ctx());
        if let Some(v2) = v2 {
            prop_assert_eq!(&v2, &v, "summary_and_verdict's verdict, {}", ctx());
        }
        // The screen proves only what the closure test finds too, wherever the oracle
        // decides (in its tolerance band an inexact backend may call a grasp whose origin
        // lies on the hull's boundary form-closure; the exact screen does not).
        if screen::rejects(ws) || screen::separated_by_axes(ws) {
            stats.screened += 1;
            prop_assert!(
                expect != Some(true),
                "screened out, oracle says form-closure: {}",
                ctx()
            );
            if expect.is_some() {
                prop_assert!(!v.form_closure, "screened out but form-closure: {}", ctx());
            }
        }
        if case.deficient || (expect == Some(false) && full_rank.is_none()) {
            prop_assert!(v.rank < 6, "rank {} for {}", v.rank, ctx());
        }
        if let Some(r) = full_rank {
            prop_assert_eq!(v.rank, r, "{}", ctx());
        }
        if let Some(fc) = expect {
            prop_assert_eq!(v.form_closure, fc, "{:?} from {}", v, ctx());
            match &reference {
                None => reference = Some((name.clone(), v.pq)),
                Some((other, pq)) => match (pq, v.pq) {
                    (Some(a), Some(b)) if a.is_finite() && v.rank == 6 => {
                        let tol = if name.starts_with("builtin") {
                            PQ_AGREEMENT_BUILTIN
                        } else {
                            PQ_AGREEMENT
                        };
                        prop_assert!(
                            (a - b).abs() <= tol * a,
                            "pq {} ({}) vs {} ({})",
                            a,
                            other,
                            b,
                            ctx()
                        )
                    }
                    _ => {}
                },
            }
        }
    }
    Ok(())
}

const KINDS_SEVEN: &[Kind] = &[
    Kind::Uniform7,
    Kind::Planted7,
    Kind::Planted7,
    Kind::NearBoundary7,
    Kind::DuplicateIn7,
    Kind::Contacts7,
];
const KINDS_ANY: &[Kind] = &[
    Kind::PlantedK,
    Kind::ShiftedK,
    Kind::ContactsK,
    Kind::Duplicated,
];
const KINDS_FRICTIONAL: &[Kind] = &[Kind::Frictional];
const KINDS_ADVERSARIAL: &[Kind] = &[
    Kind::NearRank,
    Kind::ZeroedCoordinates,
    Kind::Sphere,
    Kind::Cylinder,
];

/// Runs `cases` seeded cases drawn from `kinds`, each at a random scale, and checks the
/// skip and form-closure fractions.
fn run_property(name: &str, kinds: &'static [Kind], cases: u32, seed: u64, min_fc: f64) {
    let config = Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let state = RefCell::new((testers(), Stats::default()));
    let strategy = (0..kinds.len(), any::<u64>(), 0..3usize);
    let result = runner.run(&strategy, |(kind, seed, scale)| {
        if std::env::var_os("FCGRASP_TRACE_CASES").is_some() {
            eprintln!("case {:?} {seed} {scale}", kinds[kind]);
        }
        let mut case = generate(kinds[kind], seed);
        let factor = [1.0, 1e-6, 1e6][scale];
        case.wrenches
            .iter_mut()
            .for_each(|w| *w = w.map(|x| x * factor));
        let mut guard = state.borrow_mut();
        let (testers, stats) = &mut *guard;
        check_case(&case, testers, stats)
    });
    let (_, stats) = state.into_inner();
    eprintln!("{name}: {stats:?}");
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    let skipped = stats.skipped_rank + stats.skipped_band;
    assert!(
        skipped * 4 <= stats.cases,
        "{name}: skipped {skipped} of {} cases",
        stats.cases
    );
    assert!(stats.screened > 0, "{name}: the screen rejected no case");
    assert!(
        stats.form_closure as f64 >= min_fc * stats.decided as f64,
        "{name}: only {} of {} decided cases are form-closure",
        stats.form_closure,
        stats.decided
    );
}

#[test]
fn seven_wrenches_agree_with_the_exact_and_lp_oracles() {
    run_property("seven", KINDS_SEVEN, 2000, 7, 0.15);
}

#[test]
fn any_size_agrees_with_the_lp_oracle() {
    run_property("any-size", KINDS_ANY, 1500, 12, 0.15);
}

#[test]
fn frictional_grasps_agree_with_the_lp_oracle() {
    run_property("frictional", KINDS_FRICTIONAL, 1000, 20, 0.05);
}

#[test]
fn adversarial_sets_agree_with_the_oracles() {
    run_property("adversarial", KINDS_ADVERSARIAL, 800, 3, 0.02);
}

#[test]
fn oracles_agree_on_known_simplices() {
    // e_1 .. e_6 and -(1, .., 1) + shift e_1: c = (1 - shift, 1, .., 1).
    for (shift, fc, margin) in [
        (0.5, true, 7.0 * 0.5 / 6.5),
        (1.0, false, 0.0),
        (2.0, false, 7.0 / 5.0),
    ] {
        let mut ws = [[0.0; 6]; 7];
        for (k, w) in ws.iter_mut().take(6).enumerate() {
            w[k] = 1.0;
        }
        ws[6] = [-1.0 + shift, -1.0, -1.0, -1.0, -1.0, -1.0];
        let e = exact_seven(&ws);
        assert_eq!(e.form_closure, fc, "{shift}");
        assert_eq!(e.on_boundary, shift == 1.0);
        assert!((e.margin - margin).abs() < 1e-12, "{shift}: {e:?}");
        let s = lp_margin(&ws).unwrap();
        // alpha = c / sum(c) is the only null vector: s* = lambda_min.
        let lambda_min = (1.0f64 - shift).min(1.0) / (7.0 - shift);
        assert!((s - lambda_min).abs() < 1e-12, "{shift}: {s}");
        assert!(sigma_ratio(&ws) > 0.05);
    }
    let mut flat = [[0.0; 6]; 7];
    for (k, w) in flat.iter_mut().enumerate() {
        w[k % 5] = if k < 5 { 1.0 } else { -1.0 };
    }
    assert_eq!(sigma_ratio(&flat), 0.0);
    assert!(!exact_seven(&flat).form_closure);
}

/// Every kind, degenerate ones included.
const KINDS_ALL: &[Kind] = &[
    Kind::Uniform7,
    Kind::Planted7,
    Kind::NearBoundary7,
    Kind::DuplicateIn7,
    Kind::Contacts7,
    Kind::PlantedK,
    Kind::ShiftedK,
    Kind::ContactsK,
    Kind::Frictional,
    Kind::NearRank,
    Kind::ZeroedCoordinates,
    Kind::Sphere,
    Kind::Cylinder,
    Kind::Duplicated,
];

/// Warm starts change where the simplex begins, never the answer: on random neighbour
/// pairs (a case, then the same case with a run of its wrenches replaced by another
/// case's of the same kind, as when a finger moves), `summary_from` with the first LP's
/// basis (the replaced rows left out, or all of it, or garbage) gives `summary`'s verdict,
/// rank and `||PQ||`. The fast path is off so that every test is an LP.
#[test]
fn warm_starts_agree_with_cold_starts_on_neighbour_pairs() {
    let config = Config {
        cases: 1500,
        rng_seed: RngSeed::Fixed(31),
        failure_persistence: None,
        ..Config::default()
    };
    let options = ClosureOptions {
        fast_path: false,
        ..ClosureOptions::default()
    };
    let tester = || ClosureTester::with_options(fcgrasp_lp::Builtin, options);
    let state = RefCell::new((tester(), tester(), [0usize; 3]));
    let strategy = (0..KINDS_ALL.len(), any::<u64>(), 0..3usize, 0..3usize);
    let mut runner = TestRunner::new(config);
    let result = runner.run(&strategy, |(kind, seed, scale, hint)| {
        let kind = KINDS_ALL[kind];
        let factor = [1.0, 1e-6, 1e6][scale];
        let first: Vec<Wrench> = generate(kind, seed)
            .wrenches
            .iter()
            .map(|w| w.map(|x| x * factor))
            .collect();
        let other = generate(kind, seed ^ 0x5eed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let len = rng.random_range(1..=first.len().min(20));
        let at = rng.random_range(0..=first.len() - len);
        let mut second = first.clone();
        for (i, w) in second.iter_mut().skip(at).take(len).enumerate() {
            *w = other.wrenches[(at + i) % other.wrenches.len()].map(|x| x * factor);
        }
        let mut guard = state.borrow_mut();
        let (cold, warm, counts) = &mut *guard;
        cold.summary(&first)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let mut start = cold.lp_start();
        prop_assert_eq!(&start.rows[..], cold.basis());
        match hint {
            0 => start.rows.retain(|e| !(at..at + len).contains(e)),
            1 => {}
            // Out of range, repeated, and arbitrary rows.
            _ => {
                start =
                    LpStart::from_rows(vec![usize::MAX, 0, 0, second.len(), at, second.len() - 1])
            }
        }
        let a = cold
            .summary(&second)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let b = warm
            .summary_from(&second, &start)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        counts[0] += 1;
        counts[1] += usize::from(a.form_closure);
        counts[2] += usize::from(!warm.basis().is_empty());
        let close = match (a.pq, b.pq) {
            (Some(x), Some(y)) => (x - y).abs() <= PQ_AGREEMENT_BUILTIN * x.abs().max(a.po),
            (x, y) => x == y,
        };
        prop_assert!(
            close,
            "{kind:?} seed {seed}: ||PQ|| {:?} cold, {:?} warm",
            a.pq,
            b.pq
        );
        prop_assert_eq!(a.rank, b.rank);
        prop_assert!((a.po - b.po).abs() <= 1e-12 * a.po.abs());
        // The verdict compares ||PQ|| with ||PO||; two values this close differ only on
        // the boundary.
        if a.form_closure != b.form_closure {
            let pq = a.pq.unwrap_or(f64::INFINITY);
            prop_assert!(
                (pq - a.po).abs() <= 1e-6 * a.po,
                "{kind:?} seed {seed}: the verdicts differ off the boundary"
            );
        }
        Ok(())
    });
    let (_, _, counts) = state.into_inner();
    eprintln!("warm starts: {counts:?} (cases, form-closure, warm answers with a basis)");
    if let Err(e) = result {
        panic!("warm starts: {e}");
    }
    assert!(
        counts[1] * 20 >= counts[0],
        "too few form-closure cases: {counts:?}"
    );
    assert!(
        counts[2] * 2 >= counts[0],
        "too few bounded LPs: {counts:?}"
    );
}
