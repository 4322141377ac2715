//! A deterministic test scene: a 6 × 6 × 10 cm box standing on a table 0.75 m in front of the
//! camera (camera frame of DESIGN.md §1: +z forward). Coordinates are f32 values so that REST (JSON
//! f64) and gRPC (f32) carry exactly the same cloud.

use grasp_api::pb;
use serde_json::{Value, json};

/// Sampling pitch of the synthetic surfaces (m).
const PITCH: f32 = 0.005;

pub fn box_on_table() -> Vec<[f32; 3]> {
    let mut points = Vec::new();
    let table_z = 0.75f32;
    let steps = |from: f32, to: f32| {
        let n = ((to - from) / PITCH).round() as i32;
        (0..=n).map(move |i| from + i as f32 * PITCH)
    };
    // Table: 40 × 40 cm, minus the box's footprint.
    for x in steps(-0.2, 0.2) {
        for y in steps(-0.2, 0.2) {
            if x.abs() > 0.03 || y.abs() > 0.03 {
                points.push([x, y, table_z]);
            }
        }
    }
    // Box top (facing the camera) and the two sides seen from above at an angle.
    let top = table_z - 0.10;
    for x in steps(-0.03, 0.03) {
        for y in steps(-0.03, 0.03) {
            points.push([x, y, top]);
        }
    }
    for z in steps(top, table_z) {
        for t in steps(-0.03, 0.03) {
            points.push([-0.03, t, z]);
            points.push([t, -0.03, z]);
        }
    }
    points
}

pub fn rest_request(points: &[[f32; 3]], seed: u64) -> Value {
    let pts: Vec<[f64; 3]> = points
        .iter()
        .map(|p| [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])])
        .collect();
    json!({"cloud": {"points": pts}, "task": {"kind": "pick"}, "seed": seed, "max_grasps": 10})
}

pub fn grpc_request(points: &[[f32; 3]], seed: u64) -> pb::PlanRequest {
    pb::PlanRequest {
        cloud: Some(pb::Cloud {
            data: Some(pb::cloud::Data::Points(pb::Points {
                xyz_m: points.iter().flatten().copied().collect(),
                normals: vec![],
            })),
        }),
        task: Some(pb::Task {
            kind: pb::TaskKind::Pick as i32,
            ..Default::default()
        }),
        seed,
        max_grasps: Some(10),
        ..Default::default()
    }
}

pub fn grpc_cloud(data: pb::cloud::Data) -> pb::PlanRequest {
    pb::PlanRequest {
        cloud: Some(pb::Cloud { data: Some(data) }),
        ..Default::default()
    }
}
