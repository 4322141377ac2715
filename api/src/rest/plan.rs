//! `/plan`'s REST shapes (and the cloud, gripper, plane and error bodies the other endpoints
//! share), converted to and from the core's domain types.

use grasp_core::cloud::io::CloudInput;
use grasp_core::pipeline::{self as core};
use grasp_core::{Error, Result};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::cloud::Cloud;
use super::grasp::Grasp;
use super::ordered::OrderedMap;
use super::robot::Robot;
use super::task::{PlanRegistration, PlanTaskFrame, RejectedGrasp, Task};
use crate::fields;

/// `/plan` request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    pub cloud: Cloud,
    /// The cloud's frame and time, echoed in the response.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<super::Header>,
    /// Default `{"kind": "pick"}`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<Task>,
    /// Default 10.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 100)]
    pub max_grasps: Option<u32>,
    /// `auto` (default: the network for `pick`, the geometric planner for a functional task),
    /// `network` or `geometric`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = super::names::planner)]
    pub planner: Option<String>,
    /// Points kept by farthest point sampling; default 1024.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 64, maximum = 8192)]
    pub num_points: Option<u32>,
    /// Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<Gripper>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<Obstacle>,
    /// Points outside this box are dropped first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub workspace: Option<Workspace>,
    /// The table plane when known; otherwise it is estimated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Plane>,
    /// Camera center in the cloud's frame; default the origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 3, max_items = 3)]
    pub viewpoint: Option<[f64; 3]>,
    /// Minimum gripper–obstacle clearance ε of eq. 2.12 (m); default 0.005.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<Robot>,
    /// Energy as the ranking's tie-breaker: among returned grasps whose scores are within 0.05
    /// of the best remaining one, lower `energy_j` first (README "API"); default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prefer_low_energy: Option<bool>,
    /// Return the rejected candidates (`rejected_grasps`), at most 16 per reason; default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub return_rejected: Option<bool>,
}

/// Overrides of the default gripper geometry (m, kg; DESIGN.md §2); omitted fields keep it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_width: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finger_thickness: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finger_depth: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finger_length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finger_tip_z: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub palm_thickness: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
}

/// An oriented box to keep clear of: center pose (16 row-major numbers), full edge lengths (m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    #[schema(min_items = 16, max_items = 16)]
    pub pose: [f64; 16],
    #[schema(min_items = 3, max_items = 3)]
    pub size: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Workspace {
    #[schema(min_items = 3, max_items = 3)]
    pub min: [f64; 3],
    #[schema(min_items = 3, max_items = 3)]
    pub max: [f64; 3],
}

/// The plane n·p + d = 0, n pointing to the side the objects stand on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    #[schema(min_items = 3, max_items = 3)]
    pub normal: [f64; 3],
    pub d: f64,
}

/// `/plan` response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PlanResponse {
    /// Best first.
    pub grasps: Vec<Grasp>,
    /// Rejected candidates by reason (every reason, zeros included).
    #[schema(schema_with = super::names::rejection_counts)]
    pub rejected: OrderedMap<u64>,
    /// Candidates generated before filtering.
    pub candidates: u64,
    pub cloud: CloudStats,
    /// The table plane the scene constraints used, if one was found or given.
    pub table: Option<Plane>,
    /// Milliseconds per stage, in execution order.
    #[schema(value_type = std::collections::HashMap<String, f64>)]
    pub timings_ms: OrderedMap<f64>,
    pub model: Model,
    /// The task frame used (functional tasks); null for pick and when none could be placed.
    pub task_frame: Option<PlanTaskFrame>,
    /// The registered model → cloud pose (16 row-major numbers) when registration ran.
    #[schema(min_items = 16, max_items = 16)]
    pub object_pose: Option<[f64; 16]>,
    /// The registration's fitness and RMSE when it ran (trusted or not).
    pub registration: Option<PlanRegistration>,
    /// Why a functional task has no `task_frame` (then `grasps` is empty); null otherwise.
    pub no_task_frame_reason: Option<String>,
    /// The rejected candidates with their reasons, when the request set `return_rejected`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rejected_grasps: Vec<RejectedGrasp>,
    /// The request's header, echoed (the grasp poses are in its frame); absent when it had none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<super::Header>,
    /// The frame of the grasps' `pose_in_base`; absent when no robot check ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_frame_id: Option<String>,
}

/// Points kept by each preprocessing stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct CloudStats {
    pub input_points: u64,
    pub dropped_non_finite: u64,
    pub after_crop: u64,
    pub table_inliers: u64,
    pub after_voxel: u64,
    pub points_used: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Model {
    pub name: String,
    pub version: String,
    /// Learned parameters (0 for the geometric planner).
    pub params: u64,
    /// True when `planner: network` was asked for and the geometric planner answered because no
    /// network is loaded.
    pub fallback: bool,
}

/// Every error response: `{"error": {"code", "message"}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ErrorBody {
    pub error: ErrorDetail,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ErrorDetail {
    /// Machine-readable (`empty_cloud`, `unknown_name`, `payload_too_large`, ...).
    pub code: String,
    /// What is wrong, with the numbers.
    pub message: String,
    /// The request field at fault, as a dotted path (`cloud.depth.fx`, `obstacles[2].size`),
    /// for invalid arguments that name one (gRPC: the `google.rpc.BadRequest` field violation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
}

/// `/healthz` and `/readyz` when all is well.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Status {
    /// `ok` or `ready`.
    pub status: String,
}

impl TryFrom<PlanRequest> for core::PlanRequest {
    type Error = Error;

    fn try_from(value: PlanRequest) -> Result<Self> {
        let PlanRequest {
            cloud,
            header,
            task,
            max_grasps,
            planner,
            num_points,
            seed,
            gripper,
            obstacles,
            workspace,
            table,
            viewpoint,
            clearance,
            robot,
            prefer_low_energy,
            return_rejected,
        } = value;
        let mut request = core::PlanRequest::new(CloudInput::try_from(cloud)?);
        if let Some(h) = header {
            request.header = h.try_into()?;
        }
        if let Some(task) = task {
            (request.task, request.task_params) = task.into_core()?;
        }
        if let Some(n) = max_grasps {
            request.max_grasps = n as usize;
        }
        if let Some(p) = planner {
            request.planner = p.parse().map_err(|e: Error| e.at("planner"))?;
        }
        if let Some(n) = num_points {
            request.num_points = n as usize;
        }
        if let Some(s) = seed {
            request.seed = s;
        }
        fields::override_gripper(&mut request.gripper, gripper.map(Into::into));
        request.obstacles = obstacles
            .iter()
            .enumerate()
            .map(|(i, Obstacle { pose, size })| {
                let pose = fields::pose(&format!("obstacles[{i}].pose"), pose)?;
                let size = fields::point(&format!("obstacles[{i}].size"), size)?;
                fields::obstacle(i, pose, size.coords)
            })
            .collect::<Result<_>>()?;
        if let Some(Workspace { min, max }) = workspace {
            request.workspace = Some(fields::aabb(&min, &max)?);
        }
        if let Some(Plane { normal, d }) = table {
            request.table = Some(fields::plane("table", &normal, d)?);
        }
        if let Some(v) = viewpoint {
            request.viewpoint = fields::point("viewpoint", &v)?;
        }
        if let Some(c) = clearance {
            request.clearance = c;
        }
        if let Some(r) = robot {
            request.robot = r.try_into()?;
        }
        request.prefer_low_energy = prefer_low_energy.unwrap_or(false);
        request.return_rejected = return_rejected.unwrap_or(false);
        Ok(request)
    }
}

#[cfg(test)]
#[path = "plan_tests.rs"]
mod tests;
