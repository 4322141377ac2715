//! The REST (axum) transport: routes, the per-request middleware (request id, tracing span,
//! metrics), the body limit.

mod extract;
mod handlers;
mod handlers_register;
pub mod openapi;
pub mod viewer;

use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::Router;
use axum::extract::{MatchedPath, Request, State};
use axum::http::HeaderValue;
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use tracing::Instrument;

use crate::error::ErrorCode;
use crate::metrics::Metrics;
use crate::request_id::{REQUEST_ID_HEADER, request_id};
use crate::service::GraspService;
use crate::telemetry;
use crate::transport::auth::{self, BearerToken};

/// Everything a handler needs.
#[derive(Debug, Clone)]
pub struct AppState {
    pub service: GraspService,
    pub max_body_bytes: usize,
    /// Head start of a request body before its minimum rate applies (`transport::http`).
    pub client_timeout: Duration,
    /// Required on the routes that do work, when set.
    pub token: Option<BearerToken>,
    /// Whether `/metrics` is served here (else it is a 404 like any unknown path): not when
    /// metrics are off or have an address of their own.
    pub metrics: bool,
}

/// The routes the server serves (the openapi test checks each is in the contract).
pub const ROUTES: [&str; 7] = [
    "/plan",
    "/evaluate",
    "/register",
    "/healthz",
    "/readyz",
    "/metrics",
    "/openapi.yaml",
];

/// Probes and scrapes: every few seconds from each kubelet and scraper, they would bury the
/// traces of work, so their spans are logged but not exported.
const UNTRACED_ROUTES: [&str; 3] = ["/healthz", "/readyz", "/metrics"];

/// The routes that do work: their refusals are counted by error code (`graspd_rejections_total`),
/// those of probes, the contract and unknown paths are not.
const WORK_ROUTES: [&str; 3] = ["/plan", "/evaluate", "/register"];

pub fn router(state: AppState) -> Router {
    let work = Router::new()
        .route("/plan", post(handlers::plan))
        .route("/evaluate", post(handlers::evaluate))
        .route("/register", post(handlers_register::register))
        .route_layer(middleware::from_fn_with_state(state.clone(), require_token));
    let mut open = Router::new()
        .route("/healthz", get(handlers::healthz))
        .route("/readyz", get(handlers::readyz))
        .route("/openapi.yaml", get(handlers::openapi));
    if state.metrics {
        open = open.route("/metrics", get(handlers::metrics));
    }
    work.merge(open)
        .merge(viewer::routes())
        .fallback(handlers::not_found)
        .layer(middleware::from_fn_with_state(state.clone(), observe))
        .with_state(state)
}

/// The router of the metrics address (`--metrics-addr`): `/metrics` and nothing else.
pub fn metrics_router(metrics: Arc<Metrics>) -> Router {
    Router::new()
        .route(
            "/metrics",
            get(|State(metrics): State<Arc<Metrics>>| async move {
                handlers::render_metrics(&metrics)
            }),
        )
        .fallback(handlers::not_found)
        .with_state(metrics)
}

/// Refuses a call to a working route without the configured token (401), before its body is
/// parsed. The body is still read and discarded, bounded as an oversized one is
/// (`extract::drain`): answering while the client is still sending would reset the connection
/// under it, and the client would see a broken pipe instead of the 401.
async fn require_token(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let authorization = req
        .headers()
        .get(axum::http::header::AUTHORIZATION)
        .map(HeaderValue::as_bytes);
    match auth::check(state.token.as_ref(), authorization) {
        Ok(()) => next.run(req).await,
        Err(e) => {
            extract::drain(req.into_body(), state.max_body_bytes).await;
            e.into_response()
        }
    }
}

/// One span per request with its id, one log line and one metrics sample when it ends.
async fn observe(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map_or("unmatched", |p| p.as_str())
        .to_owned();
    let id = request_id(
        req.headers()
            .get(REQUEST_ID_HEADER)
            .and_then(|v| v.to_str().ok()),
    );
    let span = if UNTRACED_ROUTES.contains(&route.as_str()) {
        tracing::info_span!(target: telemetry::UNTRACED, "http", request_id = %id,
            method = %req.method(), route = %route)
    } else {
        tracing::info_span!("http", request_id = %id, method = %req.method(), route = %route,
            otel.kind = "server")
    };
    telemetry::serve_span(&span, format!("{} {route}", req.method()), req.headers());
    let start = Instant::now();
    let mut response = next.run(req).instrument(span.clone()).await;
    let seconds = start.elapsed().as_secs_f64();
    let status = response.status();
    let error_code = response
        .extensions()
        .get::<ErrorCode>()
        .filter(|_| WORK_ROUTES.contains(&route.as_str()))
        .map(|c| c.0);
    state
        .service
        .metrics()
        .observe("http", &route, status.as_str(), error_code, seconds);
    telemetry::http_status(&span, status.as_u16());
    span.in_scope(|| {
        tracing::info!(status = status.as_u16(), ms = seconds * 1e3, "request");
    });
    if let Ok(value) = HeaderValue::from_str(&id) {
        response.headers_mut().insert(REQUEST_ID_HEADER, value);
    }
    response
}

#[cfg(test)]
mod tests;
