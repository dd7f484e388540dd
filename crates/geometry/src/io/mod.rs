//! Reading and writing surface files.
//!
//! Writer: ASCII PLY ([`write_ply_to`], [`write_ply`]).
mod ply_write;

pub use ply_write::{write_ply, write_ply_to};
