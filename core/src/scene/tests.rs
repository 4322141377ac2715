//! Checks of the example scene shipped in `examples/` (written by
//! `sim/examples/make_example_scene.rs`): its cloud and its ground truth agree.

use crate::cloud::io::{DecodeLimits, Intrinsics, ply};
use crate::geometry::OrientedBox;
use crate::math::{Point, Pose, Vector};
use crate::scene::{Obstacle, Scene, SceneFrame, TABLE_LABEL};

const JSON: &str = include_str!("../../../examples/scene.json");
const PLY: &[u8] = include_bytes!("../../../examples/scene.ply");

#[test]
fn shipped_cloud_lies_on_the_shipped_ground_truth() {
    let (scene, record) = Scene::from_json(JSON).unwrap();
    let record = record.expect("the example records how its cloud was made");
    assert_eq!(scene.frame, SceneFrame::Camera);
    assert_eq!(scene.camera.intrinsics, Intrinsics::SIMULATED_SENSOR);
    assert!((4..=6).contains(&scene.objects.len()));
    let cloud = ply::decode(PLY, &DecodeLimits::default()).unwrap();
    assert_eq!(cloud.points.len(), record.points);
    assert!(cloud.points.len() <= 30_000);

    let mut per_label = vec![0usize; scene.objects.len() + 1];
    let mut far = 0;
    for p in &cloud.points {
        // 1 cm is 6σ of the normal-light noise at the example's depths; mixed edge pixels may
        // be farther from every surface.
        match scene.label_at(p, 0.01) {
            Some(label) => per_label[label as usize] += 1,
            None => far += 1,
        }
    }
    assert!(
        far * 50 < cloud.points.len(),
        "{far} points off every surface"
    );
    assert!(
        per_label.iter().all(|n| *n >= 500),
        "points per label {per_label:?}"
    );
    // The crop keeps the table only near the objects: it is the majority, not everything.
    assert!(per_label[TABLE_LABEL as usize] * 10 < cloud.points.len() * 8);
}

#[test]
fn shipped_scene_answers_gripper_collisions() {
    let (scene, _) = Scene::from_json(JSON).unwrap();
    let finger = |center: Point| {
        OrientedBox::new(
            Pose::translation(center.x, center.y, center.z),
            Vector::new(0.005, 0.011, 0.0225),
        )
        .unwrap()
    };
    // The camera's own position is free; a finger at an object's center hits that object.
    assert!(!scene.collides(&[finger(Point::origin())]).unwrap());
    for o in &scene.objects {
        let center = Point::from(o.pose.translation.vector);
        let hits = scene.collisions(&[finger(center)]).unwrap();
        assert!(
            hits.contains(&Obstacle::Object(o.label)),
            "{}: {hits:?}",
            o.name
        );
    }
    // Below the table top, on the far side from the camera.
    let plane = scene.table.plane();
    let below = Point::from(scene.table.pose.translation.vector) - plane.normal.into_inner() * 0.03;
    assert_eq!(
        scene.collisions(&[finger(below)]).unwrap(),
        vec![Obstacle::Table]
    );
}
