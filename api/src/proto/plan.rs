//! `Plan` conversions: wire request → domain request, domain response → wire response, and the
//! wire names whose empty string is the default.

use grasp_core::cloud::io::CloudInput;
use grasp_core::math::{pose_to_row_major, quaternion_wxyz};
use grasp_core::pipeline::{self as core, PlannerKind, RejectReason};
use grasp_core::robot::{SampledSegment, SampledTrajectory};
use grasp_core::task::TaskKind;
use grasp_core::{Error, Result};

use crate::fields::{RobotFields, aabb, obstacle, override_gripper, plane, point, robot};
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
            clearance,
            robot: robot_request,
            prefer_low_energy,
            return_rejected,
        } = value;
        let cloud = cloud.ok_or_else(|| Error::invalid("cloud", "is required"))?;
        let mut request = core::PlanRequest::new(CloudInput::try_from(cloud)?);
        (request.task, request.task_params) = super::task::task(task)?;
        if let Some(n) = max_grasps {
            request.max_grasps = n as usize;
        }
        request.planner = planner_kind(&planner)?;
        if let Some(n) = num_points {
            request.num_points = n as usize;
        }
        request.seed = seed;
        override_gripper(&mut request.gripper, gripper);
        request.obstacles = obstacles
            .into_iter()
            .enumerate()
            .map(|(i, pb::Box { pose, size })| obstacle(i, &pose, &size))
            .collect::<Result<_>>()?;
        if let Some(pb::Aabb { min, max }) = workspace {
            request.workspace = Some(aabb(&min, &max)?);
        }
        if let Some(pb::Plane { normal, d }) = table {
            request.table = Some(plane("table", &normal, d)?);
        }
        if !viewpoint.is_empty() {
            request.viewpoint = point("viewpoint", &viewpoint)?;
        }
        if let Some(c) = clearance {
            request.clearance = c;
        }
        if let Some(pb::RobotRequest {
            camera_to_base,
            joint_state,
            tcp_offset,
            return_trajectory,
            trajectory_rate_hz,
        }) = robot_request
        {
            request.robot = robot(RobotFields {
                camera_to_base: (!camera_to_base.is_empty()).then_some(&camera_to_base[..]),
                joint_state: (!joint_state.is_empty()).then_some(&joint_state[..]),
                tcp_offset,
                return_trajectory,
                trajectory_rate_hz,
            })?;
        }
        request.prefer_low_energy = prefer_low_energy;
        request.return_rejected = return_rejected;
        Ok(request)
    }
}

/// A task name; the empty string is the default (`pick`).
pub fn task_kind(name: &str) -> Result<TaskKind> {
    if name.is_empty() {
        Ok(TaskKind::Pick)
    } else {
        name.parse()
    }
}

/// A planner name; the empty string is the default (`auto`).
pub fn planner_kind(name: &str) -> Result<PlannerKind> {
    if name.is_empty() {
        Ok(PlannerKind::Auto)
    } else {
        name.parse()
    }
}

impl From<&core::PlanResponse> for pb::PlanResponse {
    fn from(value: &core::PlanResponse) -> Self {
        let core::PlanResponse {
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
            grasps: grasps.iter().map(pb::Grasp::from).collect(),
            rejected: RejectReason::ALL
                .iter()
                .map(|r| (r.as_str().to_owned(), rejected.get(*r) as u64))
                .collect(),
            candidates: *candidates as u64,
            cloud: Some(pb::CloudStats::from(cloud)),
            table: table.as_ref().map(|p| pb::Plane {
                normal: p.normal.iter().copied().collect(),
                d: p.d,
            }),
            timings_ms: super::stage_timings(timings),
            model: Some(pb::ModelInfo::from(model)),
            task_frame,
            object_pose,
            registration,
            no_task_frame_reason,
            rejected_grasps: rejected_grasps
                .iter()
                .map(super::task::rejected_out)
                .collect(),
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
            kind: kind.as_str().to_owned(),
            start_s,
            end_s,
            first_sample: first as u32,
            last_sample: last as u32,
        }
    }
}

impl From<&core::PlannedGrasp> for pb::Grasp {
    fn from(value: &core::PlannedGrasp) -> Self {
        let core::PlannedGrasp {
            grasp,
            base_point,
            robot,
            task,
        } = value;
        let grasp_core::grasp::Grasp { pose, width, score } = grasp;
        let (joints, energy_j, duration_s, peak_torque_nm, trajectory) = match robot {
            Some(core::RobotPlan {
                joints,
                energy_j,
                duration_s,
                peak_torque_nm,
                trajectory,
            }) => (
                joints.to_vec(),
                *energy_j,
                *duration_s,
                peak_torque_nm.to_vec(),
                trajectory.as_ref().map(pb::Trajectory::from),
            ),
            None => (Vec::new(), 0.0, 0.0, Vec::new(), None),
        };
        pb::Grasp {
            pose: pose_to_row_major(pose).to_vec(),
            position: pose.translation.vector.iter().copied().collect(),
            orientation_wxyz: quaternion_wxyz(&pose.rotation).to_vec(),
            width: *width,
            score: *score,
            base_point: base_point.iter().copied().collect(),
            joints,
            energy_j,
            duration_s,
            peak_torque_nm,
            trajectory,
            task: task.as_ref().map(super::task::assessment_out),
        }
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
            positions: positions.iter().flatten().copied().collect(),
            velocities: velocities.iter().flatten().copied().collect(),
            segments: segments.iter().map(pb::TrajectorySegment::from).collect(),
        }
    }
}

#[cfg(test)]
#[path = "plan_tests.rs"]
mod tests;
