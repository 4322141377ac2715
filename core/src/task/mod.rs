//! Functional tasks (the paper's §2.3 and eq. 2.13): what a grasp must do besides hold the
//! object, and every step that makes a plan serve it.
//!
//! - [`kind`]: what the grasp is for ([`TaskKind`], [`FunctionalKind`]).
//! - [`descriptor`]: what a task asks of a grasp (θ_max, τ_min, F, force axis) and the test of
//!   one grasp against it (eq. 2.13's direction and torque conditions).
//! - [`frame`]: the task frame (force direction, rotation axis) in which the test runs.
//! - [`request`]: the request's task fields resolved into a [`PlanTask`].
//! - [`functional`]: the procedural door, drawer and kettle objects and their parts.
//! - [`part`]: eq. 2.13's third condition, the grasp holds the functional part.
//! - [`locate`]: placing the task in the scene by registering its object model.
//! - [`filter`]: the task filter of `/plan` between the scene filter and the selection.
//! - [`truth`]: a functional scene's ground truth and its file form.

pub mod descriptor;
pub mod filter;
pub mod frame;
pub mod functional;
pub mod kind;
pub mod locate;
pub mod part;
pub mod request;
pub mod truth;

#[cfg(test)]
mod tests;

pub use descriptor::{
    DEFAULT_THETA_MAX_DEG, DOOR_LEVER_TORQUE_NM, ForceAxis, KETTLE_LIFT_FORCE_N, OPERATING_FORCE_N,
    TaskAssessment, TaskDescriptor, TaskFailure, assess,
};
pub use filter::{
    FOCUS_RADIUS, FrameSource, ObjectRegistration, TASK_APPROACH_TURNS, TaskGeometry, TaskReport,
    focus_samples, reject_reason, task_approaches, task_axes, task_filter, task_score,
};
pub use frame::{MIN_DIRECTION_COMPONENT, TaskFrame, task_frame};
pub use functional::{FunctionalObject, FunctionalPart};
pub use kind::{FunctionalKind, TaskKind};
pub use locate::{MIN_PART_FITNESS, MIN_REGISTRATION_FITNESS, functional_group, locate_task};
pub use part::{PART_TOLERANCE, PartGeometry};
pub use request::{MAX_THETA_MAX_DEG, PlanTask, TaskParams, resolve_task};
pub use truth::{FunctionalTruth, TRUTH_FORMAT};
