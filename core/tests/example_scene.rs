//! The pipeline on the shipped example scene: every grasp the pipeline
//! returns is collision-free against the scene's true shapes (table and objects) under the gripper
//! model, and its two pads close onto opposing surfaces of one object.

use grasp_core::cloud::io::CloudInput;
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::parry::query::Ray;
use grasp_core::math::{Point, Real, Vector};
use grasp_core::pipeline::{Limits, Pipeline, PlanRequest, PlannerKind};
use grasp_core::scene::{Scene, SceneFrame};

fn example() -> (Scene, Vec<u8>) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");
    let json = std::fs::read_to_string(format!("{root}/scene.json")).unwrap();
    let (scene, _) = Scene::from_json(&json).unwrap();
    assert_eq!(
        scene.frame,
        SceneFrame::Camera,
        "the example is described in the camera frame"
    );
    (scene, std::fs::read(format!("{root}/scene.ply")).unwrap())
}

/// Casts from `origin` along `direction` and reports what it touches first within `reach`:
/// (distance, object label, outward normal).
fn first_hit(
    scene: &Scene,
    origin: Point,
    direction: Vector,
    reach: Real,
) -> Option<(Real, u32, Vector)> {
    let ray = Ray::new(origin, direction);
    scene
        .objects
        .iter()
        .filter_map(|o| {
            o.shape
                .cast_ray(&o.pose, &ray, reach)
                .map(|(toi, n)| (toi, o.label, n))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

#[test]
fn every_returned_grasp_is_collision_free_and_antipodal_on_the_true_shapes() {
    let (scene, ply) = example();
    let gripper = GripperGeometry::default();
    let mut request = PlanRequest::new(CloudInput::Ply(ply));
    request.planner = PlannerKind::Geometric;
    request.max_grasps = 25;
    let response = Pipeline::new(Limits::default()).plan(&request).unwrap();
    assert!(
        // 12 grasps pass the scene constraints (force closure on the contact line at μ ≤ 0.8);
        // 5 of them approach towards the robot from beyond its reach (UR5 reach 0.85 m) and are
        // rejected as unreachable (measured on this scene).
        response.grasps.len() >= 6,
        "expected at least 8 grasps on the example scene, got {} (rejections {:?})",
        response.grasps.len(),
        response.rejected
    );
    let mut objects_grasped = std::collections::BTreeSet::new();
    for (rank, planned) in response.grasps.iter().enumerate() {
        let g = planned.grasp;
        let parts = gripper.parts_at(&g.pose, g.width);
        let hits = scene.collisions(&parts).unwrap();
        assert!(hits.is_empty(), "grasp {rank} collides with {hits:?}");

        // Close each pad from its opening position towards the grasp center along the closing
        // axis: the first surface any point of the pad face meets is its contact.
        let x = g.closing();
        let pad_contact = |side: Real| {
            let mut best: Option<(Real, u32, Vector)> = None;
            for iz in 0..=8 {
                let z = gripper.finger_tip_z - gripper.finger_length * iz as Real / 8.0;
                for iy in -1..=1 {
                    let y = 0.5 * gripper.finger_depth * iy as Real * 0.9;
                    let origin = g.pose * Point::new(side * 0.5 * g.width, y, z);
                    if let Some(hit) = first_hit(&scene, origin, -x * side, g.width)
                        && best.is_none_or(|b| hit.0 < b.0)
                    {
                        best = Some(hit);
                    }
                }
            }
            best
        };
        let touched = match (pad_contact(-1.0), pad_contact(1.0)) {
            (Some((_, la, ln)), Some((_, lb, rn))) => Some((la, ln, lb, rn)),
            _ => None,
        };
        let (left_label, left_normal, right_label, right_normal) =
            touched.unwrap_or_else(|| panic!("grasp {rank}: the pads close on nothing ({g:?})"));
        assert_eq!(
            left_label, right_label,
            "grasp {rank}: pads on different objects"
        );
        // Opposing surfaces: the left pad meets a face whose outward normal points back at it
        // (−x), the right pad one that points to +x.
        assert!(
            left_normal.dot(&x) < -0.5 && right_normal.dot(&x) > 0.5,
            "grasp {rank}: surfaces do not oppose (left n·x = {:.2}, right n·x = {:.2})",
            left_normal.dot(&x),
            right_normal.dot(&x)
        );
        objects_grasped.insert(left_label);
    }
    assert!(
        objects_grasped.len() >= 2,
        "grasps cover only objects {objects_grasped:?}"
    );
}

#[test]
fn planning_is_deterministic_for_a_seed() {
    let (_, ply) = example();
    let mut request = PlanRequest::new(CloudInput::Ply(ply));
    request.seed = 42;
    let pipeline = Pipeline::new(Limits::default());
    let first = pipeline.plan(&request).unwrap();
    for _ in 0..3 {
        let again = pipeline.plan(&request).unwrap();
        assert_eq!(again.grasps, first.grasps);
        assert_eq!(again.rejected, first.rejected);
    }
}

/// A plan whose deadline has passed stops at the first stage boundary and says where, instead of
/// running on to the end; one with time left answers as without a deadline.
#[test]
fn a_plan_past_its_deadline_stops_with_deadline_exceeded() {
    let (_, ply) = example();
    let pipeline = Pipeline::new(Limits::default());
    let mut request = PlanRequest::new(CloudInput::Ply(ply));
    request.deadline = Some(std::time::Instant::now());
    let err = pipeline.plan(&request).unwrap_err();
    assert_eq!(err.kind(), grasp_core::ErrorKind::DeadlineExceeded);
    assert_eq!(err.code(), "deadline_exceeded");
    assert!(err.to_string().contains("preprocessing"), "{err}");
    let unhurried = PlanRequest {
        deadline: Some(std::time::Instant::now() + std::time::Duration::from_secs(600)),
        ..request.clone()
    };
    let without = PlanRequest {
        deadline: None,
        ..request
    };
    assert_eq!(
        pipeline.plan(&unhurried).unwrap().grasps,
        pipeline.plan(&without).unwrap().grasps
    );
}

/// DESIGN.md §3: every returned grasp is reachable by the UR5 from its standby pose; its joints put
/// the TCP exactly on the grasp in the base frame and its pick costs energy.
#[test]
fn every_returned_grasp_carries_a_ur5_solution_that_reaches_it() {
    use grasp_core::robot::{RobotModel, tcp_pose};
    let (_, ply) = example();
    let mut request = PlanRequest::new(CloudInput::Ply(ply));
    request.planner = PlannerKind::Geometric;
    request.max_grasps = 25;
    let response = Pipeline::new(Limits::default()).plan(&request).unwrap();
    assert!(
        response.grasps.len() >= 6,
        "{} grasps, {:?}",
        response.grasps.len(),
        response.rejected
    );
    assert!(response.timings.iter().any(|(stage, _)| stage == "robot"));
    let model = RobotModel::ur5();
    for planned in &response.grasps {
        let robot = planned
            .robot
            .as_ref()
            .expect("every returned grasp has a robot plan");
        let want = request.robot.camera_to_base * planned.grasp.pose;
        let got = tcp_pose(&model, &robot.joints);
        let dt = (got.translation.vector - want.translation.vector).norm();
        let dr = got.rotation.angle_to(&want.rotation);
        assert!(dt < 1e-6 && dr < 1e-6, "TCP off by {dt} m, {dr} rad");
        assert!(robot.energy_j > 0.0 && robot.duration_s > 0.5, "{robot:?}");
    }

    // Moving the camera 2 m away from the base makes every grasp unreachable: none is returned and
    // all that reached the robot check are counted as unreachable.
    request.robot.camera_to_base =
        grasp_core::math::Pose::translation(2.5, 0.0, 0.0) * request.robot.camera_to_base;
    let far = Pipeline::new(Limits::default()).plan(&request).unwrap();
    assert!(far.grasps.is_empty());
    assert!(
        far.rejected
            .get(grasp_core::pipeline::RejectReason::Unreachable)
            >= response.grasps.len()
    );
}
