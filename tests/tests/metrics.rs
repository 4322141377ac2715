//! `/metrics` over real sockets: what a plan over each transport leaves there, and the metrics
//! address of its own (`--metrics-addr`), which takes `/metrics` off the REST port.

use std::net::SocketAddr;

use grasp_e2e::{assert_valid_plan_works, http_get, rest_plan, server, start_in_process};

const OPENMETRICS: &str = "application/openmetrics-text; version=1.0.0; charset=utf-8";

/// The value of the first sample whose line starts with `prefix`.
fn value(text: &str, prefix: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.starts_with(prefix))?;
    line.rsplit(' ').next()?.parse().ok()
}

#[tokio::test]
async fn plans_over_both_transports_show_their_stages_next_to_build_model_and_process() {
    let s = server();
    // One /plan over REST and one over gRPC, both answered with grasps.
    assert_valid_plan_works(&s).await;
    let (status, _) = rest_plan(&s, "{").await;
    assert_eq!(status, 400);
    let (status, ctype, text) = http_get(&s.metrics_url()).await;
    assert_eq!(status, 200);
    assert_eq!(ctype, OPENMETRICS);
    assert!(text.ends_with("# EOF\n"), "{text}");
    for transport in [
        r#"graspd_requests_total{transport="http",route="/plan",status="200"}"#,
        r#"graspd_requests_total{transport="grpc",route="/grasp.v1.GraspPlanner/Plan",status="Ok"}"#,
    ] {
        assert!(
            value(&text, transport).unwrap_or(0.0) >= 1.0,
            "{transport}:\n{text}"
        );
    }
    // Each finished plan observes each of its stages once; every plan decodes its cloud.
    let decode = value(
        &text,
        r#"graspd_stage_duration_seconds_count{route="plan",stage="decode"}"#,
    );
    assert!(decode.unwrap_or(0.0) >= 2.0, "{text}");
    assert!(
        text.contains(
            r#"graspd_stage_duration_seconds_bucket{le="0.0005",route="plan",stage="decode"}"#
        ),
        "{text}"
    );
    let build = format!(
        r#"graspd_build_info{{version="{}",rustc="1."#,
        env!("CARGO_PKG_VERSION")
    );
    assert!(
        text.lines()
            .any(|l| l.starts_with(&build) && l.ends_with("\"} 1")),
        "{build}... not in:\n{text}"
    );
    assert!(
        text.lines()
            .any(|l| l.starts_with("graspd_model_info{name=") && l.ends_with(" 1")),
        "{text}"
    );
    assert!(
        value(&text, r#"graspd_rejections_total{reason="malformed_json"}"#).unwrap_or(0.0) >= 1.0,
        "{text}"
    );
    if cfg!(target_os = "linux") {
        let rss = value(&text, "process_resident_memory_bytes ").expect("RSS");
        assert!(rss > 1e6, "{rss}");
        assert!(
            value(&text, "process_cpu_seconds_total ").is_some(),
            "{text}"
        );
        assert!(
            value(&text, "process_open_fds ").unwrap_or(0.0) >= 3.0,
            "{text}"
        );
    }
}

#[tokio::test]
async fn a_metrics_address_serves_metrics_there_and_not_on_the_rest_port() {
    let mut config = grasp_server::Config::local();
    config.metrics_addr = Some(SocketAddr::from(([127, 0, 0, 1], 0)));
    let s = start_in_process(config);
    let metrics = s.metrics.clone().expect("a metrics address");
    assert_valid_plan_works(&s).await;

    let (status, ctype, text) = http_get(&format!("{metrics}/metrics")).await;
    assert_eq!((status, ctype.as_str()), (200, OPENMETRICS), "{text}");
    assert!(
        text.contains("graspd_stage_duration_seconds_bucket{"),
        "{text}"
    );
    assert!(
        text.contains(r#"graspd_open_connections{port="metrics"}"#),
        "{text}"
    );

    let (status, _, body) = http_get(&format!("{}/metrics", s.http)).await;
    assert_eq!(status, 404, "{body}");
    let body: serde_json::Value = serde_json::from_str(&body).expect("the JSON error body");
    assert_eq!(body["error"]["code"], "no_route");
    // The metrics address serves nothing else.
    let (status, _, _) = http_get(&format!("{metrics}/healthz")).await;
    assert_eq!(status, 404);
}
