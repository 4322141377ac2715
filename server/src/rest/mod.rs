//! The REST (axum) transport: routes, the per-request middleware (request id, tracing span,
//! metrics), the body limit.

mod extract;
mod handlers;
mod handlers_register;
pub mod openapi;
pub mod viewer;

use std::time::Instant;

use axum::Router;
use axum::extract::{MatchedPath, Request, State};
use axum::http::HeaderValue;
use axum::middleware::{self, Next};
use axum::response::Response;
use axum::routing::{get, post};
use tracing::Instrument;

use crate::request_id::{REQUEST_ID_HEADER, request_id};
use crate::service::GraspService;

/// Everything a handler needs.
#[derive(Debug, Clone)]
pub struct AppState {
    pub service: GraspService,
    pub max_body_bytes: usize,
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

pub fn router(state: AppState) -> Router {
    Router::new()
        .route("/plan", post(handlers::plan))
        .route("/evaluate", post(handlers::evaluate))
        .route("/register", post(handlers_register::register))
        .route("/healthz", get(handlers::healthz))
        .route("/readyz", get(handlers::readyz))
        .route("/metrics", get(handlers::metrics))
        .route("/openapi.yaml", get(handlers::openapi))
        .merge(viewer::routes())
        .fallback(handlers::not_found)
        .layer(middleware::from_fn_with_state(state.clone(), observe))
        .with_state(state)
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
    let span =
        tracing::info_span!("http", request_id = %id, method = %req.method(), route = %route);
    let start = Instant::now();
    let mut response = next.run(req).instrument(span.clone()).await;
    let seconds = start.elapsed().as_secs_f64();
    let status = response.status();
    state
        .service
        .metrics()
        .observe("http", &route, status.as_str(), seconds);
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
