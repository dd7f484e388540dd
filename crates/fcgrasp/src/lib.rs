//! fcgrasp: complete, certified form-closure grasp synthesis on 3-D objects given as
//! surface points with normals (the divide-and-conquer search of Liu's ray-shooting test).
//!
//! This crate is the one dependency most users need. It re-exports every fcgrasp crate as a
//! module and adds the [`Planner`] builder, whose [`Plan`] serialises (serde) to exactly
//! the JSON of `fcgrasp plan --json`, plus the reports of the other subcommands
//! ([`Checker`], [`InspectReport`], [`ExhaustiveReport`]).
//!
//! | module | crate | what |
//! |---|---|---|
//! | [`geometry`] | `fcgrasp-geometry` | point sets, readers, the PLY writer, the thesis objects |
//! | [`wrench`] | `fcgrasp-wrench` | contact models, friction cones, wrench tables |
//! | [`lp`] | `fcgrasp-lp` | the LP trait and its backends ([`lp::AnySolver`]) |
//! | [`closure`] | `fcgrasp-closure` | the certified form-closure test |
//! | [`search`] | `fcgrasp-search` | the local search, heuristics, feasibility filters |
//! | [`tree`] | `fcgrasp-tree` | the complete tree search and the exhaustive baseline |
//! | [`kinematics`] | `fcgrasp-kinematics` | hands, inverse kinematics, the hand filter |
//!
//! LP backends are Cargo features forwarded to `fcgrasp-lp`: the built-in simplex is always
//! there; `minilp`, `good_lp` (microlp and clarabel) and `highs` add the others, chosen at
//! run time with [`Planner::solver`].
//!
//! # Example
//!
//! ```
//! use fcgrasp::geometry::LoadOptions;
//! use fcgrasp::wrench::{ContactModel, TorqueScale, WrenchTable};
//! use fcgrasp::{ObjectSource, PlanStatus, Planner};
//!
//! // The thesis's sphere (Example 7), loaded as the CLI loads `builtin:sphere`.
//! let object: ObjectSource = "builtin:sphere".parse()?;
//! let set = object.load(&LoadOptions::default(), 0)?.set;
//! assert_eq!(set.len(), 800);
//!
//! // Three frictional fingers (mu = 0.5, 8-sided cones), the complete tree search.
//! let model = ContactModel::frictional(0.5, 8)?;
//! let plan = Planner::new(set.clone()).contact_model(model).seed(7).plan()?;
//! assert_eq!(plan.status, PlanStatus::FormClosure);
//! let grasp = plan.grasp.clone().unwrap();
//! assert_eq!(grasp.len(), 3);
//!
//! // Every form-closure answer carries a certificate that needs no LP to check.
//! let table = WrenchTable::new(&set, model, TorqueScale::Auto)?;
//! let mut wrenches = Vec::new();
//! table.gather(&grasp, &mut wrenches);
//! fcgrasp::closure::verify(&wrenches, plan.verdict.as_ref().unwrap(), &Default::default())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Architecture invariant: this crate adds no algorithm of its own; it wires the crates
//! together and owns the serialisable reports (below it, only kinematics uses serde, to read
//! hand files).
#![deny(missing_docs)]

pub use fcgrasp_closure as closure;
pub use fcgrasp_geometry as geometry;
pub use fcgrasp_kinematics as kinematics;
pub use fcgrasp_lp as lp;
pub use fcgrasp_quality as quality;
pub use fcgrasp_search as search;
pub use fcgrasp_tree as tree;
pub use fcgrasp_wrench as wrench;

mod check;
mod error;
mod measure;
mod object;
mod planner;
pub mod report;

pub use check::Checker;
pub use error::{Error, ErrorKind};
pub use measure::{grasp_quality, grasp_wrenches, QualityReport};
pub use object::{builtin_mesh, builtin_solid, mesh_solid, ObjectSource, BUILTIN_PREFIX};
pub use planner::{
    ExhaustiveSettings, Method, PalmPlacement, Planner, DEFAULT_MAX_GRASPS, DEFAULT_MAX_ITERATIONS,
    DEFAULT_TRACE_CAP,
};
pub use report::{
    BudgetKind, CheckReport, ConfidenceReport, ContactReport, ExhaustiveReport, HandReport,
    ImprovementReport, ImprovementStep, InspectReport, Plan, PlanStatus, PoseReport,
    PoseSearchReport, TraceEntry,
};

/// The examples of `docs/library.md`, run as doctests so the page stays true.
#[cfg(doctest)]
#[doc = include_str!("../../../docs/library.md")]
pub struct LibraryDocs;
