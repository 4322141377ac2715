//! The domain form of a `/plan` response: grasps, rejection counts, stage timings, statistics.

use crate::geometry::Plane;
use crate::grasp::Grasp;
use crate::math::Point;
use crate::pipeline::RobotPlan;
use crate::report::{RejectedGrasp, Rejections, Timings};
use crate::task::TaskAssessment;
use crate::task::TaskReport;

/// How many points each preprocessing stage kept.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CloudStats {
    pub input_points: usize,
    pub dropped_non_finite: usize,
    pub after_crop: usize,
    pub table_inliers: usize,
    pub after_voxel: usize,
    /// Points sampled by FPS (the planner's input; the paper's N).
    pub points_used: usize,
}

/// Which planner produced the grasps.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelInfo {
    pub name: String,
    pub version: String,
    /// Learned parameters (0 for the geometric planner).
    pub params: u64,
    /// True when the request asked for the network planner and the geometric planner answered
    /// because no network is loaded.
    pub fallback: bool,
}

/// A returned grasp with the derived quantities the API reports.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedGrasp {
    pub grasp: Grasp,
    /// The paper's grasp base point (center of the palm face).
    pub base_point: Point,
    /// The UR5's joint solution, energy and duration for this grasp; `None` only where no robot
    /// check ran.
    pub robot: Option<RobotPlan>,
    /// How the grasp meets the task (eq. 2.13); `None` for `pick` or where no task frame was
    /// placed.
    pub task: Option<TaskAssessment>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PlanResponse {
    /// Best first.
    pub grasps: Vec<PlannedGrasp>,
    pub rejected: Rejections,
    /// Candidates generated before filtering.
    pub candidates: usize,
    pub cloud: CloudStats,
    /// The table plane used by the scene constraints, if any was found or given.
    pub table: Option<Plane>,
    pub timings: Timings,
    pub model: ModelInfo,
    /// The task frame used and where it came from; `None` for `pick`.
    pub task: Option<TaskReport>,
    /// Rejected candidates with their reasons, when the request asked (`return_rejected`).
    pub rejected_grasps: Vec<RejectedGrasp>,
}
