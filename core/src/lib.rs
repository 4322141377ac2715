//! graspd's core: every algorithm of the grasp-planning pipeline as plain synchronous Rust.
//!
//! Conventions (`docs/DESIGN.md` §1–§2): meters, radians, seconds; camera optical frame (+z
//! forward, +x right, +y down); grasp frame with +z the approach and +x the closing direction,
//! origin between the finger pads.
//!
//! No networking, no async, no serialization formats of the transports: the server and the
//! proto crate convert their wire types into the domain types defined here.

pub mod cloud;
pub mod constraints;
pub mod error;
pub mod eval;
pub mod geometry;
pub mod grasp;
pub mod gripper;
pub mod math;
pub mod named;
pub mod network;
pub mod pipeline;
pub mod planner;
pub mod ranking;
pub mod registration;
pub mod report;
pub mod rng;
pub mod robot;
pub mod scene;
pub mod task;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
pub mod view;

pub use error::{Error, ErrorKind, Result};
