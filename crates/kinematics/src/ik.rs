//! Position inverse kinematics of a fingertip: closed form where the finger allows it,
//! damped least squares otherwise.
//!
//! Targets are in the palm frame. A *solution* is a configuration `q` within the effective
//! joint limits whose fingertip lies within `tolerance * reach` of the target
//! ([`IkOptions::tolerance`], [`Finger::reach`]).
//!
//! # Numeric IK
//!
//! Levenberg-Marquardt damped least squares, projected onto the joint limits, from the rest
//! configuration and then from [`IkOptions::restarts`] random starts drawn uniformly within
//! the limits (`[-pi, pi]` for unlimited joints) by a `ChaCha8Rng` seeded with
//! [`IkOptions::seed`]. One step, with `e = target - tip(q)` and `J` the positional
//! Jacobian with the columns of joints at a limit that the step would push outward removed:
//!
//! ```text
//! dq = J^T (J J^T + lambda^2 I)^{-1} e,     q <- clamp(q + dq)
//! ```
//!
//! `lambda` shrinks after a step that reduces `|e|` and grows after one that does not; a
//! start gives up after [`IkOptions::max_iterations`] steps, when `lambda` exceeds
//! [`MAX_DAMPING`]` * reach`, or after [`STALL_STEPS`] steps in a row that each reduce
//! `|e|` by less than [`STALL_RATIO`] of it. The starts are the same for every call, so answers are
//! deterministic. Numeric IK finds solutions; it cannot prove that none exists, so a point
//! it reports unreachable may, rarely, be reachable from a start it did not try.

use fcgrasp_geometry::math::{self, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::chain::Finger;
use crate::joint::MovingAxis;

/// The initial damping `lambda`, as a fraction of the finger's reach.
pub const INITIAL_DAMPING: f64 = 1e-2;

/// The smallest damping, as a fraction of the reach (near a solution the step is then
/// Gauss-Newton).
pub const MIN_DAMPING: f64 = 1e-12;

/// A start is abandoned when the damping exceeds this fraction of the reach (no step
/// reduces the error: a local minimum or a limit).
pub const MAX_DAMPING: f64 = 1e3;

/// The largest change of one joint angle in one step (radians); longer steps are scaled
/// down.
pub const MAX_STEP: f64 = std::f64::consts::FRAC_PI_4;

/// A step that reduces the error by less than this fraction counts as stalled.
pub const STALL_RATIO: f64 = 1e-3;

/// A start is abandoned after this many stalled steps in a row (it is converging to a
/// point that is not on the target: a local minimum of the distance or a joint limit).
pub const STALL_STEPS: usize = 5;

/// Which solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IkMethod {
    /// The closed form when [`Finger::has_analytic_ik`], damped least squares otherwise.
    #[default]
    Auto,
    /// Always damped least squares.
    Numeric,
}

/// Options of the IK solvers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Position tolerance as a fraction of the finger's reach (default `1e-9`: for the
    /// Yaskawa finger, 1.7e-7 mm).
    pub tolerance: f64,
    /// Damped least-squares steps per start (default 100).
    pub max_iterations: usize,
    /// Random starts after the rest configuration (default 12).
    pub restarts: usize,
    /// Seed of the random starts (default 0).
    pub seed: u64,
    /// Two solutions closer than this in every joint (radians) are the same (default 1e-6).
    pub distinct: f64,
    /// Which solver (default [`IkMethod::Auto`]).
    pub method: IkMethod,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            tolerance: 1e-9,
            max_iterations: 100,
            restarts: 12,
            seed: 0,
            distinct: 1e-6,
            method: IkMethod::Auto,
        }
    }
}

/// Scratch buffers of the numeric solver.
#[derive(Debug, Default)]
struct Scratch {
    axes: Vec<MovingAxis>,
    columns: Vec<Vec3>,
    q: Vec<f64>,
    trial: Vec<f64>,
    step: Vec<f64>,
}

/// Solves the symmetric 3 x 3 system `a x = b` by Cramer's rule; `None` when singular.
fn solve3(a: &[[f64; 3]; 3], b: Vec3) -> Option<Vec3> {
    let det = math::dot(a[0], math::cross(a[1], a[2]));
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // Columns equal rows for a symmetric matrix.
    let x = math::dot(b, math::cross(a[1], a[2])) / det;
    let y = math::dot(a[0], math::cross(b, a[2])) / det;
    let z = math::dot(a[0], math::cross(a[1], b)) / det;
    let out = [x, y, z];
    math::is_finite(out).then_some(out)
}

impl Finger {
    /// The absolute position tolerance of `options` for this finger.
    pub fn ik_tolerance(&self, options: &IkOptions) -> f64 {
        options.tolerance * self.reach()
    }

    /// The starts of the numeric solver: the rest configuration, then `options.restarts`
    /// random ones.
    fn starts(&self, options: &IkOptions) -> Vec<Vec<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        let mut out = Vec::with_capacity(options.restarts + 1);
        out.push(self.rest().to_vec());
        for _ in 0..options.restarts {
            out.push(
                self.limits()
                    .iter()
                    .map(|l| {
                        let (lo, hi) = if l.is_bounded() {
                            (l.lower(), l.upper())
                        } else {
                            (
                                l.lower().max(-std::f64::consts::PI),
                                l.upper().min(std::f64::consts::PI),
                            )
                        };
                        if hi > lo {
                            rng.random_range(lo..=hi)
                        } else {
                            lo
                        }
                    })
                    .collect(),
            );
        }
        out
    }

    /// One damped least-squares run from `start`; the solution or `None`.
    fn dls(
        &self,
        target: Vec3,
        start: &[f64],
        tol: f64,
        options: &IkOptions,
        s: &mut Scratch,
    ) -> Option<Vec<f64>> {
        let n = self.dof();
        let limits = self.limits();
        s.q.clear();
        s.q.extend(start.iter().zip(limits).map(|(&q, l)| l.clamp(q)));
        let reach = self.reach();
        let mut lambda = INITIAL_DAMPING * reach;
        let mut tip = self.jacobian(&s.q, &mut s.axes, &mut s.columns);
        let mut e = math::sub(target, tip);
        let mut err = math::norm(e);
        let mut stalled = 0;
        for _ in 0..options.max_iterations {
            if err <= tol {
                return Some(s.q.clone());
            }
            if stalled >= STALL_STEPS {
                return None;
            }
            // Free joints: those not at a limit with the gradient pushing outward.
            let mut improved = false;
            while lambda <= MAX_DAMPING * reach {
                s.step.clear();
                s.step.resize(n, 0.0);
                let mut active = vec![true; n];
                let mut ok = false;
                for _pass in 0..=n {
                    let mut a = [[0.0; 3]; 3];
                    for (i, c) in s.columns.iter().enumerate() {
                        if !active.get(i).copied().unwrap_or(false) {
                            continue;
                        }
                        for r in 0..3 {
                            for k in 0..3 {
                                a[r][k] += c[r] * c[k];
                            }
                        }
                    }
                    for (r, row) in a.iter_mut().enumerate() {
                        row[r] += lambda * lambda;
                    }
                    let Some(y) = solve3(&a, e) else { break };
                    let mut blocked = false;
                    for i in 0..n {
                        let d = if active[i] {
                            math::dot(s.columns[i], y)
                        } else {
                            0.0
                        };
                        s.step[i] = d;
                        let (q, l) = (s.q[i], limits[i]);
                        if active[i] && ((q <= l.lower() && d < 0.0) || (q >= l.upper() && d > 0.0))
                        {
                            active[i] = false;
                            blocked = true;
                        }
                    }
                    if !blocked {
                        ok = true;
                        break;
                    }
                }
                if !ok {
                    lambda *= 4.0;
                    continue;
                }
                let longest = s.step.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
                let shrink = if longest > MAX_STEP {
                    MAX_STEP / longest
                } else {
                    1.0
                };
                s.trial.clear();
                s.trial.extend(
                    s.q.iter()
                        .zip(&s.step)
                        .zip(limits)
                        .map(|((&q, &d), l)| l.clamp(q + shrink * d)),
                );
                let t = self.fingertip_unchecked(&s.trial);
                let e_new = math::sub(target, t);
                let err_new = math::norm(e_new);
                if err_new < err {
                    std::mem::swap(&mut s.q, &mut s.trial);
                    lambda = (lambda / 3.0).max(MIN_DAMPING * reach);
                    improved = true;
                    break;
                }
                lambda *= 4.0;
            }
            if !improved {
                return None;
            }
            tip = self.jacobian(&s.q, &mut s.axes, &mut s.columns);
            e = math::sub(target, tip);
            let err_new = math::norm(e);
            stalled = if err - err_new < STALL_RATIO * err {
                stalled + 1
            } else {
                0
            };
            err = err_new;
        }
        (err <= tol).then(|| s.q.clone())
    }

    /// True when the target is certainly out of reach: farther than the reach from the
    /// first moving joint.
    fn beyond_reach(&self, target: Vec3, tol: f64) -> bool {
        math::norm(math::sub(target, self.pivot())) > self.reach() + tol
    }

    /// Every solution the numeric solver finds from its starts, distinct ones only, in the
    /// order found.
    pub fn ik_numeric(&self, target: Vec3, options: &IkOptions) -> Vec<Vec<f64>> {
        self.numeric_impl(target, options, false)
    }

    fn numeric_impl(&self, target: Vec3, options: &IkOptions, first_only: bool) -> Vec<Vec<f64>> {
        let tol = self.ik_tolerance(options);
        if !math::is_finite(target) || self.beyond_reach(target, tol) {
            return Vec::new();
        }
        let mut scratch = Scratch::default();
        let mut out: Vec<Vec<f64>> = Vec::new();
        for start in self.starts(options) {
            if let Some(q) = self.dls(target, &start, tol, options, &mut scratch) {
                let duplicate = out.iter().any(|s| {
                    s.iter()
                        .zip(&q)
                        .all(|(a, b)| (a - b).abs() <= options.distinct)
                });
                if !duplicate {
                    out.push(q);
                    if first_only {
                        break;
                    }
                }
            }
        }
        out
    }

    /// Every closed-form solution, or `None` when the finger has no closed form
    /// ([`Finger::has_analytic_ik`]).
    pub fn ik_analytic(&self, target: Vec3, options: &IkOptions) -> Option<Vec<Vec<f64>>> {
        let a = self.analytic()?;
        let tol = self.ik_tolerance(options);
        if !math::is_finite(target) || self.beyond_reach(target, tol) {
            return Some(Vec::new());
        }
        Some(
            a.solve(self, target, tol, options.distinct)
                .into_iter()
                .map(|q| q.to_vec())
                .collect(),
        )
    }

    /// All solutions for `target` (palm frame): every closed-form one, or those the numeric
    /// starts find (a sample when the finger is redundant).
    pub fn inverse_kinematics(&self, target: Vec3, options: &IkOptions) -> Vec<Vec<f64>> {
        match (options.method, self.ik_analytic(target, options)) {
            (IkMethod::Auto, Some(all)) => all,
            _ => self.ik_numeric(target, options),
        }
    }

    /// True when some solution exists (numeric: stops at the first one found). Agrees with
    /// `!inverse_kinematics(target, options).is_empty()`.
    pub fn reaches(&self, target: Vec3, options: &IkOptions) -> bool {
        match (options.method, self.ik_analytic(target, options)) {
            (IkMethod::Auto, Some(all)) => !all.is_empty(),
            _ => !self.numeric_impl(target, options, true).is_empty(),
        }
    }

    /// The solution nearest the rest configuration (Euclidean distance in joint space) among
    /// [`inverse_kinematics`](Self::inverse_kinematics), or `None`.
    pub fn ik_nearest_rest(&self, target: Vec3, options: &IkOptions) -> Option<Vec<f64>> {
        nearest(self.inverse_kinematics(target, options), self.rest())
    }
}

/// The configuration of `solutions` nearest `rest`.
pub(crate) fn nearest(solutions: Vec<Vec<f64>>, rest: &[f64]) -> Option<Vec<f64>> {
    let dist = |q: &[f64]| {
        q.iter()
            .zip(rest)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
    };
    solutions
        .into_iter()
        .min_by(|a, b| dist(a).total_cmp(&dist(b)))
}
