//! Searching for a grasp of a given quality (`--min-epsilon X`): a grasp counts only when
//! its Ferrari-Canny L1 epsilon is at least `X`, and the complete search answers "a grasp
//! with epsilon_l1 >= X, or a proof that none exists".
//!
//! Everything here is in the quality convention's wrench space
//! (`fcgrasp_quality::contact_wrenches`: cone edges of normal component 1, torques over
//! the torque scale), where the epsilon is the radius of the largest ball about the
//! origin inside the convex hull `conv(W_G)` of a grasp's primitive wrenches. Its support
//! function is `h_G(u) = max_{w in W_G} u.w`, and `epsilon_l1(G) = min_{|u| = 1} h_G(u)`.
//! Two facts make the search exact:
//!
//! 1. **A subset's epsilon is at most the union's.** `W_G` is a subset of the wrenches
//!    `W_N` of all the points of a node `N`, so `h_G <= h_N` and `epsilon(G) <=
//!    epsilon(N)`. A unit `u` with `h_N(u) < X` (checkable: one pass over `W_N`) proves
//!    that no grasp of the node counts, and the node is closed (`union_below`).
//! 2. **A low direction splits like a separating hyperplane.** When the node's search
//!    ends at a form-closure grasp `G` whose epsilon is below `X` (after the epsilon
//!    search has tried to raise it, `raise`), the direction `u` attaining it has every
//!    wrench of `G` at `u.w <= epsilon(G) < X`. Every grasp that counts has a wrench with
//!    `u.w >= X`, so some finger must take a point with `max_j u.w_pj` above the
//!    threshold `t = X (1 - EPSILON_SLACK)`: the node's cells are refined into the points
//!    above `t` and the rest, and the children are the ways to share the fingers out
//!    with at least one above (`crate::refine::Split::Quality`). `G` is in none of them,
//!    so the tree still terminates.
//!
//! The local minima's separating hyperplanes split with the floor too: a grasp that
//! counts has wrenches on both sides of `e` beyond `X` (`h_G(e) >= X` and `h_G(-e) >= X`
//! for the unit `e`), which is a stronger existence condition than form-closure's.
//!
//! A grasp counts when its epsilon is at least the threshold `X (1 - EPSILON_SLACK)`:
//! the relative slack keeps the proofs sound under the rounding of `u.w` (about 1e-16
//! relative) with room to spare.

use fcgrasp_closure::{ClosureTester, Verdict};
use fcgrasp_geometry::PointSet;
use fcgrasp_lp::LpSolver;
use fcgrasp_quality::{epsilon_l1, epsilon_l1_below, verify_below, Below, QualityError};
use fcgrasp_search::polish::{polish, Objective, PolishOptions, PolishStatus, QualityTable, Step};
use fcgrasp_search::{AllowedSets, Cancel, FeasibilityFilter, Neighborhood, Par, SearchError};
use fcgrasp_wrench::{Wrench, WrenchTable};

use crate::tree::{Cell, TreeError};

/// The relative slack of [`MinEpsilon::threshold`].
pub const EPSILON_SLACK: f64 = 1e-9;

/// Support points the union test (`union_below`) may add to its inner polytope before it
/// gives up (and the node is searched). A union whose epsilon is below the floor usually
/// shows it in its first few facets; one whose epsilon reaches the floor would need its
/// whole hull, which the budget declines to pay.
pub const UNION_EPSILON_POINTS: usize = 64;

/// A floor on the L1 epsilon of the grasps a search may return, with the object's wrenches
/// in the quality convention.
#[derive(Debug, Clone, Copy)]
pub struct MinEpsilon<'a> {
    /// The object's primitive wrenches in the quality convention (built with the closure
    /// table's torque scale).
    pub table: &'a QualityTable,
    /// The floor `X` (positive and finite).
    pub floor: f64,
}

impl MinEpsilon<'_> {
    /// The epsilon a grasp must reach to count, `X (1 - EPSILON_SLACK)`; also the splits'
    /// and the union test's threshold.
    pub fn threshold(&self) -> f64 {
        self.floor * (1.0 - EPSILON_SLACK)
    }

    /// The quality-convention wrenches of `points`, appended to `out`.
    fn gather(&self, points: impl IntoIterator<Item = usize>, out: &mut Vec<Wrench>) {
        for p in points {
            out.extend_from_slice(self.table.point(p));
        }
    }
}

fn quality_error(e: QualityError) -> TreeError {
    TreeError::Quality(e)
}

/// A proof, when the budget finds one, that the wrenches of all the points of `cells`
/// (an `n`-point object) have an L1 epsilon below the goal's threshold: then no grasp of
/// the node counts.
pub(crate) fn union_below(
    cells: &[Cell],
    goal: &MinEpsilon<'_>,
    n: usize,
) -> Result<Option<Below>, TreeError> {
    let mut ws = Vec::new();
    if cells.len() == 1 {
        goal.gather(cells[0].mask.points().iter().map(|&p| p as usize), &mut ws);
    } else {
        let mut seen = vec![false; n];
        for c in cells {
            for &p in c.mask.points() {
                if !std::mem::replace(&mut seen[p as usize], true) {
                    goal.gather([p as usize], &mut ws);
                }
            }
        }
    }
    below(&ws, goal)
}

/// [`union_below`] for every point some finger may take: the portfolio's first question.
pub(crate) fn allowed_union_below<F: FeasibilityFilter + ?Sized>(
    goal: &MinEpsilon<'_>,
    fingers: usize,
    filter: &F,
) -> Result<Option<Below>, TreeError> {
    let mut ws = Vec::new();
    let independent = filter.is_finger_independent();
    let allowed = |p: usize| {
        if independent {
            filter.allows(0, p)
        } else {
            (0..fingers).any(|f| filter.allows(f, p))
        }
    };
    goal.gather((0..goal.table.len()).filter(|&p| allowed(p)), &mut ws);
    below(&ws, goal)
}

fn below(ws: &[Wrench], goal: &MinEpsilon<'_>) -> Result<Option<Below>, TreeError> {
    if ws.is_empty() {
        return Ok(None);
    }
    epsilon_l1_below(ws, goal.threshold(), UNION_EPSILON_POINTS).map_err(quality_error)
}

/// What `raise` found.
#[derive(Debug)]
pub(crate) enum Raised {
    /// A grasp whose epsilon reaches the threshold, with its form-closure verdict.
    Reached {
        /// The grasp.
        grasp: Vec<usize>,
        /// Its closure verdict (form-closure).
        verdict: Verdict,
    },
    /// The epsilon search ended below the threshold at `grasp`, and `below` proves it: every
    /// wrench of `grasp` has `below.direction . w <= below.upper < threshold`.
    Short {
        /// The grasp.
        grasp: Vec<usize>,
        /// The proof.
        below: Below,
    },
    /// The epsilon search reached the threshold at a grasp the closure test, with its own
    /// tolerances, calls not form-closure (possible only for a floor near those
    /// tolerances): the grasp does not count, and its verdict's separating hyperplane
    /// splits the node as a local minimum's.
    NotClosure {
        /// The grasp.
        grasp: Vec<usize>,
        /// Its verdict (not form-closure).
        verdict: Verdict,
    },
}

/// Where the epsilon search of `raise` runs: the object, its tables, the points each
/// finger may take, and the budget.
pub(crate) struct RaiseSpace<'a, F: ?Sized> {
    pub(crate) set: &'a PointSet,
    pub(crate) table: &'a WrenchTable,
    pub(crate) allowed: &'a AllowedSets,
    pub(crate) filter: &'a F,
    pub(crate) deadline: Option<std::time::Instant>,
    pub(crate) cancel: Option<Cancel>,
    /// The epsilon search's most moves (0: the start's epsilon only).
    pub(crate) max_moves: usize,
}

/// From a form-closure grasp `start`, the epsilon search (`fcgrasp_search::polish`, within
/// the allowed sets) until the epsilon reaches the goal's threshold or no single-finger
/// move raises it; also returns the exact epsilons it computed.
pub(crate) fn raise<S: LpSolver, F: FeasibilityFilter + ?Sized>(
    space: &RaiseSpace<'_, F>,
    goal: &MinEpsilon<'_>,
    start: &[usize],
    tester: &mut ClosureTester<S>,
) -> Result<(Raised, usize), TreeError> {
    let threshold = goal.threshold();
    let options = PolishOptions {
        objective: Objective::EpsilonL1,
        neighborhood: Neighborhood::Auto,
        par: Par::Seq,
        deadline: space.deadline,
        cancel: space.cancel,
        target: Some(threshold),
        max_moves: space.max_moves,
        step: Step::First,
    };
    let r = polish(
        space.set,
        goal.table,
        space.allowed,
        space.filter,
        start,
        &options,
    )?;
    let mut evaluations = r.evaluations;
    let grasp = r.grasp;
    let mut ws = Vec::new();
    goal.gather(grasp.iter().copied(), &mut ws);
    let below = if r.status == PolishStatus::Reached {
        None
    } else {
        evaluations += 1;
        match epsilon_l1(&ws) {
            Ok(e) => {
                let b = Below {
                    upper: e.upper,
                    direction: e.certificate.direction,
                };
                verify_below(&ws, &b, threshold).then_some(b)
            }
            // The hull search could not resolve this set: any direction below the
            // threshold serves, and the full-budget test finds one when there is one;
            // without one, the grasp can be neither counted nor excluded.
            Err(QualityError::Unresolved) => {
                match epsilon_l1_below(&ws, threshold, usize::MAX).map_err(quality_error)? {
                    Some(b) => Some(b),
                    None => return Err(quality_error(QualityError::Unresolved)),
                }
            }
            Err(e) => return Err(quality_error(e)),
        }
    };
    if let Some(below) = below {
        return Ok((Raised::Short { grasp, below }, evaluations));
    }
    let verdict = tester
        .test_grasp(space.table, &grasp)
        .map_err(SearchError::from)?;
    let raised = if verdict.form_closure {
        Raised::Reached { grasp, verdict }
    } else {
        Raised::NotClosure { grasp, verdict }
    };
    Ok((raised, evaluations))
}
