use grasp_core::ErrorKind;
use grasp_core::geometry::Plane;
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::{Pose, Rotation, Vector};
use grasp_core::scene::Obstacle;
use proptest::prelude::*;

use super::*;

fn identity() -> Option<pb::Pose> {
    Some(pose_out(&Pose::identity()))
}

fn object(shape: pb::eval_object::Shape) -> pb::EvalObject {
    pb::EvalObject {
        shape: Some(shape),
        pose: identity(),
        label: None,
        name: String::new(),
    }
}

fn request(objects: Vec<pb::EvalObject>) -> pb::EvaluateRequest {
    pb::EvaluateRequest {
        grasps: vec![pb::GraspInput {
            pose: identity(),
            width_m: 0.04,
            score: 0.5,
        }],
        target: Some(pb::evaluate_request::Target::Scene(pb::EvalScene {
            objects,
            table: None,
        })),
        ..Default::default()
    }
}

fn err(r: pb::EvaluateRequest) -> grasp_core::Error {
    core::EvaluateRequest::try_from(r).unwrap_err()
}

#[test]
fn unset_fields_take_the_defaults() {
    use pb::eval_object::Shape;
    let r =
        core::EvaluateRequest::try_from(request(vec![object(Shape::ObjectId("test_box".into()))]))
            .unwrap();
    assert_eq!(r.gripper, GripperGeometry::default());
    assert_eq!(r.config, grasp_core::eval::EvalConfig::default());
    assert!(r.ground_truth.is_empty());
    let EvalTarget::Scene(scene) = r.target else {
        panic!("scene expected")
    };
    assert_eq!(scene.objects[0].label, None);
    assert_eq!(scene.objects[0].name, None);
    assert_eq!(
        scene.objects[0].source,
        ObjectSource::Library("test_box".into())
    );
}

#[test]
fn malformed_messages_name_the_field() {
    use pb::eval_object::Shape;
    let mut r = request(vec![]);
    r.target = None;
    assert!(err(r).to_string().contains("scene, cloud"));
    let e = err(request(vec![pb::EvalObject {
        shape: None,
        ..object(Shape::Sphere(pb::SphereShape { radius_m: 0.1 }))
    }]));
    assert!(e.to_string().contains("scene.objects[0]"), "{e}");
    let e = err(request(vec![object(Shape::Mesh(pb::Mesh {
        vertices_m: vec![0.0; 7],
        faces: vec![0, 1, 2],
    }))]));
    assert!(e.to_string().contains("scene.objects[0].mesh"), "{e}");
    let mut r = request(vec![]);
    r.grasps[0]
        .pose
        .as_mut()
        .and_then(|p| p.position.as_mut())
        .unwrap()
        .x = Real::NAN;
    let e = err(r);
    assert_eq!(e.kind(), ErrorKind::InvalidArgument);
    assert!(e.to_string().contains("grasps[0].pose"), "{e}");
    let mut r = request(vec![]);
    r.target = Some(pb::evaluate_request::Target::Cloud(pb::EvalCloud {
        cloud: None,
        table: None,
    }));
    assert!(err(r).to_string().contains("cloud.cloud"));
}

fn arb_pose() -> impl Strategy<Value = Pose> {
    (
        prop::array::uniform3(-1.0..1.0f64),
        prop::array::uniform3(-3.0..3.0f64),
    )
        .prop_map(|(t, r)| {
            Pose::from_parts(
                Vector::from(t).into(),
                Rotation::from_scaled_axis(Vector::from(r)),
            )
        })
}

fn close(a: &Pose, b: &Pose) -> bool {
    (a.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-12
}

proptest! {
    /// domain → proto → domain is the identity (poses to rounding: they travel as quaternions).
    #[test]
    fn domain_proto_domain_is_the_identity(
        poses in prop::collection::vec(arb_pose(), 6),
        radius in 0.001..0.5f64,
        label in prop::option::of(1u32..100),
        mu in 0.1..2.0f64,
    ) {
        let shapes = [
            ObjectSource::Library("kettle".into()),
            ObjectSource::Shape(ShapeSpec::Box { half_extents: Vector::new(radius, 0.02, 0.03) }),
            ObjectSource::Shape(ShapeSpec::Cylinder { radius, half_height: 0.05 }),
            ObjectSource::Shape(ShapeSpec::Sphere { radius }),
            ObjectSource::Shape(ShapeSpec::Capsule { radius, half_height: 0.01 }),
            ObjectSource::Shape(ShapeSpec::Mesh {
                vertices: vec![Point::origin(), Point::new(radius, 0.0, 0.0), Point::new(0.0, 0.1, 0.0)],
                faces: vec![[0, 1, 2]],
            }),
        ];
        let objects: Vec<EvalObject> = shapes
            .into_iter()
            .zip(&poses)
            .map(|(source, pose)| EvalObject { source, pose: *pose, label, name: Some("n".into()) })
            .collect();
        let mut want = core::EvaluateRequest::new(
            poses.iter().map(|p| Grasp { pose: *p, width: radius, score: 0.3 }).collect(),
            EvalTarget::Scene(EvalScene {
                objects,
                table: Some(Plane::new(Vector::new(0.0, 0.0, 1.0), -radius).unwrap()),
            }),
        );
        want.ground_truth = vec![GroundTruthInput {
            grasp: Grasp { pose: poses[0], width: 0.02, score: 1.0 },
            object: label,
        }];
        want.gripper.max_width = 0.07;
        want.config.friction_threshold = mu;
        let back = core::EvaluateRequest::try_from(pb::EvaluateRequest::from(&want)).unwrap();
        for (a, b) in want.grasps.iter().zip(&back.grasps) {
            prop_assert!(close(&a.pose, &b.pose));
            prop_assert_eq!((a.width, a.score), (b.width, b.score));
        }
        prop_assert!(close(&want.ground_truth[0].grasp.pose, &back.ground_truth[0].grasp.pose));
        prop_assert_eq!(back.ground_truth[0].object, label);
        prop_assert_eq!(back.gripper, want.gripper);
        prop_assert_eq!(back.config, want.config);
        let (EvalTarget::Scene(w), EvalTarget::Scene(b)) = (&want.target, &back.target) else {
            panic!("scene expected");
        };
        prop_assert_eq!(w.table, b.table);
        for (a, b) in w.objects.iter().zip(&b.objects) {
            prop_assert_eq!(&a.source, &b.source);
            prop_assert!(close(&a.pose, &b.pose));
            prop_assert_eq!((a.label, &a.name), (b.label, &b.name));
        }
    }
}

#[test]
fn a_cloud_request_round_trips() {
    let want = core::EvaluateRequest::new(
        vec![],
        EvalTarget::Cloud {
            cloud: CloudInput::Ply(b"ply\n".to_vec()),
            table: None,
        },
    );
    let back = core::EvaluateRequest::try_from(pb::EvaluateRequest::from(&want)).unwrap();
    assert_eq!(back, want);
}

#[test]
fn verdicts_carry_reason_names_and_labels() {
    let v = Verdict {
        success: false,
        reason: grasp_core::eval::VerdictReason::Collision,
        quality_mu: None,
        min_mu: None,
        contacts: None,
        object: None,
        closed_width: None,
        collided_with: Some(Obstacle::Table),
    };
    let p = pb::Verdict::from(&v);
    assert_eq!(p.reason, pb::VerdictReason::Collision as i32);
    assert_eq!(p.collided_with, Some(0));
    assert!(p.contacts.is_empty());
    assert_eq!(key(0.2f64), "0.2");
    assert_eq!(key(10usize), "10");
}
