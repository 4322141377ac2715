//! The gRPC (tonic) transport: `grasp.v1.GraspPlanner` over the same [`GraspService`] as REST.

use std::time::{Duration, Instant};

use axum::http;
use grasp_api::pb;
use grasp_api::pb::grasp_planner_server::{GraspPlanner, GraspPlannerServer};
use grasp_core::pipeline as core;
use grasp_core::registration::RegisterRequest;
use tonic::service::interceptor::InterceptedService;
use tonic::{Request, Response, Status};
use tracing::Instrument;

use crate::error::ServiceError;
use crate::request_id::{REQUEST_ID_HEADER, request_id};
use crate::service::GraspService;
use crate::telemetry;
use crate::transport::auth::{BearerToken, RequireToken};

#[derive(Debug, Clone)]
pub struct Planner {
    service: GraspService,
}

impl Planner {
    /// The tonic service, refusing (RESOURCE_EXHAUSTED) request messages over `max_message_bytes`
    /// and, with a `token`, calls that do not present it (UNAUTHENTICATED, before decoding).
    pub fn server(
        service: GraspService,
        max_message_bytes: usize,
        token: Option<BearerToken>,
    ) -> InterceptedService<GraspPlannerServer<Self>, RequireToken> {
        let server = GraspPlannerServer::new(Self { service })
            .max_decoding_message_size(max_message_bytes)
            .max_encoding_message_size(usize::MAX);
        InterceptedService::new(server, RequireToken(token))
    }
}

const PLAN_ROUTE: &str = "/grasp.v1.GraspPlanner/Plan";
const EVALUATE_ROUTE: &str = "/grasp.v1.GraspPlanner/Evaluate";
const REGISTER_ROUTE: &str = "/grasp.v1.GraspPlanner/Register";

#[tonic::async_trait]
impl GraspPlanner for Planner {
    async fn plan(
        &self,
        request: Request<pb::PlanRequest>,
    ) -> Result<Response<pb::PlanResponse>, Status> {
        let service = self.service.clone();
        observed(
            &self.service,
            PLAN_ROUTE,
            request,
            |r, deadline| async move {
                let response = service
                    .plan(deadline, move || Ok(core::PlanRequest::try_from(r)?))
                    .await?;
                Ok(pb::PlanResponse::from(&response))
            },
        )
        .await
    }

    async fn evaluate(
        &self,
        request: Request<pb::EvaluateRequest>,
    ) -> Result<Response<pb::EvaluateResponse>, Status> {
        let service = self.service.clone();
        observed(
            &self.service,
            EVALUATE_ROUTE,
            request,
            |r, deadline| async move {
                let response = service
                    .evaluate(deadline, move || {
                        Ok(grasp_core::eval::EvaluateRequest::try_from(r)?)
                    })
                    .await?;
                Ok(pb::EvaluateResponse::from(&response))
            },
        )
        .await
    }

    async fn register(
        &self,
        request: Request<pb::RegisterRequest>,
    ) -> Result<Response<pb::RegisterResponse>, Status> {
        let service = self.service.clone();
        observed(
            &self.service,
            REGISTER_ROUTE,
            request,
            |r, deadline| async move {
                let response = service
                    .register(deadline, move || Ok(RegisterRequest::try_from(r)?))
                    .await?;
                Ok(pb::RegisterResponse::from(&response))
            },
        )
        .await
    }
}

/// One span per call with its request id, one log line and one metrics sample when it ends,
/// the request id echoed in the response metadata. `call` gets the message and the caller's
/// deadline from its `grpc-timeout` ([`caller_deadline`]).
async fn observed<Req, Resp, F, Fut>(
    service: &GraspService,
    route: &'static str,
    request: Request<Req>,
    call: F,
) -> Result<Response<Resp>, Status>
where
    F: FnOnce(Req, Option<Instant>) -> Fut,
    Fut: std::future::Future<Output = Result<Resp, ServiceError>>,
{
    let id = request_id(
        request
            .metadata()
            .get(REQUEST_ID_HEADER)
            .and_then(|v| v.to_str().ok()),
    );
    let span = tracing::info_span!("grpc", request_id = %id, route = route, otel.kind = "server");
    // The gRPC semantic conventions name the span `package.Service/Method`.
    telemetry::serve_span(
        &span,
        route.trim_start_matches('/').to_owned(),
        request.metadata().as_ref(),
    );
    let start = Instant::now();
    let deadline = caller_deadline(start, request.metadata().get(GRPC_TIMEOUT_HEADER));
    let result = call(request.into_inner(), deadline)
        .instrument(span.clone())
        .await;
    let seconds = start.elapsed().as_secs_f64();
    let (code, error_code) = match &result {
        Ok(_) => (tonic::Code::Ok, None),
        Err(e) => (e.grpc_code(), Some(e.code())),
    };
    service
        .metrics()
        .observe("grpc", route, &format!("{code:?}"), error_code, seconds);
    telemetry::grpc_status(&span, route, code);
    span.in_scope(|| tracing::info!(code = ?code, ms = seconds * 1e3, "request"));
    // The core names fields as REST does; a gRPC caller reads grasp.v1's names.
    let mut response = result
        .map(Response::new)
        .map_err(|e| Status::from(e.rename_field(grasp_api::proto::proto_field_path)));
    if let Ok(value) = id.parse() {
        match &mut response {
            Ok(r) => r.metadata_mut().insert(REQUEST_ID_HEADER, value),
            Err(s) => s.metadata_mut().insert(REQUEST_ID_HEADER, value),
        };
    }
    response
}

/// The header in which a gRPC client sends its deadline, as a timeout relative to the call.
const GRPC_TIMEOUT_HEADER: &str = "grpc-timeout";

/// The caller's deadline: `received` plus its `grpc-timeout` ("gRPC over HTTP2": 1–8 ASCII
/// digits and a unit, H M S m u n), less a margin for the answer to travel back, since tonic
/// cancels the call at the timeout itself and the caller should see DEADLINE_EXCEEDED, not
/// CANCELLED. `None` without a valid header.
fn caller_deadline(
    received: Instant,
    header: Option<&tonic::metadata::MetadataValue<tonic::metadata::Ascii>>,
) -> Option<Instant> {
    let timeout = parse_grpc_timeout(header?.to_str().ok()?)?;
    // A tenth of the budget, at most 10 ms: enough to encode and send an error status.
    let margin = (timeout / 10).min(Duration::from_millis(10));
    Some(received + timeout.saturating_sub(margin))
}

fn parse_grpc_timeout(value: &str) -> Option<Duration> {
    let (digits, unit) = value.split_at(value.len().checked_sub(1)?);
    if digits.is_empty() || digits.len() > 8 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let n: u64 = digits.parse().ok()?;
    Some(match unit {
        "H" => Duration::from_secs(n.checked_mul(3600)?),
        "M" => Duration::from_secs(n.checked_mul(60)?),
        "S" => Duration::from_secs(n),
        "m" => Duration::from_millis(n),
        "u" => Duration::from_micros(n),
        "n" => Duration::from_nanos(n),
        _ => return None,
    })
}

/// tonic refuses a request message over `max_decoding_message_size` from its length prefix
/// (before allocating it), but with OUT_OF_RANGE; DESIGN.md §9 says RESOURCE_EXHAUSTED for
/// size, as the HTTP side's 413. The refusal is a trailers-only response, so the status is in
/// the headers, where this rewrites it (message unchanged).
pub fn oversize_is_resource_exhausted<B>(mut response: http::Response<B>) -> http::Response<B> {
    let headers = response.headers_mut();
    let out_of_range = headers
        .get("grpc-status")
        .is_some_and(|v| v.as_bytes() == b"11");
    let oversize = headers
        .get("grpc-message")
        .and_then(|v| v.to_str().ok())
        .is_some_and(|m| m.replace("%20", " ").contains("message length too large"));
    if out_of_range && oversize {
        headers.insert(
            "grpc-status",
            http::HeaderValue::from_static("8"), // RESOURCE_EXHAUSTED
        );
    }
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grpc_timeouts_parse_by_the_protocol_and_nothing_else_does() {
        assert_eq!(parse_grpc_timeout("1m"), Some(Duration::from_millis(1)));
        assert_eq!(parse_grpc_timeout("30S"), Some(Duration::from_secs(30)));
        assert_eq!(parse_grpc_timeout("2H"), Some(Duration::from_secs(7200)));
        assert_eq!(
            parse_grpc_timeout("99999999n"),
            Some(Duration::from_nanos(99_999_999))
        );
        for bad in ["", "m", "123456789m", "10x", "-1S", "1.5S", "10 S"] {
            assert_eq!(parse_grpc_timeout(bad), None, "{bad}");
        }
        let now = Instant::now();
        let header = tonic::metadata::MetadataValue::from_static("200m");
        let deadline = caller_deadline(now, Some(&header)).unwrap();
        assert_eq!(deadline - now, Duration::from_millis(190));
        assert_eq!(caller_deadline(now, None), None);
    }

    #[test]
    fn only_the_size_refusal_is_rewritten() {
        let response = |status: &'static str, message: &'static str| {
            http::Response::builder()
                .header("grpc-status", status)
                .header("grpc-message", message)
                .body(())
                .unwrap()
        };
        let r = oversize_is_resource_exhausted(response(
            "11",
            "Error,%20decoded%20message%20length%20too%20large:%20found%2010%20bytes",
        ));
        assert_eq!(r.headers()["grpc-status"], "8");
        let r = oversize_is_resource_exhausted(response("11", "seek%20past%20end"));
        assert_eq!(r.headers()["grpc-status"], "11");
        let r = oversize_is_resource_exhausted(response("3", "message%20length%20too%20large"));
        assert_eq!(r.headers()["grpc-status"], "3");
    }
}
