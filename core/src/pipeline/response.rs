//! The domain form of a `/plan` response: grasps, rejection counts, stage timings, statistics.

use crate::constraints::scene::Contact;
use crate::geometry::Plane;
use crate::grasp::Grasp;
use crate::math::{Point, Real, UnitVector};
use crate::pipeline::{Header, RobotPlan};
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

/// A straight motion of the gripper before or after it closes, as MoveIt's
/// `moveit_msgs/GripperTranslation` has it: along `direction` (unit, in the cloud's frame) for
/// `desired_distance`, and never less than `min_distance` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperTranslation {
    pub direction: UnitVector,
    pub desired_distance: Real,
    pub min_distance: Real,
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
    /// The approach from the pre-grasp, along the gripper's +z.
    pub approach: GripperTranslation,
    /// The motion after closing: the task's force direction for a functional task, away from
    /// the table (up) for a pick.
    pub retreat: GripperTranslation,
    /// What the left (x = −w/2) and right pad touch in the cloud; `None` where the scene
    /// constraints did not run (no contact was computed).
    pub contacts: Option<[Contact; 2]>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PlanResponse {
    /// The request's header, echoed.
    pub header: Header,
    /// The robot base frame of the grasps' `robot.tcp_in_base`, when the robot check ran.
    pub base_frame_id: Option<String>,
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
