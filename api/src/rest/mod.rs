//! The REST wire types: plain JSON shapes (`"position": [x, y, z]`), with their conversions to
//! and from the core's domain types. Requests refuse unknown fields, so that a typo is a 400, not
//! a silently ignored option. The OpenAPI contract is generated from these types.

mod eval;
mod eval_response;
mod grasp;
mod ordered;
mod plan;
mod register;
mod robot;
mod task;

pub use eval::{
    AngleError, Contact, EvalCloudStats, EvalMetrics, EvalObject, EvalScene, EvaluateRequest,
    EvaluateResponse, EvaluatedObject, GraspInput, GroundTruthGrasp, Mesh, Shape, Verdict,
};
pub use grasp::{Grasp, Trajectory, TrajectorySegment};
pub use ordered::OrderedMap;
pub use plan::{
    Cloud, CloudStats, Depth, ErrorBody, ErrorDetail, Gripper, Model, Obstacle, PlanRequest,
    PlanResponse, Plane, Status, Workspace,
};
pub use register::{Hypothesis, ModelCloud, RegisterRequest, RegisterResponse, TaskFrame};
pub use robot::Robot;
pub use task::{GraspTask, PlanRegistration, PlanTaskFrame, RejectedGrasp, Task, TaskFrameInput};
