//! One backend-agnostic suite, instantiated once per enabled backend.
//!
//! Every solve goes through [`check`] (or [`solve_checked`]), which also verifies the
//! solution's own invariants: `x` is feasible, `value = c . x`, and duals, when the backend
//! gives them, satisfy `y >= 0`, `A^T y = c`, `b . y = value` (an optimality certificate).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use fcgrasp_lp::{DenseLp, LpSolver, LpStatus, Solution, WarmStart};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What a test expects.
#[derive(Debug, Clone, Copy)]
enum Expected<'a> {
    /// Optimal with this value and, when given, this unique optimal `x`.
    Optimal(f64, Option<&'a [f64]>),
    Unbounded,
    Infeasible,
}

/// A dense LP owned by a test.
#[derive(Debug, Clone)]
struct Lp {
    c: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Lp {
    fn new(c: &[f64], a: &[f64], b: &[f64]) -> Self {
        Lp {
            c: c.to_vec(),
            a: a.to_vec(),
            b: b.to_vec(),
        }
    }

    fn n(&self) -> usize {
        self.c.len()
    }

    fn m(&self) -> usize {
        self.b.len()
    }

    fn row(&self, i: usize) -> &[f64] {
        &self.a[i * self.n()..(i + 1) * self.n()]
    }

    fn dense(&self) -> DenseLp<'_> {
        DenseLp::new(&self.c, &self.a, &self.b).unwrap()
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Solves `lp` with `solver` (reusing `ws`), checks the solution's invariants with relative
/// tolerance `tol`, and returns it.
fn solve_checked<S: LpSolver>(solver: &S, ws: &mut S::Workspace, lp: &Lp, tol: f64) -> Solution {
    solve_checked_from(solver, ws, lp, WarmStart::NONE, tol)
}

/// [`solve_checked`] through [`LpSolver::solve_from`].
fn solve_checked_from<S: LpSolver>(
    solver: &S,
    ws: &mut S::Workspace,
    lp: &Lp,
    start: WarmStart<'_>,
    tol: f64,
) -> Solution {
    let mut out = Solution::default();
    solver
        .solve_from(&lp.dense(), start, ws, &mut out)
        .unwrap_or_else(|e| panic!("{}: {e}", solver.name()));
    if out.status != LpStatus::Optimal {
        return out;
    }
    let who = solver.name();
    assert_eq!(out.x.len(), lp.n(), "{who}: x has the wrong length");
    let xnorm = norm(&out.x);
    for i in 0..lp.m() {
        let r = lp.row(i);
        let viol = dot(r, &out.x) - lp.b[i];
        assert!(
            viol <= tol * (1.0 + lp.b[i].abs() + norm(r) * xnorm),
            "{who}: row {i} violated by {viol}"
        );
    }
    let cx = dot(&lp.c, &out.x);
    let vscale = 1.0 + out.value.abs() + norm(&lp.c) * xnorm;
    assert!(
        (cx - out.value).abs() <= tol * vscale,
        "{who}: value {} but c.x = {cx}",
        out.value
    );
    if !out.duals.is_empty() {
        assert_eq!(
            out.duals.len(),
            lp.m(),
            "{who}: duals have the wrong length"
        );
        let ymax = out.duals.iter().fold(0.0f64, |a, y| a.max(y.abs()));
        let mut aty = vec![0.0; lp.n()];
        let mut scale = norm(&lp.c);
        for (i, &y) in out.duals.iter().enumerate() {
            assert!(y >= -tol * (1.0 + ymax), "{who}: dual {i} = {y} < 0");
            for (s, &a) in aty.iter_mut().zip(lp.row(i)) {
                *s += y * a;
            }
            scale += y.abs() * norm(lp.row(i));
        }
        for (k, (s, c)) in aty.iter().zip(&lp.c).enumerate() {
            assert!(
                (s - c).abs() <= tol * (1.0 + scale),
                "{who}: (A^T y)_{k} = {s} but c_{k} = {c}"
            );
        }
        let by = dot(&lp.b, &out.duals);
        let bscale: f64 = 1.0
            + out
                .duals
                .iter()
                .zip(&lp.b)
                .map(|(y, b)| (y * b).abs())
                .sum::<f64>();
        assert!(
            (by - out.value).abs() <= tol * (bscale + vscale),
            "{who}: b.y = {by} but value = {}",
            out.value
        );
    }
    out
}

/// The one place that compares a solve with an expectation.
fn check<S: LpSolver>(solver: &S, lp: &Lp, tol: f64, expected: Expected<'_>) {
    let mut ws = S::Workspace::default();
    let out = solve_checked(solver, &mut ws, lp, tol);
    let who = solver.name();
    match expected {
        Expected::Optimal(value, x) => {
            assert_eq!(out.status, LpStatus::Optimal, "{who}: {lp:?}");
            assert!(
                (out.value - value).abs() <= tol * (1.0 + value.abs()),
                "{who}: value {} expected {value}",
                out.value
            );
            if let Some(x) = x {
                for (k, (got, want)) in out.x.iter().zip(x).enumerate() {
                    assert!(
                        (got - want).abs() <= tol * (1.0 + want.abs()),
                        "{who}: x_{k} = {got} expected {want}"
                    );
                }
            }
        }
        Expected::Unbounded => assert_eq!(out.status, LpStatus::Unbounded, "{who}: {lp:?}"),
        Expected::Infeasible => assert_eq!(out.status, LpStatus::Infeasible, "{who}: {lp:?}"),
    }
}

// ---------------------------------------------------------------------------------------
// Problem generators and the brute-force oracle.

fn unit_vector(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    loop {
        let v: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let s = norm(&v);
        if s > 1e-3 && s <= 1.0 {
            return v.into_iter().map(|x| x / s).collect();
        }
    }
}

/// The ray-shooting LP of the closure crate for `k` random unit wrenches in `R^n`:
/// `max t.x s.t. (w_i - P).x <= 1`, `P` the centroid, `t = -P`.
fn ray_shooting(rng: &mut ChaCha8Rng, n: usize, k: usize) -> Lp {
    let w: Vec<Vec<f64>> = (0..k).map(|_| unit_vector(rng, n)).collect();
    ray_shooting_of(&w)
}

/// The ray-shooting LP of the wrenches `w` (see [`ray_shooting`]).
fn ray_shooting_of(w: &[Vec<f64>]) -> Lp {
    let (n, k) = (w[0].len(), w.len());
    let mut p = vec![0.0; n];
    for wi in w {
        for (pj, wj) in p.iter_mut().zip(wi) {
            *pj += wj / k as f64;
        }
    }
    let c: Vec<f64> = p.iter().map(|v| -v).collect();
    let a: Vec<f64> = w
        .iter()
        .flat_map(|wi| wi.iter().zip(&p).map(|(a, b)| a - b))
        .collect();
    Lp {
        c,
        a,
        b: vec![1.0; k],
    }
}

/// [`ray_shooting`] with every row scaled by `10^scale_exp` and `dups` random rows repeated.
#[cfg(feature = "builtin")]
fn scaled_ray_shooting(
    rng: &mut ChaCha8Rng,
    n: usize,
    k: usize,
    scale_exp: i32,
    dups: usize,
) -> Lp {
    let mut lp = ray_shooting(rng, n, k);
    let scale = 10f64.powi(scale_exp);
    lp.a.iter_mut().for_each(|a| *a *= scale);
    for _ in 0..dups {
        let i = rng.random_range(0..k);
        let row = lp.row(i).to_vec();
        lp.a.extend(row);
        lp.b.push(1.0);
    }
    lp
}

/// Solves the square system `m x = r` (row-major), `None` when nearly singular.
fn solve_square(n: usize, m: &[f64], r: &[f64]) -> Option<Vec<f64>> {
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row = m[i * n..(i + 1) * n].to_vec();
            row.push(r[i]);
            row
        })
        .collect();
    for col in 0..n {
        let piv = (col..n).max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))?;
        if a[piv][col].abs() < 1e-9 {
            return None;
        }
        a.swap(col, piv);
        let pivot_row = a[col].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (v, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                    *v -= f * p;
                }
            }
        }
    }
    Some((0..n).map(|i| a[i][n] / a[i][i]).collect())
}

fn subsets(m: usize, k: usize, f: &mut impl FnMut(&[usize])) {
    fn rec(start: usize, m: usize, k: usize, cur: &mut Vec<usize>, f: &mut impl FnMut(&[usize])) {
        if cur.len() == k {
            f(cur);
            return;
        }
        for i in start..m {
            cur.push(i);
            rec(i + 1, m, k, cur, f);
            cur.pop();
        }
    }
    rec(0, m, k, &mut Vec::new(), f);
}

/// Vertex enumeration for an LP whose rows have rank `n` (generic random data, `m >= n`):
/// infeasible when no vertex is feasible, unbounded when feasible but `c` is in the cone of
/// no `n` rows, otherwise the best vertex.
fn brute_force(lp: &Lp) -> (LpStatus, f64) {
    let (n, m) = (lp.n(), lp.m());
    assert!(m >= n);
    let tol = 1e-9;
    let mut best: Option<f64> = None;
    let mut dual_feasible = false;
    subsets(m, n, &mut |s| {
        let rows: Vec<f64> = s.iter().flat_map(|&i| lp.row(i).to_vec()).collect();
        let rhs: Vec<f64> = s.iter().map(|&i| lp.b[i]).collect();
        if let Some(x) = solve_square(n, &rows, &rhs) {
            let feasible = (0..m).all(|i| dot(lp.row(i), &x) <= lp.b[i] + tol);
            if feasible {
                let v = dot(&lp.c, &x);
                best = Some(best.map_or(v, |b: f64| b.max(v)));
            }
        }
        // A_S^T y = c: transpose the rows.
        let mut t = vec![0.0; n * n];
        for r in 0..n {
            for k in 0..n {
                t[k * n + r] = rows[r * n + k];
            }
        }
        if let Some(y) = solve_square(n, &t, &lp.c) {
            if y.iter().all(|&v| v >= -tol) {
                dual_feasible = true;
            }
        }
    });
    match best {
        None => (LpStatus::Infeasible, f64::NAN),
        Some(_) if !dual_feasible => (LpStatus::Unbounded, f64::NAN),
        Some(v) => (LpStatus::Optimal, v),
    }
}

// ---------------------------------------------------------------------------------------
// The suite, generic over the backend.

mod suite {
    use super::*;

    pub fn bounded_known<S: LpSolver>(s: &S, tol: f64) {
        // max x + y on the box 0 <= x <= 1, 0 <= y <= 2.
        let lp = Lp::new(
            &[1.0, 1.0],
            &[1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0],
            &[1.0, 2.0, 0.0, 0.0],
        );
        check(s, &lp, tol, Expected::Optimal(3.0, Some(&[1.0, 2.0])));
        // max x + 2y s.t. x + y <= 4, x <= 3, y <= 3, x, y >= 0: (1, 3).
        let lp = Lp::new(
            &[1.0, 2.0],
            &[1.0, 1.0, 1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0],
            &[4.0, 3.0, 3.0, 0.0, 0.0],
        );
        check(s, &lp, tol, Expected::Optimal(7.0, Some(&[1.0, 3.0])));
        // n = 1: max -x s.t. x <= 5, -x <= 3: x = -3.
        let lp = Lp::new(&[-1.0], &[1.0, -1.0], &[5.0, 3.0]);
        check(s, &lp, tol, Expected::Optimal(3.0, Some(&[-3.0])));
        // n = 6 box |x_k| <= 1: x = sign(c), value sum |c|.
        let c = [1.0, -2.0, 0.5, -0.25, 3.0, -1.5];
        let mut a = Vec::new();
        for k in 0..6 {
            for sign in [1.0, -1.0] {
                let mut row = [0.0; 6];
                row[k] = sign;
                a.extend_from_slice(&row);
            }
        }
        let lp = Lp::new(&c, &a, &[1.0; 12]);
        let x: Vec<f64> = c.iter().map(|v: &f64| v.signum()).collect();
        check(s, &lp, tol, Expected::Optimal(8.25, Some(&x)));
        // Needs phase 1: 2 <= x <= 5, 1 <= y <= 4, minimise x + y.
        let lp = Lp::new(
            &[-1.0, -1.0],
            &[-1.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 1.0],
            &[-2.0, 5.0, -1.0, 4.0],
        );
        check(s, &lp, tol, Expected::Optimal(-3.0, Some(&[2.0, 1.0])));
        // Zero objective: any feasible point, value 0.
        let lp = Lp::new(&[0.0, 0.0], &[1.0, 1.0], &[1.0]);
        check(s, &lp, tol, Expected::Optimal(0.0, None));
        // A zero row with b >= 0 is harmless.
        let lp = Lp::new(&[1.0], &[0.0, 1.0], &[0.0, 2.0]);
        check(s, &lp, tol, Expected::Optimal(2.0, Some(&[2.0])));
    }

    pub fn unbounded<S: LpSolver>(s: &S, tol: f64) {
        // max x s.t. -x <= 1.
        check(
            s,
            &Lp::new(&[1.0], &[-1.0], &[1.0]),
            tol,
            Expected::Unbounded,
        );
        // No rows at all.
        check(s, &Lp::new(&[0.0, 1.0], &[], &[]), tol, Expected::Unbounded);
        // max x + y s.t. x - y <= 1, -x + y <= 1: unbounded along (1, 1).
        let lp = Lp::new(&[1.0, 1.0], &[1.0, -1.0, -1.0, 1.0], &[1.0, 1.0]);
        check(s, &lp, tol, Expected::Unbounded);
        // n = 6 box with x_6's upper bound missing.
        let mut a = Vec::new();
        let mut b = Vec::new();
        for k in 0..6 {
            for sign in [1.0, -1.0] {
                if k == 5 && sign > 0.0 {
                    continue;
                }
                let mut row = [0.0; 6];
                row[k] = sign;
                a.extend_from_slice(&row);
                b.push(1.0);
            }
        }
        let lp = Lp::new(&[1.0, 1.0, 1.0, 1.0, 1.0, 1e-3], &a, &b);
        check(s, &lp, tol, Expected::Unbounded);
        // Rows with a common recession direction d0 (a_i . d0 < 0) and c = d0.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let d0 = unit_vector(&mut rng, 6);
        let mut a = Vec::new();
        for _ in 0..40 {
            let mut r = unit_vector(&mut rng, 6);
            if dot(&r, &d0) > -0.05 {
                let f = dot(&r, &d0) + 0.05;
                for (rk, dk) in r.iter_mut().zip(&d0) {
                    *rk -= f * dk;
                }
            }
            a.extend(r);
        }
        let lp = Lp::new(&d0, &a, &[0.0; 40]);
        check(s, &lp, tol, Expected::Unbounded);
        let lp = Lp::new(&d0, &a, &[1.0; 40]);
        check(s, &lp, tol, Expected::Unbounded);
    }

    pub fn infeasible<S: LpSolver>(s: &S, tol: f64) {
        // x <= -1 and x >= 1.
        check(
            s,
            &Lp::new(&[1.0], &[1.0, -1.0], &[-1.0, -1.0]),
            tol,
            Expected::Infeasible,
        );
        // A zero row with b < 0.
        check(
            s,
            &Lp::new(&[1.0], &[0.0, 1.0], &[-1.0, 1.0]),
            tol,
            Expected::Infeasible,
        );
        // Infeasible and dual infeasible (y free and unbounded): still infeasible.
        let lp = Lp::new(&[0.0, 1.0], &[1.0, 0.0, -1.0, 0.0], &[-1.0, -1.0]);
        check(s, &lp, tol, Expected::Infeasible);
        // n = 6: sum x <= -1 and sum x >= 1, inside a box.
        let mut a = vec![1.0; 6];
        a.extend([-1.0; 6]);
        let mut b = vec![-1.0, -1.0];
        for k in 0..6 {
            for sign in [1.0, -1.0] {
                let mut row = [0.0; 6];
                row[k] = sign;
                a.extend_from_slice(&row);
                b.push(10.0);
            }
        }
        let lp = Lp::new(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &a, &b);
        check(s, &lp, tol, Expected::Infeasible);
        // A thin triangle that misses x >= 0.5: x + y <= 0, -y <= 0, x >= 0.5 (empty).
        let lp = Lp::new(
            &[1.0, 1.0],
            &[1.0, 1.0, 0.0, -1.0, -1.0, 0.0],
            &[0.0, 0.0, -0.5],
        );
        check(s, &lp, tol, Expected::Infeasible);
    }

    pub fn degenerate<S: LpSolver>(s: &S, tol: f64) {
        // n = 2: eight rows (with duplicates) active at (1, 1).
        let rows: [([f64; 2], f64); 11] = [
            ([1.0, 0.0], 1.0),
            ([1.0, 0.0], 1.0),
            ([1.0, 0.0], 1.0),
            ([0.0, 1.0], 1.0),
            ([1.0, 1.0], 2.0),
            ([1.0, 1.0], 2.0),
            ([2.0, 1.0], 3.0),
            ([1.0, 2.0], 3.0),
            ([-1.0, 0.0], 0.0),
            ([0.0, -1.0], 0.0),
            ([0.0, -1.0], 0.0),
        ];
        let a: Vec<f64> = rows.iter().flat_map(|r| r.0).collect();
        let b: Vec<f64> = rows.iter().map(|r| r.1).collect();
        check(
            s,
            &Lp::new(&[1.0, 1.0], &a, &b),
            tol,
            Expected::Optimal(2.0, Some(&[1.0, 1.0])),
        );
        check(
            s,
            &Lp::new(&[1.0, 0.5], &a, &b),
            tol,
            Expected::Optimal(1.5, Some(&[1.0, 1.0])),
        );
        // n = 6: x_k <= 1, x_j + x_k <= 2, sum x <= 6 (twice each), x_k >= -1: 6 + 15 + 1
        // rows active at the optimum x = 1.
        let mut a = Vec::new();
        let mut b = Vec::new();
        for _ in 0..2 {
            for k in 0..6 {
                let mut row = [0.0; 6];
                row[k] = 1.0;
                a.extend_from_slice(&row);
                b.push(1.0);
                row[k] = -1.0;
                a.extend_from_slice(&row);
                b.push(1.0);
            }
            for j in 0..6 {
                for k in j + 1..6 {
                    let mut row = [0.0; 6];
                    row[j] = 1.0;
                    row[k] = 1.0;
                    a.extend_from_slice(&row);
                    b.push(2.0);
                }
            }
            a.extend([1.0; 6]);
            b.push(6.0);
        }
        let lp = Lp::new(&[1.0; 6], &a, &b);
        check(s, &lp, tol, Expected::Optimal(6.0, Some(&[1.0; 6])));
        // Everything through the origin: value 0 at x = 0 with c in the cone of the rows.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let m = 30;
        let a: Vec<f64> = (0..m).flat_map(|_| unit_vector(&mut rng, 6)).collect();
        let mut c = vec![0.0; 6];
        for i in [3, 7, 11, 19, 23, 28, 29] {
            let y = rng.random_range(0.1..1.0);
            for k in 0..6 {
                c[k] += y * a[i * 6 + k];
            }
        }
        let lp = Lp::new(&c, &a, &vec![0.0; m]);
        check(s, &lp, tol, Expected::Optimal(0.0, Some(&[0.0; 6])));
    }

    /// Beale's (1955) and Kuhn's cycling examples, `x >= 0` written as rows.
    pub fn cycling<S: LpSolver>(s: &S, tol: f64) {
        let nonneg = |n: usize| -> Vec<f64> {
            let mut a = Vec::new();
            for k in 0..n {
                let mut row = vec![0.0; n];
                row[k] = -1.0;
                a.extend(row);
            }
            a
        };
        // Beale (the variant in Bazaraa et al.): min -3/4 x1 + 20 x2 - 1/2 x3 + 6 x4,
        // optimum -5/4 at (1, 0, 1, 0).
        let mut a = vec![
            0.25, -8.0, -1.0, 9.0, //
            0.5, -12.0, -0.5, 3.0, //
            0.0, 0.0, 1.0, 0.0,
        ];
        a.extend(nonneg(4));
        let lp = Lp::new(
            &[0.75, -20.0, 0.5, -6.0],
            &a,
            &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        );
        assert_eq!(brute_force(&lp), (LpStatus::Optimal, 1.25));
        check(
            s,
            &lp,
            tol,
            Expected::Optimal(1.25, Some(&[1.0, 0.0, 1.0, 0.0])),
        );
        // Chvatal's version: max 10 x1 - 57 x2 - 9 x3 - 24 x4, optimum 1 at (1, 0, 1, 0).
        let mut a = vec![
            0.5, -5.5, -2.5, 9.0, //
            0.5, -1.5, -0.5, 1.0, //
            1.0, 0.0, 0.0, 0.0,
        ];
        a.extend(nonneg(4));
        let lp = Lp::new(
            &[10.0, -57.0, -9.0, -24.0],
            &a,
            &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        );
        assert_eq!(brute_force(&lp), (LpStatus::Optimal, 1.0));
        check(
            s,
            &lp,
            tol,
            Expected::Optimal(1.0, Some(&[1.0, 0.0, 1.0, 0.0])),
        );
        // Kuhn: min -2 x1 - 3 x2 + x3 + 12 x4 with two degenerate rows at x = 0.
        let mut a = vec![
            -2.0,
            -9.0,
            1.0,
            9.0, //
            1.0 / 3.0,
            1.0,
            -1.0 / 3.0,
            -2.0, //
            2.0,
            3.0,
            -1.0,
            -12.0,
        ];
        a.extend(nonneg(4));
        let lp = Lp::new(
            &[2.0, 3.0, -1.0, -12.0],
            &a,
            &[0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0],
        );
        let (status, value) = brute_force(&lp);
        assert_eq!(status, LpStatus::Optimal);
        check(s, &lp, tol, Expected::Optimal(value, None));
        // The same LPs with the rows permuted (the pivot order changes).
        let perm = [6, 2, 4, 0, 5, 1, 3];
        let a2: Vec<f64> = perm.iter().flat_map(|&i| lp.row(i).to_vec()).collect();
        let b2: Vec<f64> = perm.iter().map(|&i| lp.b[i]).collect();
        check(
            s,
            &Lp::new(&lp.c, &a2, &b2),
            tol,
            Expected::Optimal(value, None),
        );
    }

    /// Random LPs with `n <= 3` against vertex enumeration.
    pub fn random_small<S: LpSolver>(s: &S, tol: f64) {
        let mut rng = ChaCha8Rng::seed_from_u64(2024);
        let mut ws = S::Workspace::default();
        let mut seen = [0usize; 3];
        for case in 0..300 {
            let n = 1 + case % 3;
            let m = n + rng.random_range(0..6);
            let c: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let a: Vec<f64> = (0..m * n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let b: Vec<f64> = (0..m).map(|_| rng.random_range(-0.5..1.0)).collect();
            let lp = Lp::new(&c, &a, &b);
            let (status, value) = brute_force(&lp);
            let out = solve_checked(s, &mut ws, &lp, tol);
            assert_eq!(out.status, status, "{}: case {case} {lp:?}", s.name());
            seen[status as usize] += 1;
            if status == LpStatus::Optimal {
                assert!(
                    (out.value - value).abs() <= 1e3 * tol * (1.0 + value.abs()),
                    "{}: case {case}: {} vs {value}",
                    s.name(),
                    out.value
                );
            }
        }
        // The generator reaches every outcome.
        assert!(seen.iter().all(|&k| k > 10), "{seen:?}");
    }

    /// Ray-shooting LPs with n = 1 and n = 6 and m from 1 to 300, reusing one workspace.
    /// Returns the solutions for cross-backend comparison.
    pub fn ray_shooting_sizes<S: LpSolver>(s: &S, tol: f64) -> Vec<Solution> {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut ws = S::Workspace::default();
        let mut all = Vec::new();
        for n in [1, 6] {
            for m in [1, 2, 3, 5, 6, 7, 8, 12, 20, 40, 80, 150, 300, 7, 1] {
                for _ in 0..2 {
                    let lp = ray_shooting(&mut rng, n, m);
                    let out = solve_checked(s, &mut ws, &lp, tol);
                    // x = 0 is feasible (b = 1 > 0).
                    assert_ne!(out.status, LpStatus::Infeasible, "{}", s.name());
                    all.push(out);
                }
            }
        }
        all
    }
}

/// The suite for one backend; `$reference` are the backends `ray_shooting_sizes` compares
/// it with, never itself (the built-in ones against the other built-in method, since the
/// default build has no other backend).
macro_rules! backend_suite {
    ($name:ident, $feature:literal, $solver:expr, $tol:expr, [$($reference:expr),+]) => {
        #[cfg(feature = $feature)]
        mod $name {
            use super::*;

            const TOL: f64 = $tol;

            #[test]
            fn bounded_known() {
                suite::bounded_known(&$solver, TOL);
            }

            #[test]
            fn unbounded() {
                suite::unbounded(&$solver, TOL);
            }

            #[test]
            fn infeasible() {
                suite::infeasible(&$solver, TOL);
            }

            #[test]
            fn degenerate() {
                suite::degenerate(&$solver, TOL);
            }

            #[test]
            fn cycling() {
                suite::cycling(&$solver, TOL);
            }

            #[test]
            fn random_small() {
                suite::random_small(&$solver, TOL);
            }

            /// Same statuses and values as the reference backends.
            #[test]
            fn ray_shooting_sizes() {
                let ours = suite::ray_shooting_sizes(&$solver, TOL);
                #[cfg(feature = "builtin")]
                for reference in [$(suite::ray_shooting_sizes(&$reference, 1e-9)),+] {
                    assert_eq!(ours.len(), reference.len());
                    for (i, (a, b)) in ours.iter().zip(&reference).enumerate() {
                        assert_eq!(a.status, b.status, "case {i}");
                        if a.status == LpStatus::Optimal {
                            assert!(
                                (a.value - b.value).abs() <= 1e2 * TOL * (1.0 + b.value.abs()),
                                "case {i}: {} vs {}",
                                a.value,
                                b.value
                            );
                        }
                    }
                }
                assert!(ours.iter().any(|s| s.status == LpStatus::Optimal));
                assert!(ours.iter().any(|s| s.status == LpStatus::Unbounded));
            }
        }
    };
}

// `Builtin` picks the primal or the dual simplex by size: against both, each case meets
// the other method at least once.
backend_suite!(
    builtin,
    "builtin",
    fcgrasp_lp::Builtin,
    1e-9,
    [fcgrasp_lp::BuiltinPrimal, fcgrasp_lp::BuiltinDual]
);
backend_suite!(
    builtin_primal,
    "builtin",
    fcgrasp_lp::BuiltinPrimal,
    1e-9,
    [fcgrasp_lp::BuiltinDual]
);
backend_suite!(
    builtin_dual,
    "builtin",
    fcgrasp_lp::BuiltinDual,
    1e-9,
    [fcgrasp_lp::BuiltinPrimal]
);
backend_suite!(
    minilp,
    "minilp",
    fcgrasp_lp::Minilp,
    1e-7,
    [fcgrasp_lp::Builtin]
);
backend_suite!(
    microlp,
    "good_lp",
    fcgrasp_lp::GoodLpMicrolp,
    1e-7,
    [fcgrasp_lp::Builtin]
);
backend_suite!(
    clarabel,
    "good_lp",
    fcgrasp_lp::GoodLpClarabel,
    1e-6,
    [fcgrasp_lp::Builtin]
);
backend_suite!(
    highs,
    "highs",
    fcgrasp_lp::GoodLpHighs,
    1e-7,
    [fcgrasp_lp::Builtin]
);
backend_suite!(
    any_default,
    "builtin",
    fcgrasp_lp::AnySolver::new(fcgrasp_lp::default_backend()).unwrap(),
    1e-9,
    [fcgrasp_lp::BuiltinPrimal, fcgrasp_lp::BuiltinDual]
);

/// The built-in solver against minilp on random ray-shooting LPs, with row scales from
/// 1e-3 to 1e3 and duplicated rows.
#[cfg(all(feature = "builtin", feature = "minilp"))]
mod builtin_vs_minilp {
    use super::*;
    use proptest::prelude::{any, prop_assert, prop_assert_eq, proptest, ProptestConfig};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn agree(seed in any::<u64>(), k in 1usize..60, scale_exp in -3i32..=3, dups in 0usize..4) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let lp = scaled_ray_shooting(&mut rng, 6, k, scale_exp, dups);
            let mut ws = fcgrasp_lp::BuiltinWorkspace::default();
            let ours = solve_checked(&fcgrasp_lp::Builtin, &mut ws, &lp, 1e-9);
            let theirs = solve_checked(&fcgrasp_lp::Minilp, &mut (), &lp, 1e-7);
            prop_assert_eq!(ours.status, theirs.status);
            if ours.status == LpStatus::Optimal {
                prop_assert!(
                    (ours.value - theirs.value).abs() <= 1e-7 * (1.0 + theirs.value.abs()),
                    "{} vs {}", ours.value, theirs.value
                );
            }
        }
    }
}

/// The built-in solver's dual simplex (`BuiltinDual`, on every size) against its primal
/// simplex on random LPs with `b >= 0` (ray shooting, scaled and duplicated rows, and
/// general `b` with zeros), and a check that the dual path, not a hand-over to the primal,
/// answers the bounded ones.
#[cfg(feature = "builtin")]
mod dual_vs_primal {
    use super::*;
    use fcgrasp_lp::builtin::Method;
    use fcgrasp_lp::builtin::DUAL_MIN_ROWS_PER_VAR;
    use fcgrasp_lp::{Builtin, BuiltinDual, BuiltinPrimal, BuiltinWorkspace};
    use proptest::prelude::{any, prop_assert, prop_assert_eq, proptest, ProptestConfig};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn agree(
            seed in any::<u64>(),
            n in 1usize..8,
            k in 1usize..90,
            scale_exp in -3i32..=3,
            dups in 0usize..4,
            zero_b in any::<bool>(),
        ) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut lp = scaled_ray_shooting(&mut rng, n, k, scale_exp, dups);
            if zero_b {
                // Some right-hand sides 0 (x = 0 is a degenerate vertex), the others spread.
                for b in &mut lp.b {
                    *b = if rng.random_bool(0.3) { 0.0 } else { rng.random_range(0.1..3.0) };
                }
            }
            let mut ws = BuiltinWorkspace::default();
            let dual = solve_checked(&BuiltinDual, &mut ws, &lp, 1e-9);
            let method = ws.method();
            let primal = solve_checked(&BuiltinPrimal, &mut ws, &lp, 1e-9);
            prop_assert_eq!(ws.method(), Method::Primal);
            prop_assert_eq!(dual.status, primal.status);
            if dual.status == LpStatus::Optimal {
                prop_assert!(
                    (dual.value - primal.value).abs() <= 1e-8 * (1.0 + primal.value.abs()),
                    "{} vs {}", dual.value, primal.value
                );
            }
            if dual.status == LpStatus::Unbounded {
                // Only the primal proves unboundedness (with a ray).
                prop_assert_eq!(method, Method::Primal);
            }
        }
    }

    /// Ray-shooting LPs whose rows positively span R^n (the form-closure case: a bounded
    /// LP with `P` inside) are all answered by the dual simplex: by `BuiltinDual` at every
    /// size, by `Builtin` from `DUAL_MIN_ROWS_PER_VAR n` rows on (and by the primal below).
    #[test]
    fn bounded_ray_shooting_takes_the_dual_path() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut ws = BuiltinWorkspace::default();
        let mut out = Solution::default();
        let mut optimal = 0;
        for case in 0..400 {
            let k = 7 + case % 120;
            let lp = ray_shooting(&mut rng, 6, k);
            BuiltinDual.solve(&lp.dense(), &mut ws, &mut out).unwrap();
            if out.status != LpStatus::Optimal {
                continue;
            }
            optimal += 1;
            assert_eq!(ws.method(), Method::Dual, "hand-over at k = {k}");
            Builtin.solve(&lp.dense(), &mut ws, &mut out).unwrap();
            let expect = if k >= DUAL_MIN_ROWS_PER_VAR * 6 {
                Method::Dual
            } else {
                Method::Primal
            };
            assert_eq!(ws.method(), expect, "k = {k}");
        }
        assert!(optimal > 300, "{optimal}");
    }
}

/// Warm starts of the built-in solver on neighbour pairs of ray-shooting LPs: the second
/// LP has a block of the first's wrenches replaced (a finger that moved), some wrenches
/// repeated (degenerate vertices) or all of them in a 5-dimensional subspace (unbounded).
/// Started from the first LP's basis without the replaced rows, and from garbage rows,
/// `solve_from` gives a checked solution with the cold solve's status and value, and
/// the warm start is what answers most bounded pairs.
#[cfg(feature = "builtin")]
mod builtin_warm {
    use super::*;
    use fcgrasp_lp::{Builtin, BuiltinDual, BuiltinPrimal, BuiltinWorkspace};
    use proptest::prelude::{any, prop_assert, prop_assert_eq, proptest, ProptestConfig};
    use std::cell::Cell;

    thread_local! {
        static COUNTS: Cell<(usize, usize)> = const { Cell::new((0, 0)) };
    }

    fn pair<S: LpSolver<Workspace = BuiltinWorkspace>>(
        solver: &S,
        seed: u64,
        k: usize,
        replaced: usize,
        dups: usize,
        flat: bool,
        garbage: bool,
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut w: Vec<Vec<f64>> = (0..k).map(|_| unit_vector(&mut rng, 6)).collect();
        if flat {
            w.iter_mut().for_each(|v| v[5] = 0.0);
        }
        for _ in 0..dups {
            let i = rng.random_range(0..w.len());
            w.push(w[i].clone());
        }
        let first = ray_shooting_of(&w);
        let mut ws = BuiltinWorkspace::default();
        let cold1 = solve_checked(solver, &mut ws, &first, 1e-9);
        let replaced = replaced.min(w.len());
        let at = rng.random_range(0..=w.len() - replaced);
        for v in w.iter_mut().skip(at).take(replaced) {
            *v = unit_vector(&mut rng, 6);
            if flat {
                v[5] = 0.0;
            }
        }
        let second = ray_shooting_of(&w);
        let rows: Vec<usize> = if garbage {
            vec![usize::MAX, 3, 3, w.len(), 0]
        } else {
            cold1
                .basis
                .iter()
                .copied()
                .filter(|e| !(at..at + replaced).contains(e))
                .collect()
        };
        let cold = solve_checked(solver, &mut ws, &second, 1e-9);
        let warm = solve_checked_from(solver, &mut ws, &second, WarmStart::rows(&rows), 1e-9);
        prop_assert_eq!(cold.status, warm.status);
        if cold.status == LpStatus::Optimal {
            prop_assert!(
                (cold.value - warm.value).abs() <= 1e-9 * (1.0 + cold.value.abs()),
                "{} cold, {} warm",
                cold.value,
                warm.value
            );
            prop_assert!(warm.basis.len() <= 6);
            COUNTS.with(|c| {
                let (n, used) = c.get();
                c.set((n + 1, used + usize::from(ws.warm_started())));
            });
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn warm_and_cold_agree(
            seed in any::<u64>(),
            k in 7usize..120,
            replaced in 1usize..25,
            dups in 0usize..4,
            flat in proptest::bool::weighted(0.1),
            garbage in proptest::bool::weighted(0.1),
            method in 0usize..3,
        ) {
            match method {
                0 => pair(&Builtin, seed, k, replaced, dups, flat, garbage)?,
                1 => pair(&BuiltinDual, seed, k, replaced, dups, flat, garbage)?,
                _ => pair(&BuiltinPrimal, seed, k, replaced, dups, flat, garbage)?,
            }
        }
    }

    /// The counts of the property above, on a fixed set of pairs: the warm start answers
    /// most bounded ones (a hand-over to the cold path is the exception).
    #[test]
    fn the_warm_start_answers_most_pairs() {
        for seed in 0..300u64 {
            let k = 20 + (seed as usize * 7) % 100;
            pair(&Builtin, seed, k, 20, 0, false, false).unwrap();
        }
        let (n, used) = COUNTS.with(Cell::get);
        assert!(n > 200, "{n} bounded pairs");
        assert!(used * 10 >= n * 9, "warm answers {used} of {n}");
    }
}
