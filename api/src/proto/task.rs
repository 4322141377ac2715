//! The task fields of `Plan`: the request's task (kind, eq. 2.13 parameters, explicit frame)
//! into the core's [`TaskKind`] and [`TaskParams`], and the response's task frame, registration,
//! per-grasp assessments and rejected candidates out.

use grasp_core::Result;
use grasp_core::pipeline::RejectedGrasp;
use grasp_core::task::TaskAssessment;
use grasp_core::task::TaskFrame;
use grasp_core::task::{
    ForceAxis, ObjectRegistration, TaskKind, TaskParams, TaskReport, task_frame,
};

use super::enums::WireEnum;
use super::geometry::{point_in, point_out, pose_out, vector_in, vector_out};
use crate::pb;

/// The request's task: `None` is `pick` with no parameters.
pub fn task(value: Option<pb::Task>) -> Result<(TaskKind, TaskParams)> {
    let Some(pb::Task {
        kind,
        model_id,
        theta_max_deg,
        tau_min_nm,
        applied_force_n,
        force_axis,
        frame,
    }) = value
    else {
        return Ok((TaskKind::Pick, TaskParams::default()));
    };
    let params = TaskParams {
        model_id: (!model_id.is_empty()).then_some(model_id),
        theta_max_deg,
        tau_min_nm,
        applied_force_n,
        force_axis: ForceAxis::from_wire("task.force_axis", force_axis)?,
        frame: frame.map(frame_in).transpose()?,
    };
    let kind = TaskKind::from_wire("task.kind", kind)?.unwrap_or(TaskKind::Pick);
    Ok((kind, params))
}

/// An explicit task frame (cloud frame): origin, force direction, and a rotation axis or none.
pub fn frame_in(value: pb::TaskFrame) -> Result<TaskFrame> {
    let pb::TaskFrame {
        origin,
        rotation_axis,
        force_direction,
    } = value;
    task_frame(
        point_in("task.frame.origin", origin)?,
        vector_in("task.frame.force_direction", force_direction)?,
        rotation_axis
            .map(|a| vector_in("task.frame.rotation_axis", Some(a)))
            .transpose()?,
    )
}

pub fn frame_out(frame: &TaskFrame) -> pb::TaskFrame {
    let TaskFrame {
        origin,
        rotation_axis,
        force_direction,
    } = frame;
    pb::TaskFrame {
        origin: Some(point_out(origin)),
        rotation_axis: rotation_axis.as_ref().map(|a| vector_out(a)),
        force_direction: Some(vector_out(force_direction)),
    }
}

/// The response's task fields: `task_frame`, `object_pose`, `registration`,
/// `no_task_frame_reason` (all unset for `pick`).
pub fn report_out(
    report: Option<&TaskReport>,
) -> (
    Option<pb::PlanTaskFrame>,
    Option<pb::Pose>,
    Option<pb::PlanRegistration>,
    String,
) {
    let Some(TaskReport {
        kind: _,
        frame,
        source,
        registration,
        unresolved,
    }) = report
    else {
        return (None, None, None, String::new());
    };
    let task_frame = match (frame, source) {
        (Some(f), Some(s)) => Some(pb::PlanTaskFrame {
            frame: Some(frame_out(f)),
            source: s.to_wire(),
        }),
        _ => None,
    };
    let (object_pose, registration) = match registration {
        Some(ObjectRegistration {
            model_id,
            pose,
            fitness,
            rmse,
            iterations,
            converged,
            part_pose: _,
            part_fitness: _,
        }) => (
            Some(pose_out(pose)),
            Some(pb::PlanRegistration {
                model_id: model_id.clone(),
                fitness: *fitness,
                rmse_m: *rmse,
                iterations: *iterations as u64,
                converged: *converged,
            }),
        ),
        None => (None, None),
    };
    (
        task_frame,
        object_pose,
        registration,
        unresolved.clone().unwrap_or_default(),
    )
}

pub fn assessment_out(a: &TaskAssessment) -> pb::TaskAssessment {
    let TaskAssessment {
        force_angle,
        lever_arm,
        torque,
        feasibility,
        failure: _,
    } = a;
    pb::TaskAssessment {
        force_angle_deg: force_angle.to_degrees(),
        lever_arm_m: *lever_arm,
        torque_nm: *torque,
        feasibility: *feasibility,
    }
}

pub fn rejected_out(r: &RejectedGrasp) -> pb::RejectedGrasp {
    let RejectedGrasp { grasp, reason } = r;
    pb::RejectedGrasp {
        pose: Some(pose_out(&grasp.pose)),
        width_m: grasp.width,
        score: grasp.score,
        reason: reason.to_wire(),
    }
}
