//! `grasp-cli register` against the server under test (in-process on loopback unless
//! GRASPD_HTTP_URL / GRASPD_GRPC_URL name one): the shipped drawer scene registers its library
//! model near the scene's true pose over both transports, the two answers agree, a request file
//! goes through as it is, and a refusal exits non-zero with the server's reason.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn example(name: &str) -> String {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples"))
        .join(name)
        .display()
        .to_string()
}

async fn grasp_cli(args: Vec<String>) -> Output {
    tokio::task::spawn_blocking(move || {
        Command::new(grasp_e2e::grasp_cli())
            .arg("register")
            .args(&args)
            .output()
            .expect("grasp-cli runs")
    })
    .await
    .unwrap()
}

/// Runs `grasp-cli register --json ...` and parses the response.
async fn register_json(mut args: Vec<String>) -> Value {
    args.push("--json".into());
    let output = grasp_cli(args).await;
    assert!(
        output.status.success(),
        "grasp-cli failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("the response is JSON")
}

fn drawer_args(server: &str, grpc: bool) -> Vec<String> {
    let mut args: Vec<String> = vec![
        "--cloud".into(),
        example("functional/drawer_pull.ply"),
        "--model-id".into(),
        "drawer_pull".into(),
        "--seed".into(),
        "3".into(),
        "--server".into(),
        server.into(),
    ];
    if grpc {
        args.push("--grpc".into());
    }
    args
}

fn numbers(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).expect("an array of numbers")
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_drawer_example_registers_alike_over_both_transports() {
    let urls = grasp_e2e::server();
    let truth: Value = serde_json::from_slice(
        &std::fs::read(example("functional/drawer_pull.task.json")).unwrap(),
    )
    .unwrap();
    let rest = register_json(drawer_args(&urls.http, false)).await;
    assert_eq!(rest["model_id"], "drawer_pull", "{rest:#}");
    // Measured 0.78 on this render: fitness counts the camera-facing model points, some of
    // which the cabinet hides.
    assert!(rest["fitness"].as_f64().unwrap() > 0.6, "{rest:#}");
    let pose = numbers(&rest["pose"]);
    let true_pose = numbers(&truth["object_pose"]);
    let translation = |p: &[f64]| [p[3], p[7], p[11]];
    // Measured 2.4 cm from the true origin.
    assert!(
        distance(&translation(&pose), &translation(&true_pose)) < 0.04,
        "{pose:?} vs {true_pose:?}"
    );
    let frame = &rest["task_frame"];
    let force = numbers(&frame["force_direction"]);
    let true_force = numbers(&truth["task_frame"]["force_direction"]);
    let cos: f64 = force.iter().zip(&true_force).map(|(a, b)| a * b).sum();
    assert!(
        cos > 10f64.to_radians().cos(),
        "{force:?} vs {true_force:?}"
    );

    // The same PLY bytes and seed over gRPC: the same registration.
    let grpc = register_json(drawer_args(&urls.grpc, true)).await;
    assert_eq!(grpc["model_id"], rest["model_id"]);
    assert!((grpc["fitness"].as_f64().unwrap() - rest["fitness"].as_f64().unwrap()).abs() < 1e-9);
    assert!(
        distance(&numbers(&grpc["pose"]), &pose) < 1e-9,
        "{grpc:#} vs {rest:#}"
    );

    // The human-readable report over gRPC: the fit, the matrix's rows and the task frame.
    let output = grasp_cli(drawer_args(&urls.grpc, true)).await;
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.starts_with("model drawer_pull: fitness "), "{text}");
    assert!(text.contains("pose (model -> scene, m):"), "{text}");
    assert!(
        text.contains("   +0.0000   +0.0000   +0.0000   +1.0000"),
        "{text}"
    );
    assert!(text.contains("task frame: origin ("), "{text}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_request_file_is_sent_as_is_and_a_refusal_names_its_reason() {
    let urls = grasp_e2e::server();
    let dir = std::env::temp_dir().join(format!("grasp-cli-register-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let request = dir.join("register.json");
    std::fs::write(
        &request,
        r#"{"model_id": "drawer_pull", "icp_max_iterations": 5, "seed": 3}"#,
    )
    .unwrap();
    // `--request FILE --cloud the drawer`, to `server`.
    let args = |server: &String, grpc: bool| {
        let mut args = vec![
            "--request".to_owned(),
            request.display().to_string(),
            "--cloud".into(),
            example("functional/drawer_pull.ply"),
            "--server".into(),
            server.clone(),
        ];
        if grpc {
            args.push("--grpc".into());
        }
        args
    };
    for (server, grpc) in [(&urls.http, false), (&urls.grpc, true)] {
        let response = register_json(args(server, grpc)).await;
        // The file's limit holds: three ICP passes (coarse, narrow, dense) of at most 5 steps
        // each, where the defaults take 42.
        assert!(
            response["iterations"].as_u64().unwrap() <= 15,
            "{response:#}"
        );
    }

    std::fs::write(
        &request,
        r#"{"model_id": "no_such_model", "icp_max_iterations": 5}"#,
    )
    .unwrap();
    for (server, grpc, status) in [(&urls.http, false, "404"), (&urls.grpc, true, "NotFound")] {
        let output = grasp_cli(args(server, grpc)).await;
        assert!(!output.status.success(), "an unknown model was registered");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            stderr.contains(status) && stderr.contains("no_such_model"),
            "{stderr}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
