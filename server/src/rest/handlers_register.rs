//! The `/register` handler.

use axum::Json;
use axum::extract::State;
use grasp_api::pb;
use grasp_api::rest::{self as dto, RegisterRequest, RegisterResponse};
use grasp_core::registration as core;

use super::AppState;
use super::extract::DeferredJson;
use super::handlers::rest_response;
use crate::error::ServiceError;

/// Registers an object model (library id or inline cloud) in a scene cloud: PPF + ICP.
#[utoipa::path(
    post,
    path = "/register",
    request_body = RegisterRequest,
    security((), ("bearer" = [])),
    responses(
        (status = 200, description = "The pose, its fitness (low when the scene does not hold the object) and the PPF hypotheses", body = RegisterResponse),
        (status = 400, description = "Malformed request, empty or invalid cloud, bad tolerance", body = dto::ErrorBody),
        (status = 401, description = "The server requires a bearer token and the call lacks it or presents another", body = dto::ErrorBody, headers(("WWW-Authenticate" = String, description = "`Bearer realm=\"graspd\"`"))),
        (status = 404, description = "Unknown model_id", body = dto::ErrorBody),
        (status = 413, description = "Body, scene or inline model over the limits", body = dto::ErrorBody),
        (status = 408, description = "The body arrived below 500 bytes a second after the client timeout", body = dto::ErrorBody),
        (status = 422, description = "Well formed but not supported", body = dto::ErrorBody),
        (status = 503, description = "Every slot busy and the queue full, or no slot freed within the queue wait: retry after `Retry-After` seconds", body = dto::ErrorBody, headers(("Retry-After" = u64, description = "Seconds until a retry is likely to be admitted"))),
        (status = 504, description = "Registration took longer than the request timeout", body = dto::ErrorBody),
    )
)]
pub async fn register(
    State(state): State<AppState>,
    body: DeferredJson<RegisterRequest>,
) -> Result<Json<RegisterResponse>, ServiceError> {
    let response = state
        .service
        .register(None, move || {
            Ok(core::RegisterRequest::try_from(body.parse()?)?)
        })
        .await?;
    rest_response(pb::RegisterResponse::from(&response))
}
