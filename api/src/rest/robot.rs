//! The REST shape of the request's robot: `robot: {camera_to_base, joint_state, tcp_offset}` and
//! the trajectory options.

use grasp_core::Result;
use grasp_core::pipeline as core;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::fields;

/// The UR5 every returned grasp must be reachable by (DESIGN.md §3); omitted fields keep defaults.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Check the robot at all; default true. False: no reachability filter, and no joints,
    /// energy, trajectory or `pose_in_base` on the grasps (a cell whose own planner moves the
    /// arm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// The name of the frame `camera_to_base` maps into; default `base_link`
    /// (ur_description's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_frame_id: Option<String>,
    /// Maps camera-frame points to the robot base frame, 16 row-major numbers; default the
    /// camera 0.75 m above (0.45, 0) looking straight down.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 16, max_items = 16)]
    pub camera_to_base: Option<Vec<f64>>,
    /// Current joints (rad); default the standby pose (π, −π/2, π/2, −π/2, −π/2, 0), the tool
    /// down over the default camera's workspace.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 6, max_items = 6)]
    pub joint_state: Option<Vec<f64>>,
    /// Flange-to-TCP distance along the flange z axis (m), in (0, 0.5]; default 0.145.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tcp_offset: Option<f64>,
    /// Return each grasp's sampled trajectory (`grasps[].trajectory`); default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub return_trajectory: Option<bool>,
    /// Its sample rate (Hz), in [1, 1000]; default 100. Only with `return_trajectory: true`,
    /// and `trajectory_rate_hz × max_grasps` ≤ 5000.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory_rate_hz: Option<f64>,
}

impl TryFrom<Robot> for core::RobotRequest {
    type Error = grasp_core::Error;

    fn try_from(value: Robot) -> Result<Self> {
        let Robot {
            enabled,
            base_frame_id,
            camera_to_base,
            joint_state,
            tcp_offset,
            return_trajectory,
            trajectory_rate_hz,
        } = value;
        fields::robot(fields::RobotFields {
            camera_to_base: camera_to_base
                .map(|m| fields::pose("robot.camera_to_base", &m))
                .transpose()?,
            joint_state: joint_state.as_deref(),
            tcp_offset,
            return_trajectory: return_trajectory.unwrap_or(false),
            trajectory_rate_hz,
            enabled,
            base_frame_id,
        })
    }
}
