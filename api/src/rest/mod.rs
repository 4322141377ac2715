//! The REST wire types: plain JSON shapes (`"position": [x, y, z]`), and the conversions of the
//! requests to the core's domain types (responses are made from their gRPC messages,
//! [`crate::transcode`]). Requests refuse unknown fields, so that a typo is a 400, not
//! a silently ignored option. The OpenAPI contract is generated from these types.

mod cloud;
mod eval;
mod grasp;
mod header;
pub mod names;
mod ordered;
mod plan;
mod register;
mod robot;
mod task;

pub use cloud::{CameraInfo, Cloud, Depth, PointCloud2, PointField, cloud_input};
pub use eval::{
    AngleError, Contact, EvalCloudStats, EvalMetrics, EvalObject, EvalScene, EvaluateRequest,
    EvaluateResponse, EvaluatedObject, GraspInput, GroundTruthGrasp, Mesh, Shape, Verdict,
};
pub use grasp::{Grasp, GripperTranslation, Trajectory, TrajectorySegment};
pub use header::{Header, Stamp};
pub use ordered::OrderedMap;
pub use plan::{
    CloudStats, ErrorBody, ErrorDetail, Gripper, Model, Obstacle, PlanRequest, PlanResponse, Plane,
    Status, Workspace,
};
pub use register::{Hypothesis, RegisterRequest, RegisterResponse, TaskFrame};
pub use robot::Robot;
pub use task::{GraspTask, PlanRegistration, PlanTaskFrame, RejectedGrasp, Task, TaskFrameInput};
