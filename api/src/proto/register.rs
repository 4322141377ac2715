//! `Register` conversions: wire request → core request, core response → wire response (the
//! same validation as the REST shapes, through the shared helpers of [`crate::fields`]).

use grasp_core::cloud::io::CloudInput;
use grasp_core::registration::{ModelSource, RegisterRequest, RegisterResponse, TableChoice};
use grasp_core::{Error, Result};

use super::cloud::cloud_input;
use super::geometry::{optional_pose_in, pose_out};
use super::plane_in;
use super::task::frame_out;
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
            icp_convergence_m2,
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
        request.init_pose = optional_pose_in("init_pose", init_pose)?;
        if let Some(e) = matching_epsilon {
            request.matching_epsilon = e;
        }
        if let Some(k) = icp_max_iterations {
            request.icp_max_iterations = k as usize;
        }
        if let Some(e) = icp_convergence_m2 {
            request.icp_convergence = e;
        }
        request.table =
            TableChoice::from_request(table.map(|t| plane_in("table", t)).transpose()?, no_table)?;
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
            pose: Some(pose_out(pose)),
            fitness: *fitness,
            rmse_m: *rmse,
            iterations: *iterations as u64,
            converged: *converged,
            hypotheses: hypotheses
                .iter()
                .map(|h| pb::PoseHypothesis {
                    pose: Some(pose_out(&h.pose)),
                    score: h.score as u64,
                    votes: h.votes as u64,
                })
                .collect(),
            task_frame: task_frame.as_ref().map(frame_out),
            scene_points: *scene_points as u64,
            timings: super::stage_timings(timings),
        }
    }
}
