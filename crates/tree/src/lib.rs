//! The complete divide-and-conquer search of thesis chapter 4, and the exhaustive baseline.
//!
//! A node is a partition of the allowed points into cells, each with the fingers that must
//! take its points. At a node the local search (`fcgrasp-search`) runs restricted to the
//! cells. Form-closure ends the search. Otherwise the local minimum's separating
//! hyperplane `Y = {w : e.w = 0}` (eq. 4.1, from the closure test) refines every cell into
//! the points with a wrench strictly on the positive side only, strictly on the negative
//! side only, on both sides (frictional), or on neither (within tolerance); the children
//! are every way to share each cell's fingers over its parts such that some finger
//! supplies a wrench strictly on each side (the existence condition), visited depth first
//! in order of eq. 4.3's `h`.
//!
//! Completeness and termination are argued in `docs/tree.md`: the children partition the
//! parent's grasps that can possibly be form-closure, and none of them contains the local
//! minimum that refined the parent, so each path strictly shrinks a finite grasp space.
//!
//! Architecture invariant: this crate knows nothing about kinematics (it sees them through
//! `FeasibilityFilter`), JSON, or the terminal.
#![deny(missing_docs)]

pub mod exhaustive;
pub mod refine;
pub mod tree;

pub use exhaustive::{exhaustive, ExhaustiveOptions, ExhaustiveResult};
pub use refine::Side;
pub use tree::{
    Budget, Cell, NoSolutionReason, NodeRecord, NodeResult, Outcome, TreeError, TreeOptions,
    TreeResult, TreeSearch, TreeStats, TreeTraceStep, SEPARATION_TOLERANCE,
};
