//! The `/plan` pipeline: request and response domain types and the stage sequence
//! decode → sanitize → crop → voxel → table → normals → sample → candidates → scene filter → rank (with the robot check).
//!
//! Both transports (REST and gRPC) convert their wire types into [`PlanRequest`] and call
//! [`Pipeline::plan`]; nothing else in the workspace plans grasps.

mod plan;
mod preprocess;
mod request;
mod response;
mod robot;

pub use plan::Pipeline;
pub use preprocess::{ObjectCloud, PreprocessConfig, PreprocessInput, Preprocessed, preprocess};
pub use request::{Limits, PlanRequest, PlannerKind, TaskKind};
pub use response::{
    CloudStats, ModelInfo, PlanResponse, PlannedGrasp, RejectReason, Rejections, Timings,
};
pub use robot::{
    MAX_TCP_OFFSET, MAX_TRAJECTORY_RATE_BUDGET, RobotPlan, RobotRequest, default_camera_to_base,
    plan_grasp,
};
