//! The `/plan` pipeline: request and response domain types and the stage sequence
//! decode → sanitize → crop → voxel → table → normals → sample → [task frame: request or
//! registration] → candidates → scene filter → [task filter] → rank (with the robot check).
//!
//! Both transports (REST and gRPC) convert their wire types into [`PlanRequest`] and call
//! [`Pipeline::plan`]; nothing else in the workspace plans grasps.

mod header;
mod motion;
mod plan;
mod preprocess;
mod request;
mod response;
mod robot;

pub use header::{Header, MAX_FRAME_ID_BYTES, Stamp};
pub use plan::{Pipeline, PlanSwitches};
pub use preprocess::{PreprocessConfig, PreprocessInput, Preprocessed, preprocess};
pub use request::{Limits, MAX_CLEARANCE, PlanRequest, PlannerKind};
pub use response::{CloudStats, GripperTranslation, ModelInfo, PlanResponse, PlannedGrasp};

// The shared result types' former home, kept for the crates that import them from here.
pub use crate::report::{
    MAX_REJECTED_PER_REASON, RejectReason, RejectedGrasp, RejectedLog, Rejections, Timings,
};
pub use crate::view::ObjectCloud;
pub use robot::{
    MAX_TCP_OFFSET, MAX_TRAJECTORY_RATE_BUDGET, RobotPlan, RobotRequest, default_camera_to_base,
    plan_grasp,
};
