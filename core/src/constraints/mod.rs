//! Constraints that filter grasp candidates on the observed scene: eq. 2.12 and its visibility
//! rules. The task constraints of eq. 2.13 are [`crate::task`]'s.

pub mod known;
pub mod scene;
pub mod visibility;
