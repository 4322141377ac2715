//! The wire form of a domain `/plan` request, for clients that speak gRPC: a request read in the
//! REST shape (and validated into the core's [`core::PlanRequest`]) becomes the `PlanRequest`
//! message the server turns back into the same domain request. Every field is sent explicitly,
//! so the server's defaults cannot differ from the client's; explicit points become f32, the
//! contract's sensor precision.

use grasp_core::geometry::{Aabb, OrientedBox};
use grasp_core::pipeline::{self as core, default_camera_to_base};
use grasp_core::task::TaskParams;

use super::cloud::pb_cloud;
use super::enums::WireEnum;
use super::geometry::{point_out, pose_out, vector_out};
use super::task::frame_out;
use super::{gripper_out, plane_out};
use crate::pb;

impl From<&core::PlanRequest> for pb::PlanRequest {
    fn from(value: &core::PlanRequest) -> Self {
        let core::PlanRequest {
            cloud,
            header,
            task,
            task_params,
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
            robot,
            prefer_low_energy,
            return_rejected,
            // The server's, not the caller's: a deadline travels as the call's timeout.
            deadline: _,
        } = value;
        let TaskParams {
            model_id,
            theta_max_deg,
            tau_min_nm,
            applied_force_n,
            force_axis,
            frame,
        } = task_params;
        let core::RobotRequest {
            enabled,
            base_frame_id,
            camera_to_base,
            joint_state,
            tcp_offset,
            trajectory_rate_hz,
        } = robot;
        pb::PlanRequest {
            cloud: Some(pb_cloud(cloud)),
            task: Some(pb::Task {
                kind: task.to_wire(),
                model_id: model_id.clone().unwrap_or_default(),
                theta_max_deg: *theta_max_deg,
                tau_min_nm: *tau_min_nm,
                applied_force_n: *applied_force_n,
                force_axis: force_axis.map_or(0, WireEnum::to_wire),
                frame: frame.as_ref().map(frame_out),
            }),
            // Counts above u32::MAX cannot pass the core's limits; saturating keeps them refused.
            max_grasps: Some(u32::try_from(*max_grasps).unwrap_or(u32::MAX)),
            planner: planner.to_wire(),
            num_points: Some(u32::try_from(*num_points).unwrap_or(u32::MAX)),
            seed: *seed,
            gripper: Some(gripper_out(gripper)),
            obstacles: obstacles
                .iter()
                .map(|OrientedBox { pose, half_extents }| pb::Box {
                    pose: Some(pose_out(pose)),
                    size_m: Some(vector_out(&(half_extents * 2.0))),
                })
                .collect(),
            workspace: workspace.as_ref().map(|Aabb { min, max }| pb::Aabb {
                min: Some(point_out(min)),
                max: Some(point_out(max)),
            }),
            table: table.as_ref().map(plane_out),
            viewpoint: Some(point_out(viewpoint)),
            clearance_m: Some(*clearance),
            robot: Some(pb::RobotRequest {
                // Unset is the default camera exactly: a pose rebuilt from its quaternion may
                // differ from it in the last bits.
                camera_to_base: (*camera_to_base != default_camera_to_base())
                    .then(|| pose_out(camera_to_base)),
                joint_state_rad: joint_state.to_vec(),
                tcp_offset_m: *tcp_offset,
                return_trajectory: trajectory_rate_hz.is_some(),
                trajectory_rate_hz: *trajectory_rate_hz,
                enabled: Some(*enabled),
                base_frame_id: base_frame_id.clone(),
            }),
            prefer_low_energy: *prefer_low_energy,
            return_rejected: *return_rejected,
            header: super::header_out(header),
        }
    }
}

#[cfg(test)]
mod tests {
    use grasp_core::cloud::io::CloudInput;
    use grasp_core::geometry::Plane;
    use grasp_core::math::{Point, Pose, Vector};
    use grasp_core::pipeline::PlannerKind;
    use grasp_core::task::ForceAxis;
    use grasp_core::task::TaskKind;

    use super::*;

    fn round_trip(request: &core::PlanRequest) -> core::PlanRequest {
        core::PlanRequest::try_from(pb::PlanRequest::from(request)).unwrap()
    }

    /// A rotation rebuilt from its quaternion is equal to rounding (and may be the opposite
    /// quaternion of the same rotation).
    fn assert_same_pose(a: &Pose, b: &Pose) {
        let d = a.inverse() * b;
        assert!(d.rotation.angle() < 1e-12, "{a} vs {b}");
        assert!(d.translation.vector.norm() < 1e-12, "{a} vs {b}");
    }

    #[test]
    fn a_default_request_survives_the_wire() {
        let request = core::PlanRequest::new(CloudInput::Ply(b"ply\n".to_vec()));
        assert_eq!(round_trip(&request), request);
    }

    #[test]
    fn every_set_field_survives_the_wire() {
        // f32-exact coordinates: the contract carries explicit points as f32.
        let mut request = core::PlanRequest::new(CloudInput::points(vec![
            Point::new(0.25, -0.5, 0.75),
            Point::new(0.125, 0.0, 1.0),
        ]));
        request.task = TaskKind::Custom;
        request.task_params = TaskParams {
            model_id: Some("door_lever".into()),
            theta_max_deg: Some(20.0),
            tau_min_nm: Some(0.5),
            applied_force_n: Some(10.0),
            force_axis: Some(ForceAxis::Pads),
            frame: None,
        };
        request.max_grasps = 3;
        request.planner = PlannerKind::Geometric;
        request.num_points = 512;
        request.seed = 42;
        request.gripper.max_width = 0.07;
        request.obstacles = vec![
            OrientedBox::new(
                Pose::translation(0.1, 0.2, 0.3),
                Vector::new(0.05, 0.1, 0.2),
            )
            .unwrap(),
        ];
        request.workspace =
            Some(Aabb::new(Point::new(-1.0, -1.0, 0.0), Point::new(1.0, 1.0, 2.0)).unwrap());
        request.table = Some(Plane::new(Vector::new(0.0, 0.0, -1.0), 1.5).unwrap());
        request.viewpoint = Point::new(0.0, 0.0, -0.5);
        request.clearance = 0.01;
        let camera = Pose::from_parts(
            grasp_core::math::na::Translation3::new(0.4, 0.1, 0.8),
            grasp_core::math::Rotation::from_euler_angles(3.0, 0.1, -1.5),
        );
        request.robot.camera_to_base = camera;
        request.robot.joint_state = [0.1, -1.0, 1.0, -1.5, -1.5, 0.0];
        request.robot.tcp_offset = Some(0.2);
        request.robot.trajectory_rate_hz = Some(50.0);
        request.robot.enabled = false;
        request.robot.base_frame_id = "world".into();
        request.prefer_low_energy = true;
        request.return_rejected = true;
        request.header = core::Header {
            frame_id: "camera_color_optical_frame".into(),
            stamp: Some(core::Stamp::new("stamp", 1_700_000_000, 999_999_999).unwrap()),
        };
        let mut back = round_trip(&request);
        assert_same_pose(&back.robot.camera_to_base, &camera);
        back.robot.camera_to_base = camera;
        assert_eq!(back, request);
    }
}
