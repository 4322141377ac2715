//! `graspd`: binds the REST, gRPC (and metrics) ports and serves until SIGTERM/SIGINT.

use clap::Parser;
use grasp_server::{Config, Listeners, serve, shutdown_signal, telemetry};

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let config = Config::parse();
    let telemetry = telemetry::init(&config)?;
    let listeners = Listeners::bind(&config).await?;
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
    let served = serve(config, listeners, async {
        let _ = first_rx.await;
    })
    .await;
    // After the drain, so the spans of the last requests are among those sent; on an error
    // too, since the spans before it explain it.
    telemetry.shutdown().await;
    served
}

/// Exit status after a second signal: 128 + SIGINT, what shells report for an interrupted job.
const EXIT_SECOND_SIGNAL: i32 = 130;
