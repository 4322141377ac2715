//! `Register` conversions: wire request → core request (and back, for clients), core response →
//! wire response (the same validation as the REST shapes, through the shared helpers of
//! [`crate::fields`]).

use grasp_core::cloud::io::CloudInput;
use grasp_core::registration::{ModelSource, RegisterRequest, RegisterResponse, TableChoice};
use grasp_core::{Error, Result};

use super::cloud::{cloud_input, pb_cloud};
use super::geometry::{optional_pose_in, pose_out};
use super::task::frame_out;
use super::{plane_in, plane_out};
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

/// The wire form of a domain registration request, for clients. Every field is sent explicitly,
/// so the server's defaults cannot differ from the client's.
impl From<&RegisterRequest> for pb::RegisterRequest {
    fn from(request: &RegisterRequest) -> Self {
        let RegisterRequest {
            cloud,
            model,
            init_pose,
            matching_epsilon,
            icp_max_iterations,
            icp_convergence,
            table,
            upright,
            seed,
        } = request;
        let (table, no_table) = match table {
            TableChoice::Estimate => (None, false),
            TableChoice::Given(plane) => (Some(plane_out(plane)), false),
            TableChoice::None => (None, true),
        };
        pb::RegisterRequest {
            cloud: Some(pb_cloud(cloud)),
            model: Some(match model {
                ModelSource::Id(id) => pb::register_request::Model::ModelId(id.clone()),
                ModelSource::Cloud(model) => {
                    pb::register_request::Model::ModelCloud(pb_cloud(model))
                }
            }),
            init_pose: init_pose.as_ref().map(pose_out),
            matching_epsilon: Some(*matching_epsilon),
            // Counts above u32::MAX cannot pass the server's limits; saturating keeps them refused.
            icp_max_iterations: Some(u32::try_from(*icp_max_iterations).unwrap_or(u32::MAX)),
            icp_convergence_m2: Some(*icp_convergence),
            table,
            no_table,
            no_upright: !upright,
            seed: *seed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rest;

    #[test]
    fn the_wire_request_converts_back_to_the_same_domain_request() {
        let body = serde_json::json!({
            // Values f32 holds exactly: the wire's points are f32.
            "cloud": {"points": [[0.0, 0.0, 0.5], [0.125, 0.0, 0.5], [0.0, 0.125, 0.5]]},
            "model_cloud": {"points": [[0.0, 0.0, 0.0], [0.125, 0.0, 0.0]]},
            "init_pose": [1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1],
            "matching_epsilon": 0.5,
            "icp_max_iterations": 20,
            "icp_convergence": 1e-8,
            "table": {"normal": [0, 0, -1], "d": 0.625},
            "no_upright": true,
            "seed": 9,
        });
        let wire: rest::RegisterRequest = serde_json::from_value(body).unwrap();
        let domain = RegisterRequest::try_from(wire).unwrap();
        let back = RegisterRequest::try_from(pb::RegisterRequest::from(&domain)).unwrap();
        assert_eq!(back, domain);

        let alone: rest::RegisterRequest = serde_json::from_value(serde_json::json!({
            "cloud": {"points": [[0.0, 0.0, 0.5]]}, "model_id": "drawer_pull", "no_table": true,
        }))
        .unwrap();
        let domain = RegisterRequest::try_from(alone).unwrap();
        let wire = pb::RegisterRequest::from(&domain);
        assert!(wire.no_table && wire.table.is_none());
        assert_eq!(RegisterRequest::try_from(wire).unwrap(), domain);
    }
}
