//! What a robot cell needs besides the grasp pose, over both transports: the cloud's header
//! echoed, each grasp's rank id, its pose in the robot base frame, MoveIt-style approach and
//! retreat and its two contacts; and the robot stage turned off per request.

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_api::pb;
use grasp_api::rest::PlanResponse;
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::{Pose, pose_from_row_major};
use grasp_core::pipeline::default_camera_to_base;
use grasp_e2e::{grpc_plan, rest_plan, server};
use serde_json::json;

const FRAME: &str = "camera_depth_optical_frame";

fn example_ply() -> Vec<u8> {
    std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/scene.ply"
    ))
    .unwrap()
}

async fn rest(robot: serde_json::Value) -> PlanResponse {
    let body = json!({
        "cloud": {"ply_b64": BASE64.encode(example_ply())},
        "header": {"frame_id": FRAME, "stamp": {"sec": 1_700_000_000, "nanosec": 250_000_000}},
        "planner": "geometric", "seed": 7, "max_grasps": 5, "robot": robot,
    });
    let (status, body) = rest_plan(&server(), body.to_string()).await;
    assert_eq!(status, 200, "{body}");
    serde_json::from_value(body).expect("the /plan shape")
}

async fn grpc(robot: pb::RobotRequest) -> PlanResponse {
    let request = pb::PlanRequest {
        cloud: Some(pb::Cloud {
            data: Some(pb::cloud::Data::Ply(example_ply())),
        }),
        header: Some(pb::Header {
            frame_id: FRAME.into(),
            stamp: Some(prost_types::Timestamp {
                seconds: 1_700_000_000,
                nanos: 250_000_000,
            }),
        }),
        planner: pb::Planner::Geometric as i32,
        seed: 7,
        max_grasps: Some(5),
        robot: Some(robot),
        ..Default::default()
    };
    let response = grpc_plan(&server(), request).await.expect("gRPC plan");
    PlanResponse::try_from(response).expect("a well-formed response")
}

fn pose(m: &[f64; 16]) -> Pose {
    pose_from_row_major(m).expect("a rigid pose")
}

/// The checks both transports' answers must pass, with the robot stage on.
fn assert_cell_fields(r: &PlanResponse) {
    let header = r.header.as_ref().expect("the echoed header");
    assert_eq!(header.frame_id, FRAME);
    let stamp = header.stamp.expect("the echoed stamp");
    assert_eq!((stamp.sec, stamp.nanosec), (1_700_000_000, 250_000_000));
    assert_eq!(r.base_frame_id.as_deref(), Some("base_link"));
    assert!(!r.grasps.is_empty(), "the example scene has grasps");
    let finger_length = GripperGeometry::default().finger_length;
    for (rank, g) in r.grasps.iter().enumerate() {
        assert_eq!(g.id as usize, rank);
        let tcp = pose(&g.pose);
        // The default camera: the base-frame pose is camera_to_base × the cloud-frame pose.
        let want = default_camera_to_base() * tcp;
        let in_base = pose(&g.pose_in_base.expect("pose_in_base with the robot on"));
        assert!((want.translation.vector - in_base.translation.vector).norm() < 1e-9);
        assert!(want.rotation.angle_to(&in_base.rotation) < 1e-9);

        let approach = &g.pre_grasp_approach;
        let z = tcp.rotation * grasp_core::math::Vector::z();
        let direction = grasp_core::math::Vector::from(approach.direction);
        assert!(
            (direction - z).norm() < 1e-9,
            "approach along the gripper's +z"
        );
        assert_eq!(approach.desired_distance_m, 0.10);
        assert_eq!(approach.min_distance_m, finger_length);
        // A pick retreats up: away from the table, against the camera's view direction here.
        let up = grasp_core::math::Vector::from(g.post_grasp_retreat.direction);
        assert!((up.norm() - 1.0).abs() < 1e-9);
        let table = r.table.as_ref().expect("the example scene's table");
        assert!((up - grasp_core::math::Vector::from(table.normal)).norm() < 1e-9);

        assert_eq!(g.contacts.len(), 2, "grasp {rank}");
        let closing = tcp.rotation * grasp_core::math::Vector::x();
        let [left, right] = [&g.contacts[0], &g.contacts[1]];
        let offset = |c: &grasp_api::rest::Contact| {
            (grasp_core::math::Vector::from(c.point) - tcp.translation.vector).dot(&closing)
        };
        // The left pad sits at x = −w/2, the right at +w/2; each contact is between the pads.
        assert!(offset(left) < offset(right), "grasp {rank}");
        for c in [left, right] {
            assert!(
                offset(c).abs() <= g.width / 2.0 + 1e-6,
                "grasp {rank}: {c:?}"
            );
            assert!((grasp_core::math::Vector::from(c.normal).norm() - 1.0).abs() < 1e-6);
        }
    }
}

#[tokio::test]
async fn headers_base_poses_approach_retreat_and_contacts_over_both_transports() {
    let over_rest = rest(json!({})).await;
    assert_cell_fields(&over_rest);
    let over_grpc = grpc(pb::RobotRequest::default()).await;
    assert_cell_fields(&over_grpc);
    assert_eq!(over_rest.grasps.len(), over_grpc.grasps.len());
}

#[tokio::test]
async fn the_robot_stage_can_be_turned_off_and_the_base_frame_named() {
    let off_rest = rest(json!({"enabled": false})).await;
    let off_grpc = grpc(pb::RobotRequest {
        enabled: Some(false),
        ..Default::default()
    })
    .await;
    for r in [&off_rest, &off_grpc] {
        assert!(!r.grasps.is_empty());
        assert!(r.base_frame_id.is_none());
        assert_eq!(
            r.rejected
                .0
                .iter()
                .find(|e| e.0 == "unreachable")
                .map(|e| e.1),
            Some(0)
        );
        for g in &r.grasps {
            assert!(g.joints.is_none() && g.energy_j.is_none() && g.pose_in_base.is_none());
            // The motions do not need the robot.
            assert_eq!(g.pre_grasp_approach.desired_distance_m, 0.10);
        }
    }
    let named = rest(json!({"base_frame_id": "world"})).await;
    assert_eq!(named.base_frame_id.as_deref(), Some("world"));
    let named = grpc(pb::RobotRequest {
        base_frame_id: "world".into(),
        ..Default::default()
    })
    .await;
    assert_eq!(named.base_frame_id.as_deref(), Some("world"));
}
