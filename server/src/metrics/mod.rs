//! The server's metrics, kept in a `prometheus-client` registry and rendered as OpenMetrics
//! text: requests by transport, route and status with their latency, each stage's time in plan,
//! evaluate and register, the calls running and waiting for a slot, refusals by error code, open
//! connections per port, the build and the served model, and the process's own resources.

mod labels;
mod process;

use std::sync::Mutex;

use grasp_core::pipeline::ModelInfo;
use grasp_core::report::Timings;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::Histogram;
use prometheus_client::registry::{Registry, Unit};

use crate::transport::connections::ConnectionLimit;
pub use labels::Operation;
use labels::{
    BuildLabels, ModelLabels, PortLabels, RejectionLabels, RequestLabels, RouteLabels, StageLabels,
};

/// What `/metrics` answers with (OpenMetrics 1.0, which Prometheus asks for first).
pub const CONTENT_TYPE: &str = "application/openmetrics-text; version=1.0.0; charset=utf-8";

/// Upper bounds (s) of the request latency buckets: the Prometheus client libraries' default
/// buckets (5 ms .. 10 s) plus 30 s, the default request timeout.
pub const LATENCY_BUCKETS_S: [f64; 12] = [
    0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0,
];

/// Upper bounds (s) of the stage time buckets: the same 1-2.5-5 steps, started a decade
/// lower because stages are a few milliseconds each (docs/BENCHMARKS.md measures decode at
/// 0.8 ms and the slowest stage, candidates, at 41 ms on a full frame), up to 10 s, a stage that
/// alone takes a third of the default request timeout.
pub const STAGE_BUCKETS_S: [f64; 14] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0,
];

type HistogramFamily<L> = Family<L, Histogram, fn() -> Histogram>;

fn latency_histogram() -> Histogram {
    Histogram::new(LATENCY_BUCKETS_S)
}

fn stage_histogram() -> Histogram {
    Histogram::new(STAGE_BUCKETS_S)
}

#[derive(Debug)]
pub struct Metrics {
    registry: Registry,
    requests: Family<RequestLabels, Counter>,
    request_duration: HistogramFamily<RouteLabels>,
    stage_duration: HistogramFamily<StageLabels>,
    rejections: Family<RejectionLabels, Counter>,
    plans_in_flight: Gauge,
    plans_queued: Gauge,
    open_connections: Family<PortLabels, Gauge>,
    /// Each listening port's connection limit, read into `open_connections` when rendered.
    connections: Mutex<Vec<(&'static str, ConnectionLimit)>>,
    model: Family<ModelLabels, Gauge>,
}

/// Decrements the in-flight gauge when dropped (when the blocking plan really finishes).
#[derive(Debug)]
pub struct InFlight(Gauge);

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.dec();
    }
}

impl Default for Metrics {
    fn default() -> Self {
        Self::new()
    }
}

impl Metrics {
    pub fn new() -> Self {
        let mut registry = Registry::default();
        let requests = Family::default();
        registry.register(
            "graspd_requests",
            "Requests by transport, route and status",
            requests.clone(),
        );
        let request_duration = HistogramFamily::new_with_constructor(latency_histogram as _);
        registry.register_with_unit(
            "graspd_request_duration",
            "Request latency by transport and route",
            Unit::Seconds,
            request_duration.clone(),
        );
        let stage_duration = HistogramFamily::new_with_constructor(stage_histogram as _);
        registry.register_with_unit(
            "graspd_stage_duration",
            "Time of each stage of the plans, evaluations and registrations that finished",
            Unit::Seconds,
            stage_duration.clone(),
        );
        let rejections = Family::default();
        registry.register(
            "graspd_rejections",
            "Plan, evaluate and register calls answered with an error, by its code (the REST \
             body's error.code, the gRPC grasp-error-code)",
            rejections.clone(),
        );
        let plans_in_flight = Gauge::default();
        registry.register(
            "graspd_plans_in_flight",
            "Plans, evaluations and registrations being computed now",
            plans_in_flight.clone(),
        );
        let plans_queued = Gauge::default();
        registry.register(
            "graspd_plans_queued",
            "Plans, evaluations and registrations waiting for a slot (at most --max-queued-plans)",
            plans_queued.clone(),
        );
        let open_connections = Family::default();
        registry.register(
            "graspd_open_connections",
            "Connections open on each port (at most --max-connections on http and grpc)",
            open_connections.clone(),
        );
        let build = Family::<BuildLabels, Gauge>::default();
        build
            .get_or_create(&BuildLabels {
                version: env!("CARGO_PKG_VERSION"),
                rustc: env!("GRASPD_RUSTC_VERSION"),
            })
            .set(1);
        registry.register("graspd_build_info", "The graspd build, always 1", build);
        let model = Family::default();
        registry.register(
            "graspd_model_info",
            "The model that answers `planner: network` (fallback: the geometric planner, as no \
             network is loaded), always 1",
            model.clone(),
        );
        process::register(&mut registry);
        Self {
            registry,
            requests,
            request_duration,
            stage_duration,
            rejections,
            plans_in_flight,
            plans_queued,
            open_connections,
            connections: Mutex::default(),
            model,
        }
    }

    /// Records one finished request. `transport` is `http` or `grpc`; `error_code` is the code
    /// of the error a plan, evaluate or register call was answered with, if any.
    pub fn observe(
        &self,
        transport: &'static str,
        route: &str,
        status: &str,
        error_code: Option<&'static str>,
        seconds: f64,
    ) {
        self.requests
            .get_or_create(&RequestLabels {
                transport,
                route: route.to_owned(),
                status: status.to_owned(),
            })
            .inc();
        self.request_duration
            .get_or_create(&RouteLabels {
                transport,
                route: route.to_owned(),
            })
            .observe(seconds);
        if let Some(reason) = error_code {
            self.rejections
                .get_or_create(&RejectionLabels { reason })
                .inc();
        }
    }

    /// Records the stage times of one finished call, each stage once (a stage that ran several
    /// times counts with its total).
    pub fn observe_stages(&self, operation: Operation, timings: &Timings) {
        let mut seen: Vec<&'static str> = Vec::new();
        for (stage, _) in timings.iter() {
            if seen.contains(&stage) {
                continue;
            }
            seen.push(stage);
            let ms = timings.get(stage).unwrap_or_default();
            self.stage_duration
                .get_or_create(&StageLabels {
                    route: operation.label(),
                    stage,
                })
                .observe(ms / 1e3);
        }
    }

    pub fn plan_started(&self) -> InFlight {
        self.plans_in_flight.inc();
        InFlight(self.plans_in_flight.clone())
    }

    pub fn plans_in_flight(&self) -> i64 {
        self.plans_in_flight.get()
    }

    /// The gauge of calls waiting for a slot, for the admission queue to keep.
    pub fn plans_queued(&self) -> &Gauge {
        &self.plans_queued
    }

    /// Reports `limit`'s open connections as `graspd_open_connections{port="<port>"}`.
    pub fn watch_connections(&self, port: &'static str, limit: ConnectionLimit) {
        self.connections
            .lock()
            // A poisoned lock only means another thread panicked while pushing a port.
            .unwrap_or_else(|p| p.into_inner())
            .push((port, limit));
    }

    /// Reports `model` as the served model (`graspd_model_info`), replacing any before it.
    pub fn set_model(&self, model: &ModelInfo) {
        let ModelInfo {
            name,
            version,
            params: _,
            fallback,
        } = model;
        self.model.clear();
        self.model
            .get_or_create(&ModelLabels {
                name: name.clone(),
                version: version.clone(),
                fallback: *fallback,
            })
            .set(1);
    }

    /// The OpenMetrics text of every metric, the process's sampled now.
    pub fn render(&self) -> String {
        for (port, limit) in self
            .connections
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .iter()
        {
            let open = i64::try_from(limit.open()).unwrap_or(i64::MAX);
            self.open_connections
                .get_or_create(&PortLabels { port })
                .set(open);
        }
        let mut out = String::new();
        // Writing to a String cannot fail, and no metric here fails to encode otherwise.
        if let Err(e) = prometheus_client::encoding::text::encode(&mut out, &self.registry) {
            tracing::error!(error = %e, "encoding the metrics failed");
        }
        out
    }
}

#[cfg(test)]
mod tests;
