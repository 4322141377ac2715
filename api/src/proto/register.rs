//! `Register` conversions: wire request → core request, core response → wire response (the
//! same validation as the REST shapes, through the shared helpers of [`crate::fields`]).

use grasp_core::cloud::io::CloudInput;
use grasp_core::math::pose_to_row_major;
use grasp_core::registration::{ModelSource, RegisterRequest, RegisterResponse, TableChoice};
use grasp_core::{Error, Result};

use super::cloud::cloud_input;
use crate::fields::{plane, pose};
use crate::pb;

impl TryFrom<pb::RegisterRequest> for RegisterRequest {
    type Error = Error;

    fn try_from(value: pb::RegisterRequest) -> Result<Self> {
        let pb::RegisterRequest {
            cloud,
            model,
            init_pose,
            matching_epsilon,
            icp_max_iterations,
            icp_convergence,
            table,
            no_table,
            no_upright,
            seed,
        } = value;
        let cloud = cloud.ok_or_else(|| Error::invalid("cloud", "is required"))?;
        let model = match model {
            Some(pb::register_request::Model::ModelId(id)) => ModelSource::Id(id),
            Some(pb::register_request::Model::ModelCloud(cloud)) => {
                ModelSource::Cloud(cloud_input("model_cloud", cloud)?)
            }
            None => return Err(Error::invalid("model", "needs model_id or model_cloud")),
        };
        let mut request = RegisterRequest::new(CloudInput::try_from(cloud)?, model);
        if !init_pose.is_empty() {
            request.init_pose = Some(pose("init_pose", &init_pose)?);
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
                .map(|pb::Plane { normal, d }| plane("table", &normal, d))
                .transpose()?,
            no_table,
        )?;
        request.upright = !no_upright;
        request.seed = seed;
        Ok(request)
    }
}

impl From<&RegisterResponse> for pb::RegisterResponse {
    fn from(value: &RegisterResponse) -> Self {
        let RegisterResponse {
            model_id,
            pose,
            fitness,
            rmse,
            iterations,
            converged,
            hypotheses,
            task_frame,
            scene_points,
            timings,
        } = value;
        Self {
            model_id: model_id.clone(),
            pose: pose_to_row_major(pose).to_vec(),
            fitness: *fitness,
            rmse: *rmse,
            iterations: *iterations as u64,
            converged: *converged,
            hypotheses: hypotheses
                .iter()
                .map(|h| pb::PoseHypothesis {
                    pose: pose_to_row_major(&h.pose).to_vec(),
                    score: h.score as u64,
                    votes: h.votes as u64,
                })
                .collect(),
            task_frame: task_frame.map(|t| pb::TaskFrame {
                origin: t.origin.coords.iter().copied().collect(),
                rotation_axis: t
                    .rotation_axis
                    .map_or_else(Vec::new, |a| a.iter().copied().collect()),
                force_direction: t.force_direction.iter().copied().collect(),
            }),
            scene_points: *scene_points as u64,
            timings_ms: super::stage_timings(timings),
        }
    }
}
