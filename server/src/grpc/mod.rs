//! The gRPC (tonic) transport: `grasp.v1.GraspPlanner` over the same [`GraspService`] as REST.

use std::time::Instant;

use axum::http;
use grasp_api::pb;
use grasp_api::pb::grasp_planner_server::{GraspPlanner, GraspPlannerServer};
use grasp_core::pipeline as core;
use grasp_core::registration::RegisterRequest;
use tonic::{Request, Response, Status};
use tracing::Instrument;

use crate::error::ServiceError;
use crate::request_id::{REQUEST_ID_HEADER, request_id};
use crate::service::GraspService;

#[derive(Debug, Clone)]
pub struct Planner {
    service: GraspService,
}

impl Planner {
    /// The tonic service, refusing (RESOURCE_EXHAUSTED) request messages over `max_message_bytes`.
    pub fn server(service: GraspService, max_message_bytes: usize) -> GraspPlannerServer<Self> {
        GraspPlannerServer::new(Self { service })
            .max_decoding_message_size(max_message_bytes)
            .max_encoding_message_size(usize::MAX)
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
        observed(&self.service, PLAN_ROUTE, request, |r| async move {
            let response = service
                .plan(move || Ok(core::PlanRequest::try_from(r)?))
                .await?;
            Ok(pb::PlanResponse::from(&response))
        })
        .await
    }

    async fn evaluate(
        &self,
        request: Request<pb::EvaluateRequest>,
    ) -> Result<Response<pb::EvaluateResponse>, Status> {
        let service = self.service.clone();
        observed(&self.service, EVALUATE_ROUTE, request, |r| async move {
            let response = service
                .evaluate(move || Ok(grasp_core::eval::EvaluateRequest::try_from(r)?))
                .await?;
            Ok(pb::EvaluateResponse::from(&response))
        })
        .await
    }

    async fn register(
        &self,
        request: Request<pb::RegisterRequest>,
    ) -> Result<Response<pb::RegisterResponse>, Status> {
        let service = self.service.clone();
        observed(&self.service, REGISTER_ROUTE, request, |r| async move {
            let response = service
                .register(move || Ok(RegisterRequest::try_from(r)?))
                .await?;
            Ok(pb::RegisterResponse::from(&response))
        })
        .await
    }
}

/// One span per call with its request id, one log line and one metrics sample when it ends,
/// the request id echoed in the response metadata.
async fn observed<Req, Resp, F, Fut>(
    service: &GraspService,
    route: &'static str,
    request: Request<Req>,
    call: F,
) -> Result<Response<Resp>, Status>
where
    F: FnOnce(Req) -> Fut,
    Fut: std::future::Future<Output = Result<Resp, ServiceError>>,
{
    let id = request_id(
        request
            .metadata()
            .get(REQUEST_ID_HEADER)
            .and_then(|v| v.to_str().ok()),
    );
    let span = tracing::info_span!("grpc", request_id = %id, route = route);
    let start = Instant::now();
    let result = call(request.into_inner()).instrument(span.clone()).await;
    let seconds = start.elapsed().as_secs_f64();
    let code = match &result {
        Ok(_) => tonic::Code::Ok,
        Err(e) => e.grpc_code(),
    };
    service
        .metrics()
        .observe("grpc", route, &format!("{code:?}"), seconds);
    span.in_scope(|| tracing::info!(code = ?code, ms = seconds * 1e3, "request"));
    let mut response = result.map(Response::new).map_err(Status::from);
    if let Ok(value) = id.parse() {
        match &mut response {
            Ok(r) => r.metadata_mut().insert(REQUEST_ID_HEADER, value),
            Err(s) => s.metadata_mut().insert(REQUEST_ID_HEADER, value),
        };
    }
    response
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
