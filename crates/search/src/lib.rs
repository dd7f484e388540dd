//! Local search for form-closure grasps (thesis section 3.2, Fig. 3.4).
//!
//! From a seeded random grasp (finger `f` at point `g_f`), each iteration moves one finger
//! to another point, taking the candidate grasp with the strictly smallest performance
//! index, until the grasp is form-closure (Step 2) or no candidate strictly improves
//! (Step 5, a local minimum). The index is `||PO||` by default, the distance between the
//! centroid `P` of the grasp's primitive wrenches and the origin of wrench space, updated
//! incrementally from per-point wrench sums; or `||PO|| - ||PQ||` ([`PoMinusPq`]).
//!
//! Candidates (the thesis's `4n`): every finger moved to every neighbour of its point
//! ([`Neighborhood::Graph`]) or to any point of its cell ([`Neighborhood::Cell`]) that no
//! other finger holds, that its [`AllowedSets`] mask contains, and that the
//! [`FeasibilityFilter`] accepts. Ties are broken by the lowest finger, then the lowest
//! point, so results and traces are identical for any thread count ([`Par`]).
//!
//! Architecture invariant: this crate knows nothing about the tree or kinematics; it sees
//! kinematics only through [`FeasibilityFilter`], and LP backends only through the
//! `fcgrasp_lp::LpSolver` trait.
#![deny(missing_docs)]

pub mod allowed;
pub mod filter;
pub mod heuristic;
pub mod local;
pub mod multistart;

pub use allowed::{AllowedSets, PointMask};
pub use filter::{FeasibilityFilter, NoFilter};
pub use heuristic::{Heuristic, HeuristicKind, Po, PoMinusPq};
pub use local::{
    check_grasp, initial_grasp, LocalSearch, Move, Neighborhood, Par, Problem, SearchError,
    SearchOptions, SearchResult, Status, TraceStep,
};
pub use multistart::{multi_start, MultiStartResult};
