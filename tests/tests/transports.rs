//! REST and gRPC are one service: the same scene gives the same grasps over both.

use base64::Engine;
use grasp_e2e::{grpc_plan, rest_plan, scene, server};

#[tokio::test]
async fn rest_and_grpc_give_the_same_grasps() {
    let s = server();
    // The shipped example scene, as the same PLY bytes over both transports.
    let ply = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/scene.ply"
    ))
    .unwrap();
    let rest_request = serde_json::json!({
        "cloud": {"ply_b64": base64::engine::general_purpose::STANDARD.encode(&ply)},
        "seed": 42,
        "max_grasps": 10,
    });
    let (status, rest) = rest_plan(&s, rest_request.to_string()).await;
    assert_eq!(status, 200, "{rest}");
    let grpc_request = grasp_api::pb::PlanRequest {
        seed: 42,
        max_grasps: Some(10),
        ..scene::grpc_cloud(grasp_api::pb::cloud::Data::Ply(ply))
    };
    let grpc = grpc_plan(&s, grpc_request).await.expect("gRPC plan");
    let rest_grasps = rest["grasps"].as_array().expect("grasps");
    assert!(
        !rest_grasps.is_empty(),
        "the scene must have grasps: {rest}"
    );
    assert_eq!(rest_grasps.len(), grpc.grasps.len());
    for (i, (r, g)) in rest_grasps.iter().zip(&grpc.grasps).enumerate() {
        let pose: Vec<f64> = r["pose"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(pose.len(), 16);
        for (a, b) in pose.iter().zip(&g.pose) {
            assert!(
                (a - b).abs() < 1e-6,
                "grasp {i}: pose {pose:?} vs {:?}",
                g.pose
            );
        }
        assert!(
            (r["width"].as_f64().unwrap() - g.width).abs() < 1e-6,
            "grasp {i} width"
        );
        assert!(
            (r["score"].as_f64().unwrap() - g.score).abs() < 1e-6,
            "grasp {i} score"
        );
    }
    for (reason, n) in &grpc.rejected {
        assert_eq!(
            rest["rejected"][reason].as_u64(),
            Some(*n),
            "rejected {reason}"
        );
    }
}

/// The same scene as JSON points over REST and f32 points over gRPC: the numbers are f32 values
/// in both, so the core receives bit-identical clouds and must answer identically.
#[tokio::test]
async fn json_points_and_grpc_points_give_the_same_grasps() {
    let s = server();
    let points = scene::box_on_table();
    let (status, rest) = rest_plan(&s, scene::rest_request(&points, 42).to_string()).await;
    assert_eq!(status, 200, "{rest}");
    let grpc = grpc_plan(&s, scene::grpc_request(&points, 42))
        .await
        .expect("gRPC plan");
    assert_eq!(rest["candidates"].as_u64(), Some(grpc.candidates), "{rest}");
    let rest_grasps = rest["grasps"].as_array().expect("grasps");
    assert_eq!(rest_grasps.len(), grpc.grasps.len());
    for (i, (r, g)) in rest_grasps.iter().zip(&grpc.grasps).enumerate() {
        for (a, b) in r["pose"].as_array().unwrap().iter().zip(&g.pose) {
            assert!((a.as_f64().unwrap() - b).abs() < 1e-6, "grasp {i}");
        }
    }
}
