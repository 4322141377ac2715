//! REST handlers: a few lines each, all planning goes through [`crate::service::GraspService`].

use axum::Json;
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use grasp_api::pb;
use grasp_api::rest::{self as dto, EvaluateRequest, EvaluateResponse};
use grasp_core::pipeline as core;

use super::AppState;
use super::extract::DeferredJson;
use crate::error::{ErrorKind, ServiceError};
use crate::metrics::Metrics;

/// Plans ranked grasps for a cloud.
#[utoipa::path(
    post,
    path = "/plan",
    request_body = dto::PlanRequest,
    security((), ("bearer" = [])),
    responses(
        (status = 200, description = "Ranked grasps (possibly none) and the rejection counts", body = dto::PlanResponse),
        (status = 400, description = "Malformed request, empty or invalid cloud, unknown name", body = dto::ErrorBody),
        (status = 401, description = "The server requires a bearer token and the call lacks it or presents another", body = dto::ErrorBody, headers(("WWW-Authenticate" = String, description = "`Bearer realm=\"graspd\"`"))),
        (status = 404, description = "A task's model_id the server does not know", body = dto::ErrorBody),
        (status = 413, description = "Body or cloud over the documented limits", body = dto::ErrorBody),
        (status = 408, description = "The body arrived below 500 bytes a second after the client timeout", body = dto::ErrorBody),
        (status = 422, description = "Well formed but not supported", body = dto::ErrorBody),
        (status = 503, description = "Every slot busy and the queue full, or no slot freed within the queue wait: retry after `Retry-After` seconds", body = dto::ErrorBody, headers(("Retry-After" = u64, description = "Seconds until a retry is likely to be admitted"))),
        (status = 504, description = "Planning took longer than the request timeout", body = dto::ErrorBody),
    )
)]
pub async fn plan(
    State(state): State<AppState>,
    body: DeferredJson<dto::PlanRequest>,
) -> Result<Json<dto::PlanResponse>, ServiceError> {
    let response = state
        .service
        .plan(None, move || {
            Ok(core::PlanRequest::try_from(body.parse()?)?)
        })
        .await?;
    rest_response(pb::PlanResponse::from(&response))
}

/// Scores grasps against known shapes (inline meshes, primitives, library objects by id) or a
/// cloud: per-grasp verdicts in request order and the metrics of DESIGN.md §7.
#[utoipa::path(
    post,
    path = "/evaluate",
    request_body = EvaluateRequest,
    security((), ("bearer" = [])),
    responses(
        (status = 200, description = "One verdict per grasp and the metrics", body = EvaluateResponse),
        (status = 400, description = "Malformed request, grasp, shape or cloud", body = dto::ErrorBody),
        (status = 401, description = "The server requires a bearer token and the call lacks it or presents another", body = dto::ErrorBody, headers(("WWW-Authenticate" = String, description = "`Bearer realm=\"graspd\"`"))),
        (status = 404, description = "An object_id the server does not know", body = dto::ErrorBody),
        (status = 413, description = "Body, grasps, objects, mesh size, cloud or work budget (closing queries, ground truth × grasps) over the documented limits", body = dto::ErrorBody),
        (status = 408, description = "The body arrived below 500 bytes a second after the client timeout", body = dto::ErrorBody),
        (status = 422, description = "Well formed but not supported", body = dto::ErrorBody),
        (status = 503, description = "Every slot busy and the queue full, or no slot freed within the queue wait: retry after `Retry-After` seconds", body = dto::ErrorBody, headers(("Retry-After" = u64, description = "Seconds until a retry is likely to be admitted"))),
        (status = 504, description = "Evaluation took longer than the request timeout", body = dto::ErrorBody),
    )
)]
pub async fn evaluate(
    State(state): State<AppState>,
    body: DeferredJson<EvaluateRequest>,
) -> Result<Json<EvaluateResponse>, ServiceError> {
    let response = state
        .service
        .evaluate(None, move || {
            Ok(grasp_core::eval::EvaluateRequest::try_from(body.parse()?)?)
        })
        .await?;
    rest_response(pb::EvaluateResponse::from(&response))
}

/// The REST body of a response, made from its gRPC message so that both transports carry the
/// same numbers. The message is the server's own, so a failure here is an internal fault.
pub(super) fn rest_response<M, R>(message: M) -> Result<Json<R>, ServiceError>
where
    R: TryFrom<M, Error = grasp_core::Error>,
{
    R::try_from(message)
        .map(Json)
        .map_err(|e| grasp_core::Error::Internal(format!("response transcoding: {e}")).into())
}

/// Liveness: the process answers.
#[utoipa::path(get, path = "/healthz", responses((status = 200, body = dto::Status)))]
pub async fn healthz() -> Json<dto::Status> {
    Json(dto::Status {
        status: "ok".into(),
    })
}

/// Readiness: 200 once the pipeline is loaded, 503 before that and while shutting down.
#[utoipa::path(
    get,
    path = "/readyz",
    responses((status = 200, body = dto::Status), (status = 503, body = dto::ErrorBody))
)]
pub async fn readyz(State(state): State<AppState>) -> Result<Json<dto::Status>, ServiceError> {
    if state.service.is_ready() {
        Ok(Json(dto::Status {
            status: "ready".into(),
        }))
    } else {
        Err(ServiceError::new(
            ErrorKind::Overloaded,
            "not_ready",
            "the pipeline is not ready (starting up or shutting down)",
        ))
    }
}

/// Metrics in the OpenMetrics text format (what Prometheus scrapes).
///
/// A 404 when metrics are off, or served on an address of their own (`--metrics-addr`).
#[utoipa::path(
    get,
    path = "/metrics",
    responses((status = 200, content_type = "application/openmetrics-text", body = String))
)]
pub async fn metrics(State(state): State<AppState>) -> impl IntoResponse {
    render_metrics(state.service.metrics())
}

pub fn render_metrics(metrics: &Metrics) -> Response {
    (
        [(header::CONTENT_TYPE, crate::metrics::CONTENT_TYPE)],
        metrics.render(),
    )
        .into_response()
}

/// This contract.
#[utoipa::path(
    get,
    path = "/openapi.yaml",
    responses((status = 200, content_type = "application/yaml", body = Object, description = "The OpenAPI 3.1 document (a YAML mapping)"))
)]
pub async fn openapi() -> impl IntoResponse {
    (
        [(header::CONTENT_TYPE, "application/yaml")],
        super::openapi::OPENAPI_YAML,
    )
}

/// Unknown paths get the JSON error body too.
pub async fn not_found(uri: axum::http::Uri) -> ServiceError {
    ServiceError::new(
        ErrorKind::NotFound,
        "no_route",
        format!("no route {}; see /openapi.yaml", uri.path()),
    )
}
