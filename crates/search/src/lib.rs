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
//! # Example
//! ```
//! use fcgrasp_geometry::{Neighbors, PointSet};
//! use fcgrasp_lp::builtin::Builtin;
//! use fcgrasp_search::*;
//! use fcgrasp_wrench::{ContactModel, TorqueScale, WrenchTable};
//!
//! // The six face centres of a cube, normals outward, neighbours around the equator and poles.
//! let p = vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
//! let edges = [(0, 2), (2, 1), (1, 3), (3, 0), (0, 4), (4, 1), (1, 5), (5, 0)];
//! let set = PointSet::new(p.clone(), p, Neighbors::from_edges(6, edges).unwrap()).unwrap();
//! let table = WrenchTable::new(&set, ContactModel::frictional(0.5, 8).unwrap(), TorqueScale::Auto).unwrap();
//! let allowed = AllowedSets::all(set.len(), 4);
//! let problem = Problem { set: &set, table: &table, allowed: &allowed, filter: &NoFilter };
//! let options = SearchOptions::default();
//! let mut search = LocalSearch::new(Builtin, options.closure);
//! let r = search.run(&problem, &Po, &options, 42).unwrap();
//! // Either answer comes with the closure verdict of the final grasp.
//! assert!(matches!(r.status, Status::FormClosure | Status::LocalMinimum));
//! assert_eq!(r.verdict.form_closure, r.status == Status::FormClosure);
//! ```
//!
//! Architecture invariant: this crate knows nothing about the tree or kinematics; it sees
//! kinematics only through [`FeasibilityFilter`], and LP backends only through the
//! `fcgrasp_lp::LpSolver` trait.
#![deny(missing_docs)]

pub mod allowed;
pub mod bound;
mod cell;
pub mod heuristic;
mod initial;
pub mod local;
pub mod multistart;
mod options;
pub mod polish;
mod quality_table;
mod seed;

pub use allowed::{AllowedSets, PointMask};
/// The feasibility filter, defined with the point sets in `fcgrasp-geometry`.
pub use fcgrasp_geometry::filter::{self, FeasibilityFilter, GraspFilter, NoFilter};
pub use heuristic::{Heuristic, HeuristicKind, Po, PoMinusPq};
pub use local::{
    check_grasp, check_points, initial_grasp, Cancel, LocalSearch, Move, Neighborhood, Par,
    Problem, SearchError, SearchOptions, SearchResult, Status, TraceStep, DEFAULT_MAX_ITERATIONS,
};
pub use multistart::{multi_start, MultiStartResult};
pub use polish::{
    polish, Objective, PolishOptions, PolishResult, PolishStatus, PolishStep, QualityTable, Step,
};
