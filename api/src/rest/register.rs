//! `/register`'s REST shapes: `cloud`, `model_id` or `model_cloud`, optional `init_pose` in;
//! `pose`, `fitness`, `rmse`, `iterations`, `hypotheses`, `timings_ms` out.

use grasp_core::cloud::io::CloudInput;
use grasp_core::registration::{self as core, ModelSource, TableChoice};
use grasp_core::{Error, Result};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::cloud::{Cloud, cloud_input};
use super::ordered::OrderedMap;
use super::plan::Plane;
use crate::fields;

/// `/register` request: exactly one of `model_id` and `model_cloud`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RegisterRequest {
    /// The scene, in the camera frame.
    pub cloud: Cloud,
    /// A library model: `door_handle` (alias `door_lever`), `drawer_pull`, `kettle_handle`
    /// (alias `kettle`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_id: Option<String>,
    /// An inline model in its own frame, in any cloud encoding (`points` may carry `normals`,
    /// outward, one per point; otherwise they are estimated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_cloud: Option<Cloud>,
    /// T_init, model → scene, 16 row-major numbers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 16, max_items = 16)]
    pub init_pose: Option<Vec<f64>>,
    /// Matching tolerance coefficient of eq. 2.9; default 0.6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matching_epsilon: Option<f64>,
    /// K, ICP steps per pass; default 50, at most 1000.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub icp_max_iterations: Option<u32>,
    /// ε of the ICP stop on the mean squared error (m²); default 1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub icp_convergence: Option<f64>,
    /// The table plane (n·p + d = 0) when known; otherwise estimated, unless `no_table`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Plane>,
    /// The scene is the object alone: no table removal, no upright prior.
    #[serde(default)]
    pub no_table: bool,
    /// Drop the upright prior (the model's up along the table normal).
    #[serde(default)]
    pub no_upright: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RegisterResponse {
    pub model_id: String,
    /// Model → scene, 16 row-major numbers.
    pub pose: Vec<f64>,
    /// Fraction of the camera-facing model points within the final ICP gate (8 mm) of the scene.
    pub fitness: f64,
    pub rmse: f64,
    pub iterations: u64,
    pub converged: bool,
    /// PPF hypotheses, best eq. 2.9 score first.
    pub hypotheses: Vec<Hypothesis>,
    /// The model's task frame in the scene frame, for library models with one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task_frame: Option<TaskFrame>,
    /// Scene points left for registration after the table and speckle removal.
    pub scene_points: u64,
    /// Milliseconds per stage, in execution order.
    #[schema(value_type = std::collections::HashMap<String, f64>)]
    pub timings_ms: OrderedMap<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Hypothesis {
    pub pose: Vec<f64>,
    pub score: u64,
    pub votes: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct TaskFrame {
    pub origin: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 3, max_items = 3)]
    pub rotation_axis: Option<[f64; 3]>,
    pub force_direction: [f64; 3],
}

impl TryFrom<RegisterRequest> for core::RegisterRequest {
    type Error = Error;

    fn try_from(value: RegisterRequest) -> Result<Self> {
        let RegisterRequest {
            cloud,
            model_id,
            model_cloud,
            init_pose,
            matching_epsilon,
            icp_max_iterations,
            icp_convergence,
            table,
            no_table,
            no_upright,
            seed,
        } = value;
        let model = match (model_id, model_cloud) {
            (Some(id), None) => ModelSource::Id(id),
            (None, Some(cloud)) => ModelSource::Cloud(cloud_input("model_cloud", cloud)?),
            _ => {
                return Err(Error::invalid(
                    "model",
                    "needs exactly one of model_id and model_cloud",
                ));
            }
        };
        let mut request = core::RegisterRequest::new(CloudInput::try_from(cloud)?, model);
        if let Some(m) = init_pose {
            request.init_pose = Some(fields::pose("init_pose", &m)?);
        }
        if let Some(e) = matching_epsilon {
            request.matching_epsilon = e;
        }
        if let Some(k) = icp_max_iterations {
            request.icp_max_iterations = k as usize;
        }
        if let Some(e) = icp_convergence {
            request.icp_convergence = e;
        }
        request.table = TableChoice::from_request(
            table
                .map(|Plane { normal, d }| fields::plane("table", &normal, d))
                .transpose()?,
            no_table,
        )?;
        request.upright = !no_upright;
        request.seed = seed.unwrap_or(0);
        Ok(request)
    }
}
