//! `Plan`'s gRPC response in `/plan`'s REST shape (grasp-cli prints both transports alike).

use grasp_core::math::quaternion_wxyz;
use grasp_core::pipeline::RejectReason;
use grasp_core::robot::SegmentKind;
use grasp_core::task::FrameSource;
use grasp_core::{Error, Result};

use super::{array, point, pose, pose_matrix, stage_timings, translation, vector};
use crate::pb;
use crate::proto::enums::WireEnum;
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

impl From<pb::PlanRegistration> for PlanRegistration {
    fn from(value: pb::PlanRegistration) -> Self {
        let pb::PlanRegistration {
            model_id,
            fitness,
            rmse_m,
            iterations,
            converged,
        } = value;
        PlanRegistration {
            model_id,
            fitness,
            rmse: rmse_m,
            iterations,
            converged,
        }
    }
}

same_fields! {
    { force_angle_deg, lever_arm_m, torque_nm, feasibility }
    pb::TaskAssessment => GraspTask,
}

impl TryFrom<pb::TrajectorySegment> for TrajectorySegment {
    type Error = Error;

    fn try_from(value: pb::TrajectorySegment) -> Result<Self> {
        let pb::TrajectorySegment {
            kind,
            start_s,
            end_s,
            first_sample,
            last_sample,
        } = value;
        Ok(TrajectorySegment {
            kind: SegmentKind::response_name("trajectory.segments.kind", kind)?,
            start_s,
            end_s,
            first_sample,
            last_sample,
        })
    }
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
            timings,
            model,
            task_frame,
            object_pose,
            registration,
            no_task_frame_reason,
            rejected_grasps,
            header,
            base_frame_id,
        } = value;
        Ok(PlanResponse {
            grasps: grasps
                .into_iter()
                .map(Grasp::try_from)
                .collect::<Result<_>>()?,
            rejected: in_reason_order(rejected)?,
            candidates,
            cloud: CloudStats::from(cloud.unwrap_or_default()),
            table: table.map(Plane::try_from).transpose()?,
            timings_ms: stage_timings(timings),
            model: Model::from(model.unwrap_or_default()),
            task_frame: task_frame.map(PlanTaskFrame::try_from).transpose()?,
            object_pose: object_pose
                .map(|p| pose_matrix("object_pose", Some(p)))
                .transpose()?,
            registration: registration.map(PlanRegistration::from),
            no_task_frame_reason: (!no_task_frame_reason.is_empty())
                .then_some(no_task_frame_reason),
            rejected_grasps: rejected_grasps
                .into_iter()
                .map(RejectedGrasp::try_from)
                .collect::<Result<_>>()?,
            header: header.map(super::header),
            base_frame_id: (!base_frame_id.is_empty()).then_some(base_frame_id),
        })
    }
}

/// The rejection counts by name in the core's reason order ([`RejectReason::ALL`], as `/plan`
/// lists them), whatever order the message carried them in.
fn in_reason_order(counts: Vec<pb::RejectionCount>) -> Result<OrderedMap<u64>> {
    let mut entries = counts
        .into_iter()
        .map(|pb::RejectionCount { reason, count }| {
            Ok((
                RejectReason::from_response("rejected.reason", reason)?,
                count,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    entries.sort_by_key(|(reason, _)| *reason);
    Ok(OrderedMap(
        entries
            .into_iter()
            .map(|(reason, count)| (reason.as_str().to_owned(), count))
            .collect(),
    ))
}

impl TryFrom<pb::Grasp> for Grasp {
    type Error = Error;

    fn try_from(value: pb::Grasp) -> Result<Self> {
        let pb::Grasp {
            pose: pose_message,
            width_m,
            score,
            base_point,
            joints_rad,
            energy_j,
            duration_s,
            peak_torque_nm,
            trajectory,
            task,
            id,
            pose_in_base,
            pre_grasp_approach,
            post_grasp_retreat,
            contacts,
        } = value;
        // An empty joint list: no robot check ran, so the robot fields are absent too.
        let robot = !joints_rad.is_empty();
        let tcp = pose("grasps.pose", pose_message)?;
        Ok(Grasp {
            pose: grasp_core::math::pose_to_row_major(&tcp),
            position: tcp.translation.vector.into(),
            orientation_wxyz: quaternion_wxyz(&tcp.rotation),
            width: width_m,
            score,
            base_point: point("grasps.base_point", base_point)?,
            joints: robot
                .then(|| array("grasp joints", joints_rad))
                .transpose()?,
            energy_j: robot.then_some(energy_j),
            duration_s: robot.then_some(duration_s),
            peak_torque_nm: robot
                .then(|| array("grasp peak_torque_nm", peak_torque_nm))
                .transpose()?,
            trajectory: trajectory.map(Trajectory::try_from).transpose()?,
            task: task.map(GraspTask::from),
            id,
            pose_in_base: pose_in_base
                .map(|p| pose_matrix("grasps.pose_in_base", Some(p)))
                .transpose()?,
            pre_grasp_approach: translation("grasps.pre_grasp_approach", pre_grasp_approach)?,
            post_grasp_retreat: translation("grasps.post_grasp_retreat", post_grasp_retreat)?,
            contacts: contacts
                .into_iter()
                .map(super::contact)
                .collect::<Result<_>>()?,
        })
    }
}

impl TryFrom<pb::Trajectory> for Trajectory {
    type Error = Error;

    fn try_from(value: pb::Trajectory) -> Result<Self> {
        let pb::Trajectory {
            sample_rate_hz,
            times_s,
            positions_rad,
            velocities_rad_per_s,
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
            positions: rows("positions_rad", positions_rad)?,
            velocities: rows("velocities_rad_per_s", velocities_rad_per_s)?,
            times_s,
            segments: segments
                .into_iter()
                .map(TrajectorySegment::try_from)
                .collect::<Result<_>>()?,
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
            origin: point("task_frame.origin", origin)?,
            force_direction: vector("task_frame.force_direction", force_direction)?,
            rotation_axis: rotation_axis
                .map(|a| vector("task_frame.rotation_axis", Some(a)))
                .transpose()?,
            source: FrameSource::response_name("task_frame.source", source)?,
        })
    }
}

impl TryFrom<pb::RejectedGrasp> for RejectedGrasp {
    type Error = Error;

    fn try_from(value: pb::RejectedGrasp) -> Result<Self> {
        let pb::RejectedGrasp {
            pose,
            width_m,
            score,
            reason,
        } = value;
        Ok(RejectedGrasp {
            pose: pose_matrix("rejected_grasps.pose", pose)?,
            width: width_m,
            score,
            reason: RejectReason::response_name("rejected_grasps.reason", reason)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejections_come_in_the_core_reason_order() {
        let counts = RejectReason::ALL
            .iter()
            .rev()
            .map(|r| pb::RejectionCount {
                reason: r.to_wire(),
                count: 1,
            })
            .collect();
        let names: Vec<String> = in_reason_order(counts)
            .unwrap()
            .0
            .into_iter()
            .map(|e| e.0)
            .collect();
        let want: Vec<String> = RejectReason::ALL
            .iter()
            .map(|r| r.as_str().to_owned())
            .collect();
        assert_eq!(names, want);
    }

    #[test]
    fn an_unspecified_reason_is_the_sender_s_error() {
        let counts = vec![pb::RejectionCount {
            reason: 0,
            count: 1,
        }];
        assert!(in_reason_order(counts).is_err());
    }
}
