use grasp_core::ErrorKind;
use grasp_core::math::Point;
use grasp_core::pipeline::PlannerKind;
use grasp_core::task::{FunctionalKind, TaskKind};

use super::*;

fn parse(json: &str) -> Result<core::PlanRequest> {
    let dto: PlanRequest =
        serde_json::from_str(json).map_err(|e| Error::invalid("json", e.to_string()))?;
    core::PlanRequest::try_from(dto)
}

#[test]
fn minimal_request_takes_the_defaults() {
    let r = parse(r#"{"cloud": {"points": [[0, 0, 0.5], [0.1, 0, 0.5]]}}"#).unwrap();
    let want = core::PlanRequest::new(CloudInput::points(vec![
        Point::new(0.0, 0.0, 0.5),
        Point::new(0.1, 0.0, 0.5),
    ]));
    assert_eq!(r, want);
}

#[test]
fn fields_reach_the_domain_request() {
    let r = parse(
        r#"{"cloud": {"ply_b64": "cGx5"}, "task": {"kind": "drawer_pull"}, "max_grasps": 3,
            "planner": "geometric", "num_points": 720, "seed": 9, "gripper": {"mass": 1.5},
            "obstacles": [{"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1], "size": [0.2, 0.2, 0.1]}],
            "workspace": {"min": [-1, -1, 0], "max": [1, 1, 2]},
            "table": {"normal": [0, 0, -1], "d": 0.75}, "viewpoint": [0, 0, 0], "clearance": 0.01}"#,
    )
    .unwrap();
    assert_eq!(r.cloud, CloudInput::Ply(b"ply".to_vec()));
    assert_eq!(r.task, TaskKind::Functional(FunctionalKind::DrawerPull));
    assert_eq!(r.planner, PlannerKind::Geometric);
    assert_eq!((r.max_grasps, r.num_points, r.seed), (3, 720, 9));
    assert_eq!(r.gripper.mass, 1.5);
    assert_eq!(r.obstacles.len(), 1);
    assert!((r.obstacles[0].half_extents.z - 0.05).abs() < 1e-12);
    assert!(r.workspace.is_some() && r.table.is_some());
    assert_eq!(r.clearance, 0.01);
}

fn invalid(json: &str) -> String {
    let e = parse(json).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidArgument, "{e}");
    e.to_string()
}

#[test]
fn cloud_needs_exactly_one_representation() {
    assert!(invalid(r#"{"cloud": {}}"#).contains("got none"));
    let msg = invalid(r#"{"cloud": {"points": [], "ply_b64": ""}}"#);
    assert!(msg.contains("points and ply_b64"), "{msg}");
    let msg = invalid(r#"{"cloud": {"pcd_b64": "not base64!"}}"#);
    assert!(
        msg.contains("cloud.pcd_b64") && msg.contains("base64"),
        "{msg}"
    );
    let msg = invalid(
        r#"{"cloud": {"depth": {"width": 1, "height": 1, "fx": 1, "fy": 1, "cx": 0, "cy": 0, "depth_scale": 1}}}"#,
    );
    assert!(msg.contains("png_b64, u16_b64, f32_b64; got none"), "{msg}");
    let msg = invalid(
        r#"{"cloud": {"depth": {"u16_b64": "", "width": 1, "height": 1, "fx": 1, "fy": 1, "cx": 0}}}"#,
    );
    assert!(msg.contains("all of fx, fy, cx, cy"), "{msg}");
    let msg = invalid(
        r#"{"cloud": {"depth": {"png_b64": "", "width": 1, "height": 1, "fx": 1, "fy": 1, "cx": 0, "cy": 0, "step": 2}}}"#,
    );
    assert!(msg.contains("not a PNG"), "{msg}");
    let msg = invalid(r#"{"cloud": {"ply_b64": "", "normals": [[0, 0, 1]]}}"#);
    assert!(msg.contains("cloud.normals"), "{msg}");
    let msg = invalid(r#"{"cloud": {"points": [[0, 0, 1]], "normals": []}}"#);
    assert!(msg.contains("one normal per point"), "{msg}");
}

#[test]
fn camera_info_takes_ros_1_and_ros_2_names() {
    for (k, d) in [("k", "d"), ("K", "D")] {
        let body = format!(
            r#"{{"cloud": {{"depth": {{"u16_b64": "AAA=", "width": 1, "height": 1,
                "camera_info": {{"{k}": [1, 0, 0, 0, 1, 0, 0, 0, 1], "{d}": [], "distortion_model": ""}}}}}}}}"#
        );
        let r = parse(&body).unwrap();
        let CloudInput::Depth(image) = r.cloud else {
            panic!("a depth image: {:?}", r.cloud)
        };
        assert_eq!(image.encoding, grasp_core::cloud::io::DepthEncoding::Mono16);
        assert_eq!(image.depth_scale, 0.001);
        assert_eq!(image.intrinsics.fx, 1.0);
    }
}

#[test]
fn unknown_task_names_it_and_lists_the_valid_ones() {
    let msg = invalid(r#"{"cloud": {"points": [[0,0,1]]}, "task": {"kind": "fly"}}"#);
    for name in [
        "fly",
        "pick",
        "door_handle",
        "kettle_handle",
        "drawer_pull",
        "custom",
    ] {
        assert!(msg.contains(name), "{msg}");
    }
}

#[test]
fn non_rigid_obstacle_pose_is_refused() {
    let msg = invalid(
        r#"{"cloud": {"points": [[0,0,1]]}, "obstacles": [{"pose": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "size": [1,1,1]}]}"#,
    );
    assert!(msg.contains("obstacles[0].pose"), "{msg}");
}

#[test]
fn typos_and_wrong_lengths_fail_deserialization() {
    assert!(
        serde_json::from_str::<PlanRequest>(r#"{"cloud": {"points": []}, "max_grasp": 3}"#)
            .is_err()
    );
    assert!(serde_json::from_str::<PlanRequest>(r#"{"cloud": {"points": [[1, 2]]}}"#).is_err());
}
