//! In-process router tests (axum `oneshot`): status codes and the uniform error body.

use std::sync::Arc;

use axum::body::{Body, to_bytes};
use axum::http::{Request, StatusCode, header};
use grasp_core::pipeline::Pipeline;
use serde_json::Value;
use tower::ServiceExt;

use super::*;
use crate::config::Config;

fn app(max_body_bytes: usize, ready: bool) -> Router {
    let mut config = Config::local();
    config.max_body_bytes = max_body_bytes;
    app_with(config, ready)
}

fn app_with(config: Config, ready: bool) -> Router {
    let service = GraspService::new(Pipeline::default(), &config, Arc::default());
    service.set_ready(ready);
    router(AppState {
        service,
        max_body_bytes: config.max_body_bytes,
        client_timeout: config.client_timeout,
        token: config.bearer_token(),
        metrics: config.metrics,
    })
}

async fn call(app: Router, req: Request<Body>) -> (StatusCode, Vec<u8>) {
    let response = app.oneshot(req).await.unwrap();
    let status = response.status();
    (
        status,
        to_bytes(response.into_body(), usize::MAX)
            .await
            .unwrap()
            .to_vec(),
    )
}

fn post_plan(body: impl Into<Body>) -> Request<Body> {
    Request::post("/plan")
        .header(header::CONTENT_TYPE, "application/json")
        .body(body.into())
        .unwrap()
}

fn error_of(body: &[u8]) -> (String, String) {
    let v: Value = serde_json::from_slice(body).unwrap();
    let e = &v["error"];
    (
        e["code"].as_str().unwrap().to_owned(),
        e["message"].as_str().unwrap().to_owned(),
    )
}

#[tokio::test]
async fn malformed_json_gets_the_error_body() {
    let (status, body) = call(app(1 << 20, true), post_plan("{\"cloud\": ")).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(error_of(&body).0, "malformed_json");
}

#[tokio::test]
async fn wrong_field_type_names_the_path() {
    let (status, body) = call(
        app(1 << 20, true),
        post_plan(r#"{"cloud": {"points": [[1, 2]]}}"#),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    let (code, message) = error_of(&body);
    assert_eq!(code, "invalid_request");
    assert!(message.contains("cloud.points[0]"), "{message}");
    let body: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(body["error"]["field"], "cloud.points[0]");
}

#[tokio::test]
async fn oversized_body_is_413_with_the_limit() {
    let (status, body) = call(app(1000, true), post_plan(vec![b' '; 5000])).await;
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE);
    let (code, message) = error_of(&body);
    assert_eq!(code, "payload_too_large");
    assert!(message.contains("1000"), "{message}");
}

#[tokio::test]
async fn valid_request_reaches_the_pipeline() {
    // One point: a valid cloud with nothing to grasp, which is a 200 with no grasps and the
    // preprocessing counts, not an error.
    let (status, body) = call(
        app(1 << 20, true),
        post_plan(r#"{"cloud": {"points": [[0, 0, 1]]}, "planner": "geometric"}"#),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{}", String::from_utf8_lossy(&body));
    let body: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(body["grasps"].as_array().map(Vec::len), Some(0), "{body}");
    assert_eq!(body["cloud"]["input_points"], 1, "{body}");
    assert_eq!(body["model"]["name"], "geometric-gpd", "{body}");
}

#[tokio::test]
async fn readiness_follows_the_service() {
    let get = |path: &str| Request::get(path).body(Body::empty()).unwrap();
    assert_eq!(
        call(app(1 << 20, false), get("/readyz")).await.0,
        StatusCode::SERVICE_UNAVAILABLE
    );
    assert_eq!(
        call(app(1 << 20, true), get("/readyz")).await.0,
        StatusCode::OK
    );
    assert_eq!(
        call(app(1 << 20, false), get("/healthz")).await.0,
        StatusCode::OK
    );
    let (status, body) = call(app(1 << 20, true), get("/nope")).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert_eq!(error_of(&body).0, "no_route");
}

#[tokio::test]
async fn metrics_count_requests_by_route_and_status() {
    let app = app(1 << 20, true);
    call(app.clone(), post_plan("{")).await;
    let (status, body) = call(app, Request::get("/metrics").body(Body::empty()).unwrap()).await;
    assert_eq!(status, StatusCode::OK);
    let text = String::from_utf8(body).unwrap();
    assert!(
        text.contains(r#"graspd_requests_total{transport="http",route="/plan",status="400"} 1"#),
        "{text}"
    );
}

#[tokio::test]
async fn refused_work_is_counted_by_error_code_and_unknown_paths_are_not() {
    let get = |path: &str| Request::get(path).body(Body::empty()).unwrap();
    let app = with_token();
    call(app.clone(), post_plan("{")).await;
    call(app.clone(), get("/nope")).await;
    let request = Request::post("/plan")
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::AUTHORIZATION, format!("Bearer {TOKEN}"))
        .body(Body::from("{"))
        .unwrap();
    call(app.clone(), request).await;
    let (_, body) = call(app, get("/metrics")).await;
    let text = String::from_utf8(body).unwrap();
    assert!(
        text.contains(r#"graspd_rejections_total{reason="unauthenticated"} 1"#),
        "{text}"
    );
    assert!(
        text.contains(r#"graspd_rejections_total{reason="malformed_json"} 1"#),
        "{text}"
    );
    assert!(!text.contains("no_route"), "{text}");
}

const TOKEN: &str = "0123456789abcdef0123";

fn with_token() -> Router {
    let mut config = Config::local();
    config.auth_token = Some(crate::transport::auth::BearerToken::new(TOKEN).unwrap());
    app_with(config, true)
}

#[tokio::test]
async fn with_a_token_the_working_routes_answer_401_before_reading_the_body() {
    for path in ["/plan", "/evaluate", "/register"] {
        // Malformed JSON: a 401 rather than a 400 shows the body was never parsed.
        let request = Request::post(path)
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from("{"))
            .unwrap();
        let response = with_token().oneshot(request).await.unwrap();
        assert_eq!(response.status(), StatusCode::UNAUTHORIZED, "{path}");
        assert_eq!(
            response.headers()[header::WWW_AUTHENTICATE],
            r#"Bearer realm="graspd""#
        );
        let body = to_bytes(response.into_body(), usize::MAX).await.unwrap();
        assert_eq!(error_of(&body).0, "unauthenticated");
    }
    let request = Request::post("/plan")
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::AUTHORIZATION, format!("Bearer {TOKEN}"))
        .body(Body::from("{"))
        .unwrap();
    let (status, body) = call(with_token(), request).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "admitted, then parsed");
    assert_eq!(error_of(&body).0, "malformed_json");
}

#[tokio::test]
async fn with_a_token_health_readiness_metrics_and_the_contract_stay_open() {
    for path in [
        "/healthz",
        "/readyz",
        "/metrics",
        "/openapi.yaml",
        "/viewer",
    ] {
        let (status, _) = call(
            with_token(),
            Request::get(path).body(Body::empty()).unwrap(),
        )
        .await;
        assert_eq!(status, StatusCode::OK, "{path}");
    }
}

#[tokio::test]
async fn metrics_can_be_turned_off() {
    let mut config = Config::local();
    config.metrics = false;
    let (status, body) = call(
        app_with(config, true),
        Request::get("/metrics").body(Body::empty()).unwrap(),
    )
    .await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert_eq!(error_of(&body).0, "no_route");
}

#[test]
fn every_route_is_in_the_contract() {
    let doc = openapi::generate();
    for route in ROUTES {
        assert!(
            doc.contains(&format!("  {route}:\n")),
            "{route} missing from openapi.yaml"
        );
    }
}
