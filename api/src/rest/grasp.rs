//! The REST shape of a returned grasp and of its trajectory.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Grasp {
    /// TCP pose in the cloud's frame, 16 row-major numbers (+z approach, +x closing).
    #[schema(min_items = 16, max_items = 16)]
    pub pose: [f64; 16],
    #[schema(min_items = 3, max_items = 3)]
    pub position: [f64; 3],
    #[schema(min_items = 4, max_items = 4)]
    pub orientation_wxyz: [f64; 4],
    /// Opening between the pads (m).
    pub width: f64,
    /// In [0, 1].
    pub score: f64,
    /// Center of the palm face (the paper's grasp base point).
    #[schema(min_items = 3, max_items = 3)]
    pub base_point: [f64; 3],
    /// The UR5's joint solution for the grasp (rad); null when no robot check ran.
    #[schema(min_items = 6, max_items = 6)]
    pub joints: Option<[f64; 6]>,
    /// Energy of eq. 3.2 over start → pre-grasp → grasp → close (J).
    pub energy_j: Option<f64>,
    /// Duration of that trajectory (s).
    pub duration_s: Option<f64>,
    /// Peak |torque| per joint along it (N·m).
    #[schema(min_items = 6, max_items = 6)]
    pub peak_torque_nm: Option<[f64; 6]>,
    /// That trajectory, present only when the request set `robot.return_trajectory`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<Trajectory>,
    /// How the grasp meets the task (eq. 2.13); null for pick.
    #[serde(default)]
    pub task: Option<super::task::GraspTask>,
    /// Stable within the response: the grasp's rank, 0 for the best.
    pub id: u32,
    /// The TCP pose in the robot base frame (`base_frame_id`), 16 row-major numbers; absent when
    /// no robot check ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 16, max_items = 16)]
    pub pose_in_base: Option<[f64; 16]>,
    /// From the pre-grasp (the robot check plans through it) along the gripper's +z.
    pub pre_grasp_approach: GripperTranslation,
    /// After closing: along the task's force direction for a functional task, up (away from the
    /// table) for a pick.
    pub post_grasp_retreat: GripperTranslation,
    /// What the left (x = −w/2) and right pad touch in the cloud; absent when no contact was
    /// computed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contacts: Vec<super::Contact>,
}

/// A straight gripper motion (moveit_msgs/GripperTranslation): along `direction` (unit, in the
/// cloud's frame) for `desired_distance_m`, and never less than `min_distance_m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct GripperTranslation {
    #[schema(min_items = 3, max_items = 3)]
    pub direction: [f64; 3],
    pub desired_distance_m: f64,
    pub min_distance_m: f64,
}

/// Samples of the 1 kHz trajectory the energy is computed on: the first is the request's
/// `joint_state`, the last the grasp's `joints`, and every segment boundary is one of them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Trajectory {
    /// The requested rate (Hz); samples are 1/rate apart except next to segment boundaries.
    pub sample_rate_hz: f64,
    /// Time of each sample from the start (s).
    pub times_s: Vec<f64>,
    /// Joint positions per sample (rad).
    pub positions: Vec<[f64; 6]>,
    /// Joint velocities per sample (rad/s).
    pub velocities: Vec<[f64; 6]>,
    /// `to_pre_grasp`, `approach`, `close`, in this order.
    pub segments: Vec<TrajectorySegment>,
}

/// One part of a trajectory; `first_sample` and `last_sample` index its samples (both included;
/// a segment's `last_sample` is the next one's `first_sample`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct TrajectorySegment {
    /// `to_pre_grasp`, `approach` or `close`.
    #[schema(schema_with = super::names::segment_kind)]
    pub kind: String,
    pub start_s: f64,
    pub end_s: f64,
    pub first_sample: u32,
    pub last_sample: u32,
}
