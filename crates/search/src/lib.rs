//! Local search for form-closure grasps (thesis section 3.2).
#![deny(missing_docs)]

pub mod filter;

pub use filter::{FeasibilityFilter, NoFilter};
