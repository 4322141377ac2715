//! `graspd`: binds the REST and gRPC ports and serves until SIGTERM/SIGINT.

use anyhow::Context;
use clap::Parser;
use grasp_server::{Config, init_tracing, serve, shutdown_signal};
use tokio::net::TcpListener;

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let config = Config::parse();
    init_tracing(config.log_format);
    let http = TcpListener::bind(config.http_addr)
        .await
        .with_context(|| format!("binding the HTTP address {}", config.http_addr))?;
    let grpc = TcpListener::bind(config.grpc_addr)
        .await
        .with_context(|| format!("binding the gRPC address {}", config.grpc_addr))?;
    // The first SIGTERM/SIGINT starts the drain; a second one means the operator will not wait
    // for it: exit at once, non-zero (as a shell's Ctrl-C twice does).
    let (first_tx, first_rx) = tokio::sync::oneshot::channel::<()>();
    tokio::spawn(async move {
        shutdown_signal().await;
        let _ = first_tx.send(());
        shutdown_signal().await;
        tracing::warn!("second signal: exiting without finishing the drain");
        std::process::exit(EXIT_SECOND_SIGNAL);
    });
    serve(config, http, grpc, async {
        let _ = first_rx.await;
    })
    .await
}

/// Exit status after a second signal: 128 + SIGINT, what shells report for an interrupted job.
const EXIT_SECOND_SIGNAL: i32 = 130;
