//! The REST shape of a returned grasp and of its trajectory.

use grasp_core::math::{pose_to_row_major, quaternion_wxyz};
use grasp_core::pipeline as core;
use grasp_core::robot::SampledTrajectory;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::pb;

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
    pub joints: Option<[f64; 6]>,
    /// Energy of eq. 3.2 over start → pre-grasp → grasp → close (J).
    pub energy_j: Option<f64>,
    /// Duration of that trajectory (s).
    pub duration_s: Option<f64>,
    /// Peak |torque| per joint along it (N·m).
    pub peak_torque_nm: Option<[f64; 6]>,
    /// That trajectory, present only when the request set `robot.return_trajectory`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<Trajectory>,
    /// How the grasp meets the task (eq. 2.13); null for pick.
    #[serde(default)]
    pub task: Option<super::task::GraspTask>,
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
    pub kind: String,
    pub start_s: f64,
    pub end_s: f64,
    pub first_sample: u32,
    pub last_sample: u32,
}

impl From<&core::PlannedGrasp> for Grasp {
    fn from(value: &core::PlannedGrasp) -> Self {
        let core::PlannedGrasp {
            grasp,
            base_point,
            robot,
            task,
        } = value;
        let grasp_core::grasp::Grasp { pose, width, score } = grasp;
        let t = pose.translation.vector;
        let robot = robot.as_ref();
        Grasp {
            pose: pose_to_row_major(pose),
            position: [t.x, t.y, t.z],
            orientation_wxyz: quaternion_wxyz(&pose.rotation),
            width: *width,
            score: *score,
            base_point: [base_point.x, base_point.y, base_point.z],
            joints: robot.map(|r| r.joints),
            energy_j: robot.map(|r| r.energy_j),
            duration_s: robot.map(|r| r.duration_s),
            peak_torque_nm: robot.map(|r| r.peak_torque_nm),
            trajectory: robot.and_then(|r| r.trajectory.as_ref().map(Trajectory::from)),
            task: task.as_ref().map(super::task::GraspTask::from),
        }
    }
}

impl From<&SampledTrajectory> for Trajectory {
    fn from(value: &SampledTrajectory) -> Self {
        let SampledTrajectory {
            sample_rate_hz,
            times_s,
            positions,
            velocities,
            segments,
        } = value;
        Trajectory {
            sample_rate_hz: *sample_rate_hz,
            times_s: times_s.clone(),
            positions: positions.clone(),
            velocities: velocities.clone(),
            segments: segments
                .iter()
                .map(|s| TrajectorySegment::from(pb::TrajectorySegment::from(s)))
                .collect(),
        }
    }
}
