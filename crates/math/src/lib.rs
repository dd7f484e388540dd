//! Fixed-size vector arithmetic shared by the fcgrasp crates, with no dependencies.
//!
//! - [`vec3`]: points and directions of the object frame, `[f64; 3]`, and the geometric
//!   tolerance of a usable normal;
//! - [`vec6`]: wrenches, `[f64; 6]` (force, then torque divided by the torque scale).
//!
//! Plain arrays rather than a linear-algebra crate's types: every kernel is a handful of
//! multiply-adds on the stack, in one fixed summation order, so that the same inputs give
//! bit-identical results in every crate that uses them (the searches compare such values
//! for ties).

pub mod vec3;
pub mod vec6;
