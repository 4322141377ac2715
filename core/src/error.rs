//! The error type of the core. Messages are lowercase and carry the numbers that explain the
//! failure; the server maps [`ErrorKind`] to HTTP and gRPC status codes in exactly one place.

/// Coarse classes of failure, each mapped once to a transport status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The request is malformed or violates a documented constraint (HTTP 400 / INVALID_ARGUMENT).
    InvalidArgument,
    /// The request is well formed but names something the product cannot do (HTTP 422 /
    /// FAILED_PRECONDITION).
    Unprocessable,
    /// A referenced resource (object model, ...) does not exist (HTTP 404 / NOT_FOUND).
    NotFound,
    /// The input exceeds a documented size limit (HTTP 413 / RESOURCE_EXHAUSTED).
    PayloadTooLarge,
    /// The work ran past its deadline and stopped (HTTP 504 / DEADLINE_EXCEEDED).
    DeadlineExceeded,
    /// A genuine internal fault (HTTP 500 / INTERNAL).
    Internal,
}

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("malformed {format} data: {reason}")]
    Parse {
        format: &'static str,
        reason: String,
    },
    #[error("the cloud has no points")]
    EmptyCloud,
    #[error("the cloud has no finite points ({dropped} NaN/Inf points dropped)")]
    NoFinitePoints { dropped: usize },
    #[error("the cloud has no points left after {stage} ({before} points before it)")]
    NothingLeft { stage: &'static str, before: usize },
    #[error("{what} has {count} points, more than the limit of {limit}")]
    TooManyPoints {
        what: &'static str,
        count: usize,
        limit: usize,
    },
    #[error("{count} {what}, more than the limit of {limit}")]
    TooMany {
        what: &'static str,
        count: usize,
        limit: usize,
    },
    #[error("{what} is {size} bytes, more than the limit of {limit}")]
    TooLarge {
        what: &'static str,
        size: usize,
        limit: usize,
    },
    #[error("invalid {field}: {reason}")]
    InvalidArgument { field: String, reason: String },
    #[error("unknown {what} `{name}`; expected one of: {expected}")]
    Unknown {
        what: &'static str,
        name: String,
        expected: String,
        /// The request field that named it, once the caller knows it ([`Error::at`]).
        field: Option<String>,
    },
    #[error("{what} is not supported: {reason}")]
    Unsupported { what: String, reason: String },
    #[error("{what} `{id}` not found")]
    NotFound { what: &'static str, id: String },
    /// The network model file is missing, corrupt, or does not follow the network contract.
    #[error("network model: {reason}")]
    Model { reason: String },
    #[error("{what} ran past its deadline of {budget_ms:.0} ms and stopped after {stage}")]
    DeadlineExceeded {
        what: &'static str,
        stage: &'static str,
        budget_ms: f64,
    },
    #[error("internal error: {0}")]
    Internal(String),
}

impl Error {
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Parse { .. }
            | Error::EmptyCloud
            | Error::NoFinitePoints { .. }
            | Error::NothingLeft { .. }
            | Error::InvalidArgument { .. }
            | Error::Unknown { .. } => ErrorKind::InvalidArgument,
            Error::TooManyPoints { .. } | Error::TooMany { .. } | Error::TooLarge { .. } => {
                ErrorKind::PayloadTooLarge
            }
            Error::Unsupported { .. } => ErrorKind::Unprocessable,
            Error::NotFound { .. } => ErrorKind::NotFound,
            Error::DeadlineExceeded { .. } => ErrorKind::DeadlineExceeded,
            Error::Model { .. } | Error::Internal(_) => ErrorKind::Internal,
        }
    }

    /// A short machine-readable code for error bodies (`{"error": {"code", "message"}}`).
    pub fn code(&self) -> &'static str {
        match self {
            Error::Parse { .. } => "malformed_cloud",
            Error::EmptyCloud => "empty_cloud",
            Error::NoFinitePoints { .. } => "no_finite_points",
            Error::NothingLeft { .. } => "empty_after_preprocessing",
            Error::TooManyPoints { .. } => "too_many_points",
            Error::TooMany { .. } | Error::TooLarge { .. } => "too_large",
            Error::InvalidArgument { .. } => "invalid_argument",
            Error::Unknown { .. } => "unknown_name",
            Error::Unsupported { .. } => "unsupported",
            Error::NotFound { .. } => "not_found",
            Error::Model { .. } => "model",
            Error::DeadlineExceeded { .. } => "deadline_exceeded",
            Error::Internal(_) => "internal",
        }
    }

    /// The request field an invalid argument is about, as a dotted path
    /// (`cloud.depth.camera_info.k`, `obstacles[2].size`).
    pub fn field(&self) -> Option<&str> {
        match self {
            Error::InvalidArgument { field, .. } => Some(field),
            Error::Unknown { field, .. } => field.as_deref(),
            _ => None,
        }
    }

    /// The same error, naming `field` as the request field of an unknown name (the parser of a
    /// name does not know which field held it); other errors are returned as they are.
    pub fn at(self, field: impl Into<String>) -> Self {
        match self {
            Error::Unknown {
                what,
                name,
                expected,
                field: None,
            } => Error::Unknown {
                what,
                name,
                expected,
                field: Some(field.into()),
            },
            other => other,
        }
    }

    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidArgument {
            field: field.into(),
            reason: reason.into(),
        }
    }

    pub fn parse(format: &'static str, reason: impl Into<String>) -> Self {
        Error::Parse {
            format,
            reason: reason.into(),
        }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
