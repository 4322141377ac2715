//! The task fields of `Plan`: the request's task (kind, eq. 2.13 parameters, explicit frame)
//! into the core's [`TaskKind`] and [`TaskParams`], and the response's task frame, registration,
//! per-grasp assessments and rejected candidates out.

use grasp_core::Result;
use grasp_core::math::{Real, Vector, pose_to_row_major};
use grasp_core::pipeline::RejectedGrasp;
use grasp_core::task::TaskAssessment;
use grasp_core::task::TaskFrame;
use grasp_core::task::{ObjectRegistration, TaskKind, TaskParams, TaskReport, task_frame};

use super::plan::task_kind;
use crate::fields::point;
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
        force_axis: if force_axis.is_empty() {
            None
        } else {
            Some(force_axis.parse()?)
        },
        frame: frame.map(|f| frame_in(&f)).transpose()?,
    };
    Ok((task_kind(&kind)?, params))
}

/// An explicit task frame (cloud frame): origin and force direction of 3 numbers, rotation axis
/// of 3 or none.
pub fn frame_in(value: &pb::TaskFrame) -> Result<TaskFrame> {
    let pb::TaskFrame {
        origin,
        rotation_axis,
        force_direction,
    } = value;
    let vector = |field: &str, v: &[Real]| point(field, v).map(|p| Vector::from(p.coords));
    task_frame(
        point("task.frame.origin", origin)?,
        vector("task.frame.force_direction", force_direction)?,
        if rotation_axis.is_empty() {
            None
        } else {
            Some(vector("task.frame.rotation_axis", rotation_axis)?)
        },
    )
}

pub fn frame_out(frame: &TaskFrame) -> pb::TaskFrame {
    let TaskFrame {
        origin,
        rotation_axis,
        force_direction,
    } = frame;
    pb::TaskFrame {
        origin: origin.coords.iter().copied().collect(),
        rotation_axis: rotation_axis.map_or_else(Vec::new, |a| a.iter().copied().collect()),
        force_direction: force_direction.iter().copied().collect(),
    }
}

/// The response's task fields: `task_frame`, `object_pose`, `registration`,
/// `no_task_frame_reason` (all unset for `pick`).
pub fn report_out(
    report: Option<&TaskReport>,
) -> (
    Option<pb::PlanTaskFrame>,
    Vec<Real>,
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
        return (None, Vec::new(), None, String::new());
    };
    let task_frame = match (frame, source) {
        (Some(f), Some(s)) => Some(pb::PlanTaskFrame {
            frame: Some(frame_out(f)),
            source: s.as_str().to_owned(),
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
            pose_to_row_major(pose).to_vec(),
            Some(pb::PlanRegistration {
                model_id: model_id.clone(),
                fitness: *fitness,
                rmse: *rmse,
                iterations: *iterations as u64,
                converged: *converged,
            }),
        ),
        None => (Vec::new(), None),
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
        pose: pose_to_row_major(&grasp.pose).to_vec(),
        width: grasp.width,
        score: grasp.score,
        reason: reason.as_str().to_owned(),
    }
}
