//! Operational endpoints: liveness, readiness, metrics, gRPC health and reflection, the contract.

use grasp_e2e::{http_get, rest_plan, server};
use tokio_stream::StreamExt;
use tonic_health::pb::HealthCheckRequest;
use tonic_health::pb::health_check_response::ServingStatus;
use tonic_health::pb::health_client::HealthClient;
use tonic_reflection::pb::v1::ServerReflectionRequest;
use tonic_reflection::pb::v1::server_reflection_client::ServerReflectionClient;
use tonic_reflection::pb::v1::server_reflection_request::MessageRequest;
use tonic_reflection::pb::v1::server_reflection_response::MessageResponse;

async fn get(path: &str) -> (u16, String, String) {
    http_get(&format!("{}{path}", server().http)).await
}

#[tokio::test]
async fn healthz_and_readyz() {
    let (status, _, body) = get("/healthz").await;
    assert_eq!((status, body.as_str()), (200, r#"{"status":"ok"}"#));
    let (status, _, body) = get("/readyz").await;
    assert_eq!((status, body.as_str()), (200, r#"{"status":"ready"}"#));
}

#[tokio::test]
async fn metrics_count_plans_by_route_and_status() {
    let s = server();
    let (status, _) = rest_plan(&s, "{").await;
    assert_eq!(status, 400);
    let response = reqwest::get(s.metrics_url()).await.expect("GET /metrics");
    assert_eq!(response.status(), 200);
    let ctype = response.headers()["content-type"]
        .to_str()
        .unwrap()
        .to_owned();
    assert!(ctype.starts_with("application/openmetrics-text"), "{ctype}");
    let text = response.text().await.expect("body");
    let line = text
        .lines()
        .find(|l| {
            l.starts_with(r#"graspd_requests_total{transport="http",route="/plan",status="400"}"#)
        })
        .unwrap_or_else(|| panic!("no /plan 400 counter in:\n{text}"));
    let count: u64 = line.rsplit(' ').next().unwrap().parse().unwrap();
    assert!(count >= 1, "{line}");
    assert!(
        text.contains("graspd_request_duration_seconds_bucket{"),
        "{text}"
    );
    assert!(text.contains("graspd_plans_in_flight "), "{text}");
}

#[tokio::test]
async fn grpc_health_is_serving() {
    let s = server();
    let mut client = HealthClient::new(grasp_e2e::channel(&s).await);
    for service in ["", grasp_api::SERVICE_NAME] {
        let r = client
            .check(HealthCheckRequest {
                service: service.into(),
            })
            .await
            .expect("health check")
            .into_inner();
        assert_eq!(r.status(), ServingStatus::Serving, "service `{service}`");
    }
}

#[tokio::test]
async fn reflection_lists_the_planner() {
    let s = server();
    let mut client = ServerReflectionClient::new(grasp_e2e::channel(&s).await);
    let request = ServerReflectionRequest {
        host: String::new(),
        message_request: Some(MessageRequest::ListServices(String::new())),
    };
    let mut stream = client
        .server_reflection_info(tokio_stream::iter([request]))
        .await
        .expect("reflection")
        .into_inner();
    let response = stream.next().await.expect("one response").expect("ok");
    let Some(MessageResponse::ListServicesResponse(list)) = response.message_response else {
        panic!("unexpected reflection answer: {response:?}");
    };
    let names: Vec<_> = list.service.iter().map(|s| s.name.as_str()).collect();
    assert!(names.contains(&"grasp.v1.GraspPlanner"), "{names:?}");
    assert!(names.contains(&"grpc.health.v1.Health"), "{names:?}");
}

#[tokio::test]
async fn openapi_yaml_is_the_committed_contract_and_lists_every_route() {
    let (status, ctype, body) = get("/openapi.yaml").await;
    assert_eq!(status, 200);
    assert_eq!(ctype, "application/yaml");
    assert!(
        body == include_str!("../../openapi.yaml"),
        "served contract differs from the file"
    );
    for route in grasp_server::rest::ROUTES {
        assert!(
            body.contains(&format!("\n  {route}:\n")),
            "{route} not in the contract"
        );
    }
}

#[tokio::test]
async fn unknown_route_gets_the_error_body() {
    let (status, _, body) = get("/nope").await;
    assert_eq!(status, 404);
    let v: serde_json::Value = serde_json::from_str(&body).expect("JSON");
    assert_eq!(v["error"]["code"], "no_route");
}
