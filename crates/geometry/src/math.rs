//! Fixed-size 3-vector arithmetic and the geometric tolerances of this crate, from
//! [`fcgrasp_math::vec3`] (shared with the wrench crate, which needs no point sets).
//!
//! Vectors are plain `[f64; 3]` arrays in the object frame.

pub use fcgrasp_math::vec3::*;
