//! Constraints that filter grasp candidates: the scene constraints of eq. 2.12 and the task
//! constraints of eq. 2.13.

pub mod scene;
pub mod task;
pub mod task_part;
pub mod visibility;
