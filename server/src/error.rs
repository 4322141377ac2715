//! The one error type both transports return, and its two mappings: to an HTTP status with the
//! JSON body `{"error": {"code", "message", "field"}}`, and to a gRPC status with the same message
//! and the `google.rpc` details of AIP-193: `ErrorInfo` (the code as its reason), `BadRequest`
//! (the field at fault) and `RetryInfo` (when to retry).

use std::time::Duration;

use axum::Json;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use grasp_api::rest::{ErrorBody, ErrorDetail};
use tonic_types::{ErrorDetails, StatusExt};

/// Closed set of failure classes; each maps to exactly one HTTP and one gRPC status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    InvalidArgument,
    NotFound,
    PayloadTooLarge,
    /// Well formed but not something the service can do (a task without its constraints yet).
    Unprocessable,
    /// Too many plans in flight, or not ready yet.
    Overloaded,
    Timeout,
    /// The call lacks the bearer token the server requires, or presents another.
    Unauthenticated,
    /// The client sent its request too slowly (REST body below the minimum rate).
    RequestTimeout,
    Internal,
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct ServiceError {
    kind: ErrorKind,
    code: &'static str,
    message: String,
    /// When a refused call may be retried: `Retry-After` (REST), `google.rpc.RetryInfo` (gRPC).
    retry_after: Option<Duration>,
    /// The request field at fault, as a dotted path.
    field: Option<String>,
}

/// The [`ServiceError::code`] a REST error response was made from, in its extensions: what the
/// metrics count refusals by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ErrorCode(pub &'static str);

/// `google.rpc.ErrorInfo.domain`: the service that produced the error (AIP-193).
pub const ERROR_DOMAIN: &str = "graspd";

/// Longest error message sent or logged, in bytes. Messages quote the caller's input (an unknown
/// name, a bad value); a caller that sends a megabyte-long name must not get it echoed back into
/// the response, the log line and `grpc-message`.
pub const MAX_MESSAGE_BYTES: usize = 1024;

impl ServiceError {
    pub fn new(kind: ErrorKind, code: &'static str, message: impl Into<String>) -> Self {
        Self {
            kind,
            code,
            message: bounded(message.into()),
            retry_after: None,
            field: None,
        }
    }

    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(bounded(field.into()));
        self
    }

    pub fn field(&self) -> Option<&str> {
        self.field.as_deref()
    }

    /// The same error with its field path renamed, in the field and in the message, for a
    /// transport whose messages name fields differently.
    pub fn rename_field(mut self, rename: impl Fn(&str) -> String) -> Self {
        if let Some(old) = self.field.take() {
            let new = bounded(rename(&old));
            self.message = self.message.replacen(&old, &new, 1);
            self.field = Some(new);
        }
        self
    }

    pub fn with_retry_after(mut self, after: Duration) -> Self {
        self.retry_after = Some(after);
        self
    }

    pub fn retry_after(&self) -> Option<Duration> {
        self.retry_after
    }

    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// Machine-readable code (`empty_cloud`, `overloaded`, ...).
    pub fn code(&self) -> &'static str {
        self.code
    }

    pub fn message(&self) -> &str {
        &self.message
    }

    pub fn http_status(&self) -> StatusCode {
        match self.kind {
            ErrorKind::InvalidArgument => StatusCode::BAD_REQUEST,
            ErrorKind::NotFound => StatusCode::NOT_FOUND,
            ErrorKind::PayloadTooLarge => StatusCode::PAYLOAD_TOO_LARGE,
            ErrorKind::Unprocessable => StatusCode::UNPROCESSABLE_ENTITY,
            ErrorKind::Overloaded => StatusCode::SERVICE_UNAVAILABLE,
            ErrorKind::Timeout => StatusCode::GATEWAY_TIMEOUT,
            ErrorKind::Unauthenticated => StatusCode::UNAUTHORIZED,
            ErrorKind::RequestTimeout => StatusCode::REQUEST_TIMEOUT,
            ErrorKind::Internal => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    pub fn grpc_code(&self) -> tonic::Code {
        match self.kind {
            ErrorKind::InvalidArgument => tonic::Code::InvalidArgument,
            ErrorKind::NotFound => tonic::Code::NotFound,
            ErrorKind::PayloadTooLarge => tonic::Code::ResourceExhausted,
            ErrorKind::Unprocessable => tonic::Code::FailedPrecondition,
            ErrorKind::Overloaded => tonic::Code::Unavailable,
            ErrorKind::Timeout => tonic::Code::DeadlineExceeded,
            ErrorKind::Unauthenticated => tonic::Code::Unauthenticated,
            ErrorKind::RequestTimeout => tonic::Code::DeadlineExceeded,
            ErrorKind::Internal => tonic::Code::Internal,
        }
    }
}

/// `message` cut to at most [`MAX_MESSAGE_BYTES`] (on a character boundary), saying how much was
/// cut.
fn bounded(mut message: String) -> String {
    if message.len() <= MAX_MESSAGE_BYTES {
        return message;
    }
    let total = message.len();
    let mut end = MAX_MESSAGE_BYTES;
    while !message.is_char_boundary(end) {
        end -= 1;
    }
    message.truncate(end);
    message.push_str(&format!("… ({} of {total} bytes not shown)", total - end));
    message
}

impl From<grasp_core::Error> for ServiceError {
    fn from(e: grasp_core::Error) -> Self {
        use grasp_core::ErrorKind as Core;
        let kind = match e.kind() {
            Core::InvalidArgument => ErrorKind::InvalidArgument,
            Core::Unprocessable => ErrorKind::Unprocessable,
            Core::NotFound => ErrorKind::NotFound,
            Core::PayloadTooLarge => ErrorKind::PayloadTooLarge,
            Core::DeadlineExceeded => ErrorKind::Timeout,
            Core::Internal => ErrorKind::Internal,
        };
        let field = e.field().map(str::to_owned);
        let error = Self::new(kind, e.code(), e.to_string());
        match field {
            Some(f) => error.with_field(f),
            None => error,
        }
    }
}

impl IntoResponse for ServiceError {
    fn into_response(self) -> Response {
        let status = self.http_status();
        let body = ErrorBody {
            error: ErrorDetail {
                code: self.code.to_owned(),
                message: self.message,
                field: self.field,
            },
        };
        let mut response = (status, Json(body)).into_response();
        response.extensions_mut().insert(ErrorCode(self.code));
        if self.kind == ErrorKind::Unauthenticated {
            // RFC 6750 §3: a 401 names the scheme the resource expects.
            response.headers_mut().insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static(r#"Bearer realm="graspd""#),
            );
        }
        if let Some(after) = self.retry_after {
            // RFC 9110 §10.2.3: delay-seconds, a non-negative integer.
            let seconds = after.as_secs_f64().ceil() as u64;
            response
                .headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(seconds));
        }
        response
    }
}

/// gRPC metadata key carrying [`ServiceError::code`] next to the status message.
pub const GRPC_ERROR_CODE_KEY: &str = "grasp-error-code";

impl From<ServiceError> for tonic::Status {
    fn from(e: ServiceError) -> Self {
        let mut details = ErrorDetails::new();
        // AIP-193: the reason is UPPER_SNAKE_CASE; it is the REST body's code, upper-cased.
        details.set_error_info(
            e.code.to_uppercase(),
            ERROR_DOMAIN,
            std::collections::HashMap::new(),
        );
        if let Some(field) = &e.field {
            details.add_bad_request_violation(field.clone(), e.message.clone());
        }
        if let Some(after) = e.retry_after {
            details.set_retry_info(Some(after));
        }
        let mut status = tonic::Status::with_error_details(e.grpc_code(), e.message, details);
        status.metadata_mut().insert(
            GRPC_ERROR_CODE_KEY,
            tonic::metadata::MetadataValue::from_static(e.code),
        );
        status
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_errors_keep_their_code_and_message() {
        let e = ServiceError::from(grasp_core::Error::EmptyCloud);
        assert_eq!(e.http_status(), StatusCode::BAD_REQUEST);
        assert_eq!(e.grpc_code(), tonic::Code::InvalidArgument);
        assert_eq!(e.code(), "empty_cloud");
        let e = ServiceError::from(grasp_core::Error::TooManyPoints {
            what: "cloud",
            count: 3,
            limit: 2,
        });
        assert_eq!(e.http_status(), StatusCode::PAYLOAD_TOO_LARGE);
        assert_eq!(e.grpc_code(), tonic::Code::ResourceExhausted);
        assert!(e.message().contains('3') && e.message().contains('2'));
        let status = tonic::Status::from(e);
        assert_eq!(
            status.metadata().get(GRPC_ERROR_CODE_KEY).unwrap(),
            "too_many_points"
        );
        let info = status.get_details_error_info().expect("ErrorInfo detail");
        assert_eq!(
            (info.reason.as_str(), info.domain.as_str()),
            ("TOO_MANY_POINTS", "graspd")
        );
        assert!(status.get_details_bad_request().is_none());
    }

    #[test]
    fn a_renamed_field_is_renamed_in_the_message_and_the_violation() {
        let e = ServiceError::from(grasp_core::Error::invalid(
            "robot.joint_state[4]",
            "6.3 rad is outside the joint limits",
        ))
        .rename_field(grasp_api::proto::proto_field_path);
        assert_eq!(e.field(), Some("robot.joint_state_rad[4]"));
        assert!(
            e.message()
                .starts_with("invalid robot.joint_state_rad[4]: 6.3 rad"),
            "{}",
            e.message()
        );
        let status = tonic::Status::from(e);
        let bad = status.get_details_bad_request().expect("BadRequest detail");
        assert_eq!(bad.field_violations[0].field, "robot.joint_state_rad[4]");
    }

    #[test]
    fn an_invalid_field_is_named_in_the_body_and_as_a_field_violation() {
        let e = ServiceError::from(grasp_core::Error::invalid(
            "cloud.depth.camera_info.k",
            "is not [fx 0 cx; 0 fy cy; 0 0 1]",
        ));
        assert_eq!(e.field(), Some("cloud.depth.camera_info.k"));
        let status = tonic::Status::from(e.clone());
        let bad = status.get_details_bad_request().expect("BadRequest detail");
        assert_eq!(bad.field_violations.len(), 1);
        assert_eq!(bad.field_violations[0].field, "cloud.depth.camera_info.k");
        assert!(bad.field_violations[0].description.contains("fx 0 cx"));
        let info = status.get_details_error_info().expect("ErrorInfo detail");
        assert_eq!(info.reason, "INVALID_ARGUMENT");
        let response = e.into_response();
        assert_eq!(response.status(), StatusCode::BAD_REQUEST);
    }

    #[test]
    fn long_messages_are_cut_on_a_character_boundary() {
        let name = "é".repeat(100_000);
        let e = ServiceError::from(grasp_core::Error::Unknown {
            what: "planner",
            name: name.clone(),
            expected: "network, geometric".into(),
            field: None,
        });
        assert!(
            e.message().len() < MAX_MESSAGE_BYTES + 64,
            "{}",
            e.message().len()
        );
        assert!(e.message().contains("bytes not shown"));
        assert!(e.message().starts_with("unknown planner"));
        let short = ServiceError::new(ErrorKind::InvalidArgument, "bad", "short");
        assert_eq!(short.message(), "short");
    }

    #[test]
    fn a_retry_hint_reaches_both_transports() {
        let e = ServiceError::new(ErrorKind::Overloaded, "overloaded", "busy")
            .with_retry_after(Duration::from_millis(1500));
        let response = e.clone().into_response();
        assert_eq!(response.status(), StatusCode::SERVICE_UNAVAILABLE);
        assert_eq!(response.headers()[header::RETRY_AFTER], "2");
        let status = tonic::Status::from(e);
        assert_eq!(status.code(), tonic::Code::Unavailable);
        let retry = status.get_details_retry_info().expect("RetryInfo detail");
        assert_eq!(retry.retry_delay, Some(Duration::from_millis(1500)));
        assert_eq!(
            status.metadata().get(GRPC_ERROR_CODE_KEY).unwrap(),
            "overloaded"
        );
    }
}
