//! The REST port's accept loop: HTTP/1.1 connections (in TLS when configured) under the
//! connection limit, each with a deadline for its TLS handshake and for every request's headers.
//!
//! The client timeouts follow Apache's `mod_reqtimeout` (`RequestReadTimeout header=20
//! body=20,MinRate=500`), the usual defence against slow-loris clients: headers must be complete
//! within the client timeout of the connection's opening or of its previous response, which
//! also closes idle keep-alive connections; a body must have arrived at
//! [`MIN_BODY_RATE`] bytes a second on average after the same head start (`rest::extract`).

use std::future::Future;
use std::time::Duration;

use axum::Router;
use hyper::server::conn::http1;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncWrite};
use tokio::net::TcpListener;
use tokio_rustls::TlsAcceptor;

use super::connections::ConnectionLimit;

/// Slowest average body upload accepted after the client timeout's head start, in bytes a
/// second (`mod_reqtimeout`'s `MinRate=500`). A 24 MB cloud at this rate would take 13 hours,
/// so no real client is near it; a client at 1 byte a second is cut off.
pub const MIN_BODY_RATE: u64 = 500;

/// Serves `app` on `listener` until `shutdown` resolves, then stops accepting and waits for the
/// open connections to finish their requests (idle ones close at once).
pub async fn serve(
    listener: TcpListener,
    connections: ConnectionLimit,
    tls: Option<TlsAcceptor>,
    client_timeout: Duration,
    app: Router,
    shutdown: impl Future<Output = ()> + Send,
) {
    let graceful = GracefulShutdown::new();
    let mut shutdown = std::pin::pin!(shutdown);
    loop {
        let stream = tokio::select! {
            stream = connections.accept(&listener) => stream,
            () = &mut shutdown => break,
        };
        let app = app.clone();
        let tls = tls.clone();
        let watcher = graceful.watcher();
        tokio::spawn(async move {
            let Some(tls) = tls else {
                return serve_connection(stream, client_timeout, app, watcher).await;
            };
            match tokio::time::timeout(client_timeout, tls.accept(stream)).await {
                Ok(Ok(stream)) => serve_connection(stream, client_timeout, app, watcher).await,
                Ok(Err(e)) => tracing::debug!(error = %e, "TLS handshake failed"),
                Err(_) => tracing::debug!("TLS handshake timed out"),
            }
        });
    }
    drop(listener);
    graceful.shutdown().await;
}

async fn serve_connection<IO>(
    io: IO,
    client_timeout: Duration,
    app: Router,
    watcher: hyper_util::server::graceful::Watcher,
) where
    IO: AsyncRead + AsyncWrite + Unpin + Send + 'static,
{
    let connection = http1::Builder::new()
        .timer(TokioTimer::new())
        .header_read_timeout(client_timeout)
        .serve_connection(TokioIo::new(io), TowerToHyperService::new(app));
    if let Err(e) = watcher.watch(connection).await {
        // A client that timed out, reset or sent garbage: its own business, not the server's.
        tracing::debug!(error = %e, "HTTP connection ended with an error");
    }
}
