//! The request a load run repeats and how one is sent: the `/plan` body as it is over REST, and
//! the same request as a gRPC `PlanRequest` (REST shape → domain request → wire message, so both
//! transports ask the server for the same plan).

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context, Result, anyhow};
use grasp_api::pb;
use grasp_api::pb::grasp_planner_client::GraspPlannerClient;
use grasp_api::rest as dto;
use grasp_core::pipeline as core;
use serde_json::Value;
use tonic::transport::{Channel, Endpoint};

use super::report::Outcome;
use crate::access::Access;
use crate::transport::{cloud_dto, read_cloud};

/// The `/plan` request of a run: the request file (default `{}`), with its `cloud` replaced by
/// the cloud file when one is given. Checked against the REST contract before the run starts,
/// so a typo fails once instead of once per request.
pub fn plan_request(request: Option<&Path>, cloud: Option<&Path>) -> Result<Value> {
    let mut body = match request {
        Some(path) => {
            let bytes =
                std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
            serde_json::from_slice(&bytes)
                .with_context(|| format!("{} is not JSON", path.display()))?
        }
        None => Value::Object(Default::default()),
    };
    if let Some(path) = cloud {
        let cloud = serde_json::to_value(cloud_dto(read_cloud(path)?))?;
        body.as_object_mut()
            .ok_or_else(|| anyhow!("the request must be a JSON object"))?
            .insert("cloud".into(), cloud);
    }
    serde_json::from_value::<dto::PlanRequest>(body.clone())
        .context("the request is not a /plan request body")?;
    Ok(body)
}

/// The gRPC message of a `/plan` body.
pub fn grpc_request(body: &Value) -> Result<pb::PlanRequest> {
    let rest: dto::PlanRequest = serde_json::from_value(body.clone())?;
    let domain = core::PlanRequest::try_from(rest)
        .map_err(|e| anyhow!("the request is invalid, so it has no gRPC form: {e}"))?;
    Ok(pb::PlanRequest::from(&domain))
}

/// Where and how requests go.
#[derive(Debug)]
pub enum Target {
    Rest {
        client: reqwest::Client,
        endpoint: String,
        body: Arc<Vec<u8>>,
        access: Access,
    },
    Grpc {
        // Boxed: an endpoint (with its TLS settings) is several times the REST variant's size.
        endpoint: Box<Endpoint>,
        request: Arc<pb::PlanRequest>,
        access: Access,
    },
}

impl Target {
    pub fn rest(server: &str, body: &Value, timeout: Duration, access: &Access) -> Result<Self> {
        Ok(Self::Rest {
            client: access.rest_client(Some(timeout))?,
            endpoint: format!("{}/plan", server.trim_end_matches('/')),
            body: Arc::new(serde_json::to_vec(body)?),
            access: access.clone(),
        })
    }

    pub fn grpc(server: &str, body: &Value, timeout: Duration, access: &Access) -> Result<Self> {
        Ok(Self::Grpc {
            endpoint: Box::new(access.grpc_endpoint(server)?.timeout(timeout)),
            request: Arc::new(grpc_request(body)?),
            access: access.clone(),
        })
    }

    /// A worker's own connection: one HTTP/2 channel per gRPC worker, as independent clients
    /// would have; REST workers share the HTTP/1.1 keep-alive pool.
    pub fn connect(&self) -> Result<Connection> {
        match self {
            Self::Rest {
                client,
                endpoint,
                body,
                access,
            } => Ok(Connection::Rest {
                client: client.clone(),
                endpoint: endpoint.clone(),
                body: Arc::clone(body),
                access: access.clone(),
            }),
            Self::Grpc {
                endpoint,
                request,
                access,
            } => {
                // Lazy: a server that is down is a failed request (counted), not a failed run.
                let channel = endpoint.connect_lazy();
                Ok(Connection::Grpc {
                    client: GraspPlannerClient::new(channel).max_decoding_message_size(usize::MAX),
                    request: Arc::clone(request),
                    access: access.clone(),
                })
            }
        }
    }
}

/// A worker's connection and the request it repeats.
#[derive(Debug)]
pub enum Connection {
    Rest {
        client: reqwest::Client,
        endpoint: String,
        body: Arc<Vec<u8>>,
        access: Access,
    },
    Grpc {
        client: GraspPlannerClient<Channel>,
        request: Arc<pb::PlanRequest>,
        access: Access,
    },
}

impl Connection {
    /// Sends one request and waits for the whole answer.
    pub async fn send(&mut self) -> Outcome {
        match self {
            Self::Rest {
                client,
                endpoint,
                body,
                access,
            } => {
                let request = access.authorize_rest(client.post(endpoint.as_str()));
                send_rest(request, body.as_ref().clone()).await
            }
            Self::Grpc {
                client,
                request,
                access,
            } => match access.authorize_grpc(request.as_ref().clone()) {
                Err(e) => Outcome::failure("invalid token", e.to_string()),
                Ok(request) => match client.plan(request).await {
                    Ok(_) => Outcome::success(grpc_code_name(tonic::Code::Ok)),
                    Err(status) => grpc_failure(&status),
                },
            },
        }
    }
}

async fn send_rest(request: reqwest::RequestBuilder, body: Vec<u8>) -> Outcome {
    let response = request
        .header(reqwest::header::CONTENT_TYPE, "application/json")
        .body(body)
        .send()
        .await;
    let response = match response {
        Ok(r) => r,
        Err(e) => return transport_failure(&e),
    };
    let status = response.status();
    let retry_after = response
        .headers()
        .get(reqwest::header::RETRY_AFTER)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.trim().parse::<u64>().ok())
        .map(Duration::from_secs);
    // The whole body is read: a plan is answered when its last byte arrives.
    match response.bytes().await {
        Ok(_) if status.is_success() => Outcome::success(status.as_str()),
        Ok(bytes) => {
            let message = format!(
                "{status}: {}",
                String::from_utf8_lossy(&bytes[..bytes.len().min(200)])
            );
            if status == reqwest::StatusCode::SERVICE_UNAVAILABLE {
                Outcome::refusal(status.as_str(), message, retry_after)
            } else {
                Outcome::failure(status.as_str(), message)
            }
        }
        Err(e) => transport_failure(&e),
    }
}

/// A gRPC error: a refusal when the server itself answered `UNAVAILABLE` (tonic reports a
/// failed connection with that code too, but with the transport error as its source).
fn grpc_failure(status: &tonic::Status) -> Outcome {
    use tonic_types::StatusExt;
    let code = grpc_code_name(status.code());
    let message = format!("{code}: {}", status.message());
    let from_server = std::error::Error::source(status).is_none();
    if status.code() == tonic::Code::Unavailable && from_server {
        let retry_after = status
            .get_details_retry_info()
            .and_then(|info| info.retry_delay);
        Outcome::refusal(code, message, retry_after)
    } else {
        Outcome::failure(code, message)
    }
}

fn transport_failure(e: &reqwest::Error) -> Outcome {
    let kind = if e.is_timeout() {
        "timeout"
    } else if e.is_connect() {
        "connect error"
    } else {
        "transport error"
    };
    // The source chain names the cause (refused, reset, ...).
    let mut message = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        message = format!("{message}: {s}");
        source = s.source();
    }
    Outcome::failure(kind, message)
}

/// The canonical name of a gRPC status code (as in grpc/status.proto's `Code`).
pub fn grpc_code_name(code: tonic::Code) -> &'static str {
    use tonic::Code;
    match code {
        Code::Ok => "OK",
        Code::Cancelled => "CANCELLED",
        Code::Unknown => "UNKNOWN",
        Code::InvalidArgument => "INVALID_ARGUMENT",
        Code::DeadlineExceeded => "DEADLINE_EXCEEDED",
        Code::NotFound => "NOT_FOUND",
        Code::AlreadyExists => "ALREADY_EXISTS",
        Code::PermissionDenied => "PERMISSION_DENIED",
        Code::ResourceExhausted => "RESOURCE_EXHAUSTED",
        Code::FailedPrecondition => "FAILED_PRECONDITION",
        Code::Aborted => "ABORTED",
        Code::OutOfRange => "OUT_OF_RANGE",
        Code::Unimplemented => "UNIMPLEMENTED",
        Code::Internal => "INTERNAL",
        Code::Unavailable => "UNAVAILABLE",
        Code::DataLoss => "DATA_LOSS",
        Code::Unauthenticated => "UNAUTHENTICATED",
    }
}
