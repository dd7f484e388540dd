//! The performance indices the local search minimises (thesis section 3.2).

use fcgrasp_closure::Summary;

/// A performance index: smaller means closer to form-closure.
///
/// The search evaluates the index of every candidate grasp each iteration and takes the
/// strictly smallest. `po` is `||PO||`, the distance from the centroid `P` of the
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
}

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
