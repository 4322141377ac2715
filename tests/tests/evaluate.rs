//! `/evaluate` and gRPC `Evaluate` end to end: known answers on a hand-built scene, the shipped
//! example scene scored against its true shapes, REST and gRPC giving the same answer, and every
//! malformed or oversized request refused with a clear 4xx while the server keeps working.

use base64::Engine;
use grasp_api::pb;
use grasp_api::rest::{EvaluateRequest, EvaluateResponse};
use grasp_e2e::{Server, assert_json_close, grpc_client, rest_error, rest_post, server};
use serde_json::{Value, json};
use tonic::Code;

/// A top-down grasp (TCP +z = world −z, closing along world x) with its TCP at (x, y, z).
fn top_down(x: f64, y: f64, z: f64) -> Value {
    json!({"pose": [1, 0, 0, x, 0, -1, 0, y, 0, 0, -1, z, 0, 0, 0, 1], "width": 0.05, "score": 1.0})
}

const IDENTITY_AT: fn(f64) -> Value = |z| json!([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, z, 0, 0, 0, 1]);

/// Across the box (ok), a finger through it (collision), in free air (no_contact).
fn known_grasps(top: f64) -> Value {
    json!([
        top_down(0.0, 0.0, top - 0.02),
        top_down(0.04, 0.0, top - 0.02),
        top_down(0.3, 0.3, 0.2),
    ])
}

const KNOWN: [&str; 3] = ["ok", "collision", "no_contact"];

/// A 12-triangle closed box mesh with outward faces (corner i: x = bit 0, y = bit 1, z = bit 2).
fn box_mesh(h: [f64; 3]) -> Value {
    let vertices: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            let s = |bit: u32, v: f64| if i & (1 << bit) != 0 { v } else { -v };
            [s(0, h[0]), s(1, h[1]), s(2, h[2])]
        })
        .collect();
    json!({"vertices": vertices, "faces": [
        [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
        [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]]})
}

/// The 4 × 6 × 8 cm box on the table z = 0, as `object` (a primitive, mesh or id form).
fn box_request(object: Value, top: f64) -> Value {
    json!({
        "grasps": known_grasps(top),
        "scene": {"objects": [object], "table": {"normal": [0, 0, 1], "d": 0}},
    })
}

fn primitive_box() -> Value {
    json!({"shape": {"kind": "box", "half_extents": [0.02, 0.03, 0.04]}, "pose": IDENTITY_AT(0.04)})
}

/// The request over gRPC, converted as grasp-cli converts it.
fn grpc_request(body: &Value) -> pb::EvaluateRequest {
    let dto: EvaluateRequest = serde_json::from_value(body.clone()).expect("a valid REST body");
    pb::EvaluateRequest::try_from(dto).expect("a convertible request")
}

/// Map entries in numeric key order (a JSON object read through `Value` comes back sorted as
/// strings).
fn numeric_order(r: &mut EvaluateResponse) {
    let key = |k: &String| k.parse::<f64>().unwrap_or(f64::INFINITY);
    r.metrics
        .precision_at
        .0
        .sort_by(|a, b| key(&a.0).total_cmp(&key(&b.0)));
    r.metrics
        .ap_per_mu
        .0
        .sort_by(|a, b| key(&a.0).total_cmp(&key(&b.0)));
    r.metrics
        .effective_grasps
        .0
        .sort_by(|a, b| key(&a.0).total_cmp(&key(&b.0)));
}

async fn grpc_evaluate(
    s: &Server,
    r: pb::EvaluateRequest,
) -> Result<EvaluateResponse, tonic::Status> {
    let mut client = grpc_client(s).await.max_encoding_message_size(usize::MAX);
    let response = client.evaluate(r).await?.into_inner();
    Ok(EvaluateResponse::try_from(response).expect("a well-formed response"))
}

/// Evaluates `body` over both transports, checks they agree (all but the timings), returns it.
async fn evaluate_both(s: &Server, body: &Value) -> EvaluateResponse {
    let (status, rest) = rest_post(s, "/evaluate", body.to_string()).await;
    assert_eq!(status, 200, "{rest}");
    let mut rest: EvaluateResponse = serde_json::from_value(rest).expect("REST response shape");
    let mut grpc = grpc_evaluate(s, grpc_request(body))
        .await
        .expect("gRPC Evaluate");
    let stages = |r: &EvaluateResponse| {
        r.timings_ms
            .0
            .iter()
            .map(|t| t.0.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(stages(&rest), stages(&grpc));
    rest.timings_ms.0.clear();
    grpc.timings_ms.0.clear();
    numeric_order(&mut rest);
    // Rotated object poses reach the core through a matrix over REST and a quaternion over gRPC:
    // the answers agree to rounding, not bit for bit.
    assert_json_close(
        &serde_json::to_value(&rest).unwrap(),
        &serde_json::to_value(&grpc).unwrap(),
        1e-9,
        "evaluate",
    );
    rest
}

fn reasons(r: &EvaluateResponse) -> Vec<&str> {
    r.verdicts.iter().map(|v| v.reason.as_str()).collect()
}

async fn assert_valid_evaluate_works(s: &Server) {
    let r = evaluate_both(s, &box_request(primitive_box(), 0.08)).await;
    assert_eq!(reasons(&r), KNOWN);
}

#[tokio::test]
async fn a_box_on_a_table_gives_the_known_verdicts_in_every_object_form() {
    let s = server();
    let forms = [
        (primitive_box(), 0.08, "box"),
        (
            json!({"mesh": box_mesh([0.02, 0.03, 0.04]), "pose": IDENTITY_AT(0.04)}),
            0.08,
            "mesh",
        ),
        // The library's test_box: 6 × 4 × 10 cm, closed along its 6 cm side.
        (
            json!({"object_id": "test_box", "pose": IDENTITY_AT(0.05)}),
            0.10,
            "mesh",
        ),
    ];
    for (object, top, kind) in forms {
        let r = evaluate_both(&s, &box_request(object.clone(), top)).await;
        assert_eq!(reasons(&r), KNOWN, "{object}");
        assert_eq!(r.objects[0].kind, kind);
        let ok = &r.verdicts[0];
        assert!(
            ok.success && ok.object == Some(1) && ok.quality_mu == Some(0.2),
            "{ok:?}"
        );
        assert_eq!(ok.contacts.len(), 2);
        // The pads touch the box faces x = ±half width, whose outward normals face them.
        let half = if top == 0.10 { 0.03 } else { 0.02 };
        for (c, sign) in ok.contacts.iter().zip([-1.0, 1.0]) {
            assert!((c.point[0] - sign * half).abs() < 1e-6, "{c:?}");
            assert!((c.normal[0] - sign).abs() < 1e-6, "{c:?}");
        }
        assert_eq!(r.verdicts[1].collided_with, Some(1));
        assert!(r.verdicts[2].contacts.is_empty());
        assert_eq!(r.metrics.precision_at.get("1"), Some(&1.0));
        assert_eq!(r.metrics.successes, 1);
    }
}

#[tokio::test]
async fn ground_truth_enables_recall_and_coverage() {
    let s = server();
    let mut body = box_request(primitive_box(), 0.08);
    body["ground_truth"] = json!([top_down(0.0, 0.0, 0.06)]);
    let r = evaluate_both(&s, &body).await;
    assert_eq!(r.metrics.recall, Some(1.0));
    assert_eq!(r.metrics.coverage, Some(1.0));
    assert_eq!(
        r.metrics.pose_angle_error.as_ref().map(|a| a.mean_deg),
        Some(0.0)
    );
    // Without ground truth they are null, not 0.
    let r = evaluate_both(&s, &box_request(primitive_box(), 0.08)).await;
    assert!(r.metrics.recall.is_none() && r.metrics.coverage.is_none());
}

#[tokio::test]
async fn planned_grasps_on_the_example_scene_score_against_its_true_shapes() {
    let s = server();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let ply = std::fs::read(format!("{root}/examples/scene.ply")).unwrap();
    let plan = json!({"cloud": {"ply_b64": base64::engine::general_purpose::STANDARD.encode(&ply)},
                      "seed": 42, "max_grasps": 10});
    let (status, planned) = rest_post(&s, "/plan", plan.to_string()).await;
    assert_eq!(status, 200, "{planned}");
    let grasps: Vec<Value> = planned["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| json!({"pose": g["pose"], "width": g["width"], "score": g["score"]}))
        .collect();
    assert!(!grasps.is_empty(), "{planned}");
    let file: Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{root}/examples/scene.json")).unwrap(),
    )
    .unwrap();
    let objects: Vec<Value> = file["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| json!({"shape": o["shape"], "pose": o["pose"], "label": o["label"], "name": o["name"]}))
        .collect();
    let body =
        json!({"grasps": grasps, "scene": {"objects": objects, "table": file["table"]["plane"]}});
    let r = evaluate_both(&s, &body).await;
    assert_eq!(r.verdicts.len(), grasps.len());
    assert_eq!(r.objects.len(), objects.len());
    let known = [
        "ok",
        "collision",
        "no_contact",
        "different_objects",
        "no_force_closure",
    ];
    assert!(
        r.verdicts
            .iter()
            .all(|v| known.contains(&v.reason.as_str()))
    );
    println!(
        "example scene: {} of {} planned grasps succeed, AP {:.3}, reasons {:?}",
        r.metrics.successes,
        r.metrics.grasps,
        r.metrics.ap,
        reasons(&r)
    );
    // The planner's grasps hold on the true shapes more often than not.
    assert!(
        2 * r.metrics.successes > r.metrics.grasps,
        "{:?}",
        reasons(&r)
    );
    assert!(
        r.metrics.precision_at.get("1") == Some(&1.0) || r.metrics.successes < r.metrics.grasps
    );
}

#[tokio::test]
async fn a_cloud_is_scored_with_its_table_plane() {
    let s = server();
    // The box's surface on a 2 mm grid and the table around it, as JSON points.
    let mut points = Vec::new();
    let h = [0.02, 0.03, 0.04];
    let n = |len: f64| (2.0 * len / 0.002).round() as i32;
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for sign in [-1.0, 1.0] {
            for i in 0..=n(h[u]) {
                for j in 0..=n(h[v]) {
                    let mut p = [0.0, 0.0, h[2]];
                    p[axis] += sign * h[axis];
                    p[u] += -h[u] + 0.002 * f64::from(i);
                    p[v] += -h[v] + 0.002 * f64::from(j);
                    points.push(p);
                }
            }
        }
    }
    for i in 0..=40 {
        for j in 0..=40 {
            let (x, y) = (-0.2 + 0.01 * f64::from(i), -0.2 + 0.01 * f64::from(j));
            if x.abs() > h[0] || y.abs() > h[1] {
                points.push([x, y, 0.0]);
            }
        }
    }
    let body = json!({"grasps": known_grasps(0.08), "cloud": {"points": points},
                      "table": {"normal": [0, 0, 1], "d": 0}});
    // gRPC carries explicit points as f32, so compare each transport with the known answer.
    let (status, rest) = rest_post(&s, "/evaluate", body.to_string()).await;
    assert_eq!(status, 200, "{rest}");
    let rest: EvaluateResponse = serde_json::from_value(rest).unwrap();
    assert_eq!(reasons(&rest), KNOWN);
    let stats = rest.cloud.as_ref().unwrap();
    assert!(
        stats.normals_estimated && stats.table_points > 1000,
        "{stats:?}"
    );
    let grpc = grpc_evaluate(&s, grpc_request(&body)).await.unwrap();
    assert_eq!(reasons(&grpc), KNOWN);
}

async fn assert_refused(s: &Server, body: Value, http: u16, code: Code, words: &[&str]) {
    let (status, rest) = rest_post(s, "/evaluate", body.to_string()).await;
    let (_, message) = rest_error(status, &rest, http);
    let grpc = grpc_evaluate(s, grpc_request(&body))
        .await
        .expect_err("must be refused");
    assert_eq!(grpc.code(), code, "{grpc:?}");
    for w in words {
        assert!(message.contains(w), "`{w}` not in REST: {message}");
        assert!(
            grpc.message().contains(w),
            "`{w}` not in gRPC: {}",
            grpc.message()
        );
    }
    assert_valid_evaluate_works(s).await;
}

#[tokio::test]
async fn an_unknown_object_id_is_not_found() {
    let s = server();
    let body = box_request(
        json!({"object_id": "no_such_object", "pose": IDENTITY_AT(0.05)}),
        0.08,
    );
    assert_refused(
        &s,
        body,
        404,
        Code::NotFound,
        &["no_such_object", "not found"],
    )
    .await;
}

#[tokio::test]
async fn an_oversized_mesh_is_resource_exhausted() {
    let s = server();
    // One more face than the per-request limit (400 000), each a valid triangle.
    let mut mesh = box_mesh([0.02, 0.03, 0.04]);
    mesh["faces"] = Value::Array(vec![json!([0, 1, 2]); 400_001]);
    let body = box_request(json!({"mesh": mesh, "pose": IDENTITY_AT(0.04)}), 0.08);
    assert_refused(
        &s,
        body,
        413,
        Code::ResourceExhausted,
        &["400001", "400000", "mesh faces"],
    )
    .await;
}

#[tokio::test]
async fn a_metre_wide_gripper_on_many_grasps_is_refused_before_any_work() {
    let s = server();
    let mut body = box_request(primitive_box(), 0.08);
    let mut wide = top_down(0.3, 0.3, 0.2);
    wide["width"] = json!(1.0);
    body["grasps"] = Value::Array(vec![wide; 2_000]);
    body["gripper"] = json!({"max_width": 1.0, "finger_depth": 1.0, "finger_length": 1.0});
    assert_refused(
        &s,
        body,
        413,
        Code::ResourceExhausted,
        &["closing queries", "50000000"],
    )
    .await;
}

#[tokio::test]
async fn too_many_grasps_are_resource_exhausted() {
    let s = server();
    let mut body = box_request(primitive_box(), 0.08);
    body["grasps"] = Value::Array(vec![top_down(0.3, 0.3, 0.2); 10_001]);
    assert_refused(
        &s,
        body,
        413,
        Code::ResourceExhausted,
        &["10001 grasps", "10000"],
    )
    .await;
}

#[tokio::test]
async fn a_nan_pose_is_invalid() {
    let s = server();
    // JSON has no NaN: REST refuses the literal as malformed JSON.
    let text = box_request(primitive_box(), 0.08)
        .to_string()
        .replacen("0.3,", "NaN,", 1);
    let (status, body) = rest_post(&s, "/evaluate", text).await;
    rest_error(status, &body, 400);
    // gRPC carries it: refused by the edge's rigid-pose check, naming the grasp.
    let mut request = grpc_request(&box_request(primitive_box(), 0.08));
    let position = request.grasps[2]
        .pose
        .as_mut()
        .and_then(|p| p.position.as_mut())
        .expect("a grasp position");
    position.x = f64::NAN;
    let e = grpc_evaluate(&s, request).await.expect_err("NaN pose");
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("grasps[2].pose"), "{}", e.message());
    assert_valid_evaluate_works(&s).await;
}

#[tokio::test]
async fn empty_grasps_score_zero() {
    let s = server();
    let mut body = box_request(primitive_box(), 0.08);
    body["grasps"] = json!([]);
    let r = evaluate_both(&s, &body).await;
    assert!(r.verdicts.is_empty());
    assert_eq!(r.metrics.ap, 0.0);
    assert_eq!(r.metrics.precision_at.get("50"), Some(&0.0));
    assert_valid_evaluate_works(&s).await;
}

#[tokio::test]
async fn a_non_unit_table_normal_is_normalized_and_a_zero_one_refused() {
    let s = server();
    let mut body = box_request(primitive_box(), 0.08);
    body["scene"]["table"] = json!({"normal": [0, 0, 5], "d": 0});
    let r = evaluate_both(&s, &body).await;
    assert_eq!(reasons(&r), KNOWN);
    assert_eq!(r.table.as_ref().map(|t| t.normal), Some([0.0, 0.0, 1.0]));
    body["scene"]["table"] = json!({"normal": [0, 0, 0], "d": 0});
    let (status, rest) = rest_post(&s, "/evaluate", body.to_string()).await;
    let (_, message) = rest_error(status, &rest, 400);
    assert!(message.contains("normal"), "{message}");
    assert_valid_evaluate_works(&s).await;
}

#[tokio::test]
async fn malformed_scenes_are_bad_requests() {
    let s = server();
    let cases = [
        (
            json!({"pose": IDENTITY_AT(0.0)}),
            "exactly one of mesh, object_id, shape",
        ),
        (
            json!({"shape": {"kind": "sphere", "radius": -1}, "pose": IDENTITY_AT(0.0)}),
            "sphere radius",
        ),
        (
            json!({"mesh": {"vertices": [[0, 0, 0]], "faces": [[0, 1, 2]]}, "pose": IDENTITY_AT(0.0)}),
            "indexes past",
        ),
        (
            json!({"shape": {"kind": "box", "half_extents": [0.1, 0.1, 0.1]}, "pose": [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}),
            "rigid",
        ),
    ];
    for (object, words) in cases {
        let (status, rest) = rest_post(
            &s,
            "/evaluate",
            box_request(object.clone(), 0.08).to_string(),
        )
        .await;
        let (_, message) = rest_error(status, &rest, 400);
        assert!(message.contains(words), "{object}: {message}");
    }
    assert_valid_evaluate_works(&s).await;
}
