//! The union test of [`TreeOptions::prune_union`](crate::TreeOptions::prune_union): do the
//! wrenches of a set of points together positively span R^6?
//!
//! Where they do not, no grasp drawn from those points is form-closure, and the tree prunes
//! the node (docs/tree.md). The portfolio asks it once of every point some finger may take,
//! which proves `no_solution` before any search.
//!
//! A subset that positively spans proves the union does. Cutting planes: a small seed
//! subset (below), and while the subset does not span, its separating direction `e` names
//! the wrench of the union with the largest `e.w`, which joins the subset. When no wrench of
//! the union has `e.w > tolerance` (the tree's base separation tolerance), `e` certifies
//! that the union does not span with that margin. When the wrench is already in the subset
//! (the closure test's tolerance is relative) or after [`UNION_ROUNDS`] rounds, the whole
//! union is tested. Unions of at most [`UNION_DIRECT`] wrenches are tested directly.
//!
//! Seeds: for a node's cells, per signed coordinate axis the extreme wrench of the point
//! whose wrench sum is extreme along it (one pass over the cells' points); for the
//! portfolio's question about all allowed points, the table's cached
//! [`WrenchTable::extremes`] that belong to the union (no pass at all).

use fcgrasp_closure::{ClosureOptions, ClosureTester};
use fcgrasp_lp::LpSolver;
use fcgrasp_search::{FeasibilityFilter, SearchError};
use fcgrasp_wrench::{Wrench, WrenchTable};

use crate::tree::Cell;
use fcgrasp_math::vec6::dot;

/// Unions of at most this many wrenches are tested directly; larger ones first by cutting
/// planes on a small subset (a positively spanning subset settles it at a fraction of the
/// cost of an LP over thousands of wrenches), see [`UNION_ROUNDS`].
pub const UNION_DIRECT: usize = 64;

/// The most cutting-plane rounds of a union test (each one closure test on a subset of at
/// most `12 + UNION_ROUNDS` wrenches and one pass over the union) before the whole union is
/// tested.
pub const UNION_ROUNDS: usize = 24;

/// The union test's closure tester and buffers (reused across tests).
#[derive(Debug)]
pub(crate) struct UnionTest<S: LpSolver> {
    tester: ClosureTester<S>,
    wrenches: Vec<Wrench>,
    points: Vec<usize>,
    chosen: Vec<usize>,
}

impl<S: LpSolver + Clone> UnionTest<S> {
    pub(crate) fn new(solver: S, closure: ClosureOptions) -> Self {
        UnionTest {
            tester: ClosureTester::with_options(solver, closure),
            wrenches: Vec::new(),
            points: Vec::new(),
            chosen: Vec::new(),
        }
    }

    /// Tests with `closure` from now on (a new tester when it differs from the current
    /// one's options).
    pub(crate) fn set_closure(&mut self, closure: ClosureOptions) {
        if *self.tester.options() != closure {
            self.tester = ClosureTester::with_options(self.tester.solver().clone(), closure);
        }
    }

    /// Do the wrenches of all points of the cells (of an `n`-point object) together
    /// positively span R^6? Also returns the number of closure tests run.
    pub(crate) fn cells_span(
        &mut self,
        cells: &[Cell],
        table: &WrenchTable,
        n: usize,
        tolerance: f64,
    ) -> Result<(bool, usize), SearchError> {
        self.points.clear();
        if cells.len() == 1 {
            self.points
                .extend(cells[0].mask.points().iter().map(|&p| p as usize));
        } else {
            let mut seen = vec![false; n];
            for c in cells {
                for &p in c.mask.points() {
                    if !std::mem::replace(&mut seen[p as usize], true) {
                        self.points.push(p as usize);
                    }
                }
            }
        }
        if self.points.len() * table.per_point() <= UNION_DIRECT {
            return self.whole(table, 0);
        }
        // One pass: the points with the largest and smallest wrench sum per axis.
        let first = self.points.first().copied().unwrap_or(0);
        let mut hi = [(first, f64::NEG_INFINITY); 6];
        let mut lo = [(first, f64::INFINITY); 6];
        for &p in &self.points {
            let s = table.sum(p);
            for a in 0..6 {
                if s[a] > hi[a].1 {
                    hi[a] = (p, s[a]);
                }
                if s[a] < lo[a].1 {
                    lo[a] = (p, s[a]);
                }
            }
        }
        let m = table.per_point();
        self.chosen.clear();
        for a in 0..6 {
            for (sign, p) in [(1.0, hi[a].0), (-1.0, lo[a].0)] {
                let j = argmax_by(table.point(p), |w| sign * w[a]).0;
                let i = p * m + j;
                if !self.chosen.contains(&i) {
                    self.chosen.push(i);
                }
            }
        }
        self.rounds(table, tolerance)
    }

    /// Do the wrenches of every point some finger may take (`filter.allows`) positively span
    /// R^6? Also returns the number of closure tests run. Every grasp of `fingers` fingers
    /// that `filter` allows draws its wrenches from this union.
    pub(crate) fn allowed_span<F: FeasibilityFilter + ?Sized>(
        &mut self,
        table: &WrenchTable,
        fingers: usize,
        filter: &F,
        tolerance: f64,
    ) -> Result<(bool, usize), SearchError> {
        let n = table.len();
        let asked = if filter.is_finger_independent() {
            1
        } else {
            fingers
        };
        self.points.clear();
        self.points
            .extend((0..n).filter(|&p| (0..asked).any(|f| filter.allows(f, p))));
        if self.points.is_empty() {
            // No finger may take any point (a hand out of reach, or a palm in the object):
            // the empty set spans nothing.
            return Ok((false, 0));
        }
        let m = table.per_point();
        if self.points.len() * m <= UNION_DIRECT {
            return self.whole(table, 0);
        }
        self.chosen.clear();
        let all = self.points.len() == n;
        for &i in table.extremes() {
            let in_union = all || self.points.binary_search(&(i / m)).is_ok();
            if in_union && !self.chosen.contains(&i) {
                self.chosen.push(i);
            }
        }
        if self.chosen.is_empty() {
            // No extreme wrench lies in the union: seed the rounds with its first point's.
            let first = self.points[0] * m;
            self.chosen.extend(first..first + m);
        }
        self.rounds(table, tolerance)
    }

    /// The cutting-plane rounds from the seed subset `self.chosen` (indices into
    /// `table.all()`) over the union `self.points`.
    fn rounds(
        &mut self,
        table: &WrenchTable,
        tolerance: f64,
    ) -> Result<(bool, usize), SearchError> {
        let all = table.all();
        let mut tests = 0;
        for _ in 0..UNION_ROUNDS {
            self.wrenches.clear();
            self.wrenches
                .extend(self.chosen.iter().filter_map(|&i| all.get(i).copied()));
            tests += 1;
            let v = self.tester.test(&self.wrenches)?;
            if v.form_closure {
                return Ok((true, tests));
            }
            let e = v.separating_hyperplane;
            let (i, d) = most_beyond(&self.points, table, &e);
            if d <= tolerance {
                // Every wrench of the union has `e.w <= tolerance`: no grasp drawn from it
                // is form-closure with the tree's margin (docs/tree.md).
                return Ok((false, tests));
            }
            if self.chosen.contains(&i) {
                break;
            }
            self.chosen.push(i);
        }
        self.whole(table, tests)
    }

    /// One closure test on the whole union, after `tests` others.
    fn whole(&mut self, table: &WrenchTable, tests: usize) -> Result<(bool, usize), SearchError> {
        self.wrenches.clear();
        for &p in &self.points {
            self.wrenches.extend_from_slice(table.point(p));
        }
        let s = self.tester.summary(&self.wrenches)?;
        Ok((s.form_closure, tests + 1))
    }
}

/// The wrench of `points` (an index into `table.all()`) with the largest `e.w`, and that
/// value.
fn most_beyond(points: &[usize], table: &WrenchTable, e: &Wrench) -> (usize, f64) {
    let m = table.per_point();
    let mut best = (0, f64::NEG_INFINITY);
    for &p in points {
        let (j, d) = argmax_by(table.point(p), |w| dot(w, e));
        if d > best.1 {
            best = (p * m + j, d);
        }
    }
    best
}

/// The index and value of the largest `f(w)` over `ws` (the first on ties; `(0, -inf)` when
/// empty).
fn argmax_by(ws: &[Wrench], f: impl Fn(&Wrench) -> f64) -> (usize, f64) {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, w) in ws.iter().enumerate() {
        let v = f(w);
        if v > best.1 {
            best = (i, v);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::{TreeOptions, TreeSearch};
    use fcgrasp_geometry::generators::random::cone_cloud;
    use fcgrasp_geometry::{Neighbors, PointSet};
    use fcgrasp_lp::builtin::Builtin;
    use fcgrasp_search::PointMask;
    use fcgrasp_wrench::{ContactModel, TorqueScale};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Case `case`'s table: a third frictionless (70 to 120 points), the rest frictional
    /// (12 to 40 points, 4 to 8 cone sides), normals within 60 to 180 degrees of +z, so
    /// that some unions span and some do not.
    fn case_table(case: usize, rng: &mut ChaCha8Rng) -> WrenchTable {
        let frictionless = case % 3 == 0;
        let n = if frictionless {
            rng.random_range(70..120)
        } else {
            rng.random_range(12..40)
        };
        let aperture = [60.0, 95.0, 140.0, 180.0][case % 4];
        let (positions, normals) = cone_cloud(n, aperture, rng);
        let set = PointSet::new(positions, normals, Neighbors::empty(n).unwrap()).unwrap();
        let model = if frictionless {
            ContactModel::Frictionless
        } else {
            ContactModel::frictional(0.3, rng.random_range(4..9)).unwrap()
        };
        WrenchTable::new(&set, model, TorqueScale::Auto).unwrap()
    }

    /// One closure test on the wrenches of `points`.
    fn full_test(table: &WrenchTable, points: &[usize]) -> bool {
        let mut w = Vec::new();
        table.gather(points, &mut w);
        ClosureTester::new(Builtin)
            .summary(&w)
            .unwrap()
            .form_closure
    }

    /// The cutting-plane union test agrees with one closure test on the whole union, on
    /// unions that span and unions that do not, one cell or two overlapping ones.
    #[test]
    fn union_test_agrees_with_the_full_closure_test() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let options = TreeOptions::default();
        let mut union = UnionTest::new(Builtin, options.search.closure);
        let (mut yes, mut no) = (0, 0);
        for case in 0..60 {
            let table = case_table(case, &mut rng);
            let n = table.len();
            let mut pick = |keep: f64| {
                Arc::new(PointMask::from_points(
                    n,
                    (0..n).filter(|_| rng.random_bool(keep)),
                ))
            };
            let cells = if case % 2 == 0 {
                vec![Cell {
                    mask: pick(0.8),
                    fingers: vec![0],
                }]
            } else {
                vec![
                    Cell {
                        mask: pick(0.5),
                        fingers: vec![0],
                    },
                    Cell {
                        mask: pick(0.5),
                        fingers: vec![1],
                    },
                ]
            };
            let (spans, tests) = union
                .cells_span(&cells, &table, n, options.side_tolerance)
                .unwrap();
            let mut points: Vec<usize> = cells
                .iter()
                .flat_map(|c| c.mask.points().iter().map(|&p| p as usize))
                .collect();
            points.sort_unstable();
            points.dedup();
            assert_eq!(spans, full_test(&table, &points), "case {case}");
            assert!(tests >= 1);
            if spans {
                yes += 1;
            } else {
                no += 1;
            }
        }
        assert!(yes >= 10 && no >= 10, "spanning {yes}, not spanning {no}");
    }

    /// The closure options a run brings replace the tester's (the searcher is built
    /// without options).
    #[test]
    fn the_runs_closure_options_reach_the_union_tester() {
        let mut union = UnionTest::new(Builtin, ClosureOptions::default());
        let mut options = ClosureOptions {
            fast_path: false,
            ..ClosureOptions::default()
        };
        options.tolerances.certificate = 1e-7;
        union.set_closure(options);
        assert_eq!(*union.tester.options(), options);
        union.set_closure(ClosureOptions::default());
        assert_eq!(*union.tester.options(), ClosureOptions::default());
    }

    /// Finger `f` may take the points `p` with `(p + f) % period != 0`; `shared` makes every
    /// finger finger 0.
    struct Stripes {
        period: usize,
        shared: bool,
    }

    impl FeasibilityFilter for Stripes {
        fn allows(&self, finger: usize, point: usize) -> bool {
            let f = if self.shared { 0 } else { finger };
            (point + f) % self.period != 0
        }
        fn is_finger_independent(&self) -> bool {
            self.shared
        }
    }

    /// The portfolio's union test over the allowed points (seeded by the table's cached
    /// extremes) agrees with one closure test on those points, with and without a filter.
    #[test]
    fn allowed_union_test_agrees_with_the_full_closure_test() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let options = TreeOptions::default();
        let mut tree = TreeSearch::new(Builtin);
        let (mut yes, mut no) = (0, 0);
        for case in 0..48 {
            let table = case_table(case, &mut rng);
            let filter = Stripes {
                period: [usize::MAX, 2, 3][case % 3],
                shared: case % 2 == 0,
            };
            let fingers = 3;
            let (spans, tests) = tree
                .allowed_union_spans(&table, fingers, &filter, &options)
                .unwrap();
            let asked = if filter.shared { 1 } else { fingers };
            let points: Vec<usize> = (0..table.len())
                .filter(|&p| (0..asked).any(|f| filter.allows(f, p)))
                .collect();
            assert_eq!(spans, full_test(&table, &points), "case {case}");
            assert!(tests >= 1);
            if spans {
                yes += 1;
            } else {
                no += 1;
            }
        }
        assert!(yes >= 8 && no >= 8, "spanning {yes}, not spanning {no}");
    }
}
