//! `Register`'s gRPC response in `/register`'s REST shape.

use grasp_core::{Error, Result};

use super::{array, optional_array, stage_timings};
use crate::pb;
use crate::rest::{Hypothesis, RegisterResponse, TaskFrame};

same_fields! {
    { pose, score, votes }
    pb::PoseHypothesis => Hypothesis,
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
            origin: array("task_frame.origin", origin)?,
            rotation_axis: optional_array("task_frame.rotation_axis", rotation_axis)?,
            force_direction: array("task_frame.force_direction", force_direction)?,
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
            rmse,
            iterations,
            converged,
            hypotheses,
            task_frame,
            scene_points,
            timings_ms,
        } = value;
        Ok(RegisterResponse {
            model_id,
            pose,
            fitness,
            rmse,
            iterations,
            converged,
            hypotheses: hypotheses.into_iter().map(Hypothesis::from).collect(),
            task_frame: task_frame.map(TaskFrame::try_from).transpose()?,
            scene_points,
            timings_ms: stage_timings(timings_ms),
        })
    }
}
