//! `/plan` with the functional tasks on the shipped example scenes (`examples/functional/`),
//! every returned grasp judged against the scene's TRUE object and task frame (not the
//! registered ones): the evaluator's closing on the true shapes must end on a functional part,
//! and the force direction and the torque must meet eq. 2.13 in the true frame.

use crate::cloud::io::CloudInput;
use crate::eval::{EvalConfig, Evaluator};
use crate::gripper::GripperGeometry;
use crate::math::parry::shape::Cuboid;
use crate::math::{Point, Real, Vector};
use crate::pipeline::{
    Pipeline, PlanRequest, PlanResponse, PlanSwitches, PlannerKind, RejectReason,
};
use crate::scene::Scene;
use crate::task::FunctionalKind;
use crate::task::FunctionalTruth;
use crate::task::{FrameSource, TaskKind, TaskParams, task_frame};
use crate::task::{TaskDescriptor, assess};

struct Example {
    kind: FunctionalKind,
    ply: &'static [u8],
    scene: &'static str,
    truth: &'static str,
}

const EXAMPLES: [Example; 3] = [
    Example {
        kind: FunctionalKind::DoorHandle,
        ply: include_bytes!("../../../examples/functional/door_handle.ply"),
        scene: include_str!("../../../examples/functional/door_handle.json"),
        truth: include_str!("../../../examples/functional/door_handle.task.json"),
    },
    Example {
        kind: FunctionalKind::DrawerPull,
        ply: include_bytes!("../../../examples/functional/drawer_pull.ply"),
        scene: include_str!("../../../examples/functional/drawer_pull.json"),
        truth: include_str!("../../../examples/functional/drawer_pull.task.json"),
    },
    Example {
        kind: FunctionalKind::KettleHandle,
        ply: include_bytes!("../../../examples/functional/kettle_handle.ply"),
        scene: include_str!("../../../examples/functional/kettle_handle.json"),
        truth: include_str!("../../../examples/functional/kettle_handle.task.json"),
    },
];

/// The plan request of an example: its cloud, its task, and its support plane from the scene
/// file (a robot knows its floor or table; the door example's camera, low in front of the door
/// as a robot's would be, sees more leaf than table: `without_the_support_plane_the_door_is_still_registered`).
fn request(example: &Example) -> PlanRequest {
    let (scene, _) = Scene::from_json(example.scene).unwrap();
    let mut r = PlanRequest::new(CloudInput::Ply(example.ply.to_vec()));
    r.task = TaskKind::from(example.kind);
    r.planner = PlannerKind::Geometric;
    r.max_grasps = 10;
    r.table = Some(scene.table.plane());
    r
}

/// Asserts that every grasp of `response` serves the task on the TRUE object: eq. 2.13's
/// direction and torque in the true task frame, and the true functional part inside the
/// closing region (the box swept between the pads at the grasp's width). Returns how many of
/// them the evaluator also closes with force closure at μ ≤ 0.8 on the true shapes (a stricter
/// protocol: it opens the hand fully first, DESIGN.md §7).
fn check_against_truth(example: &Example, response: &PlanResponse) -> usize {
    let (scene, _) = Scene::from_json(example.scene).unwrap();
    let truth = FunctionalTruth::from_json(example.truth).unwrap();
    let descriptor = TaskDescriptor::builtin(example.kind);
    let gripper = GripperGeometry::default();
    // The object's parts are one rigid body: a pad on the bar and its post holds the pull.
    let parts: Vec<_> = truth.parts.iter().map(|(_, label, _)| *label).collect();
    let evaluator = Evaluator::new(&scene, gripper, EvalConfig::default())
        .unwrap()
        .with_rigid_groups(&[parts]);
    let functional = truth.functional_labels();
    let mut closed = 0;
    for (i, g) in response.grasps.iter().enumerate() {
        let region = gripper.closing_region(g.grasp.width);
        let (box_pose, cuboid) = (g.grasp.pose * region.pose, Cuboid::new(region.half_extents));
        let on_part = scene
            .objects
            .iter()
            .filter(|o| functional.contains(&o.label))
            .any(|o| {
                o.shape
                    .intersects_cuboid(&o.pose, &box_pose, &cuboid)
                    .unwrap()
            });
        let a = assess(&g.grasp, &descriptor, &truth.task_frame, on_part);
        let verdict = evaluator.evaluate(&g.grasp).unwrap();
        assert_eq!(
            a.failure, None,
            "{:?} grasp {i}: {a:?} against the true frame (evaluator: {:?} on {:?}, hit {:?})",
            example.kind, verdict.reason, verdict.object, verdict.collided_with
        );
        closed += usize::from(verdict.success);
    }
    closed
}

#[test]
fn every_returned_grasp_serves_the_task_on_the_true_object() {
    let pipeline = Pipeline::default();
    for example in &EXAMPLES {
        let response = pipeline.plan(&request(example)).unwrap();
        let task = response
            .task
            .as_ref()
            .expect("a functional plan reports its task");
        assert_eq!(task.kind, TaskKind::from(example.kind));
        assert_eq!(task.source, Some(FrameSource::Registration), "{task:?}");
        let registration = task.registration.as_ref().unwrap();
        let truth = FunctionalTruth::from_json(example.truth).unwrap();
        let frame = task.frame.unwrap();
        let origin_error = (frame.origin - truth.task_frame.origin).norm();
        let direction_error = frame
            .force_direction
            .angle(&truth.task_frame.force_direction)
            .to_degrees();
        let closed = check_against_truth(example, &response);
        let part_rotation = registration.part_pose.map(|p| {
            p.rotation
                .angle_to(&truth.object_pose.rotation)
                .to_degrees()
        });
        eprintln!(
            "{:?}: fitness {:.3} (functional group {:?}, its rotation {:?}° from the truth), \
             task origin {:.1} mm and force direction {:.2}° from the truth; {} grasps ({closed} \
             with force closure at μ ≤ 0.8); {:.0} ms in all, {:?}; rejected {:?}",
            example.kind,
            registration.fitness,
            registration.part_fitness,
            part_rotation,
            origin_error * 1e3,
            direction_error,
            response.grasps.len(),
            response.timings.total_ms(),
            response.timings,
            response.rejected
        );
        assert!(
            !response.grasps.is_empty(),
            "{:?}: no grasp, rejected {:?}",
            example.kind,
            response.rejected
        );
        // Every returned grasp explains itself, and the task filter did reject candidates.
        for g in &response.grasps {
            let a = g.task.unwrap();
            assert!(a.failure.is_none() && a.feasibility > 0.0, "{a:?}");
            assert!(g.robot.is_some());
        }
        let task_rejections = [
            RejectReason::TaskDirection,
            RejectReason::TaskTorque,
            RejectReason::TaskPart,
        ]
        .map(|r| response.rejected.get(r));
        assert!(
            task_rejections.iter().sum::<usize>() > 0,
            "{task_rejections:?}"
        );
        assert!(response.timings.get("registration_icp").is_some());
        assert!(response.timings.get("task_filter").is_some());
    }
}

#[test]
fn the_three_arms_of_fig_9_filter_progressively() {
    let pipeline = Pipeline::default();
    let example = &EXAMPLES[0];
    let mut r = request(example);
    r.max_grasps = 100;
    let arm = |scene_constraints, task_constraints| {
        let switches = PlanSwitches {
            scene_constraints,
            task_constraints,
            robot: false,
            ..PlanSwitches::default()
        };
        pipeline.plan_with(&r, &switches).unwrap()
    };
    let alone = arm(false, false);
    let scene = arm(true, false);
    let full = arm(true, true);
    // Without the robot check nothing is unreachable, and every arm assesses its grasps.
    for response in [&alone, &scene, &full] {
        assert_eq!(response.rejected.get(RejectReason::Unreachable), 0);
        assert!(
            response
                .grasps
                .iter()
                .all(|g| g.robot.is_none() && g.task.is_some())
        );
    }
    let invalid = |r: &PlanResponse| {
        r.grasps
            .iter()
            .filter(|g| g.task.unwrap().failure.is_some())
            .count()
    };
    assert!(invalid(&alone) > 0 && invalid(&scene) > 0);
    assert_eq!(invalid(&full), 0);
    // Only the scene filter counts these (the planner itself counts cloud collisions too).
    for reason in [
        RejectReason::CollisionHidden,
        RejectReason::ContactNormal,
        RejectReason::NotAntipodal,
    ] {
        assert_eq!(alone.rejected.get(reason), 0, "{reason:?}");
    }
    assert!(scene.rejected.get(RejectReason::CollisionHidden) > 0);
    assert_eq!(scene.rejected.get(RejectReason::TaskPart), 0);
}

#[test]
fn an_explicit_frame_skips_registration_and_the_part_test() {
    let pipeline = Pipeline::default();
    let example = &EXAMPLES[2];
    let truth = FunctionalTruth::from_json(example.truth).unwrap();
    let mut r = request(example);
    r.task = TaskKind::Custom;
    r.return_rejected = true;
    let f = truth.task_frame;
    r.task_params = TaskParams {
        force_axis: Some(crate::task::ForceAxis::Pads),
        frame: Some(task_frame(f.origin, f.force_direction.into_inner(), None).unwrap()),
        ..TaskParams::default()
    };
    let response = pipeline.plan(&r).unwrap();
    let task = response.task.as_ref().unwrap();
    assert_eq!(task.source, Some(FrameSource::Request));
    assert!(task.registration.is_none());
    assert!(response.timings.get("registration_icp").is_none());
    assert_eq!(response.rejected.get(RejectReason::TaskPart), 0);
    assert!(!response.grasps.is_empty());
    // The rejected candidates come back, at most 16 per reason, each with its reason counted.
    assert!(!response.rejected_grasps.is_empty());
    for reason in RejectReason::ALL {
        let n = response
            .rejected_grasps
            .iter()
            .filter(|g| g.reason == reason)
            .count();
        assert!(n <= crate::pipeline::MAX_REJECTED_PER_REASON);
        assert!(n <= response.rejected.get(reason), "{reason:?}");
    }
    assert!(
        response
            .rejected_grasps
            .iter()
            .any(|g| g.reason == RejectReason::TaskDirection)
    );
}

#[test]
fn an_untrusted_registration_returns_no_grasp_and_says_why() {
    // The door lever model registered in the pick example (primitives on a table): no door.
    let pipeline = Pipeline::default();
    let mut r = PlanRequest::new(CloudInput::Ply(
        include_bytes!("../../../examples/scene.ply").to_vec(),
    ));
    r.task = TaskKind::Functional(FunctionalKind::DoorHandle);
    r.planner = PlannerKind::Geometric;
    let response = pipeline.plan(&r).unwrap();
    let task = response.task.as_ref().unwrap();
    let fitness = task.registration.as_ref().unwrap().fitness;
    eprintln!("door lever on the pick example: fitness {fitness:.3}");
    assert!(task.frame.is_none() && task.source.is_none(), "{task:?}");
    let reason = task.unresolved.as_deref().unwrap();
    assert!(
        reason.contains("fitness") && reason.contains("door_lever"),
        "{reason}"
    );
    assert!(response.grasps.is_empty());
    // With the task constraints off the plan goes on without a frame.
    let switches = PlanSwitches {
        task_constraints: false,
        ..PlanSwitches::default()
    };
    let free = pipeline.plan_with(&r, &switches).unwrap();
    assert!(!free.grasps.is_empty() && free.grasps.iter().all(|g| g.task.is_none()));
}

#[test]
fn without_the_support_plane_the_door_is_still_registered() {
    let pipeline = Pipeline::default();
    let mut r = request(&EXAMPLES[0]);
    let given = r.table.take().unwrap();
    let response = pipeline.plan(&r).unwrap();
    // The leaf is the view's largest plane, but the table continues behind it: RANSAC keeps
    // the plane that supports the scene (`cloud::plane`), which is the table.
    let table = response.table.expect("a table plane");
    let angle = table
        .normal
        .angle(&given.facing(&r.viewpoint).normal)
        .to_degrees();
    assert!(angle < 1.0, "the table found is {angle}° off the true one");
    let task = response.task.as_ref().unwrap();
    assert_eq!(task.source, Some(FrameSource::Registration), "{task:?}");
    assert!(!response.grasps.is_empty(), "{:?}", response.rejected);
    check_against_truth(&EXAMPLES[0], &response);
}

#[test]
fn a_frame_for_pick_or_a_bad_custom_task_is_refused_before_any_work() {
    let pipeline = Pipeline::default();
    let mut r = request(&EXAMPLES[2]);
    r.task = TaskKind::Custom;
    r.task_params.force_axis = Some(crate::task::ForceAxis::Pads);
    r.task_params.theta_max_deg = Some(120.0);
    r.task_params.frame = Some(task_frame(Point::origin(), Vector::z(), None).unwrap());
    let msg = pipeline.plan(&r).unwrap_err().to_string();
    assert!(msg.contains("theta_max_deg"), "{msg}");
    let mut pick = request(&EXAMPLES[2]);
    pick.task = TaskKind::Pick;
    pick.task_params.tau_min_nm = Some(1.0 as Real);
    assert!(pipeline.plan(&pick).is_err());
    assert!(task_frame(Point::origin(), Vector::zeros(), None).is_err());
}
