//! `Register`'s gRPC response in `/register`'s REST shape.

use grasp_core::{Error, Result};

use super::{point, pose_matrix, stage_timings, vector};
use crate::pb;
use crate::rest::{Hypothesis, RegisterResponse, TaskFrame};

impl TryFrom<pb::PoseHypothesis> for Hypothesis {
    type Error = Error;

    fn try_from(value: pb::PoseHypothesis) -> Result<Self> {
        let pb::PoseHypothesis { pose, score, votes } = value;
        Ok(Hypothesis {
            pose: pose_matrix("hypotheses.pose", pose)?.to_vec(),
            score,
            votes,
        })
    }
}

impl TryFrom<pb::TaskFrame> for TaskFrame {
    type Error = Error;

    fn try_from(value: pb::TaskFrame) -> Result<Self> {
        let pb::TaskFrame {
            origin,
            rotation_axis,
            force_direction,
        } = value;
        Ok(TaskFrame {
            origin: point("task_frame.origin", origin)?,
            rotation_axis: rotation_axis
                .map(|a| vector("task_frame.rotation_axis", Some(a)))
                .transpose()?,
            force_direction: vector("task_frame.force_direction", force_direction)?,
        })
    }
}

impl TryFrom<pb::RegisterResponse> for RegisterResponse {
    type Error = Error;

    fn try_from(value: pb::RegisterResponse) -> Result<Self> {
        let pb::RegisterResponse {
            model_id,
            pose,
            fitness,
            rmse_m,
            iterations,
            converged,
            hypotheses,
            task_frame,
            scene_points,
            timings,
        } = value;
        Ok(RegisterResponse {
            model_id,
            pose: pose_matrix("pose", pose)?.to_vec(),
            fitness,
            rmse: rmse_m,
            iterations,
            converged,
            hypotheses: hypotheses
                .into_iter()
                .map(Hypothesis::try_from)
                .collect::<Result<_>>()?,
            task_frame: task_frame.map(TaskFrame::try_from).transpose()?,
            scene_points,
            timings_ms: stage_timings(timings),
        })
    }
}
