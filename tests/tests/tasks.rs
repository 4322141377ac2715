//! `/plan` with the functional tasks end to end (DESIGN.md §4 stages 8 and 11): each built-in task
//! on its shipped example scene returns grasps that serve the task on the TRUE object over REST and
//! gRPC (the same grasps), every grasp explains itself, the task frame and registration are
//! reported; an unknown task, a custom task with a zero-length axis and θ_max out of range are 4xx
//! / INVALID_ARGUMENT with a message naming the field.

use grasp_api::pb;
use grasp_core::task::FunctionalKind;
use grasp_e2e::task::example;
use grasp_e2e::{grpc_plan, pb_point, pb_vector, rest_error, rest_plan, row_major, server};
use serde_json::{Value, json};
use tonic::Code;

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

#[tokio::test]
async fn each_builtin_task_returns_only_task_valid_grasps_over_both_transports() {
    let s = server();
    for kind in FunctionalKind::ALL {
        let ex = example(kind);
        let (status, body) = rest_plan(&s, ex.rest_request().to_string()).await;
        assert_eq!(status, 200, "{kind:?}: {body}");
        let grasps = body["grasps"].as_array().expect("grasps");
        assert!(
            !grasps.is_empty(),
            "{kind:?}: no grasp: {}",
            body["rejected"]
        );
        for g in grasps {
            ex.assert_task_valid(&numbers(&g["pose"]), g["width"].as_f64().unwrap());
            let t = &g["task"];
            let angle = t["force_angle_deg"].as_f64().unwrap();
            let feasibility = t["feasibility"].as_f64().unwrap();
            assert!(angle < 30.0 && feasibility > 0.0, "{t}");
            assert!(t["torque_nm"].as_f64().is_some() && t["lever_arm_m"].as_f64().is_some());
        }
        let frame = &body["task_frame"];
        assert_eq!(frame["source"], "registration", "{frame}");
        assert_eq!(numbers(&frame["origin"]).len(), 3);
        assert_eq!(numbers(&body["object_pose"]).len(), 16);
        assert!(body["registration"]["fitness"].as_f64().unwrap() > 1.0 / 3.0);
        assert!(body["no_task_frame_reason"].is_null());
        let task_rejections: u64 = ["task_direction", "task_torque", "task_part"]
            .iter()
            .map(|r| body["rejected"][r].as_u64().unwrap())
            .sum();
        assert!(task_rejections > 0, "{}", body["rejected"]);

        let r = grpc_plan(&s, ex.grpc_request()).await.expect("gRPC plan");
        assert_eq!(r.grasps.len(), grasps.len(), "{kind:?}");
        for (pg, g) in r.grasps.iter().zip(grasps) {
            let rest_pose = numbers(&g["pose"]);
            assert!(
                row_major(&pg.pose)
                    .iter()
                    .zip(&rest_pose)
                    .all(|(a, b)| (a - b).abs() < 1e-9),
                "{kind:?}: the transports disagree"
            );
            let t = pg.task.as_ref().expect("a task assessment");
            assert!(
                (t.force_angle_deg - g["task"]["force_angle_deg"].as_f64().unwrap()).abs() < 1e-9
            );
        }
        let frame = r.task_frame.expect("a task frame");
        assert_eq!(frame.source, pb::TaskFrameSource::Registration as i32);
        assert!(r.object_pose.is_some());
        assert!(r.registration.is_some() && r.no_task_frame_reason.is_empty());
    }
}

#[tokio::test]
async fn without_a_planner_a_task_gets_the_geometric_planner_over_both_transports() {
    let s = server();
    let ex = example(FunctionalKind::DrawerPull);
    let (status, explicit) = rest_plan(&s, ex.rest_request().to_string()).await;
    assert_eq!(status, 200, "{explicit}");
    let mut request = ex.rest_request();
    request
        .as_object_mut()
        .expect("an object")
        .remove("planner");
    let mut named_auto = request.clone();
    named_auto["planner"] = json!("auto");
    for auto in [&request, &named_auto] {
        let (status, chosen) = rest_plan(&s, auto.to_string()).await;
        assert_eq!(status, 200, "{chosen}");
        assert_eq!(
            chosen["model"]["name"], "geometric-gpd",
            "{}",
            chosen["model"]
        );
        assert_eq!(chosen["model"]["fallback"], false);
        assert_eq!(chosen["grasps"], explicit["grasps"]);
    }
    // Asked for by name, the network plans the task (or the geometric planner answers as its
    // fallback, and says so).
    request["planner"] = json!("network");
    let (status, network) = rest_plan(&s, request.to_string()).await;
    assert_eq!(status, 200, "{network}");
    let model = &network["model"];
    assert!(
        model["name"] != "geometric-gpd" || model["fallback"] == true,
        "{model}"
    );

    let mut grpc = ex.grpc_request();
    grpc.planner = pb::Planner::Unspecified as i32;
    let r = grpc_plan(&s, grpc).await.expect("gRPC plan");
    assert_eq!(r.model.expect("model info").name, "geometric-gpd");
    assert_eq!(
        r.grasps.len(),
        explicit["grasps"].as_array().expect("grasps").len()
    );
}

#[tokio::test]
async fn the_plain_task_words_plan_as_their_kinds() {
    let s = server();
    for (word, kind) in [
        ("door", FunctionalKind::DoorHandle),
        ("drawer", FunctionalKind::DrawerPull),
        ("kettle", FunctionalKind::KettleHandle),
    ] {
        let ex = example(kind);
        let (status, canonical) = rest_plan(&s, ex.rest_request().to_string()).await;
        assert_eq!(status, 200, "{kind:?}: {canonical}");
        let mut request = ex.rest_request();
        request["task"]["kind"] = json!(word);
        let (status, aliased) = rest_plan(&s, request.to_string()).await;
        assert_eq!(status, 200, "{word}: {aliased}");
        assert_eq!(aliased["grasps"], canonical["grasps"], "{word}");
        assert_eq!(aliased["task_frame"], canonical["task_frame"], "{word}");
        // gRPC names kinds by enum value, which has the canonical kinds only.
    }
}

#[tokio::test]
async fn an_untrusted_registration_is_no_grasp_and_a_reason_not_an_error() {
    let s = server();
    // The door's lever registered in a scene with no door: a box on a table.
    let mut request = grasp_e2e::scene::rest_request(&grasp_e2e::scene::box_on_table(), 3);
    request["task"] = json!({"kind": "door_handle"});
    request["return_rejected"] = json!(true);
    let (status, body) = rest_plan(&s, request.to_string()).await;
    assert_eq!(status, 200, "{body}");
    assert!(body["grasps"].as_array().unwrap().is_empty());
    assert!(body["task_frame"].is_null(), "{}", body["task_frame"]);
    let reason = body["no_task_frame_reason"].as_str().expect("a reason");
    assert!(
        reason.contains("door_lever") && reason.contains("fitness"),
        "{reason}"
    );
    assert!(body["registration"]["fitness"].as_f64().is_some());
}

#[tokio::test]
async fn rejected_candidates_come_back_on_request() {
    let s = server();
    let ex = example(FunctionalKind::KettleHandle);
    let mut request = ex.rest_request();
    request["return_rejected"] = json!(true);
    let (status, body) = rest_plan(&s, request.to_string()).await;
    assert_eq!(status, 200, "{body}");
    let rejected = body["rejected_grasps"].as_array().expect("rejected_grasps");
    assert!(!rejected.is_empty());
    for r in rejected {
        let reason = r["reason"].as_str().unwrap();
        let same = rejected.iter().filter(|q| q["reason"] == reason).count();
        assert!(same <= 16, "{reason}: {same}");
        assert!(body["rejected"][reason].as_u64().unwrap() as usize >= same);
        assert_eq!(numbers(&r["pose"]).len(), 16);
    }
    // Not asked: not returned.
    let (_, plain) = rest_plan(&s, ex.rest_request().to_string()).await;
    assert!(plain.get("rejected_grasps").is_none());
}

/// Both transports refuse `task` with 400 / INVALID_ARGUMENT and a message holding `words`.
async fn assert_refused(rest_task: Value, grpc_task: pb::Task, words: &[&str]) {
    let s = server();
    let ex = example(FunctionalKind::DrawerPull);
    let mut request = ex.rest_request();
    request["task"] = rest_task;
    let (status, body) = rest_plan(&s, request.to_string()).await;
    let (_, message) = rest_error(status, &body, 400);
    for w in words {
        assert!(message.contains(w), "REST: `{w}` not in `{message}`");
    }
    let mut grpc = ex.grpc_request();
    grpc.task = Some(grpc_task);
    let status = grpc_plan(&s, grpc).await.expect_err("refused");
    assert_eq!(status.code(), Code::InvalidArgument, "{status:?}");
    for w in words {
        assert!(
            status.message().contains(w),
            "gRPC: `{w}` not in `{}`",
            status.message()
        );
    }
}

#[tokio::test]
async fn an_unknown_task_is_refused_with_the_choices() {
    let s = server();
    let mut request = example(FunctionalKind::DrawerPull).rest_request();
    request["task"] = json!({"kind": "open_sesame"});
    let (status, body) = rest_plan(&s, request.to_string()).await;
    let (_, message) = rest_error(status, &body, 400);
    for w in ["open_sesame", "door_handle", "custom"] {
        assert!(message.contains(w), "`{w}` not in `{message}`");
    }
}

#[tokio::test]
async fn a_custom_task_with_a_zero_length_axis_is_refused() {
    let frame = |axis: [f64; 3]| pb::TaskFrame {
        origin: Some(pb_point([0.0, 0.0, 0.6])),
        rotation_axis: Some(pb_vector(axis)),
        force_direction: Some(pb_vector([0.0, -1.0, 0.0])),
    };
    assert_refused(
        json!({"kind": "custom", "force_axis": "closing", "frame": {
            "origin": [0.0, 0.0, 0.6], "force_direction": [0.0, -1.0, 0.0],
            "rotation_axis": [0.0, 0.0, 0.0]}}),
        pb::Task {
            kind: pb::TaskKind::Custom as i32,
            force_axis: pb::ForceAxis::Closing as i32,
            frame: Some(frame([0.0, 0.0, 0.0])),
            ..Default::default()
        },
        &["task.frame.rotation_axis", "nonzero"],
    )
    .await;
    // A zero force direction too.
    assert_refused(
        json!({"kind": "custom", "force_axis": "retract", "frame": {
            "origin": [0.0, 0.0, 0.6], "force_direction": [0.0, 0.0, 0.0]}}),
        pb::Task {
            kind: pb::TaskKind::Custom as i32,
            force_axis: pb::ForceAxis::Retract as i32,
            frame: Some(pb::TaskFrame {
                force_direction: Some(pb_vector([0.0; 3])),
                ..frame([0.0, 0.0, 1.0])
            }),
            ..Default::default()
        },
        &["task.frame.force_direction", "nonzero"],
    )
    .await;
}

#[tokio::test]
async fn theta_max_out_of_range_is_refused() {
    for deg in [0.0, 91.0, -10.0] {
        assert_refused(
            json!({"kind": "drawer_pull", "theta_max_deg": deg}),
            pb::Task {
                kind: pb::TaskKind::DrawerPull as i32,
                theta_max_deg: Some(deg),
                ..Default::default()
            },
            &["theta_max_deg", "(0, 90]"],
        )
        .await;
    }
}

#[tokio::test]
async fn a_custom_task_with_an_explicit_frame_uses_it() {
    let s = server();
    let ex = example(FunctionalKind::KettleHandle);
    let f = ex.truth.task_frame;
    let mut request = ex.rest_request();
    request["task"] = json!({"kind": "custom", "force_axis": "pads", "frame": {
        "origin": f.origin.coords.as_slice(),
        "force_direction": f.force_direction.as_slice()}});
    let (status, body) = rest_plan(&s, request.to_string()).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(body["task_frame"]["source"], "request");
    assert!(body["registration"].is_null() && body["object_pose"].is_null());
    assert!(body["task_frame"]["rotation_axis"].is_null());
    assert!(
        !body["grasps"].as_array().unwrap().is_empty(),
        "{}",
        body["rejected"]
    );
}
