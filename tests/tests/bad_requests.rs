//! Each bad input over REST and gRPC: a 4xx / INVALID_ARGUMENT (RESOURCE_EXHAUSTED for size)
//! whose message names the problem, and the server still answers a valid request afterwards.

use std::time::{Duration, Instant};

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_api::pb;
use grasp_api::pb::cloud::Data;
use grasp_e2e::{assert_valid_plan_works, grpc_plan, rest_error, rest_plan, scene, server};
use serde_json::json;
use tonic::Code;

fn assert_status(result: Result<pb::PlanResponse, tonic::Status>, code: Code, words: &[&str]) {
    let status = result.expect_err("the request must be refused");
    assert_eq!(status.code(), code, "{status:?}");
    for w in words {
        assert!(
            status.message().contains(w),
            "`{w}` not in: {}",
            status.message()
        );
    }
}

fn assert_words(message: &str, words: &[&str]) {
    for w in words {
        assert!(message.contains(w), "`{w}` not in: {message}");
    }
}

#[tokio::test]
async fn the_field_at_fault_is_named_in_the_body_and_in_the_status_details() {
    use tonic_types::StatusExt;
    let s = server();
    let body = json!({"cloud": {"points": [[0.0, 0.0, 0.5]], "normals": []}});
    let (status, body) = rest_plan(&s, body.to_string()).await;
    let (code, message) = rest_error(status, &body, 400);
    assert_eq!(code, "invalid_argument");
    assert_words(&message, &["one normal per point"]);
    assert_eq!(body["error"]["field"], "cloud.normals", "{body}");
    let status = grpc_plan(
        &s,
        scene::grpc_cloud(Data::Points(pb::Points {
            xyz_m: vec![0.0, 0.0, 0.5],
            normals: vec![0.0, 1.0],
        })),
    )
    .await
    .expect_err("refused");
    assert_eq!(status.code(), Code::InvalidArgument);
    let bad = status.get_details_bad_request().expect("BadRequest detail");
    assert_eq!(bad.field_violations[0].field, "cloud.points.normals");
    let info = status.get_details_error_info().expect("ErrorInfo detail");
    assert_eq!(
        (info.reason.as_str(), info.domain.as_str()),
        ("INVALID_ARGUMENT", "graspd")
    );
    // An error about no one field names none.
    let (status, body) = rest_plan(&s, json!({"cloud": {"points": []}}).to_string()).await;
    rest_error(status, &body, 400);
    assert!(body["error"].get("field").is_none(), "{body}");
}

#[tokio::test]
async fn empty_cloud() {
    let s = server();
    let (status, body) = rest_plan(&s, json!({"cloud": {"points": []}}).to_string()).await;
    let (code, message) = rest_error(status, &body, 400);
    assert_eq!(code, "empty_cloud");
    assert_words(&message, &["no points"]);
    let r = grpc_plan(
        &s,
        scene::grpc_cloud(Data::Points(pb::Points {
            xyz_m: vec![],
            normals: vec![],
        })),
    )
    .await;
    assert_status(r, Code::InvalidArgument, &["no points"]);
    assert_valid_plan_works(&s).await;
}

#[tokio::test]
async fn all_nan_cloud() {
    let s = server();
    // JSON has no NaN literal: the REST form of a NaN cloud is an f32 blob.
    let blob: Vec<u8> = std::iter::repeat_n(f32::NAN.to_le_bytes(), 300)
        .flatten()
        .collect();
    let body = json!({"cloud": {"points_b64": BASE64.encode(&blob)}}).to_string();
    let (status, body) = rest_plan(&s, body).await;
    let (code, message) = rest_error(status, &body, 400);
    assert_eq!(code, "no_finite_points");
    assert_words(&message, &["no finite points", "100"]);
    let r = grpc_plan(
        &s,
        scene::grpc_cloud(Data::Points(pb::Points {
            xyz_m: vec![f32::NAN; 300],
            normals: vec![],
        })),
    );
    assert_status(r.await, Code::InvalidArgument, &["no finite points", "100"]);
    assert_valid_plan_works(&s).await;
}

#[tokio::test]
async fn truncated_ply() {
    let s = server();
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000\n\
        property float x\nproperty float y\nproperty float z\nend_header\n"
        .to_vec();
    ply.extend(std::iter::repeat_n(0u8, 12 * 10)); // 10 of the 1000 declared vertices
    let body = json!({"cloud": {"ply_b64": BASE64.encode(&ply)}}).to_string();
    let (status, body) = rest_plan(&s, body).await;
    let (code, message) = rest_error(status, &body, 400);
    assert_eq!(code, "malformed_cloud");
    assert_words(&message, &["ply"]);
    assert_status(
        grpc_plan(&s, scene::grpc_cloud(Data::Ply(ply))).await,
        Code::InvalidArgument,
        &["ply"],
    );
    assert_valid_plan_works(&s).await;
}

#[tokio::test]
async fn ten_million_points_exceed_the_documented_limit() {
    let s = server();
    let start = Instant::now();
    // 10,000,000 points really sent: ~140 MB of JSON, ~120 MB of protobuf.
    const N: usize = 10_000_000;
    let mut body = String::with_capacity(N * 14 + 32);
    body.push_str(r#"{"cloud": {"points": ["#);
    for i in 0..N {
        body.push_str(if i == 0 {
            "[0.1,0.2,0.7]"
        } else {
            ",[0.1,0.2,0.7]"
        });
    }
    body.push_str("]}}");
    let sent = body.len();
    let (status, json) = rest_plan(&s, body).await;
    let (code, message) = rest_error(status, &json, 413);
    assert_eq!(code, "payload_too_large");
    assert_words(&message, &["limit"]);
    assert!(
        sent > 64 * 1024 * 1024,
        "{sent} bytes is not over the default limit"
    );

    let r = grpc_plan(
        &s,
        scene::grpc_cloud(Data::Points(pb::Points {
            xyz_m: vec![0.5; 3 * N],
            normals: vec![],
        })),
    )
    .await;
    assert_status(r, Code::ResourceExhausted, &["too large"]);
    assert_valid_plan_works(&s).await;
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "took {:?}",
        start.elapsed()
    );
}

#[tokio::test]
async fn malformed_json() {
    let s = server();
    let (status, body) = rest_plan(&s, r#"{"cloud": {"points": [[0, 0, 1]"#).await;
    let (code, message) = rest_error(status, &body, 400);
    assert_eq!(code, "malformed_json");
    assert_words(&message, &["EOF"]);
    let (status, body) = rest_plan(&s, r#"{"cloud": {"points": [[0, 0]]}}"#).await;
    let (code, message) = rest_error(status, &body, 400);
    assert_eq!(code, "invalid_request");
    assert_words(&message, &["cloud.points", "length 2"]);
    // The path of the value at fault, as serde met it.
    assert_eq!(body["error"]["field"], "cloud.points[0]", "{body}");
    // The gRPC analog of a malformed body is a cloud that is not x, y, z triples.
    let r = grpc_plan(
        &s,
        scene::grpc_cloud(Data::Points(pb::Points {
            xyz_m: vec![0.0; 4],
            normals: vec![],
        })),
    )
    .await;
    assert_status(
        r,
        Code::InvalidArgument,
        &["cloud.points.xyz_m", "4 numbers"],
    );
    assert_valid_plan_works(&s).await;
}

#[tokio::test]
async fn unknown_task_name() {
    let s = server();
    let body = json!({"cloud": {"points": [[0, 0, 1]]}, "task": {"kind": "open_sesame"}});
    let (status, body) = rest_plan(&s, body.to_string()).await;
    let (code, message) = rest_error(status, &body, 400);
    assert_eq!(code, "unknown_name");
    assert_eq!(body["error"]["field"], "task.kind", "{body}");
    let names = [
        "open_sesame",
        "pick",
        "door_handle",
        "kettle_handle",
        "drawer_pull",
        "custom",
    ];
    assert_words(&message, &names);
    let mut request = scene::grpc_request(&[[0.0, 0.0, 1.0]], 0);
    // gRPC names kinds by enum value: one this build does not know is refused, naming the field.
    request.task = Some(pb::Task {
        kind: 99,
        ..Default::default()
    });
    assert_status(
        grpc_plan(&s, request).await,
        Code::InvalidArgument,
        &["task.kind", "99", "TaskKind"],
    );
    assert_valid_plan_works(&s).await;
}

#[tokio::test]
async fn cloud_needs_exactly_one_representation() {
    let s = server();
    let body = json!({"cloud": {"points": [[0, 0, 1]], "ply_b64": ""}}).to_string();
    let (status, body) = rest_plan(&s, body).await;
    let (_, message) = rest_error(status, &body, 400);
    assert_words(&message, &["exactly one", "points and ply_b64"]);
    assert_status(
        grpc_plan(&s, pb::PlanRequest::default()).await,
        Code::InvalidArgument,
        &["cloud"],
    );
}
