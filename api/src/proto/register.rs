//! `Register` conversions: wire request → core request, core response → wire response (the
//! same validation as the REST shapes, through the shared helpers of [`crate::fields`]).

use grasp_core::cloud::io::CloudInput;
use grasp_core::math::{Point, Real, Vector, pose_to_row_major};
use grasp_core::registration::{ModelSource, RegisterRequest, RegisterResponse, TableChoice};
use grasp_core::{Error, Result};

use crate::fields::{plane, pose};
use crate::pb;

/// x, y, z triples of a packed f32 array (finiteness is [`ModelSource::inline_cloud`]'s check).
fn triples(field: &str, xyz: &[f32]) -> Result<Vec<[Real; 3]>> {
    if !xyz.len().is_multiple_of(3) {
        return Err(Error::invalid(
            field,
            format!("needs a multiple of 3 numbers, got {}", xyz.len()),
        ));
    }
    Ok(xyz
        .chunks_exact(3)
        .map(|c| [c[0] as Real, c[1] as Real, c[2] as Real])
        .collect())
}

/// An inline model from packed points and (optionally) as many packed normals.
pub fn model_cloud(xyz: &[f32], normals: &[f32]) -> Result<ModelSource> {
    if !normals.is_empty() && normals.len() != xyz.len() {
        return Err(Error::invalid(
            "model_cloud.normals",
            format!(
                "needs one normal per point ({} numbers), got {}",
                xyz.len(),
                normals.len()
            ),
        ));
    }
    ModelSource::inline_cloud(
        triples("model_cloud.xyz", xyz)?
            .into_iter()
            .map(Point::from)
            .collect(),
        (!normals.is_empty())
            .then(|| triples("model_cloud.normals", normals))
            .transpose()?
            .map(|n| n.into_iter().map(Vector::from).collect()),
    )
}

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
            Some(pb::register_request::Model::ModelCloud(pb::ModelCloud { xyz, normals })) => {
                model_cloud(&xyz, &normals)?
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
