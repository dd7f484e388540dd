//! Branch and bound over a step's candidates: bounds on `||PQ||` without a closure test,
//! and directions learned from the tests already run.
//!
//! # The bound
//!
//! A candidate grasp has primitive wrenches `w_1 .. w_k`, centroid `P` (`||PO|| = ||P|| > 0`)
//! and ray direction `u = -P / ||P||`. Its exit point `Q = P + ||PQ|| u` lies in the hull of
//! the wrenches, so for every unit `a` with `a.u > 0` the support `h(a) = max_i a.w_i` gives
//!
//! ```text
//!     a.P + ||PQ|| (a.u) = a.Q <= h(a)     so     ||PQ|| <= (h(a) - a.P) / (a.u)
//! ```
//!
//! and for `a = u`: `||PQ|| <= h(u) + ||P||`. Each such quotient is `>= 0` because `P` is the
//! mean of the wrenches (`h(a) >= a.P`). [`pq_bound`] takes the smallest over `u` and given
//! directions with exact supports; a heuristic turns it into a bound on its index
//! ([`Heuristic::lower_bound`]). The bound is tight for the direction of the facet that the
//! ray leaves through: the closure test's LP optimum `x` gives `a = x / ||x||` with equality.
//!
//! # One step's branch and bound
//!
//! A candidate moves finger `f` of the current grasp (points `g_1 .. g_n`, wrench sum `S`)
//! to point `p`. Its supports split by point: `h(a) = max(max_{j != f} h_{g_j}(a), h_p(a))`,
//! so for a fixed direction the grasp's part is computed once per finger and only
//! `h_p(a)` (one pass over the point's `m` wrenches) per candidate; `a.P` is
//! `(a.S - a.s_{g_f} + a.s_p) / k` from the per-point sums `s`. For `a = u`, which differs
//! per candidate, each point's wrenches are replaced by their ball
//! ([`WrenchTable::radius`](fcgrasp_wrench::WrenchTable::radius)): `h_q(u) <= c_q.u + r_q`
//! with `c_q = s_q / m`, one dot product per point.
//!
//! The search ranks every candidate by its bound (the `u` ball and the search's recent facet
//! normals), tests the [`BOUND_BATCH`] candidates of smallest bound, and adds the facet
//! normals ([`ClosureTester::facet_normal`](fcgrasp_closure::ClosureTester::facet_normal))
//! of the [`LEARNED_PER_BATCH`] best of them as directions that tighten the bounds of the
//! rest. It stops when no remaining candidate's bound can beat the best index found in the
//! search's total order (index on the tie grid, then finger, then point). Every bound is
//! valid, so the answer is that of testing every candidate; the batches and learned
//! directions depend only on the candidates' bounds and indices, so neither the answer nor
//! the test count depends on the thread count.
//!
//! On the cell neighbourhood of 5 contacts x 20 cone edges on `airfoil` (about 7700
//! candidates a step) they cut the closure tests of the `popq_step` example's two searches
//! from 5,110 to 105 (docs/search.md).

use fcgrasp_math::vec6::{dot, squared_norm_paired};
use fcgrasp_wrench::{Wrench, WrenchTable};

use std::sync::atomic::{AtomicU64, Ordering as AtomicOrdering};

use crate::heuristic::Heuristic;
use crate::local::sum_after_move;

/// Closure tests per batch of the branch and bound (the first [`LEARNED_PER_BATCH`] of
/// each batch's best teach the bounds a direction).
pub const BOUND_BATCH: usize = 4;

/// How many facet normals of each batch's best candidates join the bound's directions.
pub const LEARNED_PER_BATCH: usize = 2;

/// How many recent facet normals of the search's own grasps seed a step's directions.
pub const BOUND_DIRECTIONS: usize = 4;

/// A round of bound updates remembers each point's exact support per direction, shared by
/// the fingers that move there, when it updates at least this many candidates per point of
/// the object.
pub const MEMO_MIN_SHARE: f64 = 1.0;

/// A direction `a` is used only when `a.u` exceeds this (nearly orthogonal directions
/// bound nothing and divide by almost zero).
pub const MIN_DIRECTION_COSINE: f64 = 1e-3;

/// The upper bound on `||PQ||` of wrenches with centroid `centroid` (`po = ||centroid||`)
/// from the exact supports along the ray direction `u` and `directions` (unit vectors; see
/// the [module docs](self)). `+inf` when `po` is not positive and finite or there are no
/// wrenches (no bound).
pub fn pq_bound(po: f64, centroid: &Wrench, wrenches: &[Wrench], directions: &[Wrench]) -> f64 {
    if !(po > 0.0 && po.is_finite()) || wrenches.is_empty() {
        return f64::INFINITY;
    }
    let u = centroid.map(|v| -v / po);
    let mut reach = support(wrenches, &u) + po;
    for a in directions {
        let au = dot(a, &u);
        if au > MIN_DIRECTION_COSINE {
            reach = reach.min((support(wrenches, a) - dot(a, centroid)) / au);
        }
    }
    reach
}

/// `max_i a.w_i`, in four independent chains (a point's cone edges are a few dozen
/// wrenches; one chain of maxima would wait on each dot product in turn).
#[inline]
fn support(wrenches: &[Wrench], a: &Wrench) -> f64 {
    let mut h = [f64::NEG_INFINITY; 4];
    let mut quads = wrenches.chunks_exact(4);
    for q in &mut quads {
        for l in 0..4 {
            h[l] = h[l].max(dot(a, &q[l]));
        }
    }
    for w in quads.remainder() {
        h[0] = h[0].max(dot(a, w));
    }
    h[0].max(h[1]).max(h[2].max(h[3]))
}

/// A candidate of a branch-and-bound step: finger `finger` moves to `point`, whose index is
/// at least `lb` (from `||PQ|| <= reach` at `||PO|| = po`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ranked {
    pub(crate) lb: f64,
    reach: f64,
    po: f64,
    pub(crate) finger: u32,
    pub(crate) point: u32,
}

/// A bound direction with the current grasp's part of its supports.
#[derive(Debug, Clone)]
struct Direction {
    a: Wrench,
    /// Per finger `f`: `a.S - a.s_{g_f}`.
    base: Vec<f64>,
    /// Per finger `f`: `max_{j != f} h_{g_j}(a)` (`-inf` for one finger).
    others: Vec<f64>,
}

/// The bounds of one step's candidates (see the [module docs](self)).
#[derive(Debug)]
pub(crate) struct StepBounds<'a> {
    table: &'a WrenchTable,
    grasp: &'a [usize],
    sum: &'a Wrench,
    k: f64,
    /// `1 / (m k)`: `c_q . S' / (m k) = s_q . S' / (m k)`.
    inv_mk: f64,
    directions: Vec<Direction>,
    /// The exact supports `h_p(a)` of the directions of the pass in progress from
    /// `memo_first` on, per point (as f64 bits; NaN: not computed yet), shared by the
    /// candidates that move different fingers to one point. Empty when the pass covers too
    /// few candidates per point to pay for it ([`StepBounds::start_pass`]).
    memo: Vec<AtomicU64>,
    memo_first: usize,
}

impl<'a> StepBounds<'a> {
    /// The bounds for moves of `grasp` (its wrenches sum to `sum`, `k` of them), with the
    /// given starting directions (unit vectors).
    pub(crate) fn new(
        table: &'a WrenchTable,
        grasp: &'a [usize],
        sum: &'a Wrench,
        k: f64,
        directions: &[Wrench],
    ) -> Self {
        let mut b = StepBounds {
            table,
            grasp,
            sum,
            k,
            inv_mk: 1.0 / (table.per_point() as f64 * k),
            directions: Vec::new(),
            memo: Vec::new(),
            memo_first: 0,
        };
        for a in directions {
            b.learn(a);
        }
        b
    }

    /// The number of directions so far.
    pub(crate) fn directions(&self) -> usize {
        self.directions.len()
    }

    /// Adds direction `a` (a unit vector).
    pub(crate) fn learn(&mut self, a: &Wrench) {
        let t = self.table;
        let a_sum = dot(a, self.sum);
        let supports: Vec<f64> = self.grasp.iter().map(|&g| support(t.point(g), a)).collect();
        let n = self.grasp.len();
        let others = (0..n)
            .map(|f| {
                (0..n)
                    .filter(|&j| j != f)
                    .fold(f64::NEG_INFINITY, |h, j| h.max(supports[j]))
            })
            .collect();
        let base = self
            .grasp
            .iter()
            .map(|&g| a_sum - dot(a, t.sum(g)))
            .collect();
        self.directions.push(Direction {
            a: *a,
            base,
            others,
        });
    }

    /// The candidate moving finger `f` to point `p`, bounded by the `u` ball and every
    /// direction so far.
    pub(crate) fn rank<H: Heuristic>(&self, heuristic: &H, f: u32, p: u32) -> Option<Ranked> {
        let (fu, pu) = (f as usize, p as usize);
        let t = self.table;
        // The same arithmetic as `po_after_move`.
        let s = sum_after_move(t, self.grasp, self.sum, fu, pu);
        let po = squared_norm_paired(&s).sqrt() / self.k;
        let mut r = Ranked {
            lb: f64::NEG_INFINITY,
            reach: f64::INFINITY,
            po,
            finger: f,
            point: p,
        };
        if !(po > 0.0 && po.is_finite()) {
            r.lb = heuristic.lower_bound(po, f64::INFINITY)?;
            return Some(r);
        }
        // h(u) <= max_q (c_q . u + r_q), c_q . u = -(s_q . S') / (m k po).
        let ball = |q: usize| t.radius(q) - dot(t.sum(q), &s) * self.inv_mk / po;
        let mut hu = ball(pu);
        for (j, &g) in self.grasp.iter().enumerate() {
            if j != fu {
                hu = hu.max(ball(g));
            }
        }
        r.reach = hu + po;
        r.lb = heuristic.lower_bound(po, r.reach)?;
        // The balls alone (no exact support): most candidates are pruned by the first
        // batch's best, and those left get the exact supports then.
        self.update(heuristic, &mut r, 0, f64::NEG_INFINITY);
        Some(r)
    }

    /// Tightens `r.reach` by the directions from `first` on, and its bound with it. A
    /// candidate whose bound already exceeds `enough` (the best index found) with `p`'s ball
    /// in place of its exact support is left at that bound, which prunes it.
    pub(crate) fn update<H: Heuristic>(
        &self,
        heuristic: &H,
        r: &mut Ranked,
        first: usize,
        enough: f64,
    ) {
        if !(r.po > 0.0 && r.po.is_finite()) {
            return;
        }
        let (fu, pu) = (r.finger as usize, r.point as usize);
        let sp = self.table.sum(pu);
        let (m, rp) = (self.table.per_point() as f64, self.table.radius(pu));
        let mut reach = r.reach;
        // Directions where the ball leaves the bound in doubt: (direction, a.P, a.u).
        let mut exact = [(0usize, 0.0, 0.0); 8];
        let mut doubt = 0;
        for (i, d) in self.directions.iter().enumerate().skip(first) {
            let a_sp = dot(&d.a, sp);
            let ap = (d.base[fu] + a_sp) / self.k;
            let au = -ap / r.po;
            if au > MIN_DIRECTION_COSINE {
                // h_p(a) <= a.c_p + r_p: when the other fingers reach that far, h is theirs.
                let ball = a_sp / m + rp;
                let others = d.others[fu];
                reach = reach.min((others.max(ball) - ap) / au);
                if ball > others {
                    if doubt < exact.len() {
                        exact[doubt] = (i, ap, au);
                        doubt += 1;
                    } else {
                        reach = reach.min(self.exact_term(r, i, ap, au));
                    }
                }
            }
        }
        let cheap = heuristic.lower_bound(r.po, reach);
        if doubt > 0 && !cheap.is_some_and(|lb| lb > enough) {
            for &(i, ap, au) in &exact[..doubt] {
                let d = &self.directions[i];
                let h = d.others[fu].max(self.point_support(i, pu));
                reach = reach.min((h - ap) / au);
            }
        }
        r.reach = reach;
        if let Some(lb) = heuristic.lower_bound(r.po, reach) {
            r.lb = r.lb.max(lb);
        }
    }

    /// `(h(a) - a.P) / (a.u)` of direction `i` for candidate `r` with the exact support.
    fn exact_term(&self, r: &Ranked, i: usize, ap: f64, au: f64) -> f64 {
        let d = &self.directions[i];
        let h = d.others[r.finger as usize].max(self.point_support(i, r.point as usize));
        (h - ap) / au
    }

    /// Prepares a pass of [`update`](Self::update)s over `candidates` candidates with the
    /// directions from `first` on: point supports are remembered when the candidates are at
    /// least [`MEMO_MIN_SHARE`] of the points (a `cell` step's first passes, where each point
    /// is a candidate for several fingers).
    pub(crate) fn start_pass(&mut self, first: usize, candidates: usize) {
        let points = self.table.len();
        let dirs = self.directions.len().saturating_sub(first);
        self.memo.clear();
        self.memo_first = first;
        if candidates as f64 >= MEMO_MIN_SHARE * points as f64 {
            let unknown = f64::NAN.to_bits();
            self.memo
                .extend((0..points * dirs).map(|_| AtomicU64::new(unknown)));
        }
    }

    /// `h_p(a)` of direction `i` at point `p`, remembered for the pass when it can be.
    fn point_support(&self, i: usize, p: usize) -> f64 {
        let compute = || support(self.table.point(p), &self.directions[i].a);
        let Some(slot) = i
            .checked_sub(self.memo_first)
            .and_then(|j| self.memo.get(j * self.table.len() + p))
        else {
            return compute();
        };
        // Racing threads store the same value, so relaxed order suffices.
        let known = f64::from_bits(slot.load(AtomicOrdering::Relaxed));
        if !known.is_nan() {
            return known;
        }
        let h = compute();
        slot.store(h.to_bits(), AtomicOrdering::Relaxed);
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heuristic::PoMinusPq;
    use fcgrasp_closure::ClosureTester;
    use fcgrasp_lp::builtin::Builtin;
    use fcgrasp_math::vec6::add_into;
    use fcgrasp_wrench::{ContactModel, TorqueScale};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random unit vector.
    fn unit(rng: &mut ChaCha8Rng) -> Wrench {
        let v: Wrench = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = dot(&v, &v).sqrt();
        v.map(|x| x / n)
    }

    /// Every candidate's bound, from the balls, the starting directions, directions
    /// learned from other candidates' facets and (with its exact supports, remembered
    /// across fingers, or only its ball, as `enough` decides) never exceeds its index from
    /// a closure test; and a candidate's own facet makes the bound tight.
    #[test]
    fn step_bounds_never_exceed_the_index_and_own_facets_are_tight() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut tested = 0;
        for (trial, (n, fingers)) in [(30, 4), (40, 5), (25, 3)].into_iter().enumerate() {
            let positions: Vec<[f64; 3]> = (0..n)
                .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
                .collect();
            let model = if trial == 2 {
                ContactModel::Frictionless
            } else {
                ContactModel::frictional(0.3, 6).unwrap()
            };
            let table =
                WrenchTable::from_contacts(&positions, &positions, model, TorqueScale::Auto)
                    .unwrap();
            let grasp: Vec<usize> = (0..fingers).collect();
            let k = (fingers * table.per_point()) as f64;
            let mut sum = [0.0; 6];
            for &g in &grasp {
                add_into(&mut sum, table.sum(g));
            }
            let start = [unit(&mut rng), unit(&mut rng)];
            let mut bounds = StepBounds::new(&table, &grasp, &sum, k, &start);
            let mut tester = ClosureTester::new(Builtin);
            let mut index = |f: usize, p: usize| {
                let mut g = grasp.clone();
                g[f] = p;
                let s = tester.summary_grasp(&table, &g).unwrap();
                (PoMinusPq.index(s.po, Some(&s)), tester.facet_normal(), s)
            };
            // Learn the facets of a few candidates, as the branch and bound does.
            for p in fingers..fingers + 3 {
                if let (_, Some(e), _) = index(0, p) {
                    bounds.learn(&e);
                }
            }
            // Remember point supports (the candidates below share points across fingers).
            bounds.start_pass(0, usize::MAX);
            for f in 0..fingers {
                for p in fingers..n {
                    let (truth, own, s) = index(f, p);
                    let mut r = bounds.rank(&PoMinusPq, f as u32, p as u32).unwrap();
                    assert!(r.lb <= truth, "ball bound {} above index {truth}", r.lb);
                    for enough in [f64::INFINITY, truth - 0.5, f64::NEG_INFINITY] {
                        let mut q = r;
                        bounds.update(&PoMinusPq, &mut q, 0, enough);
                        assert!(q.lb <= truth, "bound {} above index {truth}", q.lb);
                        assert!(q.lb >= r.lb);
                    }
                    if let (Some(e), Some(_)) = (own, s.pq) {
                        let first = bounds.directions();
                        bounds.learn(&e);
                        bounds.update(&PoMinusPq, &mut r, first, f64::INFINITY);
                        assert!(r.lb <= truth, "bound {} above index {truth}", r.lb);
                        let centroid = sum_after_move(&table, &grasp, &sum, f, p).map(|x| x / k);
                        let u_dot_e = -dot(&e, &centroid);
                        if u_dot_e > MIN_DIRECTION_COSINE * r.po {
                            assert!(
                                r.lb >= truth - 1e-7 * (1.0 + truth.abs()),
                                "{} {truth}",
                                r.lb
                            );
                            tested += 1;
                        }
                        bounds.directions.pop();
                    }
                }
            }
        }
        assert!(tested > 50, "only {tested} tight cases");
    }
}
