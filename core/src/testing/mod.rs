//! Builders for tests, here and in the crates above (the `testing` feature): scenes of exact
//! shapes and grasps on them ([`scenes`]), and sampled object surfaces, camera views of them and
//! pose errors ([`clouds`]); tabletop clouds with exact normals for the planner, the scene
//! constraints and the ranking ([`tabletop`]).

pub mod clouds;
pub mod scenes;
pub mod tabletop;

pub use clouds::*;
pub use scenes::*;
