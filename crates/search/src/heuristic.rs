//! The performance indices the local search minimises (thesis section 3.2).

use fcgrasp_closure::Summary;

/// The width of a tie: indices whose [`tie_key`]s are equal are ties, broken by the lowest
/// finger, then the lowest point (or the earliest start or child).
///
/// Indices live in the normalised wrench space (forces of normal component 1, torques
/// divided by the torque scale, by default the object's radius), so an object scaled by
/// any factor has the same indices up to rounding. Exact ties (the faces of a box, the
/// rings of a revolved object) then differ only in their last bits, and a plain `<` would
/// break them by rounding noise: the box at x 1e-9 got another grasp than at x 1. On a grid
/// of 2^-30 (about 9.3e-10, far above the noise of about 1e-15 and far below any
/// difference a search should act on) the tie is seen as one, at every scale.
pub const TIE_GRID: f64 = 1.0 / (1u64 << 30) as f64;

/// The cell of `x` on the [`TIE_GRID`]: `round(x / TIE_GRID)`, a monotone key (division by
/// a power of two is exact). The searches compare indices only through it. The cells are
/// centred on the grid's points, so the values that exact ties cluster at (0 above all:
/// `||PO|| - ||PQ||` of a grasp whose ray exits where it starts) lie mid-cell, and noise
/// of either sign keeps them in one.
#[inline]
pub fn tie_key(x: f64) -> f64 {
    (x / TIE_GRID).round()
}

/// A performance index: smaller means closer to form-closure.
///
/// The search evaluates the index of every candidate grasp each iteration and takes the
/// strictly smallest (on the [`TIE_GRID`]). `po` is `||PO||`, the distance from the centroid `P` of the
/// candidate's primitive wrenches to the origin, computed incrementally from per-point
/// wrench sums (no LP). When [`needs_closure_test`](Self::needs_closure_test) is true, the
/// search also runs the closure test on every candidate and passes its [`Summary`].
pub trait Heuristic: Sync + Send {
    /// A short stable name (`po`, `po-pq`).
    fn name(&self) -> &'static str;

    /// Does [`index`](Self::index) need a closure test per candidate?
    fn needs_closure_test(&self) -> bool;

    /// The index of a candidate with centroid distance `po` and, when asked for, its
    /// closure summary.
    fn index(&self, po: f64, summary: Option<&Summary>) -> f64;

    /// True when the heuristic needs no closure test and `index(po, None)` is a
    /// non-decreasing function of `po`. The `cell` scan then ranks candidates by the
    /// squared centroid norm `||S||^2` (no square root or division per candidate) and
    /// computes the index of the winner only. The default, `false`, is always correct.
    fn increasing_in_po(&self) -> bool {
        false
    }

    /// A lower bound on the index of every candidate with `||PO|| = po` whose `||PQ||` is at
    /// most `pq_max`, without a closure test. The search bounds `||PQ||` from supporting
    /// half-spaces of the candidate's wrenches ([`crate::bound`]) and uses this to skip the
    /// tests of candidates that cannot win (branch and bound). It must never exceed
    /// [`index`](Self::index) of such a candidate, including when its closure test's
    /// `||PO||` and `||PQ||` differ from `po` and the bound by rounding, or its `pq` is
    /// `None` (`-inf` is always allowed). The default, `None`, says the heuristic has no
    /// bound: the search then tests every candidate. A heuristic returns `None` for every
    /// candidate or for none.
    fn lower_bound(&self, po: f64, pq_max: f64) -> Option<f64> {
        let _ = (po, pq_max);
        None
    }
}

/// `||PO||`, the thesis's default (Step 4): the search pulls the centroid of the primitive
/// wrenches toward the origin. Costs a few additions per candidate.
#[derive(Debug, Clone, Copy, Default)]
pub struct Po;

impl Heuristic for Po {
    fn name(&self) -> &'static str {
        "po"
    }
    fn needs_closure_test(&self) -> bool {
        false
    }
    fn index(&self, po: f64, _summary: Option<&Summary>) -> f64 {
        po
    }
    fn increasing_in_po(&self) -> bool {
        true
    }
}

/// `||PO|| - ||PQ||` (section 3.2, Example 7): negative exactly for form-closure grasps,
/// it measures how far a grasp is from (or how deep it is into) form-closure. One closure
/// test per candidate.
///
/// When the ray never leaves the hull's affine span (`pq` is `None`: the wrenches do not
/// span R^6 and `O` is off their affine hull) `||PQ||` is taken as 0, so the index is
/// `||PO||`.
#[derive(Debug, Clone, Copy, Default)]
pub struct PoMinusPq;

impl Heuristic for PoMinusPq {
    fn name(&self) -> &'static str {
        "po-pq"
    }
    fn needs_closure_test(&self) -> bool {
        true
    }
    fn index(&self, po: f64, summary: Option<&Summary>) -> f64 {
        match summary {
            Some(s) => s.po - s.pq.unwrap_or(0.0),
            None => po,
        }
    }

    /// `||PO|| - pq_max`, less [`BOUND_SLACK`] for rounding in the closure test (also valid
    /// when `||PQ||` counts as 0, since `||PQ||` and its bounds are `>= 0` in exact
    /// arithmetic: a bound rounded below 0 counts as 0); `-inf` when `po` is not positive
    /// and finite (`P = O`) or `pq_max` is not a number.
    fn lower_bound(&self, po: f64, pq_max: f64) -> Option<f64> {
        if !(po > 0.0 && po.is_finite()) || pq_max.is_nan() {
            return Some(f64::NEG_INFINITY);
        }
        let pq_max = pq_max.max(0.0);
        Some(po - pq_max - BOUND_SLACK * (1.0 + pq_max + po))
    }
}

/// The absolute slack (in wrench units, per unit of the quantities involved) taken off
/// [`PoMinusPq`]'s lower bound so that rounding in the closure test's `||PQ||` can never
/// make the bound exceed the index it bounds.
pub const BOUND_SLACK: f64 = 1e-9;

/// The heuristics by name, for the CLI and for a search that picks one at run time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeuristicKind {
    /// [`Po`].
    #[default]
    Po,
    /// [`PoMinusPq`].
    PoMinusPq,
}

impl Heuristic for HeuristicKind {
    fn name(&self) -> &'static str {
        match self {
            HeuristicKind::Po => Po.name(),
            HeuristicKind::PoMinusPq => PoMinusPq.name(),
        }
    }
    fn needs_closure_test(&self) -> bool {
        matches!(self, HeuristicKind::PoMinusPq)
    }
    fn increasing_in_po(&self) -> bool {
        match self {
            HeuristicKind::Po => Po.increasing_in_po(),
            HeuristicKind::PoMinusPq => PoMinusPq.increasing_in_po(),
        }
    }
    fn lower_bound(&self, po: f64, pq_max: f64) -> Option<f64> {
        match self {
            HeuristicKind::Po => Po.lower_bound(po, pq_max),
            HeuristicKind::PoMinusPq => PoMinusPq.lower_bound(po, pq_max),
        }
    }
    fn index(&self, po: f64, summary: Option<&Summary>) -> f64 {
        match self {
            HeuristicKind::Po => Po.index(po, summary),
            HeuristicKind::PoMinusPq => PoMinusPq.index(po, summary),
        }
    }
}

impl std::str::FromStr for HeuristicKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "po" => Ok(HeuristicKind::Po),
            "po-pq" => Ok(HeuristicKind::PoMinusPq),
            other => Err(format!("unknown heuristic {other:?}: expected po or po-pq")),
        }
    }
}
