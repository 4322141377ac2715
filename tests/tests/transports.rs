//! REST and gRPC are one service: the same scene gives the same grasps over both.

use base64::Engine;
use grasp_api::proto::enums::WireEnum;
use grasp_core::pipeline::RejectReason;
use grasp_e2e::{grpc_plan, rest_plan, row_major, scene, server};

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
        let grpc_pose = row_major(&g.pose);
        for (a, b) in pose.iter().zip(&grpc_pose) {
            assert!(
                (a - b).abs() < 1e-6,
                "grasp {i}: pose {pose:?} vs {grpc_pose:?}"
            );
        }
        assert!(
            (r["width"].as_f64().unwrap() - g.width_m).abs() < 1e-6,
            "grasp {i} width"
        );
        assert!(
            (r["score"].as_f64().unwrap() - g.score).abs() < 1e-6,
            "grasp {i} score"
        );
    }
    assert_eq!(grpc.rejected.len(), RejectReason::ALL.len());
    for r in &grpc.rejected {
        let reason = RejectReason::from_response("reason", r.reason).unwrap();
        assert_eq!(
            rest["rejected"][reason.as_str()].as_u64(),
            Some(r.count),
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
        for (a, b) in r["pose"].as_array().unwrap().iter().zip(row_major(&g.pose)) {
            assert!((a.as_f64().unwrap() - b).abs() < 1e-6, "grasp {i}");
        }
    }
}
