//! `DeferredJson`: a JSON body extractor whose failures answer the service's error body
//! `{"error": {"code", "message"}}` (axum's "customize extractor error" example): malformed JSON,
//! a wrong field, a missing content type and an oversized body alike.
//!
//! It reads the body itself, under the documented limit, so that an oversized upload still gets
//! its 413: hyper closes a connection whose request body was not read to the end, and a client
//! still sending then sees a reset instead of the response. So the rest of an oversized body is
//! read and discarded (lingering close, as nginx does), up to [`DRAIN_FACTOR`] times the limit
//! and [`DRAIN_TIMEOUT`]; past those the connection is dropped.
//!
//! A body that falls behind the minimum upload rate ([`MIN_BODY_RATE`] after the client
//! timeout's head start) is answered 408 and its connection closed: a client trickling bytes
//! must not hold a connection and a growing buffer forever.

use std::time::Duration;

use axum::body::{Body, Bytes};
use axum::extract::{FromRequest, Request};
use axum::http::{HeaderMap, header};
use http_body_util::BodyExt;
use serde::de::DeserializeOwned;

use super::AppState;
use crate::error::{ErrorKind, ServiceError};
use crate::transport::http::MIN_BODY_RATE;

/// Oversized bodies are drained up to this multiple of the limit before answering 413.
pub const DRAIN_FACTOR: usize = 4;
/// ... and for at most this long.
pub const DRAIN_TIMEOUT: Duration = Duration::from_secs(5);

/// A JSON body read (content type checked, size limited) but not parsed yet: [`Self::parse`]
/// runs where the caller chooses, under the admission permit on the blocking pool for the
/// CPU-heavy endpoints, answering the service's error body.
#[derive(Debug, Clone)]
pub struct DeferredJson<T> {
    bytes: Bytes,
    target: std::marker::PhantomData<fn() -> T>,
}

impl<T: DeserializeOwned> DeferredJson<T> {
    /// The body as `T`; a value of the wrong shape is refused naming its path
    /// (`robot.joint_state[2]`) in the message and the error body's `field`.
    pub fn parse(&self) -> Result<T, ServiceError> {
        let mut json = serde_json::Deserializer::from_slice(&self.bytes);
        let value = serde_path_to_error::deserialize(&mut json).map_err(json_error)?;
        json.end()
            .map_err(|e| invalid("malformed_json", format!("after the JSON value: {e}")))?;
        Ok(value)
    }
}

impl<T: DeserializeOwned> FromRequest<AppState> for DeferredJson<T> {
    type Rejection = ServiceError;

    async fn from_request(req: Request, state: &AppState) -> Result<Self, Self::Rejection> {
        let (parts, body) = req.into_parts();
        if !is_json(&parts.headers) {
            return Err(missing_content_type());
        }
        Ok(Self {
            bytes: read_limited(body, state.max_body_bytes, state.client_timeout).await?,
            target: std::marker::PhantomData,
        })
    }
}

fn is_json(headers: &HeaderMap) -> bool {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .is_some_and(|mime| {
            let mime = mime.trim();
            mime.eq_ignore_ascii_case("application/json")
                || (mime.starts_with("application/") && mime.ends_with("+json"))
        })
}

fn missing_content_type() -> ServiceError {
    invalid(
        "missing_content_type",
        "expected the request header `Content-Type: application/json`".into(),
    )
}

fn invalid(code: &'static str, message: String) -> ServiceError {
    ServiceError::new(ErrorKind::InvalidArgument, code, message)
}

fn too_large(limit: usize) -> ServiceError {
    ServiceError::new(
        ErrorKind::PayloadTooLarge,
        "payload_too_large",
        format!("request body is larger than the limit of {limit} bytes"),
    )
}

/// The whole body if it fits in `limit` bytes; 413 (after a bounded drain) otherwise; 408 if it
/// falls behind the minimum rate.
async fn read_limited(
    mut body: Body,
    limit: usize,
    client_timeout: Duration,
) -> Result<Bytes, ServiceError> {
    let start = tokio::time::Instant::now();
    let mut buf: Vec<u8> = Vec::new();
    loop {
        let deadline = start + rate_deadline(buf.len(), client_timeout);
        let frame = match tokio::time::timeout_at(deadline, body.frame()).await {
            Ok(Some(frame)) => frame,
            Ok(None) => break,
            Err(_) => return Err(too_slow(buf.len(), start.elapsed())),
        };
        let frame =
            frame.map_err(|e| invalid("unreadable_body", format!("reading the body: {e}")))?;
        let Ok(data) = frame.into_data() else {
            continue; // trailers
        };
        if buf.len() + data.len() > limit {
            let drain_budget = limit.saturating_mul(DRAIN_FACTOR).saturating_sub(buf.len());
            drop(buf);
            drain(body, drain_budget).await;
            return Err(too_large(limit));
        }
        buf.extend_from_slice(&data);
    }
    Ok(Bytes::from(buf))
}

/// How long after its start a body that has delivered `received` bytes may wait for more: the
/// head start, plus the time those bytes buy at the minimum rate.
fn rate_deadline(received: usize, client_timeout: Duration) -> Duration {
    client_timeout + Duration::from_secs_f64(received as f64 / MIN_BODY_RATE as f64)
}

fn too_slow(received: usize, elapsed: Duration) -> ServiceError {
    ServiceError::new(
        ErrorKind::RequestTimeout,
        "body_too_slow",
        format!(
            "the request body arrived too slowly: {received} bytes in {:.1} s, below {MIN_BODY_RATE} bytes a second",
            elapsed.as_secs_f64()
        ),
    )
}

/// Reads and discards up to `budget` bytes of the rest of the body, for at most DRAIN_TIMEOUT.
pub(super) async fn drain(mut body: Body, budget: usize) {
    let _ = tokio::time::timeout(DRAIN_TIMEOUT, async {
        let mut left = budget;
        while let Some(Ok(frame)) = body.frame().await {
            if let Ok(data) = frame.into_data() {
                if data.len() > left {
                    return;
                }
                left -= data.len();
            }
        }
    })
    .await;
}

fn json_error(e: serde_path_to_error::Error<serde_json::Error>) -> ServiceError {
    let path = e.path().to_string();
    let e = e.into_inner();
    if e.is_syntax() || e.is_eof() || e.is_io() {
        return invalid("malformed_json", format!("malformed JSON: {e}"));
    }
    // The root's path is ".": a wrong top-level value names no field.
    if path == "." {
        return invalid("invalid_request", format!("invalid request body: {e}"));
    }
    invalid("invalid_request", format!("invalid {path}: {e}")).with_field(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_byte_received_buys_time_at_the_minimum_rate() {
        let head_start = Duration::from_secs(20);
        assert_eq!(rate_deadline(0, head_start), head_start);
        assert_eq!(
            rate_deadline(MIN_BODY_RATE as usize * 3, head_start),
            head_start + Duration::from_secs(3)
        );
    }

    #[tokio::test]
    async fn a_trickling_body_is_cut_off_and_a_complete_one_is_not() {
        let (tx, body) = trickle();
        let head_start = Duration::from_millis(300);
        let reading = tokio::spawn(read_limited(body, 1 << 20, head_start));
        // A byte every 100 ms: the deadline (0.3 s + n / 500 s) passes after about 0.3 s.
        for _ in 0..50 {
            if tx.send(Bytes::from_static(b"x")).await.is_err() || reading.is_finished() {
                break;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let e = reading.await.unwrap().unwrap_err();
        assert_eq!(e.code(), "body_too_slow");
        assert_eq!(e.http_status(), axum::http::StatusCode::REQUEST_TIMEOUT);

        let whole = Body::from(vec![7u8; 10_000]);
        let bytes = read_limited(whole, 1 << 20, head_start).await.unwrap();
        assert_eq!(bytes.len(), 10_000);
    }

    /// A body fed chunk by chunk through a channel.
    fn trickle() -> (tokio::sync::mpsc::Sender<Bytes>, Body) {
        let (tx, rx) = tokio::sync::mpsc::channel::<Bytes>(1);
        let frames = futures_util::stream::unfold(rx, |mut rx| async move {
            rx.recv()
                .await
                .map(|chunk| (Ok::<_, std::io::Error>(chunk), rx))
        });
        (tx, Body::from_stream(frames))
    }
}
