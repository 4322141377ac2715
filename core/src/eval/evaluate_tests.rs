use super::*;
use crate::cloud::io::CloudInput;
use crate::eval::request::{EvalObject, GroundTruthInput};
use crate::eval::verdict::{EvalConfig, VerdictReason};
use crate::grasp::Grasp;
use crate::gripper::GripperGeometry;
use crate::math::UnitVector;
use crate::rng::SplitMix64;
use crate::scene::{ObjectShape, ShapeSpec};
use crate::testing::{scene, top_down};

/// Half extents of the test box: 4 × 6 × 8 cm, standing on the table z = 0.
const H: [Real; 3] = [0.02, 0.03, 0.04];

fn table() -> Plane {
    Plane::new(Vector::z(), 0.0).unwrap()
}

fn box_object(spec: ShapeSpec) -> EvalObject {
    EvalObject {
        source: ObjectSource::Shape(spec),
        pose: Pose::translation(0.0, 0.0, H[2]),
        label: None,
        name: None,
    }
}

fn box_spec() -> ShapeSpec {
    ShapeSpec::Box {
        half_extents: Vector::from(H),
    }
}

fn mesh_spec() -> ShapeSpec {
    match crate::scene::shape::box_mesh(Vector::from(H)) {
        ObjectShape::Mesh(m) => ShapeSpec::Mesh {
            vertices: m.vertices().to_vec(),
            faces: m.indices().to_vec(),
        },
        other => panic!("box_mesh gave {other:?}"),
    }
}

/// Across the box (succeeds), through it (collides), in free air (no contact).
fn known_grasps() -> Vec<Grasp> {
    vec![
        top_down(0.0, 0.0, 0.06, 0.0),
        top_down(0.04, 0.0, 0.06, 0.0),
        top_down(0.3, 0.3, 0.2, 0.0),
    ]
}

fn scene_request(objects: Vec<EvalObject>, grasps: Vec<Grasp>) -> EvaluateRequest {
    EvaluateRequest::new(
        grasps,
        EvalTarget::Scene(EvalScene {
            objects,
            table: Some(table()),
        }),
    )
}

fn run(request: EvaluateRequest) -> Result<EvaluateResponse> {
    evaluate(request, &EvalLimits::default(), &ObjectLibrary::default())
}

fn reasons(r: &EvaluateResponse) -> Vec<VerdictReason> {
    r.verdicts.iter().map(|v| v.reason).collect()
}

const KNOWN: [VerdictReason; 3] = [
    VerdictReason::Ok,
    VerdictReason::Collision,
    VerdictReason::NoContact,
];

#[test]
fn a_box_on_a_table_gives_the_known_verdicts() {
    let r = run(scene_request(vec![box_object(box_spec())], known_grasps())).unwrap();
    assert_eq!(reasons(&r), KNOWN);
    assert_eq!(r.verdicts[0].object, Some(1));
    assert_eq!(r.objects[0].name, "box_1");
    // All scores are 1: rank order is input order, so precision@1 is the first grasp's success.
    assert_eq!(r.metrics.precision_at[0], (1, 1.0));
    assert_eq!(r.metrics.successes, 1);
    assert!(r.metrics.recall.is_none() && r.metrics.coverage.is_none());
    let stages: Vec<&str> = r.timings.iter().map(|t| t.0).collect();
    assert_eq!(stages, ["build", "closing", "metrics"]);
}

#[test]
fn the_table_plane_collides_like_the_scene_table() {
    // A grasp whose fingertips reach below z = 0 beside the box hits the table.
    let r = run(scene_request(
        vec![box_object(box_spec())],
        vec![top_down(0.2, 0.0, 0.005, 0.0)],
    ))
    .unwrap();
    assert_eq!(r.verdicts[0].reason, VerdictReason::Collision);
    assert_eq!(
        r.verdicts[0].collided_with,
        Some(crate::scene::Obstacle::Table)
    );
}

/// Oracle: the slab built from the plane judges random grasps as the fixture's scene table
/// (the same top surface) does through `Evaluator::new`.
#[test]
fn the_plane_slab_agrees_with_a_scene_table() {
    let fixture = scene(vec![crate::testing::box_on_table(
        1,
        0.0,
        0.0,
        Vector::from(H),
    )]);
    let reference =
        Evaluator::new(&fixture, GripperGeometry::default(), EvalConfig::default()).unwrap();
    let mut rng = SplitMix64::new(21);
    let grasps: Vec<Grasp> = (0..200)
        .map(|_| {
            top_down(
                rng.range(-0.06, 0.06),
                rng.range(-0.06, 0.06),
                rng.range(-0.01, 0.1),
                rng.range(0.0, 3.2),
            )
        })
        .collect();
    let r = run(scene_request(vec![box_object(box_spec())], grasps.clone())).unwrap();
    let mut tables = 0;
    for (g, v) in grasps.iter().zip(&r.verdicts) {
        let want = reference.evaluate(g).unwrap();
        assert_eq!(
            (v.reason, v.quality_mu),
            (want.reason, want.quality_mu),
            "{g:?}"
        );
        tables += usize::from(want.collided_with == Some(crate::scene::Obstacle::Table));
    }
    assert!(tables > 0, "no grasp reached the table");
}

#[test]
fn an_inline_box_mesh_scores_as_the_box() {
    let r = run(scene_request(vec![box_object(mesh_spec())], known_grasps())).unwrap();
    assert_eq!(reasons(&r), KNOWN);
    assert_eq!(r.objects[0].kind, "mesh");
}

#[test]
fn library_objects_are_found_by_id_and_unknown_ids_are_not_found() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/objects");
    let library = ObjectLibrary::load_dir(&dir).unwrap();
    // test_box: half extents 0.03 × 0.02 × 0.05, standing on the table.
    let object = |id: &str| EvalObject {
        source: ObjectSource::Library(id.into()),
        pose: Pose::translation(0.0, 0.0, 0.05),
        label: Some(7),
        name: None,
    };
    let grasps = vec![top_down(0.0, 0.0, 0.08, 0.0)];
    let r = evaluate(
        scene_request(vec![object("test_box")], grasps.clone()),
        &EvalLimits::default(),
        &library,
    )
    .unwrap();
    assert_eq!(
        r.verdicts[0].reason,
        VerdictReason::Ok,
        "{:?}",
        r.verdicts[0]
    );
    assert_eq!(r.verdicts[0].object, Some(7));
    assert_eq!(r.objects[0].name, "test_box");
    let e = evaluate(
        scene_request(vec![object("no_such_thing")], grasps),
        &EvalLimits::default(),
        &library,
    )
    .unwrap_err();
    assert_eq!(e.kind(), crate::error::ErrorKind::NotFound, "{e}");
}

#[test]
fn the_work_budget_fits_a_full_request_at_the_defaults_and_refuses_a_metre_wide_gripper() {
    let limits = EvalLimits::default();
    let mut full = scene_request(
        vec![box_object(box_spec())],
        vec![top_down(0.0, 0.0, 0.06, 0.0); limits.max_grasps],
    );
    full.grasps.iter_mut().for_each(|g| g.width = 0.085);
    let per_grasp = full.closing_queries() / limits.max_grasps;
    // 2 fingers × ~86 steps across the 85 mm opening, 2 pads × 23 × 46 rays (1 mm apart on a
    // 22 × 45 mm pad).
    assert!(
        (2 * 85 + 2 * 23 * 46..=2 * 88 + 2 * 23 * 46).contains(&per_grasp),
        "{per_grasp}"
    );
    full.validate(&limits).unwrap();

    let mut wide = full.clone();
    wide.gripper = GripperGeometry {
        max_width: 1.0,
        finger_depth: 1.0,
        finger_length: 1.0,
        ..GripperGeometry::default()
    };
    wide.grasps.iter_mut().for_each(|g| g.width = 1.0);
    let e = wide.validate(&limits).unwrap_err();
    assert_eq!(e.kind(), crate::error::ErrorKind::PayloadTooLarge, "{e}");
    assert!(e.to_string().contains("closing queries"), "{e}");
    // The same gripper on a handful of grasps is within the budget.
    wide.grasps.truncate(10);
    wide.validate(&limits).unwrap();

    let mut fine = full.clone();
    fine.config.step = 2e-5;
    assert!(
        fine.validate(&limits).is_err(),
        "0.02 mm steps on 10 000 grasps"
    );
}

#[test]
fn ground_truth_times_grasps_is_bounded() {
    let limits = EvalLimits::default();
    let grasps = vec![top_down(0.0, 0.0, 0.06, 0.0); limits.max_grasps];
    let truth = |n| {
        vec![
            GroundTruthInput {
                grasp: top_down(0.0, 0.0, 0.06, 0.0),
                object: None,
            };
            n
        ]
    };
    let mut request = scene_request(vec![box_object(box_spec())], grasps);
    request.ground_truth = truth(limits.max_ground_truth);
    let e = request.validate(&limits).unwrap_err();
    assert!(
        e.to_string().contains("ground-truth × grasp comparisons"),
        "{e}"
    );
    request.ground_truth = truth(10_000);
    request.validate(&limits).unwrap();
}

#[test]
fn limits_are_payload_errors_naming_the_numbers() {
    let limits = EvalLimits {
        max_grasps: 2,
        max_mesh_faces: 11,
        max_objects: 1,
        ..EvalLimits::default()
    };
    let library = ObjectLibrary::default();
    let cases = [
        (
            scene_request(vec![box_object(box_spec())], known_grasps()),
            "3 grasps",
        ),
        (
            scene_request(vec![box_object(mesh_spec())], vec![]),
            "12 mesh faces",
        ),
        (
            scene_request(vec![box_object(box_spec()), box_object(box_spec())], vec![]),
            "2 scene objects",
        ),
    ];
    for (request, want) in cases {
        let e = evaluate(request, &limits, &library).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::PayloadTooLarge, "{e}");
        assert!(e.to_string().contains(want), "{e}");
    }
}

#[test]
fn bad_objects_and_grasps_are_invalid_arguments_naming_the_field() {
    let bad_mesh = ShapeSpec::Mesh {
        vertices: vec![Point::origin(); 3],
        faces: vec![[0, 1, 5]],
    };
    let e = run(scene_request(vec![box_object(bad_mesh)], vec![])).unwrap_err();
    assert!(e.to_string().contains("scene.objects[0] (mesh)"), "{e}");
    let mut grasps = known_grasps();
    grasps[1].pose.translation.vector.y = Real::NAN;
    let e = run(scene_request(vec![box_object(box_spec())], grasps)).unwrap_err();
    assert!(e.to_string().contains("grasps[1]"), "{e}");
    let mut grasps = known_grasps();
    grasps[2].score = Real::INFINITY;
    let e = run(scene_request(vec![box_object(box_spec())], grasps)).unwrap_err();
    assert!(e.to_string().contains("grasps[2].score"), "{e}");
    let mut duplicate = box_object(box_spec());
    duplicate.label = Some(1);
    let e = run(scene_request(
        vec![box_object(box_spec()), duplicate],
        vec![],
    ))
    .unwrap_err();
    assert!(e.to_string().contains("unique"), "{e}");
}

#[test]
fn empty_grasps_score_zero() {
    let r = run(scene_request(vec![box_object(box_spec())], vec![])).unwrap();
    assert!(r.verdicts.is_empty());
    assert_eq!(r.metrics.ap, 0.0);
    assert!(r.metrics.precision_at.iter().all(|p| p.1 == 0.0));
}

#[test]
fn ground_truth_fed_back_is_covered_and_recalled() {
    let mut request = scene_request(vec![box_object(box_spec())], known_grasps());
    request.ground_truth = vec![GroundTruthInput {
        grasp: known_grasps()[0],
        object: None,
    }];
    let r = run(request.clone()).unwrap();
    assert_eq!(r.metrics.recall, Some(1.0));
    assert_eq!(r.metrics.coverage, Some(1.0));
    assert_eq!(r.metrics.angle_error.unwrap().mean, 0.0);
    request.ground_truth[0].object = Some(4);
    let e = run(request).unwrap_err();
    assert!(e.to_string().contains("ground_truth[0].object"), "{e}");
}

/// Points on the surface of the test box (1 mm grid) and on the table around it.
fn box_cloud() -> Vec<Point> {
    let mut points = Vec::new();
    let h = Vector::from(H);
    let step = 0.001;
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let nu = (2.0 * h[u] / step).round() as usize;
        let nv = (2.0 * h[v] / step).round() as usize;
        for sign in [-1.0, 1.0] {
            for i in 0..=nu {
                for j in 0..=nv {
                    let mut p = Vector::new(0.0, 0.0, h.z);
                    p[axis] += sign * h[axis];
                    p[u] += -h[u] + 2.0 * h[u] * i as Real / nu as Real;
                    p[v] += -h[v] + 2.0 * h[v] * j as Real / nv as Real;
                    points.push(Point::from(p));
                }
            }
        }
    }
    for i in 0..=60 {
        for j in 0..=60 {
            let (x, y) = (-0.3 + 0.01 * i as Real, -0.3 + 0.01 * j as Real);
            if x.abs() > h.x || y.abs() > h.y {
                points.push(Point::new(x, y, 0.0));
            }
        }
    }
    points
}

#[test]
fn a_cloud_with_a_table_plane_scores_like_the_shapes() {
    let request = |table| {
        EvaluateRequest::new(
            known_grasps(),
            EvalTarget::Cloud {
                cloud: CloudInput::points(box_cloud()),
                table,
            },
        )
    };
    let r = run(request(Some(table()))).unwrap();
    assert_eq!(reasons(&r), KNOWN);
    let summary = r.cloud.unwrap();
    assert!(
        summary.normals_estimated && summary.table_points > 3000,
        "{summary:?}"
    );
    // Unlabeled: per-object metrics are not reported.
    assert!(r.metrics.recall.is_none() && r.metrics.effective_grasps.is_empty());
    let stages: Vec<&str> = r.timings.iter().map(|t| t.0).collect();
    assert_eq!(
        stages,
        ["decode", "sanitize", "normals", "closing", "metrics"]
    );
    // Without the plane, fingers into the table are still a collision (its points block them).
    let r = run(request(None)).unwrap();
    assert_eq!(reasons(&r), KNOWN);
    assert_eq!(r.cloud.unwrap().table_points, 0);
}

#[test]
fn a_non_unit_table_normal_is_the_same_plane() {
    let scaled = Plane::new(Vector::new(0.0, 0.0, 3.0), 0.0).unwrap();
    assert_eq!(scaled.normal, UnitVector::new_normalize(Vector::z()));
    let mut request = scene_request(vec![box_object(box_spec())], known_grasps());
    if let EvalTarget::Scene(s) = &mut request.target {
        s.table = Some(scaled);
    }
    assert_eq!(reasons(&run(request).unwrap()), KNOWN);
}
