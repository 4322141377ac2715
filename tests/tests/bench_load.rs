//! `grasp-cli bench load` against the server under test (in-process on loopback unless
//! GRASPD_HTTP_URL / GRASPD_GRPC_URL name one): a few requests
//! over each transport, read back from the `--json` report.

use std::path::PathBuf;
use std::process::Command;

use serde_json::{Value, json};

fn example(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples")).join(name)
}

/// Runs `grasp-cli bench load --json ...` and parses its report.
async fn load(args: Vec<String>) -> Value {
    tokio::task::spawn_blocking(move || {
        let output = Command::new(grasp_e2e::grasp_cli())
            .args(["bench", "load", "--json"])
            .args(&args)
            .output()
            .expect("grasp-cli runs");
        assert!(
            output.status.success(),
            "grasp-cli failed: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        serde_json::from_slice(&output.stdout).expect("the report is JSON")
    })
    .await
    .unwrap()
}

fn options_file(dir: &std::path::Path, body: &Value) -> String {
    let path = dir.join("request.json");
    std::fs::write(&path, body.to_string()).unwrap();
    path.display().to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn both_transports_report_every_request_and_its_latency() {
    let urls = grasp_e2e::server();
    let dir = std::env::temp_dir().join(format!("grasp-cli-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let request = options_file(&dir, &json!({"planner": "geometric", "max_grasps": 5}));
    let cloud = example("scene.ply").display().to_string();
    for (transport, server) in [("rest", &urls.http), ("grpc", &urls.grpc)] {
        let out = dir.join(format!("{transport}.json"));
        let mut args = vec![
            "--request".into(),
            request.clone(),
            "--cloud".into(),
            cloud.clone(),
            "--requests".into(),
            "4".into(),
            "--concurrency".into(),
            "2".into(),
            "--server".into(),
            server.clone(),
            "--out".into(),
            out.display().to_string(),
        ];
        if transport == "grpc" {
            args.push("--grpc".into());
        }
        let report = load(args).await;
        let ok_status = if transport == "grpc" { "OK" } else { "200" };
        assert_eq!(report["run"]["transport"], transport, "{report:#}");
        assert_eq!(report["requests"], 4, "{report:#}");
        assert_eq!(report["ok"], 4, "{report:#}");
        assert_eq!(report["statuses"], json!({ ok_status: 4 }), "{report:#}");
        let latency = &report["latency_ms"];
        let (p50, p99, max) = (
            latency["p50"].as_f64().unwrap(),
            latency["p99"].as_f64().unwrap(),
            latency["max"].as_f64().unwrap(),
        );
        assert!(0.0 < p50 && p50 <= p99 && p99 <= max, "{latency}");
        assert!(report["ok_per_s"].as_f64().unwrap() > 0.0, "{report:#}");
        let written: Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
        assert_eq!(written["ok"], 4, "--out holds the same report");
    }

    // A run for a duration ends once the requests in flight at its end are answered.
    let report = load(vec![
        "--request".into(),
        request.clone(),
        "--cloud".into(),
        cloud.clone(),
        "--duration".into(),
        "1".into(),
        "--server".into(),
        urls.http.clone(),
    ])
    .await;
    assert!(report["elapsed_s"].as_f64().unwrap() >= 1.0, "{report:#}");
    assert!(report["ok"].as_u64().unwrap() >= 1, "{report:#}");
    assert_eq!(report["failed"], 0, "{report:#}");

    // Refusals are counted by status, and the run still reports.
    let bad = options_file(&dir, &json!({"max_grasps": 0}));
    let report = load(vec![
        "--request".into(),
        bad,
        "--cloud".into(),
        cloud.clone(),
        "--requests".into(),
        "2".into(),
        "--server".into(),
        urls.http.clone(),
    ])
    .await;
    assert_eq!(report["failed"], 2, "{report:#}");
    assert_eq!(report["statuses"], json!({"400": 2}), "{report:#}");
    assert_eq!(report["latency_ms"], Value::Null);
    assert_eq!(report["error_samples"].as_array().unwrap().len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_open_loop_starts_requests_on_its_schedule() {
    let urls = grasp_e2e::server();
    let dir = std::env::temp_dir().join(format!("grasp-cli-rate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let request = options_file(&dir, &json!({"planner": "geometric", "max_grasps": 1}));
    let report = load(vec![
        "--request".into(),
        request,
        "--cloud".into(),
        example("scene.ply").display().to_string(),
        "--rate".into(),
        "4".into(),
        "--requests".into(),
        "4".into(),
        // One in flight: the server is shared with the other tests, whose plans must not wait
        // behind these in its queue.
        "--concurrency".into(),
        "1".into(),
        "--server".into(),
        urls.http.clone(),
    ])
    .await;
    assert_eq!(report["run"]["rate_per_s"], 4.0, "{report:#}");
    assert_eq!(
        (report["requests"].as_u64(), report["ok"].as_u64()),
        (Some(4), Some(4))
    );
    // The fourth request is not sent before its slot, 3/4 s after the first.
    assert!(report["elapsed_s"].as_f64().unwrap() >= 0.75, "{report:#}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A server with one slot and no queue refuses most of a burst; the report counts the refusals
/// apart from other failures, with the retry hint each carried.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn refusals_are_reported_with_their_retry_hints_over_both_transports() {
    let mut config = grasp_server::Config::local();
    config.max_concurrent_plans = 1;
    config.max_queued_plans = Some(0);
    let server = grasp_e2e::start_in_process(config);
    let dir = std::env::temp_dir().join(format!("grasp-cli-refused-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let request = options_file(&dir, &json!({"planner": "geometric", "max_grasps": 5}));
    for (transport, url) in [("rest", &server.http), ("grpc", &server.grpc)] {
        let mut args = vec![
            "--request".into(),
            request.clone(),
            "--cloud".into(),
            example("scene.ply").display().to_string(),
            "--requests".into(),
            "24".into(),
            "--concurrency".into(),
            "8".into(),
            "--server".into(),
            url.clone(),
        ];
        if transport == "grpc" {
            args.push("--grpc".into());
        }
        let report = load(args).await;
        let refused = &report["refused"];
        let count = refused["count"].as_u64().unwrap_or(0);
        assert!(count >= 1, "eight at once against one slot: {report:#}");
        assert_eq!(
            refused["with_retry_after"].as_u64(),
            Some(count),
            "{report:#}"
        );
        assert_eq!(report["failed"].as_u64(), Some(count), "{report:#}");
        assert!(refused["latency_ms"]["max"].as_f64().unwrap() > 0.0);
    }
    std::fs::remove_dir_all(&dir).ok();
}
