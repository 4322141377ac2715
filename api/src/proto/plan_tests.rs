use grasp_core::ErrorKind;
use grasp_core::geometry::OrientedBox;
use grasp_core::grasp::Grasp;
use grasp_core::math::{Point, Pose, Real, Rotation, UnitVector, Vector, na};
use grasp_core::task::{FunctionalKind, TaskKind};
use proptest::prelude::*;

use super::*;
use crate::proto::geometry;

fn cloud(xyz_m: Vec<f32>) -> Option<pb::Cloud> {
    Some(pb::Cloud {
        data: Some(pb::cloud::Data::Points(pb::Points {
            xyz_m,
            normals: vec![],
        })),
    })
}

fn xyz(x: Real, y: Real, z: Real) -> Option<pb::Point> {
    Some(pb::Point { x, y, z })
}

fn vector(x: Real, y: Real, z: Real) -> Option<pb::Vector3> {
    Some(pb::Vector3 { x, y, z })
}

fn request() -> pb::PlanRequest {
    pb::PlanRequest {
        cloud: cloud(vec![0.0, 0.0, 0.5, 0.1, 0.0, 0.5]),
        ..Default::default()
    }
}

fn err(r: pb::PlanRequest) -> String {
    let e = core::PlanRequest::try_from(r).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidArgument, "{e}");
    e.to_string()
}

#[test]
fn unset_fields_take_the_spec_defaults() {
    let r = core::PlanRequest::try_from(request()).unwrap();
    let want = core::PlanRequest::new(CloudInput::points(vec![
        Point::new(0.0, 0.0, 0.5),
        Point::new(Real::from(0.1f32), 0.0, 0.5),
    ]));
    assert_eq!(r, want);
}

#[test]
fn set_fields_reach_the_domain_request() {
    let mut p = request();
    p.task = Some(pb::Task {
        kind: pb::TaskKind::DoorHandle as i32,
        ..Default::default()
    });
    p.max_grasps = Some(3);
    p.planner = pb::Planner::Geometric as i32;
    p.num_points = Some(512);
    p.seed = 7;
    p.gripper = Some(pb::GripperOverrides {
        max_width_m: Some(0.1),
        mass_kg: Some(1.5),
        ..Default::default()
    });
    p.viewpoint = xyz(0.0, 0.0, -1.0);
    p.clearance_m = Some(0.01);
    p.table = Some(pb::Plane {
        normal: vector(0.0, 0.0, -2.0),
        offset_m: 1.5,
    });
    let r = core::PlanRequest::try_from(p).unwrap();
    assert_eq!(r.task, TaskKind::Functional(FunctionalKind::DoorHandle));
    assert_eq!((r.max_grasps, r.num_points, r.seed), (3, 512, 7));
    assert_eq!(r.planner, PlannerKind::Geometric);
    assert_eq!((r.gripper.max_width, r.gripper.mass), (0.1, 1.5));
    assert_eq!(r.gripper.finger_length, 0.045);
    assert_eq!(r.viewpoint, Point::new(0.0, 0.0, -1.0));
    assert_eq!(r.clearance, 0.01);
    let table = r.table.unwrap();
    assert!((table.normal.z + 1.0).abs() < 1e-12 && (table.d - 0.75).abs() < 1e-12);
}

#[test]
fn missing_cloud_and_ragged_points_are_invalid() {
    let mut p = request();
    p.cloud = None;
    assert!(err(p).contains("cloud"));
    let mut p = request();
    p.cloud = Some(pb::Cloud { data: None });
    assert!(err(p).contains("exactly one"));
    let mut p = request();
    p.cloud = cloud(vec![1.0; 7]);
    assert!(err(p).contains("7 numbers"));
}

#[test]
fn a_stamp_past_a_second_of_nanoseconds_is_refused() {
    let mut p = request();
    p.header = Some(pb::Header {
        frame_id: "cam".into(),
        stamp: Some(prost_types::Timestamp {
            seconds: 1,
            nanos: -1,
        }),
    });
    assert!(err(p.clone()).contains("header.stamp"));
    p.header.as_mut().unwrap().stamp = Some(prost_types::Timestamp {
        seconds: 1,
        nanos: 1_000_000_000,
    });
    assert!(err(p.clone()).contains("header.stamp"));
    p.header.as_mut().unwrap().stamp = Some(prost_types::Timestamp {
        seconds: 1,
        nanos: 7,
    });
    let r = core::PlanRequest::try_from(p).unwrap();
    assert_eq!(r.header.frame_id, "cam");
    assert_eq!(r.header.stamp.map(|s| s.nanosec), Some(7));
}

#[test]
fn unknown_enum_values_name_their_field() {
    let mut p = request();
    p.task = Some(pb::Task {
        kind: 42,
        ..Default::default()
    });
    let msg = err(p);
    assert!(msg.contains("task.kind") && msg.contains("42"), "{msg}");
    let mut p = request();
    p.planner = -1;
    let msg = err(p);
    assert!(msg.contains("planner") && msg.contains("-1"), "{msg}");
}

#[test]
fn obstacles_need_unit_quaternions_and_three_positive_sizes() {
    let identity = geometry::pose_out(&Pose::identity());
    let mut p = request();
    p.obstacles = vec![pb::Box {
        pose: Some(identity),
        size_m: vector(0.1, 0.2, 0.3),
    }];
    let r = core::PlanRequest::try_from(p.clone()).unwrap();
    assert_eq!(
        r.obstacles,
        vec![OrientedBox::new(Pose::identity(), Vector::new(0.05, 0.1, 0.15)).unwrap()]
    );

    let mut scaled = identity;
    scaled.orientation.as_mut().unwrap().w = 2.0;
    p.obstacles[0].pose = Some(scaled);
    let msg = err(p.clone());
    assert!(
        msg.contains("obstacles[0].pose.orientation") && msg.contains("unit quaternion"),
        "{msg}"
    );

    p.obstacles[0].pose = None;
    assert!(err(p.clone()).contains("obstacles[0].pose: is required"));

    p.obstacles[0].pose = Some(identity);
    p.obstacles[0].size_m = vector(0.1, 0.0, 0.1);
    assert!(err(p.clone()).contains("obstacles[0].size"));
    p.obstacles[0].size_m = None;
    assert!(err(p).contains("obstacles[0].size_m: is required"));
}

#[test]
fn workspace_and_viewpoint_are_checked() {
    let mut p = request();
    p.workspace = Some(pb::Aabb {
        min: xyz(0.0, 0.0, 1.0),
        max: xyz(1.0, 1.0, 0.0),
    });
    assert!(err(p).contains("workspace"));
    let mut p = request();
    p.viewpoint = xyz(0.0, Real::NAN, 0.0);
    assert!(err(p).contains("viewpoint"));
}

#[test]
fn depth_images_need_one_encoding() {
    let mut p = request();
    p.cloud = Some(pb::Cloud {
        data: Some(pb::cloud::Data::Depth(pb::DepthImage {
            data: None,
            width: 2,
            height: 2,
            ..Default::default()
        })),
    });
    assert!(err(p).contains("png16, mono16, f32"));
}

#[test]
fn ros_layouts_are_checked_at_the_edge_with_their_field_paths() {
    let mut p = request();
    p.cloud = Some(pb::Cloud {
        data: Some(pb::cloud::Data::Pointcloud2(pb::PointCloud2 {
            fields: vec![pb::PointField {
                name: "x".into(),
                offset: 0,
                datatype: 263,
                count: 1,
            }],
            ..Default::default()
        })),
    });
    assert!(err(p.clone()).contains("cloud.pointcloud2.fields[0].datatype"));
    p.cloud = Some(pb::Cloud {
        data: Some(pb::cloud::Data::Depth(pb::DepthImage {
            data: Some(pb::depth_image::Data::Mono16(vec![0; 8])),
            width: 2,
            height: 2,
            camera_info: Some(pb::CameraInfo {
                k: vec![1.0; 4],
                ..Default::default()
            }),
            ..Default::default()
        })),
    });
    assert!(err(p.clone()).contains("cloud.depth.camera_info.k"));
    p.cloud = Some(pb::Cloud {
        data: Some(pb::cloud::Data::Depth(pb::DepthImage {
            data: Some(pb::depth_image::Data::Mono16(vec![0; 8])),
            width: 2,
            height: 2,
            ..Default::default()
        })),
    });
    assert!(err(p).contains("fx, fy, cx, cy, or camera_info"));
}

#[test]
fn trajectory_and_energy_options_reach_the_domain_request() {
    let mut p = request();
    p.prefer_low_energy = true;
    p.robot = Some(pb::RobotRequest {
        return_trajectory: true,
        ..Default::default()
    });
    let r = core::PlanRequest::try_from(p.clone()).unwrap();
    assert!(r.prefer_low_energy);
    assert_eq!(r.robot.trajectory_rate_hz, Some(100.0));
    p.robot = Some(pb::RobotRequest {
        return_trajectory: true,
        trajectory_rate_hz: Some(250.0),
        ..Default::default()
    });
    let r = core::PlanRequest::try_from(p.clone()).unwrap();
    assert_eq!(r.robot.trajectory_rate_hz, Some(250.0));
    // A rate without the flag is a mistake, not an ignored field.
    p.robot = Some(pb::RobotRequest {
        trajectory_rate_hz: Some(250.0),
        ..Default::default()
    });
    assert!(err(p).contains("robot.return_trajectory"));
}

fn planned(pose: Pose) -> core::PlannedGrasp {
    let grasp = Grasp {
        pose,
        width: 0.04,
        score: 0.9,
    };
    let translation = core::GripperTranslation {
        direction: UnitVector::new_normalize(grasp.approach()),
        desired_distance: 0.1,
        min_distance: 0.045,
    };
    core::PlannedGrasp {
        base_point: grasp.base_point(&Default::default()),
        grasp,
        robot: None,
        task: None,
        approach: translation,
        retreat: translation,
        contacts: None,
    }
}

proptest! {
    /// domain → proto → domain: a grasp's pose parses back to the same pose, its quaternion in
    /// x, y, z, w order.
    #[test]
    fn grasp_pose_round_trips(
        t in prop::array::uniform3(-2.0f64..2.0),
        e in prop::array::uniform3(-3.0f64..3.0),
    ) {
        let pose = Pose::from_parts(
            na::Translation3::new(t[0], t[1], t[2]),
            Rotation::from_euler_angles(e[0], e[1], e[2]),
        );
        let g = grasp_out((0, &planned(pose)));
        let back = geometry::pose_in("pose", g.pose).unwrap();
        prop_assert!((back.to_homogeneous() - pose.to_homogeneous()).abs().max() < 1e-12);
        let wire = g.pose.unwrap();
        let p = wire.position.unwrap();
        prop_assert_eq!([p.x, p.y, p.z], t);
        let q = wire.orientation.unwrap();
        let q = Rotation::from_quaternion(na::Quaternion::new(q.w, q.x, q.y, q.z));
        prop_assert!(q.angle_to(&pose.rotation) < 1e-9);
    }
}

#[test]
fn response_lists_every_reason_and_keeps_stage_order() {
    let mut rejected = core::Rejections::default();
    rejected.add_n(RejectReason::TooWide, 4);
    let mut timings = core::Timings::default();
    timings.record("sanitize", 1.0);
    timings.record("crop", 2.0);
    let r = core::PlanResponse {
        grasps: vec![planned(Pose::identity())],
        rejected,
        candidates: 5,
        cloud: core::CloudStats::default(),
        table: None,
        timings,
        model: core::ModelInfo {
            name: "geometric".into(),
            version: "0".into(),
            params: 0,
            fallback: true,
        },
        task: None,
        rejected_grasps: Vec::new(),
        header: core::Header {
            frame_id: "camera_depth_optical_frame".into(),
            stamp: Some(core::Stamp::new("stamp", 1_700_000_000, 5).unwrap()),
        },
        base_frame_id: Some("base_link".into()),
    };
    let p = pb::PlanResponse::from(&r);
    let header = p.header.clone().expect("the echoed header");
    assert_eq!(header.frame_id, "camera_depth_optical_frame");
    assert_eq!(
        header.stamp,
        Some(prost_types::Timestamp {
            seconds: 1_700_000_000,
            nanos: 5
        })
    );
    assert_eq!(p.base_frame_id, "base_link");
    let g = &p.grasps[0];
    assert_eq!(g.id, 0);
    assert!(g.pose_in_base.is_none() && g.contacts.is_empty());
    let approach = g.pre_grasp_approach.unwrap();
    assert_eq!(approach.desired_distance_m, 0.1);
    assert_eq!(approach.direction.unwrap().z, 1.0);
    assert_eq!(p.rejected.len(), RejectReason::ALL.len());
    let count = |reason: pb::RejectReason| {
        p.rejected
            .iter()
            .find(|r| r.reason == reason as i32)
            .map(|r| r.count)
    };
    assert_eq!(count(pb::RejectReason::TooWide), Some(4));
    assert_eq!(count(pb::RejectReason::Duplicate), Some(0));
    let stages: Vec<_> = p.timings.iter().map(|t| t.stage.as_str()).collect();
    assert_eq!(stages, ["sanitize", "crop"]);
    let b = p.grasps[0].base_point.unwrap();
    assert!(
        b.x == 0.0 && b.y == 0.0 && (b.z + 0.035).abs() < 1e-12,
        "{b:?}"
    );
}

#[test]
fn task_fields_reach_the_domain_request_and_bad_ones_name_themselves() {
    let mut p = request();
    p.return_rejected = true;
    p.task = Some(pb::Task {
        kind: pb::TaskKind::Custom as i32,
        model_id: "kettle".into(),
        theta_max_deg: Some(20.0),
        tau_min_nm: Some(0.5),
        applied_force_n: Some(10.0),
        force_axis: pb::ForceAxis::Pads as i32,
        frame: Some(pb::TaskFrame {
            origin: xyz(0.0, 0.1, 0.6),
            rotation_axis: None,
            force_direction: vector(0.0, -2.0, 0.0),
        }),
    });
    let r = core::PlanRequest::try_from(p.clone()).unwrap();
    assert_eq!(r.task, TaskKind::Custom);
    assert!(r.return_rejected);
    let t = &r.task_params;
    assert_eq!(t.model_id.as_deref(), Some("kettle"));
    assert_eq!(
        (t.theta_max_deg, t.tau_min_nm, t.applied_force_n),
        (Some(20.0), Some(0.5), Some(10.0))
    );
    assert_eq!(t.force_axis, Some(grasp_core::task::ForceAxis::Pads));
    let f = t.frame.unwrap();
    assert!(f.rotation_axis.is_none() && (f.force_direction.y + 1.0).abs() < 1e-12);
    let mut bad = p.clone();
    bad.task
        .as_mut()
        .unwrap()
        .frame
        .as_mut()
        .unwrap()
        .rotation_axis = vector(0.0, 0.0, 0.0);
    assert!(err(bad).contains("rotation_axis"));
    let mut bad = p.clone();
    bad.task.as_mut().unwrap().frame.as_mut().unwrap().origin = None;
    assert!(err(bad).contains("task.frame.origin"));
    let mut bad = p;
    bad.task.as_mut().unwrap().force_axis = 9;
    assert!(err(bad).contains("task.force_axis"));
}
