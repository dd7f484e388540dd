//! Finger kinematics for fcgrasp: which finger can reach which surface point (thesis
//! sections 3.3 and 5.3).
//!
//! - [`Finger`]: a serial chain of revolute (bounded or continuous), fixed and mimic joints
//!   from a base frame on the palm to a fingertip point; forward kinematics and frames.
//! - IK for the fingertip position: closed form for abduction-flexion fingers such as the
//!   Yaskawa finger ([`analytic`]), damped least squares with seeded restarts for any chain
//!   ([`ik`]).
//! - [`Hand`]: the palm's pose in the object frame plus fingers; the built-in
//!   [`Hand::yaskawa`], hand files ([`mod@file`], TOML), URDF hands ([`urdf`]).
//! - [`HandFilter`]: the search's [`FeasibilityFilter`](fcgrasp_geometry::FeasibilityFilter),
//!   cached per finger and point, and the joint angles of a grasp.
//! - Reachable workspaces ([`workspace`]) and a printable [`HandSummary`].
//!
//! Frames (see `docs/kinematics.md`): the *object frame* is the point set's frame (origin at
//! the centre of mass, the object's units); the *palm frame* `H` has pose
//! [`Hand::palm`] in it (`x_O = R_H x_H + t_H`); each finger's base frame has pose
//! [`Finger::base`] in `H`. IK targets of a [`Finger`] are in the palm frame, those of a
//! [`Hand`] and a [`HandFilter`] in the object frame.
//!
//! # Example
//! ```
//! use fcgrasp_kinematics::{Hand, IkOptions};
//! let hand = Hand::yaskawa();
//! let finger = &hand.fingers()[0];
//! let q = [0.2, -0.4, -0.9];
//! let tip = hand.fingertip(0, &q).unwrap();          // object frame
//! let solutions = hand.inverse_kinematics(0, tip, &IkOptions::default()).unwrap();
//! assert!(solutions.iter().any(|s| s.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9)));
//! assert!(finger.has_analytic_ik());
//! ```
//!
//! Architecture invariant: this crate knows nothing about wrenches, linear programming or the
//! search tree; it depends on `fcgrasp-search` only for the filter trait.
#![deny(missing_docs)]

pub mod analytic;
pub mod chain;
pub mod collision;
pub mod error;
pub mod file;
pub mod filter;
pub mod hand;
pub mod ik;
mod joint;
mod load;
pub mod palm;
pub mod summary;
pub mod transform;
pub mod urdf;
pub mod workspace;
pub mod yaskawa;

pub use chain::{
    Finger, FingerFrames, Joint, JointSpec, JointSpecKind, Limits, Motion, MAX_FINGER_JOINTS,
};
pub use collision::{Collider, CollisionOptions, FingerBody, Geometry, Solid, SolidKind};
pub use error::{KinematicsError, KinematicsErrorKind};
pub use filter::{FilterOptions, HandFilter};
pub use hand::{Hand, LengthUnit, LoadOptions, MAX_HAND_FILE_BYTES};
pub use ik::{IkMethod, IkOptions};
pub use summary::{FingerSummary, HandSummary, JointSummary};
pub use transform::Pose;
pub use urdf::UrdfOptions;
pub use workspace::{Sampling, WorkspaceSummary};
