//! The REST shapes of `/plan`'s task: the request's `task` object, and the response's
//! `task_frame`, `registration`, per-grasp `task` and `rejected_grasps`.

use grasp_core::Result;
use grasp_core::math::{Point, Vector};
use grasp_core::task::{TaskKind, TaskParams, task_frame};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// What the grasps are for. Only `kind` is required; the other fields override the kind's
/// eq. 2.13 parameters (README "Tasks").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// `pick`, `door_handle`, `kettle_handle`, `drawer_pull` or `custom`; `door`, `kettle` and
    /// `drawer` name the functional kinds too.
    #[schema(schema_with = super::names::task_kind)]
    pub kind: String,
    /// The object model registered for the task frame and part labels (`door_lever`,
    /// `drawer_pull`, `kettle`, or the task names); default: the kind's (custom: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_id: Option<String>,
    /// Largest angle between the grasp's force direction and the task's (degrees, (0, 90]);
    /// default 30.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_max_deg: Option<f64>,
    /// Smallest torque about the rotation axis, τ = F·R (N·m, ≥ 0); default door_handle 1,
    /// the others 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_min_nm: Option<f64>,
    /// F of τ = F·R (N, > 0); default 22.2 (kettle_handle 15).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub applied_force_n: Option<f64>,
    /// The gripper axis carrying the force: `closing`, `pads` or `retract`; default the kind's
    /// (door_handle closing, kettle_handle pads, drawer_pull retract); custom needs one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = super::names::force_axis)]
    pub force_axis: Option<String>,
    /// An explicit task frame in the cloud's frame; registration is skipped when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<TaskFrameInput>,
}

/// A task frame in the cloud's frame (m; directions need not be unit, but nonzero).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TaskFrameInput {
    pub origin: [f64; 3],
    /// The direction the grasp must push or pull in.
    pub force_direction: [f64; 3],
    /// The axis the part turns about; null or absent for a translation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 3, max_items = 3)]
    pub rotation_axis: Option<[f64; 3]>,
}

impl Task {
    pub fn into_core(self) -> Result<(TaskKind, TaskParams)> {
        let Task {
            kind,
            model_id,
            theta_max_deg,
            tau_min_nm,
            applied_force_n,
            force_axis,
            frame,
        } = self;
        // An explicit empty name is an error over REST (the empty string is proto3's unset).
        let kind = kind
            .parse()
            .map_err(|e: grasp_core::Error| e.at("task.kind"))?;
        let frame = match frame {
            Some(TaskFrameInput {
                origin,
                force_direction,
                rotation_axis,
            }) => Some(task_frame(
                Point::from(origin),
                Vector::from(force_direction),
                rotation_axis.map(Vector::from),
            )?),
            None => None,
        };
        let params = TaskParams {
            model_id,
            theta_max_deg,
            tau_min_nm,
            applied_force_n,
            force_axis: force_axis
                .map(|a| a.parse())
                .transpose()
                .map_err(|e: grasp_core::Error| e.at("task.force_axis"))?,
            frame,
        };
        Ok((kind, params))
    }
}

/// The task frame a plan used, in the cloud's frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PlanTaskFrame {
    pub origin: [f64; 3],
    pub force_direction: [f64; 3],
    /// Null for a task without a rotation axis.
    #[schema(min_items = 3, max_items = 3)]
    pub rotation_axis: Option<[f64; 3]>,
    /// `registration` (the registered model's frame) or `request` (the request's `frame`).
    #[schema(schema_with = super::names::frame_source)]
    pub source: String,
}

/// The registration a functional plan ran (trusted or not).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PlanRegistration {
    pub model_id: String,
    /// Fraction of the camera-facing model points within 8 mm of the scene; below 1/3 no task
    /// frame is placed.
    pub fitness: f64,
    pub rmse: f64,
    pub iterations: u64,
    pub converged: bool,
}

/// How a returned grasp meets the task (eq. 2.13).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct GraspTask {
    /// Angle between the grasp's force direction and the task's (degrees).
    pub force_angle_deg: f64,
    /// Distance from the grasp to the task's rotation axis (m); 0 without an axis.
    pub lever_arm_m: f64,
    /// τ = F·R (N·m).
    pub torque_nm: f64,
    /// 1 at the task's direction, falling linearly to 0 at θ_max.
    pub feasibility: f64,
}

/// A candidate a filter dropped (`return_rejected`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RejectedGrasp {
    #[schema(min_items = 16, max_items = 16)]
    pub pose: [f64; 16],
    pub width: f64,
    pub score: f64,
    /// One of the keys of `rejected`.
    #[schema(schema_with = super::names::reject_reason)]
    pub reason: String,
}
