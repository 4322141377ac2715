//! graspd: the REST (axum) and gRPC (tonic) transports over one [`service::GraspService`].
//!
//! Start the whole server with [`serve`] on listeners you bound (tests use `127.0.0.1:0`).

pub mod admission;
pub mod config;
pub mod error;
pub mod grpc;
pub mod metrics;
pub mod model;
mod request_id;
pub mod rest;
pub mod service;
pub mod telemetry;
pub mod transport;

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use grasp_core::pipeline::{Limits, Pipeline};
use tokio::net::TcpListener;
use tokio::sync::watch;
use tonic_health::ServingStatus;

pub use config::{Config, LogFormat};
pub use request_id::REQUEST_ID_HEADER;

use crate::metrics::Metrics;
use crate::service::GraspService;
use crate::transport::connections::ConnectionLimit;

/// Streams one gRPC connection may have open at once: far above what the admission queue lets
/// run (`max_concurrent_plans` + `max_queued_plans`), far below what would let one client hold
/// unbounded server state.
pub const GRPC_MAX_STREAMS_PER_CONNECTION: u32 = 64;
/// HTTP/2 PING interval on idle gRPC connections.
pub const GRPC_KEEPALIVE_INTERVAL: Duration = Duration::from_secs(30);
/// How long a keepalive PING may go unanswered before the connection is closed.
pub const GRPC_KEEPALIVE_TIMEOUT: Duration = Duration::from_secs(10);

/// Connections a metrics address holds open at once: a few scrapers, not clients.
pub const METRICS_MAX_CONNECTIONS: usize = 64;

/// The sockets [`serve`] serves on.
#[derive(Debug)]
pub struct Listeners {
    pub http: TcpListener,
    pub grpc: TcpListener,
    /// `/metrics` alone, when it has an address of its own ([`Config::separate_metrics_addr`]);
    /// ignored while metrics are off.
    pub metrics: Option<TcpListener>,
}

impl Listeners {
    /// Binds the addresses of `config`.
    pub async fn bind(config: &Config) -> anyhow::Result<Self> {
        let bind = |what: &'static str, addr: std::net::SocketAddr| async move {
            TcpListener::bind(addr)
                .await
                .with_context(|| format!("binding the {what} address {addr}"))
        };
        let metrics = match config.separate_metrics_addr() {
            Some(addr) => Some(bind("metrics", addr).await?),
            None => None,
        };
        Ok(Self {
            http: bind("HTTP", config.http_addr).await?,
            grpc: bind("gRPC", config.grpc_addr).await?,
            metrics,
        })
    }
}

/// Runs the servers until `shutdown` resolves, then: readiness and gRPC health go NOT_SERVING,
/// all keep serving for `config.shutdown_delay`, then stop accepting and drain in-flight
/// requests for at most `config.shutdown_grace`.
///
/// Returns early with an error if any server fails.
pub async fn serve(
    config: Config,
    listeners: Listeners,
    shutdown: impl Future<Output = ()> + Send,
) -> anyhow::Result<()> {
    let Listeners {
        http: http_listener,
        grpc: grpc_listener,
        metrics: metrics_listener,
    } = listeners;
    let metrics_listener = metrics_listener.filter(|_| config.metrics);
    let http_addr = http_listener.local_addr()?;
    let grpc_addr = grpc_listener.local_addr()?;
    let metrics_addr = metrics_listener
        .as_ref()
        .map(TcpListener::local_addr)
        .transpose()?;
    // Certificates and the token are checked before anything loads: a typo fails at once.
    let tls = config.tls_files();
    let http_tls = tls
        .as_ref()
        .map(transport::tls::http_acceptor)
        .transpose()?;
    let grpc_tls = tls.as_ref().map(transport::tls::grpc_config).transpose()?;
    let token = config.bearer_token();
    if config.shutdown_grace < config.request_timeout {
        tracing::warn!(
            grace_s = config.shutdown_grace.as_secs_f64(),
            request_timeout_s = config.request_timeout.as_secs_f64(),
            "the shutdown grace is shorter than the request timeout: a restart may cut requests off"
        );
    }
    let metrics = Arc::new(Metrics::default());
    let objects = config
        .load_objects()
        .map_err(|e| anyhow::anyhow!("loading the object models: {e}"))?;
    let object_count = objects.len();
    // Parsing and optimizing the plans takes up to seconds: off the async workers, and before
    // either transport reports ready.
    let load_config = config.clone();
    let network = tokio::task::spawn_blocking(move || model::load(&load_config))
        .await
        .context("the model loading task")??;
    let mut pipeline = Pipeline::new(Limits::default());
    if let Some(network) = network {
        pipeline = pipeline.with_network(network);
    }
    metrics.set_model(&pipeline.network_planner_model());
    let service = GraspService::with_objects(pipeline, objects, &config, Arc::clone(&metrics));

    let (health, health_service) = tonic_health::server::health_reporter();
    set_health(&health, ServingStatus::NotServing).await;
    let reflection = config
        .reflection
        .then(|| {
            tonic_reflection::server::Builder::configure()
                .register_encoded_file_descriptor_set(grasp_api::FILE_DESCRIPTOR_SET)
                .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
                .build_v1()
        })
        .transpose()
        .context("building the reflection service")?;

    let (stop_tx, stop_rx) = watch::channel(false);
    let stopped = |mut rx: watch::Receiver<bool>| async move {
        // An error means the sender is gone, which also means stop.
        let _ = rx.wait_for(|stop| *stop).await;
    };

    let app = rest::router(rest::AppState {
        service: service.clone(),
        max_body_bytes: config.max_body_bytes,
        client_timeout: config.client_timeout,
        token: token.clone(),
        metrics: config.metrics && metrics_listener.is_none(),
    });
    let http_connections = ConnectionLimit::new(config.max_connections, config.client_timeout);
    let grpc_connections = ConnectionLimit::new(config.max_connections, config.client_timeout);
    metrics.watch_connections("http", http_connections.clone());
    metrics.watch_connections("grpc", grpc_connections.clone());
    let http_serving = transport::http::serve(
        http_listener,
        http_connections,
        http_tls,
        config.client_timeout,
        app,
        stopped(stop_rx.clone()),
    );
    let mut http = tokio::spawn(async move {
        http_serving.await;
        anyhow::Ok(())
    });
    // Plain HTTP whatever the REST port serves: the address is meant for an internal network.
    let mut metrics_server = tokio::spawn({
        let serving = metrics_listener.map(|listener| {
            let connections = ConnectionLimit::new(METRICS_MAX_CONNECTIONS, config.client_timeout);
            metrics.watch_connections("metrics", connections.clone());
            transport::http::serve(
                listener,
                connections,
                None,
                config.client_timeout,
                rest::metrics_router(Arc::clone(&metrics)),
                stopped(stop_rx.clone()),
            )
        });
        async move {
            if let Some(serving) = serving {
                serving.await;
            }
            anyhow::Ok(())
        }
    });
    let planner = grpc::Planner::server(service.clone(), config.max_body_bytes, token);
    let mut grpc_builder = tonic::transport::Server::builder();
    if let Some(tls) = grpc_tls {
        grpc_builder = grpc_builder
            .tls_config(tls)
            .context("the gRPC TLS configuration")?;
    }
    let grpc_serving = grpc_builder
        // One connection may not open streams without bound: a client multiplexing more
        // calls than this waits for its own streams to finish (HTTP/2 flow control).
        .max_concurrent_streams(Some(GRPC_MAX_STREAMS_PER_CONNECTION))
        .concurrency_limit_per_connection(GRPC_MAX_STREAMS_PER_CONNECTION as usize)
        // Dead peers (a controller that lost power, a NAT that forgot the flow) are noticed
        // and their connections closed instead of held open forever.
        .http2_keepalive_interval(Some(GRPC_KEEPALIVE_INTERVAL))
        .http2_keepalive_timeout(Some(GRPC_KEEPALIVE_TIMEOUT))
        .layer(tower::util::MapResponseLayer::new(
            grpc::oversize_is_resource_exhausted::<tonic::body::Body>,
        ))
        .add_service(health_service)
        .add_optional_service(reflection)
        .add_service(planner)
        .serve_with_incoming_shutdown(grpc_connections.incoming(grpc_listener), stopped(stop_rx));
    let mut grpc = tokio::spawn(async move { grpc_serving.await.map_err(anyhow::Error::from) });

    // The registration models' PPF tables are built off the request path; a request that
    // arrives first builds (and waits for) its own model once.
    if config.warm_models {
        let warming = service.clone();
        tokio::spawn(async move {
            if let Err(e) = warming.warm_models().await {
                tracing::error!(error = %e, "building the registration models failed");
            }
        });
    }
    // The pipeline is built and its network (if any) loaded, so both transports may take traffic.
    service.set_ready(true);
    set_health(&health, ServingStatus::Serving).await;
    tracing::info!(%http_addr, %grpc_addr, metrics_addr = ?metrics_addr, tls = tls.is_some(), token = config.bearer_token().is_some(),
        max_body_bytes = config.max_body_bytes, max_concurrent_plans = config.max_concurrent_plans,
        max_connections = config.max_connections, objects = object_count, "graspd ready");

    let early = tokio::select! {
        () = shutdown => None,
        r = &mut http => Some(("http", r.map_err(anyhow::Error::from).and_then(|r| r))),
        r = &mut grpc => Some(("grpc", r.map_err(anyhow::Error::from).and_then(|r| r))),
        r = &mut metrics_server, if metrics_addr.is_some() =>
            Some(("metrics", r.map_err(anyhow::Error::from).and_then(|r| r))),
    };
    service.set_ready(false);
    set_health(&health, ServingStatus::NotServing).await;
    if let Some((which, result)) = early {
        let _ = stop_tx.send(true);
        http.abort();
        grpc.abort();
        metrics_server.abort();
        return result
            .and_then(|()| Err(anyhow::anyhow!("server stopped unexpectedly")))
            .with_context(|| format!("the {which} server"));
    }
    // Readiness is already down: whoever routes by it stops sending while both servers still
    // answer, so the requests routed meanwhile are served instead of refused at a closed port.
    if !config.shutdown_delay.is_zero() {
        tracing::info!(
            delay_s = config.shutdown_delay.as_secs_f64(),
            "shutting down: not ready, still serving"
        );
        tokio::time::sleep(config.shutdown_delay).await;
    }
    let _ = stop_tx.send(true);
    tracing::info!(
        grace_s = config.shutdown_grace.as_secs_f64(),
        "shutting down: draining"
    );
    let drained = tokio::time::timeout(config.shutdown_grace, async {
        tokio::join!(&mut http, &mut grpc, &mut metrics_server)
    })
    .await;
    match drained {
        Ok((h, g, m)) => {
            h.context("http server task")?.context("http server")?;
            g.context("grpc server task")?.context("grpc server")?;
            m.context("metrics server task")?
                .context("metrics server")?;
            tracing::info!("shut down cleanly");
        }
        Err(_) => {
            http.abort();
            grpc.abort();
            metrics_server.abort();
            // Non-zero, so a supervisor sees that requests were cut off.
            anyhow::bail!(
                "the drain took longer than the {:.0} s grace period; in-flight requests were dropped",
                config.shutdown_grace.as_secs_f64()
            );
        }
    }
    Ok(())
}

async fn set_health(reporter: &tonic_health::server::HealthReporter, status: ServingStatus) {
    reporter
        .set_service_status(grasp_api::SERVICE_NAME, status)
        .await;
    // The empty name is the server as a whole (gRPC health checking protocol).
    reporter.set_service_status("", status).await;
}

/// Resolves on SIGTERM or SIGINT (Ctrl-C).
pub async fn shutdown_signal() {
    let ctrl_c = async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => tracing::info!("SIGINT received"),
        () = term => tracing::info!("SIGTERM received"),
    }
}
