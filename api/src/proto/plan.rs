//! `Plan` conversions: wire request → domain request, domain response → wire response, and the
//! wire names whose empty string is the default.

use grasp_core::cloud::io::CloudInput;
use grasp_core::geometry::Aabb;
use grasp_core::pipeline::{self as core, PlannerKind, RejectReason};
use grasp_core::robot::{SampledSegment, SampledTrajectory};
use grasp_core::{Error, Result};

use super::enums::WireEnum;
use super::geometry::{
    optional_pose_in, point_in, point_out, pose_in, pose_out, vector_in, vector_out,
};
use super::{plane_in, plane_out};
use crate::fields::{RobotFields, obstacle, override_gripper, robot};
use crate::pb;

impl TryFrom<pb::PlanRequest> for core::PlanRequest {
    type Error = Error;

    fn try_from(value: pb::PlanRequest) -> Result<Self> {
        let pb::PlanRequest {
            cloud,
            task,
            max_grasps,
            planner,
            num_points,
            seed,
            gripper,
            obstacles,
            workspace,
            table,
            viewpoint,
            clearance_m,
            robot: robot_request,
            prefer_low_energy,
            return_rejected,
            header,
        } = value;
        let cloud = cloud.ok_or_else(|| Error::invalid("cloud", "is required"))?;
        let mut request = core::PlanRequest::new(CloudInput::try_from(cloud)?);
        if let Some(h) = header {
            request.header = super::header_in(h)?;
        }
        (request.task, request.task_params) = super::task::task(task)?;
        if let Some(n) = max_grasps {
            request.max_grasps = n as usize;
        }
        request.planner = PlannerKind::from_wire("planner", planner)?.unwrap_or(PlannerKind::Auto);
        if let Some(n) = num_points {
            request.num_points = n as usize;
        }
        request.seed = seed;
        override_gripper(&mut request.gripper, gripper.map(Into::into));
        request.obstacles = obstacles
            .into_iter()
            .enumerate()
            .map(|(i, pb::Box { pose, size_m })| {
                let pose = pose_in(&format!("obstacles[{i}].pose"), pose)?;
                let size = vector_in(&format!("obstacles[{i}].size_m"), size_m)?;
                obstacle(i, pose, size)
            })
            .collect::<Result<_>>()?;
        if let Some(pb::Aabb { min, max }) = workspace {
            request.workspace = Some(Aabb::new(
                point_in("workspace.min", min)?,
                point_in("workspace.max", max)?,
            )?);
        }
        if let Some(t) = table {
            request.table = Some(plane_in("table", t)?);
        }
        if let Some(v) = viewpoint {
            request.viewpoint = point_in("viewpoint", Some(v))?;
        }
        if let Some(c) = clearance_m {
            request.clearance = c;
        }
        if let Some(pb::RobotRequest {
            camera_to_base,
            joint_state_rad,
            tcp_offset_m,
            return_trajectory,
            trajectory_rate_hz,
            enabled,
            base_frame_id,
        }) = robot_request
        {
            request.robot = robot(RobotFields {
                camera_to_base: optional_pose_in("robot.camera_to_base", camera_to_base)?,
                joint_state: (!joint_state_rad.is_empty()).then_some(&joint_state_rad[..]),
                tcp_offset: tcp_offset_m,
                return_trajectory,
                trajectory_rate_hz,
                enabled,
                base_frame_id: Some(base_frame_id),
            })?;
        }
        request.prefer_low_energy = prefer_low_energy;
        request.return_rejected = return_rejected;
        Ok(request)
    }
}

impl From<&core::PlanResponse> for pb::PlanResponse {
    fn from(value: &core::PlanResponse) -> Self {
        let core::PlanResponse {
            header,
            base_frame_id,
            grasps,
            rejected,
            candidates,
            cloud,
            table,
            timings,
            model,
            task,
            rejected_grasps,
        } = value;
        let (task_frame, object_pose, registration, no_task_frame_reason) =
            super::task::report_out(task.as_ref());
        pb::PlanResponse {
            grasps: grasps.iter().enumerate().map(grasp_out).collect(),
            rejected: RejectReason::ALL
                .iter()
                .map(|r| pb::RejectionCount {
                    reason: r.to_wire(),
                    count: rejected.get(*r) as u64,
                })
                .collect(),
            candidates: *candidates as u64,
            cloud: Some(pb::CloudStats::from(cloud)),
            table: table.as_ref().map(plane_out),
            timings: super::stage_timings(timings),
            model: Some(pb::ModelInfo::from(model)),
            task_frame,
            object_pose,
            registration,
            no_task_frame_reason,
            rejected_grasps: rejected_grasps
                .iter()
                .map(super::task::rejected_out)
                .collect(),
            header: super::header_out(header),
            base_frame_id: base_frame_id.clone().unwrap_or_default(),
        }
    }
}

/// Also the REST shape's source (the two carry the same numbers).
impl From<&core::CloudStats> for pb::CloudStats {
    fn from(value: &core::CloudStats) -> Self {
        let core::CloudStats {
            input_points,
            dropped_non_finite,
            after_crop,
            table_inliers,
            after_voxel,
            points_used,
        } = *value;
        pb::CloudStats {
            input_points: input_points as u64,
            dropped_non_finite: dropped_non_finite as u64,
            after_crop: after_crop as u64,
            table_inliers: table_inliers as u64,
            after_voxel: after_voxel as u64,
            points_used: points_used as u64,
        }
    }
}

/// Also the REST shape's source.
impl From<&core::ModelInfo> for pb::ModelInfo {
    fn from(value: &core::ModelInfo) -> Self {
        let core::ModelInfo {
            name,
            version,
            params,
            fallback,
        } = value;
        pb::ModelInfo {
            name: name.clone(),
            version: version.clone(),
            params: *params,
            fallback: *fallback,
        }
    }
}

/// Also the REST shape's source.
impl From<&SampledSegment> for pb::TrajectorySegment {
    fn from(value: &SampledSegment) -> Self {
        let SampledSegment {
            kind,
            first,
            last,
            start_s,
            end_s,
        } = *value;
        pb::TrajectorySegment {
            kind: kind.to_wire(),
            start_s,
            end_s,
            first_sample: first as u32,
            last_sample: last as u32,
        }
    }
}

/// The grasp ranked `rank` (0 the best), its rank its id.
fn grasp_out((rank, value): (usize, &core::PlannedGrasp)) -> pb::Grasp {
    let core::PlannedGrasp {
        grasp,
        base_point,
        robot,
        task,
        approach,
        retreat,
        contacts,
    } = value;
    let grasp_core::grasp::Grasp { pose, width, score } = grasp;
    let (pose_in_base, joints, energy_j, duration_s, peak_torque_nm, trajectory) = match robot {
        Some(core::RobotPlan {
            tcp_in_base,
            joints,
            energy_j,
            duration_s,
            peak_torque_nm,
            trajectory,
        }) => (
            Some(pose_out(tcp_in_base)),
            joints.to_vec(),
            *energy_j,
            *duration_s,
            peak_torque_nm.to_vec(),
            trajectory.as_ref().map(pb::Trajectory::from),
        ),
        None => (None, Vec::new(), 0.0, 0.0, Vec::new(), None),
    };
    pb::Grasp {
        pose: Some(pose_out(pose)),
        width_m: *width,
        score: *score,
        base_point: Some(point_out(base_point)),
        joints_rad: joints,
        energy_j,
        duration_s,
        peak_torque_nm,
        trajectory,
        task: task.as_ref().map(super::task::assessment_out),
        // Counts above u32::MAX cannot pass the core's max_grasps limit.
        id: u32::try_from(rank).unwrap_or(u32::MAX),
        pose_in_base,
        pre_grasp_approach: Some(translation_out(approach)),
        post_grasp_retreat: Some(translation_out(retreat)),
        contacts: contacts
            .iter()
            .flatten()
            .map(|c| pb::Contact {
                point: Some(point_out(&c.point)),
                normal: Some(vector_out(&c.normal)),
                object: None,
                normal_assumed: !c.observed,
            })
            .collect(),
    }
}

fn translation_out(t: &core::GripperTranslation) -> pb::GripperTranslation {
    let core::GripperTranslation {
        direction,
        desired_distance,
        min_distance,
    } = t;
    pb::GripperTranslation {
        direction: Some(vector_out(direction)),
        desired_distance_m: *desired_distance,
        min_distance_m: *min_distance,
    }
}

impl From<&SampledTrajectory> for pb::Trajectory {
    fn from(value: &SampledTrajectory) -> Self {
        let SampledTrajectory {
            sample_rate_hz,
            times_s,
            positions,
            velocities,
            segments,
        } = value;
        pb::Trajectory {
            sample_rate_hz: *sample_rate_hz,
            times_s: times_s.clone(),
            positions_rad: positions.iter().flatten().copied().collect(),
            velocities_rad_per_s: velocities.iter().flatten().copied().collect(),
            segments: segments.iter().map(pb::TrajectorySegment::from).collect(),
        }
    }
}

#[cfg(test)]
#[path = "plan_tests.rs"]
mod tests;
