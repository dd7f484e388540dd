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
//! # Example
//! ```
//! use fcgrasp_geometry::{Neighbors, PointSet};
//! use fcgrasp_lp::builtin::Builtin;
//! use fcgrasp_search::{HeuristicKind, NoFilter};
//! use fcgrasp_tree::{
//!     exhaustive, ExhaustiveOptions, Outcome, TreeOptions, TreeProblem, TreeSearch,
//! };
//! use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
//!
//! // Eight points on the top of a box, all normals up: nothing pushes the object up, so
//! // no grasp can be form-closure, and the tree proves it.
//! let p: Vec<[f64; 3]> = (0..8).map(|i| [(i % 4) as f64, (i / 4) as f64, 1.0]).collect();
//! let set = PointSet::new(p, vec![[0.0, 0.0, 1.0]; 8], Neighbors::empty(8).unwrap()).unwrap();
//! let table = WrenchTable::new(&set, ContactModel::frictional(0.3, 6).unwrap(), TorqueScale::Auto).unwrap();
//! let options = TreeOptions::default();
//! let problem = TreeProblem {
//!     set: &set,
//!     table: &table,
//!     fingers: 3,
//!     filter: &NoFilter,
//!     heuristic: &HeuristicKind::Po,
//!     min_epsilon: None,
//! };
//! let r = TreeSearch::new(Builtin).run(&problem, &options, 0).unwrap();
//! assert!(matches!(r.outcome, Outcome::NoSolution(_)));
//! // The exhaustive baseline agrees.
//! let ex = exhaustive(&Builtin, &table, 3, &NoFilter, &ExhaustiveOptions::default()).unwrap();
//! assert!(ex.first.is_none());
//! assert_eq!(ex.grasps_tested, 56);
//! ```
//!
//! Architecture invariant: this crate knows nothing about kinematics (it sees them through
//! `FeasibilityFilter`), JSON, or the terminal.
#![deny(missing_docs)]

pub mod exhaustive;
mod outcome;
pub mod portfolio;
pub mod quality;
pub mod refine;
pub mod tree;
pub mod union;

pub use exhaustive::{exhaustive, search_space, ExhaustiveOptions, ExhaustiveResult};
pub use portfolio::{
    Member, Portfolio, PortfolioOptions, PortfolioResult, PortfolioStats, Shares, HEAD_START,
    TREE_LEAD, UNION_AFTER,
};
pub use quality::{MinEpsilon, EPSILON_SLACK, UNION_EPSILON_POINTS};
pub use refine::Side;
pub use tree::{
    answer_without_search, Budget, Cell, NoSolutionReason, NodeRecord, NodeResult, Outcome,
    Started, TreeError, TreeOptions, TreeProblem, TreeResult, TreeRun, TreeSearch, TreeStats,
    TreeTraceStep, ROOT_PROBES, SIDE_TOLERANCE,
};
pub use union::{UNION_DIRECT, UNION_ROUNDS};
