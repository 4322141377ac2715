//! The optional bearer token (RFC 6750 §2.1) that `/plan`, `/evaluate`, `/register` and their
//! RPCs require when the server is given one. It is checked on the request's headers, before
//! the body is decoded (REST: `rest::require_token`; gRPC: [`RequireToken`]), so a caller without
//! it costs the server no parsing, no planning and no queue place. Health, readiness, the
//! contract and the viewer stay open.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use subtle::ConstantTimeEq;

use crate::error::{ErrorKind, ServiceError};

/// The shared secret. `Debug` does not print it.
#[derive(Clone)]
pub struct BearerToken(Arc<[u8]>);

impl std::fmt::Debug for BearerToken {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("BearerToken(..)")
    }
}

/// Shortest token accepted: 16 characters of a random base64 or hex string are ≥ 64 bits.
pub const MIN_TOKEN_CHARS: usize = 16;

impl BearerToken {
    /// A token of RFC 6750's `b6token` characters (letters, digits, `-._~+/`, trailing `=`),
    /// at least [`MIN_TOKEN_CHARS`] long.
    pub fn new(token: &str) -> anyhow::Result<Self> {
        let body = token.trim_end_matches('=');
        anyhow::ensure!(
            token.len() >= MIN_TOKEN_CHARS,
            "the bearer token has {} characters; at least {MIN_TOKEN_CHARS} are needed",
            token.len()
        );
        anyhow::ensure!(
            body.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b"-._~+/".contains(&b)),
            "the bearer token may hold only letters, digits and -._~+/ (then '=' padding)"
        );
        Ok(Self(token.as_bytes().into()))
    }

    /// The token in `path`, without the trailing newline an editor or `echo` leaves.
    pub fn from_file(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the bearer token file {}", path.display()))?;
        Self::new(text.trim_end()).with_context(|| format!("in {}", path.display()))
    }

    /// Whether an `Authorization` value presents this token. The scheme is case-insensitive
    /// (RFC 9110 §11.1); the token is compared in constant time, so the time to refuse does not
    /// tell how much of a guess was right.
    pub fn admits(&self, authorization: Option<&[u8]>) -> bool {
        let Some(value) = authorization else {
            return false;
        };
        let Some(space) = value.iter().position(|&b| b == b' ') else {
            return false;
        };
        let (scheme, credentials) = value.split_at(space);
        let credentials = credentials.trim_ascii();
        scheme.eq_ignore_ascii_case(b"bearer") && bool::from(credentials.ct_eq(&self.0))
    }
}

/// Checks one call's `Authorization`: `Ok` without a configured token.
pub fn check(
    token: Option<&BearerToken>,
    authorization: Option<&[u8]>,
) -> Result<(), ServiceError> {
    match token {
        None => Ok(()),
        Some(token) if token.admits(authorization) => Ok(()),
        Some(_) => Err(ServiceError::new(
            ErrorKind::Unauthenticated,
            "unauthenticated",
            match authorization {
                None => "this server requires `Authorization: Bearer <token>`",
                Some(_) => "the bearer token is not this server's",
            },
        )),
    }
}

/// The gRPC side: a tonic interceptor, which sees the call's metadata before its message is
/// decoded.
#[derive(Debug, Clone)]
pub struct RequireToken(pub Option<BearerToken>);

impl tonic::service::Interceptor for RequireToken {
    fn call(&mut self, request: tonic::Request<()>) -> Result<tonic::Request<()>, tonic::Status> {
        let authorization = request
            .metadata()
            .get("authorization")
            .map(|v| v.as_bytes());
        check(self.0.as_ref(), authorization)?;
        Ok(request)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOKEN: &str = "s3cr3t-t0ken-0123456789";

    #[test]
    fn only_the_bearer_scheme_with_the_exact_token_is_admitted() {
        let token = BearerToken::new(TOKEN).unwrap();
        assert!(token.admits(Some(format!("Bearer {TOKEN}").as_bytes())));
        assert!(token.admits(Some(format!("bearer  {TOKEN} ").as_bytes())));
        assert!(!token.admits(None));
        assert!(!token.admits(Some(TOKEN.as_bytes())));
        assert!(!token.admits(Some(format!("Basic {TOKEN}").as_bytes())));
        assert!(!token.admits(Some(format!("Bearer {TOKEN}x").as_bytes())));
        assert!(!token.admits(Some(format!("Bearer {}", &TOKEN[1..]).as_bytes())));
        assert!(!token.admits(Some(b"Bearer ")));
    }

    #[test]
    fn short_or_ill_formed_tokens_are_refused_at_startup() {
        assert!(BearerToken::new("short").is_err());
        assert!(BearerToken::new("has a space in it, long").is_err());
        assert!(BearerToken::new("bad=padding=in-the-middle").is_err());
        assert!(BearerToken::new("dGhpcyBpcyBhIHRva2Vu==").is_ok());
        assert_eq!(
            format!("{:?}", BearerToken::new(TOKEN).unwrap()),
            "BearerToken(..)"
        );
    }

    #[test]
    fn a_refusal_is_401_and_unauthenticated_saying_what_is_missing() {
        let token = BearerToken::new(TOKEN).unwrap();
        assert!(check(None, None).is_ok());
        let missing = check(Some(&token), None).unwrap_err();
        assert_eq!(missing.http_status(), axum::http::StatusCode::UNAUTHORIZED);
        assert_eq!(missing.grpc_code(), tonic::Code::Unauthenticated);
        assert!(missing.message().contains("Authorization: Bearer"));
        let wrong = check(Some(&token), Some(b"Bearer not-the-token-at-all")).unwrap_err();
        assert!(wrong.message().contains("not this server's"));
        assert!(!wrong.message().contains(TOKEN));
    }

    #[test]
    fn a_token_file_may_end_with_a_newline() {
        let path = std::env::temp_dir().join(format!("graspd-token-{}", std::process::id()));
        std::fs::write(&path, format!("{TOKEN}\n")).unwrap();
        let token = BearerToken::from_file(&path).unwrap();
        assert!(token.admits(Some(format!("Bearer {TOKEN}").as_bytes())));
        std::fs::remove_file(&path).unwrap();
    }
}
