//! The robot stage (DESIGN.md §3) over both transports: every grasp `/plan` returns carries the
//! UR5's joint solution, energy and duration (and, on request, its trajectory); a camera_to_base
//! that is not a rigid transform, a bad joint state, tool offset or trajectory rate is refused;
//! energy breaks near-ties when asked to.

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_api::pb;
use grasp_e2e::{assert_valid_plan_works, grpc_plan, rest_error, rest_plan, scene, server};
use serde_json::json;
use tonic::Code;

fn example_ply() -> Vec<u8> {
    std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/scene.ply"
    ))
    .unwrap()
}

#[tokio::test]
async fn every_grasp_has_joints_energy_and_duration_over_rest_and_grpc() {
    let s = server();
    let ply = example_ply();
    let body = json!({"cloud": {"ply_b64": BASE64.encode(&ply)}, "seed": 7, "max_grasps": 10});
    let (status, rest) = rest_plan(&s, body.to_string()).await;
    assert_eq!(status, 200, "{rest}");
    let grasps = rest["grasps"].as_array().expect("grasps");
    assert!(!grasps.is_empty(), "{rest}");
    for (i, g) in grasps.iter().enumerate() {
        let joints = g["joints"]
            .as_array()
            .unwrap_or_else(|| panic!("grasp {i}: {g}"));
        assert_eq!(joints.len(), 6, "grasp {i}: {g}");
        assert!(
            joints
                .iter()
                .all(|q| q.as_f64().is_some_and(f64::is_finite))
        );
        assert!(g["energy_j"].as_f64().unwrap() > 0.0, "grasp {i}: {g}");
        assert!(g["duration_s"].as_f64().unwrap() > 0.0, "grasp {i}: {g}");
    }
    assert!(rest["timings_ms"]["robot"].as_f64().is_some(), "{rest}");
    assert!(rest["rejected"]["unreachable"].as_u64().is_some(), "{rest}");

    let request = pb::PlanRequest {
        seed: 7,
        max_grasps: Some(10),
        ..scene::grpc_cloud(pb::cloud::Data::Ply(ply))
    };
    let grpc = grpc_plan(&s, request).await.expect("gRPC plan");
    assert_eq!(grpc.grasps.len(), grasps.len());
    for (g, r) in grpc.grasps.iter().zip(grasps) {
        assert_eq!(g.joints_rad.len(), 6);
        assert!(g.energy_j > 0.0 && g.duration_s > 0.0, "{g:?}");
        for (a, b) in g.joints_rad.iter().zip(r["joints"].as_array().unwrap()) {
            assert!((a - b.as_f64().unwrap()).abs() < 1e-9);
        }
        assert!((g.energy_j - r["energy_j"].as_f64().unwrap()).abs() < 1e-9);
    }
}

#[tokio::test]
async fn a_singular_or_scaled_camera_to_base_is_refused_naming_it() {
    let s = server();
    let zeros = vec![0.0; 16];
    let mut scaled = vec![
        0.0, -1.0, 0.0, 0.45, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.75, 0.0, 0.0, 0.0, 1.0,
    ];
    for v in [0, 1, 2, 4, 5, 6, 8, 9, 10] {
        scaled[v] *= 2.0;
    }
    // gRPC's pose is a position and a quaternion: the same two faults are a zero quaternion and
    // one of norm 2.
    let quaternion = |x: f64, y: f64, z: f64, w: f64| pb::Pose {
        position: Some(pb::Point {
            x: 0.45,
            y: 0.0,
            z: 0.75,
        }),
        orientation: Some(pb::Quaternion { x, y, z, w }),
    };
    let grpc_bad = [
        quaternion(0.0, 0.0, 0.0, 0.0),
        quaternion(0.0, 0.0, 0.0, 2.0),
    ];
    for (bad, grpc_bad) in [zeros, scaled].into_iter().zip(grpc_bad) {
        let body = json!({"cloud": {"points": [[0, 0, 1]]}, "robot": {"camera_to_base": bad}});
        let (status, body) = rest_plan(&s, body.to_string()).await;
        let (_, message) = rest_error(status, &body, 400);
        assert!(message.contains("robot.camera_to_base"), "{message}");

        let mut request = scene::grpc_request(&[[0.0, 0.0, 1.0]], 0);
        request.robot = Some(pb::RobotRequest {
            camera_to_base: Some(grpc_bad),
            ..Default::default()
        });
        let status = grpc_plan(&s, request).await.expect_err("must be refused");
        assert_eq!(status.code(), Code::InvalidArgument, "{status:?}");
        assert!(
            status.message().contains("robot.camera_to_base"),
            "{}",
            status.message()
        );
    }
}

/// One bad robot field: the REST JSON of `robot`, the gRPC message, and the field name both
/// error messages must carry.
struct BadRobot {
    /// Raw JSON text (JSON has no NaN; `1e400` overflows f64 and stands in for it).
    rest: String,
    grpc: pb::RobotRequest,
    field: &'static str,
}

fn bad_robots() -> Vec<BadRobot> {
    let standby = START;
    let mut nan = standby.to_vec();
    nan[2] = f64::NAN;
    let mut beyond = standby.to_vec();
    beyond[4] = 6.3; // > 2π
    let short = standby[..5].to_vec();
    let robot = |joint_state_rad: Vec<f64>| pb::RobotRequest {
        joint_state_rad,
        ..Default::default()
    };
    vec![
        // JSON has no NaN: over REST the closest is a number too large for f64.
        BadRobot {
            rest: r#"{"joint_state": [0.2, -1.4, 1.5, -1.7, -1.5, 1e400]}"#.into(),
            grpc: robot(nan),
            field: "robot.joint_state",
        },
        BadRobot {
            rest: json!({"joint_state": beyond}).to_string(),
            grpc: robot(beyond.clone()),
            field: "robot.joint_state[4]",
        },
        BadRobot {
            rest: json!({"joint_state": short}).to_string(),
            grpc: robot(short.clone()),
            field: "robot.joint_state",
        },
        BadRobot {
            rest: json!({"tcp_offset": -0.1}).to_string(),
            grpc: pb::RobotRequest {
                tcp_offset_m: Some(f64::NAN),
                ..Default::default()
            },
            field: "robot.tcp_offset",
        },
        BadRobot {
            rest: json!({"tcp_offset": 0.6}).to_string(),
            grpc: pb::RobotRequest {
                tcp_offset_m: Some(0.6),
                ..Default::default()
            },
            field: "robot.tcp_offset",
        },
        BadRobot {
            rest: json!({"return_trajectory": true, "trajectory_rate_hz": 1000.5}).to_string(),
            grpc: pb::RobotRequest {
                return_trajectory: true,
                trajectory_rate_hz: Some(1000.5),
                ..Default::default()
            },
            field: "robot.trajectory_rate_hz",
        },
        BadRobot {
            rest: json!({"return_trajectory": true, "trajectory_rate_hz": 0.5}).to_string(),
            grpc: pb::RobotRequest {
                return_trajectory: true,
                trajectory_rate_hz: Some(0.5),
                ..Default::default()
            },
            field: "robot.trajectory_rate_hz",
        },
        // 1 kHz for the default 10 grasps exceeds the 5000 Hz·grasps response budget.
        BadRobot {
            rest: json!({"return_trajectory": true, "trajectory_rate_hz": 1000}).to_string(),
            grpc: pb::RobotRequest {
                return_trajectory: true,
                trajectory_rate_hz: Some(1000.0),
                ..Default::default()
            },
            field: "robot.trajectory_rate_hz",
        },
        BadRobot {
            rest: json!({"trajectory_rate_hz": 100}).to_string(),
            grpc: pb::RobotRequest {
                trajectory_rate_hz: Some(100.0),
                ..Default::default()
            },
            field: "robot.return_trajectory",
        },
    ]
}

#[tokio::test]
async fn bad_joint_states_tool_offsets_and_rates_are_refused_naming_the_field() {
    let s = server();
    for bad in bad_robots() {
        let body = format!(
            r#"{{"cloud": {{"points": [[0, 0, 1]]}}, "max_grasps": 10, "robot": {}}}"#,
            bad.rest
        );
        let (status, body) = rest_plan(&s, body).await;
        let (_, message) = rest_error(status, &body, 400);
        // serde reports an out-of-range number by position, not by field.
        if !bad.rest.contains("1e400") {
            assert!(message.contains(bad.field), "{}: {message}", bad.field);
        }

        let mut request = scene::grpc_request(&[[0.0, 0.0, 1.0]], 0);
        request.robot = Some(bad.grpc);
        let status = grpc_plan(&s, request).await.expect_err("must be refused");
        assert_eq!(status.code(), Code::InvalidArgument, "{status:?}");
        // gRPC names the field as grasp.v1 does (robot.joint_state_rad[4]).
        let field = grasp_api::proto::proto_field_path(bad.field);
        assert!(
            status.message().contains(&field),
            "{field}: {}",
            status.message()
        );
    }
    assert_valid_plan_works(&s).await;
}

fn row(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// A start state off standby, so that "first sample = joint_state" says something.
const START: [f64; 6] = [0.2, -1.4, 1.5, -1.7, -1.5, 0.3];

#[tokio::test]
async fn trajectories_start_at_the_joint_state_and_end_at_the_grasp_over_both_transports() {
    let s = server();
    let ply = example_ply();
    let robot = json!({"joint_state": START, "return_trajectory": true, "trajectory_rate_hz": 50});
    let body = json!({"cloud": {"ply_b64": BASE64.encode(&ply)}, "seed": 7, "max_grasps": 3,
                      "robot": robot});
    let (status, rest) = rest_plan(&s, body.to_string()).await;
    assert_eq!(status, 200, "{rest}");
    let grasps = rest["grasps"].as_array().expect("grasps");
    assert!(!grasps.is_empty(), "{rest}");
    for g in grasps {
        let t = &g["trajectory"];
        let positions = t["positions"].as_array().expect("positions");
        let times = row(&t["times_s"]);
        assert_eq!(positions.len(), times.len());
        assert_eq!(t["velocities"].as_array().unwrap().len(), times.len());
        assert_eq!(row(&positions[0]), START.to_vec());
        assert_eq!(row(positions.last().unwrap()), row(&g["joints"]));
        assert_eq!(times[0], 0.0);
        assert_eq!(*times.last().unwrap(), g["duration_s"].as_f64().unwrap());
        assert!(times.windows(2).all(|w| w[1] > w[0]));
        // 50 Hz plus at most the boundaries and the last sample.
        assert!(times.len() as f64 <= times.last().unwrap() * 50.0 + 5.0);
        let kinds: Vec<&str> = t["segments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["kind"].as_str().unwrap())
            .collect();
        assert_eq!(kinds, ["to_pre_grasp", "approach", "close"]);
        let close = &t["segments"][2];
        assert_eq!(
            close["last_sample"].as_u64().unwrap() as usize,
            times.len() - 1
        );
    }

    let mut request = pb::PlanRequest {
        seed: 7,
        max_grasps: Some(3),
        ..scene::grpc_cloud(pb::cloud::Data::Ply(ply))
    };
    request.robot = Some(pb::RobotRequest {
        joint_state_rad: START.to_vec(),
        return_trajectory: true,
        trajectory_rate_hz: Some(50.0),
        ..Default::default()
    });
    let grpc = grpc_plan(&s, request).await.expect("gRPC plan");
    assert_eq!(grpc.grasps.len(), grasps.len());
    for (g, r) in grpc.grasps.iter().zip(grasps) {
        let t = g.trajectory.as_ref().expect("trajectory");
        let n = t.times_s.len();
        assert_eq!(t.positions_rad.len(), 6 * n);
        assert_eq!(&t.positions_rad[..6], &START[..]);
        assert_eq!(&t.positions_rad[6 * (n - 1)..], &g.joints_rad[..]);
        assert_eq!(t.times_s, row(&r["trajectory"]["times_s"]));
        assert_eq!(t.segments.len(), 3);
    }
    // Without the option there is no trajectory.
    let body = json!({"cloud": {"ply_b64": BASE64.encode(example_ply())}, "seed": 7,
                      "max_grasps": 3});
    let (_, plain) = rest_plan(&s, body.to_string()).await;
    assert!(plain["grasps"][0].get("trajectory").is_none(), "{plain}");
}

/// The documented rule, applied to a score-ordered list of (score, energy): groups from the
/// top, each the first remaining grasp and the following ones within 0.05 of its score, each
/// group in ascending energy.
fn energy_order(list: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < list.len() {
        let head = list[start].0;
        let mut end = start + 1;
        while end < list.len() && head - list[end].0 <= 0.05 {
            end += 1;
        }
        let mut group = list[start..end].to_vec();
        group.sort_by(|a, b| a.1.total_cmp(&b.1));
        out.extend(group);
        start = end;
    }
    out
}

#[tokio::test]
async fn prefer_low_energy_reorders_near_ties_by_energy_over_both_transports() {
    let s = server();
    let ply = example_ply();
    let pairs = |v: &serde_json::Value| -> Vec<(f64, f64)> {
        v["grasps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| {
                (
                    g["score"].as_f64().unwrap(),
                    g["energy_j"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let base = json!({"cloud": {"ply_b64": BASE64.encode(&ply)}, "seed": 7, "max_grasps": 10});
    let (status, by_score) = rest_plan(&s, base.to_string()).await;
    assert_eq!(status, 200, "{by_score}");
    let mut with = base.clone();
    with["prefer_low_energy"] = json!(true);
    let (status, by_energy) = rest_plan(&s, with.to_string()).await;
    assert_eq!(status, 200, "{by_energy}");
    let (score_order, energy_first) = (pairs(&by_score), pairs(&by_energy));
    assert!(score_order.len() > 1);
    assert_eq!(energy_first, energy_order(&score_order));
    // The example scene has near-ties in a non-energy order: the option must change something.
    assert_ne!(energy_first, score_order, "{score_order:?}");

    let request = pb::PlanRequest {
        seed: 7,
        max_grasps: Some(10),
        prefer_low_energy: true,
        ..scene::grpc_cloud(pb::cloud::Data::Ply(ply))
    };
    let grpc = grpc_plan(&s, request).await.expect("gRPC plan");
    let grpc_pairs: Vec<(f64, f64)> = grpc.grasps.iter().map(|g| (g.score, g.energy_j)).collect();
    assert_eq!(grpc_pairs, energy_first);
}
