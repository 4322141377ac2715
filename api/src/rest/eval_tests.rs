use crate::pb;
use grasp_core::ErrorKind;
use grasp_core::eval::EvalTarget;

use super::*;

const POSE: &str = "[1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]";

fn parse(json: &str) -> Result<core::EvaluateRequest> {
    let dto: EvaluateRequest =
        serde_json::from_str(json).map_err(|e| Error::invalid("json", e.to_string()))?;
    core::EvaluateRequest::try_from(dto)
}

fn scene_json(objects: &str) -> String {
    format!(
        r#"{{"grasps": [{{"pose": {POSE}, "width": 0.04, "score": 0.9}}],
            "scene": {{"objects": [{objects}], "table": {{"normal": [0, 0, 2], "d": 0}}}}}}"#
    )
}

#[test]
fn every_object_form_reaches_the_domain_request() {
    let r = parse(&scene_json(&format!(
        r#"{{"object_id": "test_box", "pose": {POSE}}},
           {{"mesh": {{"vertices": [[0,0,0],[0.1,0,0],[0,0.1,0]], "faces": [[0,1,2]]}}, "pose": {POSE}, "label": 5}},
           {{"shape": {{"kind": "cylinder", "radius": 0.02, "half_height": 0.05}}, "pose": {POSE}, "name": "can"}}"#
    )))
    .unwrap();
    assert_eq!(r.grasps.len(), 1);
    assert!((r.grasps[0].pose.translation.vector.z - 0.5).abs() < 1e-12);
    let EvalTarget::Scene(scene) = r.target else {
        panic!("scene expected")
    };
    assert_eq!(
        scene.objects[0].source,
        ObjectSource::Library("test_box".into())
    );
    assert_eq!(
        scene.objects[1].source.clone(),
        ObjectSource::Shape(ShapeSpec::Mesh {
            vertices: vec![
                Point::origin(),
                Point::new(0.1, 0.0, 0.0),
                Point::new(0.0, 0.1, 0.0)
            ],
            faces: vec![[0, 1, 2]],
        })
    );
    assert_eq!(scene.objects[1].label, Some(5));
    assert_eq!(scene.objects[2].name.as_deref(), Some("can"));
    // The table normal is normalized (the same plane).
    assert_eq!(scene.table.unwrap().normal.z, 1.0);
}

#[test]
fn malformed_requests_name_the_field() {
    let cases = [
        (scene_json(&format!(r#"{{"pose": {POSE}}}"#)), "none"),
        (
            scene_json(&format!(r#"{{"object_id": "a", "shape": {{"kind": "sphere", "radius": 0.1}}, "pose": {POSE}}}"#)),
            "object_id and shape",
        ),
        (
            scene_json(r#"{"object_id": "a", "pose": [1, 0, 0]}"#),
            "scene.objects[0].pose",
        ),
        (r#"{"grasps": []}"#.to_owned(), "neither"),
        (
            r#"{"grasps": [], "cloud": {"points": [[0,0,1]]}, "scene": {"objects": []}}"#.to_owned(),
            "both",
        ),
        (
            r#"{"grasps": [], "scene": {"objects": []}, "table": {"normal": [0,0,1], "d": 0}}"#
                .to_owned(),
            "scene.table",
        ),
        (
            r#"{"grasps": [{"pose": [1,0,0,0, 0,1,0,0, 0,0,1,NaN, 0,0,0,1], "width": 0, "score": 0}], "scene": {"objects": []}}"#.to_owned(),
            "json",
        ),
    ];
    for (json, want) in cases {
        let e = parse(&json).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument, "{e}");
        assert!(e.to_string().contains(want), "{want}: {e}");
    }
}

#[test]
fn a_cloud_request_takes_its_table_and_options() {
    let r = parse(
        r#"{"grasps": [], "cloud": {"points": [[0, 0, 1]]}, "table": {"normal": [0, 0, -1], "d": 0.75},
            "ground_truth": [{"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "width": 0.05, "score": 1, "object": 2}],
            "gripper": {"max_width": 0.1}, "friction_threshold": 0.4}"#,
    )
    .unwrap();
    let EvalTarget::Cloud { table, .. } = &r.target else {
        panic!("cloud expected")
    };
    assert_eq!(table.unwrap().d, 0.75);
    assert_eq!(r.ground_truth[0].object, Some(2));
    assert_eq!(r.gripper.max_width, 0.1);
    assert_eq!(r.config.friction_threshold, 0.4);
}

#[test]
fn the_response_orders_map_keys_numerically() {
    let metrics = pb::EvalMetrics {
        precision_at: [
            ("10", 0.5),
            ("5", 0.6),
            ("1", 1.0),
            ("50", 0.1),
            ("25", 0.2),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .collect(),
        ..Default::default()
    };
    let r = EvaluateResponse::try_from(pb::EvaluateResponse {
        metrics: Some(metrics),
        ..Default::default()
    })
    .unwrap();
    let keys: Vec<&str> = r
        .metrics
        .precision_at
        .0
        .iter()
        .map(|e| e.0.as_str())
        .collect();
    assert_eq!(keys, ["1", "5", "10", "25", "50"]);
}
