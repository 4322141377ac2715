//! `/register` and `Register` end to end: an inline model found in a view of it, the same answer
//! over both transports, and its refusals: unknown model id (404 / NOT_FOUND), empty
//! scene (400 / INVALID_ARGUMENT), a model over the size limit (413 / RESOURCE_EXHAUSTED), and a
//! scene without the object (200, low fitness).

use grasp_api::pb;
use grasp_api::pb::register_request::Model;
use grasp_e2e::{grpc_client, rest_error, row_major, scene, server};
use serde_json::{Value, json};
use tonic::Code;

/// An L of two boxes (a 12 cm bar and a 6 cm post, 2 cm square): no rotation maps it onto
/// itself. Faces sampled every 3 mm with outward normals, in the model frame.
fn l_model() -> Vec<([f32; 3], [f32; 3])> {
    let mut out = Vec::new();
    let mut boxed = |lo: [f32; 3], hi: [f32; 3]| {
        let n = |a: f32, b: f32| (((b - a) / 0.003).round() as i32).max(1);
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for side in [0, 1] {
                for i in 0..=n(lo[u], hi[u]) {
                    for j in 0..=n(lo[v], hi[v]) {
                        let mut p = [0.0f32; 3];
                        p[axis] = if side == 0 { lo[axis] } else { hi[axis] };
                        p[u] = lo[u] + (hi[u] - lo[u]) * i as f32 / n(lo[u], hi[u]) as f32;
                        p[v] = lo[v] + (hi[v] - lo[v]) * j as f32 / n(lo[v], hi[v]) as f32;
                        let mut normal = [0.0f32; 3];
                        normal[axis] = if side == 0 { -1.0 } else { 1.0 };
                        out.push((p, normal));
                    }
                }
            }
        }
    };
    boxed([0.0, 0.0, 0.0], [0.12, 0.02, 0.02]);
    boxed([0.0, 0.0, 0.02], [0.02, 0.02, 0.08]);
    out
}

/// The true pose: turned 30° about (1, 1, 0)/√2 and 0.6 m in front of the camera, row-major.
fn truth() -> [f64; 16] {
    let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
    let (x, y) = (
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
    );
    let t = 1.0 - c;
    [
        t * x * x + c,
        t * x * y,
        s * y,
        -0.05,
        t * x * y,
        t * y * y + c,
        -s * x,
        0.02,
        -s * y,
        s * x,
        c,
        0.6,
        0.0,
        0.0,
        0.0,
        1.0,
    ]
}

/// The camera's view of the posed model: the points whose normal faces the origin.
fn view() -> Vec<[f32; 3]> {
    let m = truth();
    l_model()
        .iter()
        .filter_map(|(p, n)| {
            let p = [p[0] as f64, p[1] as f64, p[2] as f64];
            let q: Vec<f64> = (0..3)
                .map(|r| m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3])
                .collect();
            let nn: Vec<f64> = (0..3)
                .map(|r| {
                    m[4 * r] * n[0] as f64 + m[4 * r + 1] * n[1] as f64 + m[4 * r + 2] * n[2] as f64
                })
                .collect();
            let facing = nn[0] * q[0] + nn[1] * q[1] + nn[2] * q[2] < 0.0;
            facing.then(|| [q[0] as f32, q[1] as f32, q[2] as f32])
        })
        .collect()
}

fn rest_model() -> Value {
    let (points, normals): (Vec<_>, Vec<_>) = l_model().into_iter().unzip();
    json!({"points": points, "normals": normals})
}

fn grpc_model() -> pb::Cloud {
    let (points, normals): (Vec<_>, Vec<_>) = l_model().into_iter().unzip();
    pb::Cloud {
        data: Some(pb::cloud::Data::Points(pb::Points {
            xyz_m: points.into_iter().flatten().collect(),
            normals: normals.into_iter().flatten().collect(),
        })),
    }
}

fn grpc_points(points: &[[f32; 3]]) -> pb::Cloud {
    pb::Cloud {
        data: Some(pb::cloud::Data::Points(pb::Points {
            xyz_m: points.iter().flatten().copied().collect(),
            normals: vec![],
        })),
    }
}

async fn rest_register(body: Value) -> (u16, Value) {
    let s = server();
    let response = reqwest::Client::new()
        .post(format!("{}/register", s.http))
        .json(&body)
        .send()
        .await
        .expect("POST /register");
    let status = response.status().as_u16();
    (status, response.json().await.expect("JSON body"))
}

async fn grpc_register(
    request: pb::RegisterRequest,
) -> Result<pb::RegisterResponse, tonic::Status> {
    grpc_client(&server())
        .await
        .register(request)
        .await
        .map(|r| r.into_inner())
}

fn request(cloud: pb::Cloud, model: Model) -> pb::RegisterRequest {
    pb::RegisterRequest {
        cloud: Some(cloud),
        model: Some(model),
        init_pose: None,
        matching_epsilon: None,
        icp_max_iterations: None,
        icp_convergence_m2: None,
        table: None,
        no_table: true,
        no_upright: false,
        seed: 1,
    }
}

/// (rotation error in degrees, translation error in m) of a row-major pose against [`truth`].
fn error(pose: &[f64]) -> (f64, f64) {
    let t = truth();
    assert_eq!(pose.len(), 16);
    let trace: f64 = (0..3)
        .map(|i| (0..3).map(|k| pose[4 * k + i] * t[4 * k + i]).sum::<f64>())
        .sum();
    let angle = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees();
    let shift = (0..3)
        .map(|r| (pose[4 * r + 3] - t[4 * r + 3]).powi(2))
        .sum::<f64>()
        .sqrt();
    (angle, shift)
}

#[tokio::test]
async fn an_inline_model_is_registered_alike_over_rest_and_grpc_and_absent_means_low_fitness() {
    let view = view();
    let (status, body) = rest_register(json!({
        "cloud": {"points": view}, "model_cloud": rest_model(), "no_table": true, "seed": 1
    }))
    .await;
    assert_eq!(status, 200, "{body}");
    let pose: Vec<f64> = serde_json::from_value(body["pose"].clone()).unwrap();
    let (rot, trans) = error(&pose);
    assert!(rot < 2.0 && trans < 0.005, "{rot}° {trans} m: {body}");
    let fitness = body["fitness"].as_f64().unwrap();
    assert!(fitness > 0.8, "{body}");
    assert!(!body["hypotheses"].as_array().unwrap().is_empty());
    assert!(body["timings_ms"]["registration_icp"].is_number(), "{body}");

    let g = grpc_register(request(grpc_points(&view), Model::ModelCloud(grpc_model())))
        .await
        .unwrap();
    let (grot, gtrans) = error(&row_major(&g.pose));
    assert!(grot < 2.0 && gtrans < 0.005, "{grot}° {gtrans} m");
    // The same f32 inputs and seed: the same answer.
    assert!(
        (g.fitness - fitness).abs() < 1e-9,
        "{} vs {fitness}",
        g.fitness
    );

    // No L in the scene (a box on a table): a 200 with a low fitness.
    let (status, body) = rest_register(json!({
        "cloud": {"points": scene::box_on_table()}, "model_cloud": rest_model(), "seed": 1
    }))
    .await;
    assert_eq!(status, 200, "{body}");
    // Measured 0.53 against 1.00: fitness counts the camera-facing model points, and half of
    // the L's visible faces can be laid on the box's.
    let absent = body["fitness"].as_f64().unwrap();
    assert!(absent < 0.7 * fitness, "{absent} vs {fitness}: {body}");
    let g = grpc_register(pb::RegisterRequest {
        no_table: false,
        ..request(
            grpc_points(&scene::box_on_table()),
            Model::ModelCloud(grpc_model()),
        )
    })
    .await
    .unwrap();
    assert!(g.fitness < 0.7 * fitness, "{}", g.fitness);
}

#[tokio::test]
async fn unknown_model_id_is_not_found() {
    let view = view();
    let (status, body) =
        rest_register(json!({"cloud": {"points": view}, "model_id": "teapot"})).await;
    let (code, message) = rest_error(status, &body, 404);
    assert_eq!(code, "not_found");
    assert!(message.contains("teapot"), "{message}");
    let e = grpc_register(request(grpc_points(&view), Model::ModelId("teapot".into())))
        .await
        .unwrap_err();
    assert_eq!(e.code(), Code::NotFound, "{e:?}");
    assert!(e.message().contains("teapot"), "{e:?}");
}

#[tokio::test]
async fn empty_scene_is_invalid_argument() {
    let (status, body) =
        rest_register(json!({"cloud": {"points": []}, "model_id": "kettle"})).await;
    let (code, message) = rest_error(status, &body, 400);
    assert_eq!(code, "empty_cloud");
    assert!(message.contains("no points"), "{message}");
    let e = grpc_register(request(grpc_points(&[]), Model::ModelId("kettle".into())))
        .await
        .unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument, "{e:?}");
    assert!(e.message().contains("no points"), "{e:?}");
}

#[tokio::test]
async fn a_model_over_the_limit_is_refused_for_its_size() {
    let view = view();
    // grasp_core::registration::MAX_INLINE_MODEL_POINTS + 1.
    let n = 100_001;
    let points: Vec<[f32; 3]> = (0..n).map(|i| [i as f32 * 1e-4, 0.0, 0.0]).collect();
    let (status, body) = rest_register(json!({
        "cloud": {"points": view}, "model_cloud": {"points": points}
    }))
    .await;
    let (code, message) = rest_error(status, &body, 413);
    assert_eq!(code, "too_many_points");
    assert!(message.contains(&n.to_string()), "{message}");
    let model = pb::Cloud {
        data: Some(pb::cloud::Data::Points(pb::Points {
            xyz_m: points.into_iter().flatten().collect(),
            normals: vec![],
        })),
    };
    let e = grpc_register(request(grpc_points(&view), Model::ModelCloud(model)))
        .await
        .unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{e:?}");
}

#[tokio::test]
async fn a_model_cloud_in_any_encoding_registers_as_its_points() {
    use base64::Engine;
    let view = view();
    let points: Vec<[f32; 3]> = l_model().into_iter().map(|(p, _)| p).collect();
    let packed: Vec<u8> = points
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let b64 = base64::engine::general_purpose::STANDARD.encode(&packed);
    let mut poses = Vec::new();
    for model in [json!({"points": points}), json!({"points_b64": b64})] {
        let (status, body) = rest_register(json!({
            "cloud": {"points": view}, "model_cloud": model, "no_table": true, "seed": 1
        }))
        .await;
        assert_eq!(status, 200, "{body}");
        poses.push(body["pose"].clone());
    }
    assert_eq!(poses[0], poses[1]);
    let pose: Vec<f64> = serde_json::from_value(poses[0].clone()).unwrap();
    let (rot, trans) = error(&pose);
    assert!(rot < 2.0 && trans < 0.005, "{rot}° {trans} m");

    let blob = pb::Cloud {
        data: Some(pb::cloud::Data::PointsF32(packed)),
    };
    let g = grpc_register(request(grpc_points(&view), Model::ModelCloud(blob)))
        .await
        .unwrap();
    let rest: Vec<f64> = serde_json::from_value(poses[1].clone()).unwrap();
    // The gRPC pose is the REST one to rounding: REST writes the same quaternion as a matrix.
    let grpc_pose = row_major(&g.pose);
    assert!(
        grpc_pose
            .iter()
            .zip(&rest)
            .all(|(a, b)| (a - b).abs() < 1e-12),
        "{grpc_pose:?} vs {rest:?}"
    );

    // Normals go with explicit points only.
    let (status, body) = rest_register(json!({
        "cloud": {"points": view}, "model_cloud": {"points_b64": b64, "normals": [[0, 0, 1]]}
    }))
    .await;
    let (_, message) = rest_error(status, &body, 400);
    assert!(message.contains("model_cloud.normals"), "{message}");
}
