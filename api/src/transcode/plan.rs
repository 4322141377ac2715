//! `Plan`'s gRPC response in `/plan`'s REST shape (grasp-cli prints both transports alike).

use std::collections::HashMap;

use grasp_core::pipeline::RejectReason;
use grasp_core::{Error, Result};

use super::{array, optional_array, stage_timings};
use crate::pb;
use crate::rest::{
    CloudStats, Grasp, GraspTask, Model, OrderedMap, PlanRegistration, PlanResponse, PlanTaskFrame,
    Plane, RejectedGrasp, Trajectory, TrajectorySegment,
};

same_fields! {
    {
        input_points,
        dropped_non_finite,
        after_crop,
        table_inliers,
        after_voxel,
        points_used,
    }
    pb::CloudStats => CloudStats,
}

same_fields! {
    { name, version, params, fallback }
    pb::ModelInfo => Model,
}

same_fields! {
    { model_id, fitness, rmse, iterations, converged }
    pb::PlanRegistration => PlanRegistration,
}

same_fields! {
    { force_angle_deg, lever_arm_m, torque_nm, feasibility }
    pb::TaskAssessment => GraspTask,
}

same_fields! {
    { kind, start_s, end_s, first_sample, last_sample }
    pb::TrajectorySegment => TrajectorySegment,
}

impl TryFrom<pb::PlanResponse> for PlanResponse {
    type Error = Error;

    fn try_from(value: pb::PlanResponse) -> Result<Self> {
        let pb::PlanResponse {
            grasps,
            rejected,
            candidates,
            cloud,
            table,
            timings_ms,
            model,
            task_frame,
            object_pose,
            registration,
            no_task_frame_reason,
            rejected_grasps,
        } = value;
        Ok(PlanResponse {
            grasps: grasps
                .into_iter()
                .map(Grasp::try_from)
                .collect::<Result<_>>()?,
            rejected: in_reason_order(rejected),
            candidates,
            cloud: CloudStats::from(cloud.unwrap_or_default()),
            table: table.map(Plane::try_from).transpose()?,
            timings_ms: stage_timings(timings_ms),
            model: Model::from(model.unwrap_or_default()),
            task_frame: task_frame.map(PlanTaskFrame::try_from).transpose()?,
            object_pose: optional_array("object_pose", object_pose)?,
            registration: registration.map(PlanRegistration::from),
            no_task_frame_reason: (!no_task_frame_reason.is_empty())
                .then_some(no_task_frame_reason),
            rejected_grasps: rejected_grasps
                .into_iter()
                .map(RejectedGrasp::try_from)
                .collect::<Result<_>>()?,
        })
    }
}

/// The rejection counts in the core's reason order ([`RejectReason::ALL`], as `/plan` lists
/// them); names this build does not know come last, by name.
fn in_reason_order(counts: HashMap<String, u64>) -> OrderedMap<u64> {
    let rank = |name: &str| {
        RejectReason::ALL
            .iter()
            .position(|r| r.as_str() == name)
            .unwrap_or(usize::MAX)
    };
    let mut entries: Vec<(String, u64)> = counts.into_iter().collect();
    entries.sort_by(|a, b| rank(&a.0).cmp(&rank(&b.0)).then_with(|| a.0.cmp(&b.0)));
    OrderedMap(entries)
}

impl TryFrom<pb::Grasp> for Grasp {
    type Error = Error;

    fn try_from(value: pb::Grasp) -> Result<Self> {
        let pb::Grasp {
            pose,
            position,
            orientation_wxyz,
            width,
            score,
            base_point,
            joints,
            energy_j,
            duration_s,
            peak_torque_nm,
            trajectory,
            task,
        } = value;
        // An empty joint list: no robot check ran, so the robot fields are absent too.
        let robot = !joints.is_empty();
        Ok(Grasp {
            pose: array("grasp pose", pose)?,
            position: array("grasp position", position)?,
            orientation_wxyz: array("grasp orientation_wxyz", orientation_wxyz)?,
            width,
            score,
            base_point: array("grasp base_point", base_point)?,
            joints: robot.then(|| array("grasp joints", joints)).transpose()?,
            energy_j: robot.then_some(energy_j),
            duration_s: robot.then_some(duration_s),
            peak_torque_nm: robot
                .then(|| array("grasp peak_torque_nm", peak_torque_nm))
                .transpose()?,
            trajectory: trajectory.map(Trajectory::try_from).transpose()?,
            task: task.map(GraspTask::from),
        })
    }
}

impl TryFrom<pb::Trajectory> for Trajectory {
    type Error = Error;

    fn try_from(value: pb::Trajectory) -> Result<Self> {
        let pb::Trajectory {
            sample_rate_hz,
            times_s,
            positions,
            velocities,
            segments,
        } = value;
        let rows = |field: &str, flat: Vec<f64>| -> Result<Vec<[f64; 6]>> {
            if flat.len() != 6 * times_s.len() {
                return Err(Error::invalid(
                    format!("trajectory.{field}"),
                    format!(
                        "needs 6 numbers per sample ({} samples), got {}",
                        times_s.len(),
                        flat.len()
                    ),
                ));
            }
            Ok(flat
                .chunks_exact(6)
                .map(|c| std::array::from_fn(|i| c[i]))
                .collect())
        };
        Ok(Trajectory {
            sample_rate_hz,
            positions: rows("positions", positions)?,
            velocities: rows("velocities", velocities)?,
            times_s,
            segments: segments.into_iter().map(TrajectorySegment::from).collect(),
        })
    }
}

impl TryFrom<pb::PlanTaskFrame> for PlanTaskFrame {
    type Error = Error;

    fn try_from(value: pb::PlanTaskFrame) -> Result<Self> {
        let pb::PlanTaskFrame { frame, source } = value;
        let pb::TaskFrame {
            origin,
            rotation_axis,
            force_direction,
        } = frame.ok_or_else(|| Error::invalid("response task_frame.frame", "is missing"))?;
        Ok(PlanTaskFrame {
            origin: array("task_frame.origin", origin)?,
            force_direction: array("task_frame.force_direction", force_direction)?,
            rotation_axis: optional_array("task_frame.rotation_axis", rotation_axis)?,
            source,
        })
    }
}

impl TryFrom<pb::RejectedGrasp> for RejectedGrasp {
    type Error = Error;

    fn try_from(value: pb::RejectedGrasp) -> Result<Self> {
        let pb::RejectedGrasp {
            pose,
            width,
            score,
            reason,
        } = value;
        Ok(RejectedGrasp {
            pose: array("rejected_grasps.pose", pose)?,
            width,
            score,
            reason,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejections_come_in_the_core_reason_order() {
        let counts: HashMap<String, u64> = RejectReason::ALL
            .iter()
            .rev()
            .map(|r| (r.as_str().to_owned(), 1))
            .chain([("zz_unknown".to_owned(), 2)])
            .collect();
        let names: Vec<String> = in_reason_order(counts).0.into_iter().map(|e| e.0).collect();
        let mut want: Vec<String> = RejectReason::ALL
            .iter()
            .map(|r| r.as_str().to_owned())
            .collect();
        want.push("zz_unknown".to_owned());
        assert_eq!(names, want);
    }
}
