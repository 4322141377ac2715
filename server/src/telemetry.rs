//! Logs, and optionally traces exported over OTLP/gRPC: the `http` and `grpc` request spans
//! become server spans (continuing a caller's W3C trace context), each plan, evaluation and
//! registration a child span, and each of its stages a child of that.
//!
//! Export is off unless an endpoint is named, by `--otlp-endpoint` or by the OpenTelemetry
//! environment (`OTEL_EXPORTER_OTLP_TRACES_ENDPOINT`, `OTEL_EXPORTER_OTLP_ENDPOINT`); the rest of
//! that environment (`OTEL_SERVICE_NAME`, `OTEL_RESOURCE_ATTRIBUTES`, `OTEL_TRACES_SAMPLER`,
//! `OTEL_BSP_*`, `OTEL_EXPORTER_OTLP_HEADERS`, ...) is read by the SDK as it documents.

use std::time::{Duration, SystemTime};

use anyhow::Context as _;
use axum::http::HeaderMap;
use grasp_core::report::Timings;
use opentelemetry::propagation::{Extractor, TextMapPropagator};
use opentelemetry::trace::{Span as _, Status, TraceContextExt, Tracer as _, TracerProvider as _};
use opentelemetry::{Context, KeyValue, global};
use opentelemetry_otlp::WithExportConfig;
use opentelemetry_sdk::Resource;
use opentelemetry_sdk::propagation::TraceContextPropagator;
use opentelemetry_sdk::resource::{EnvResourceDetector, TelemetryResourceDetector};
use opentelemetry_sdk::trace::SdkTracerProvider;
use tracing_opentelemetry::OpenTelemetrySpanExt;
use tracing_subscriber::filter::{EnvFilter, LevelFilter, Targets};
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;
use tracing_subscriber::{Layer, fmt};

use crate::config::{Config, LogFormat};

/// `service.name` unless `OTEL_SERVICE_NAME` or `OTEL_RESOURCE_ATTRIBUTES` name another.
pub const DEFAULT_SERVICE_NAME: &str = "graspd";

/// The instrumentation scope of the spans graspd makes itself (the stages).
const SCOPE: &str = "graspd";

/// The target of spans that are logged but never exported (probes, scrapes).
pub const UNTRACED: &str = "grasp_server::untraced";

/// How long shutdown waits for the last spans to reach the collector: a collector that is down
/// must not hold up the exit much longer than the drain itself.
pub const FLUSH_TIMEOUT: Duration = Duration::from_secs(5);

/// The installed exporter, if any; [`Telemetry::shutdown`] sends what is still queued.
#[derive(Debug)]
pub struct Telemetry {
    provider: Option<SdkTracerProvider>,
}

impl Telemetry {
    /// Exports the spans still queued and stops the exporter, for at most [`FLUSH_TIMEOUT`].
    pub async fn shutdown(self) {
        let Some(provider) = self.provider else {
            return;
        };
        // The SDK blocks until its exporting thread is done, and that thread's gRPC calls run on
        // this runtime: blocking a worker of it could starve them.
        let done =
            tokio::task::spawn_blocking(move || provider.shutdown_with_timeout(FLUSH_TIMEOUT))
                .await;
        match done {
            Ok(Ok(())) => tracing::info!("traces flushed"),
            Ok(Err(e)) => tracing::warn!(error = %e, "flushing the last traces failed"),
            Err(e) => tracing::warn!(error = %e, "the trace flush task failed"),
        }
    }
}

/// Where traces go: `flag` (`--otlp-endpoint`), else the endpoint the OpenTelemetry environment
/// names (read through `env`), the traces' own before the general one as the specification
/// orders them. `None`: no export, also when `OTEL_SDK_DISABLED=true` or
/// `OTEL_TRACES_EXPORTER=none`, the specification's off switches.
pub fn export_target(
    flag: Option<&str>,
    env: impl Fn(&str) -> Option<String>,
) -> Option<ExportTarget> {
    let set = |name: &str| env(name).filter(|v| !v.trim().is_empty());
    let is =
        |name: &str, value: &str| set(name).is_some_and(|v| v.trim().eq_ignore_ascii_case(value));
    if is("OTEL_SDK_DISABLED", "true") || is("OTEL_TRACES_EXPORTER", "none") {
        return None;
    }
    if let Some(endpoint) = flag.filter(|f| !f.is_empty()) {
        return Some(ExportTarget {
            endpoint: endpoint.to_owned(),
            source: "--otlp-endpoint",
        });
    }
    [
        "OTEL_EXPORTER_OTLP_TRACES_ENDPOINT",
        "OTEL_EXPORTER_OTLP_ENDPOINT",
    ]
    .into_iter()
    .find_map(|source| {
        Some(ExportTarget {
            endpoint: set(source)?,
            source,
        })
    })
}

/// The collector [`export_target`] chose, and what named it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportTarget {
    pub endpoint: String,
    pub source: &'static str,
}

/// Installs the global subscriber: log lines as `config.log_format` says, filtered by
/// `RUST_LOG` (default `info`), and with an export target the OpenTelemetry layer over
/// graspd's own spans. Must run inside the Tokio runtime the exporter's gRPC client uses.
pub fn init(config: &Config) -> anyhow::Result<Telemetry> {
    let target = export_target(config.otlp_endpoint.as_deref(), |name| {
        std::env::var(name).ok()
    });
    let provider = target.as_ref().map(provider).transpose()?;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let logs = match config.log_format {
        LogFormat::Json => fmt::layer().json().boxed(),
        LogFormat::Pretty => fmt::layer().boxed(),
    };
    // Spans are exported whatever RUST_LOG keeps in the logs (a quiet log must not cut traces
    // off), but only graspd's own: the transports' libraries have spans of their own that
    // would drown a trace in connection bookkeeping.
    let traces = provider.as_ref().map(|p| {
        tracing_opentelemetry::layer()
            .with_tracer(p.tracer(SCOPE))
            // A request moves between the runtime's workers: the thread it was created on
            // says nothing about it.
            .with_threads(false)
            .with_filter(
                Targets::new()
                    .with_target("grasp_server", LevelFilter::INFO)
                    .with_target(UNTRACED, LevelFilter::OFF),
            )
    });
    tracing_subscriber::registry()
        .with(logs.with_filter(filter))
        .with(traces)
        .try_init()
        .context("installing the tracing subscriber")?;
    if let (Some(provider), Some(target)) = (&provider, &target) {
        global::set_tracer_provider(provider.clone());
        tracing::info!(endpoint = %target.endpoint, from = target.source, "exporting traces over OTLP/gRPC");
    }
    Ok(Telemetry { provider })
}

fn provider(target: &ExportTarget) -> anyhow::Result<SdkTracerProvider> {
    let exporter = opentelemetry_otlp::SpanExporter::builder()
        .with_tonic()
        .with_endpoint(&target.endpoint)
        .build()
        .with_context(|| {
            format!(
                "the OTLP trace exporter to {} ({})",
                target.endpoint, target.source
            )
        })?;
    // The batch processor exports from a thread of its own: a slow or absent collector costs
    // a request nothing but a place in a bounded queue (spans past it are dropped).
    Ok(SdkTracerProvider::builder()
        .with_batch_exporter(exporter)
        .with_resource(resource())
        .build())
}

/// `service.name` graspd unless the environment names the service: the SDK's own default
/// (`unknown_service`) would hide which service a span came from.
fn resource() -> Resource {
    let mut builder = Resource::builder_empty()
        .with_service_name(DEFAULT_SERVICE_NAME)
        .with_detectors(&[
            Box::new(TelemetryResourceDetector),
            Box::new(EnvResourceDetector::new()),
        ]);
    if let Some(name) = std::env::var("OTEL_SERVICE_NAME")
        .ok()
        .filter(|n| !n.trim().is_empty())
    {
        builder = builder.with_service_name(name);
    }
    builder.build()
}

/// Reads W3C trace context (`traceparent`, `tracestate`) from HTTP headers or gRPC metadata
/// (which tonic keeps as HTTP headers).
struct Headers<'a>(&'a HeaderMap);

impl Extractor for Headers<'_> {
    fn get(&self, key: &str) -> Option<&str> {
        self.0.get(key).and_then(|v| v.to_str().ok())
    }

    fn keys(&self) -> Vec<&str> {
        self.0.keys().map(|k| k.as_str()).collect()
    }
}

/// The caller's trace context in `headers` (an empty context without a valid `traceparent`).
pub fn remote_context(headers: &HeaderMap) -> Context {
    TraceContextPropagator::new().extract(&Headers(headers))
}

/// Makes `span` a server span named `name` continuing the caller's trace in `headers`. Without
/// the OpenTelemetry layer it does nothing.
pub fn serve_span(span: &tracing::Span, name: String, headers: &HeaderMap) {
    let remote = remote_context(headers);
    if remote.span().span_context().is_valid() {
        // An error means no OpenTelemetry layer is installed: there is no export to join.
        let _ = span.set_parent(remote);
    }
    span.context().span().update_name(name);
}

/// Records an HTTP response's status on its server span; 5xx marks it failed (a 4xx is the
/// caller's error, not the server's, as the HTTP semantic conventions say).
pub fn http_status(span: &tracing::Span, status: u16) {
    span.set_attribute("http.response.status_code", i64::from(status));
    if status >= 500 {
        span.set_status(Status::error(format!("HTTP {status}")));
    }
}

/// Records a gRPC call (`route`: `/package.Service/Method`) and its status on its server span;
/// the codes the gRPC semantic conventions count as server errors mark it failed.
pub fn grpc_status(span: &tracing::Span, route: &str, code: tonic::Code) {
    use tonic::Code::*;
    span.set_attribute("rpc.system", "grpc");
    if let Some((service, method)) = route.trim_start_matches('/').split_once('/') {
        span.set_attribute("rpc.service", service.to_owned());
        span.set_attribute("rpc.method", method.to_owned());
    }
    span.set_attribute("rpc.grpc.status_code", code as i64);
    if matches!(
        code,
        Unknown | DeadlineExceeded | Unimplemented | Internal | Unavailable | DataLoss
    ) {
        span.set_status(Status::error(format!("{code:?}")));
    }
}

/// When the blocking work of a call ran: from its start (the request's conversion from the
/// wire), through the core call's start, to its end.
#[derive(Debug, Clone, Copy)]
pub struct Ran {
    started: SystemTime,
    core_started: SystemTime,
    finished: SystemTime,
}

impl Ran {
    /// Runs `convert` then `core` on its result, noting when each started and when `core`
    /// ended.
    pub fn measure<R, T, E>(
        convert: impl FnOnce() -> Result<R, E>,
        core: impl FnOnce(R) -> Result<T, E>,
    ) -> Result<(T, Ran), E> {
        let started = SystemTime::now();
        let request = convert()?;
        let core_started = SystemTime::now();
        let out = core(request)?;
        Ok((
            out,
            Ran {
                started,
                core_started,
                finished: SystemTime::now(),
            },
        ))
    }
}

/// Exports the work of one call as a span `operation` under the current span (the request's),
/// with `attributes`, and one child span per stage of `timings`. Nothing is built unless the
/// current span is sampled, so a server without export pays one lookup.
///
/// The core reports how long each stage took, not when it started (it stays a synchronous
/// library with no tracing of its own); its stages run one after another, so each is placed
/// where the one before it ended, from the core call's start. The little the core does
/// between stages (validation, assembling the response) is not timed, so a stage may show up
/// to that much early, never longer than it took.
pub fn export_work(
    operation: &'static str,
    ran: &Ran,
    timings: &Timings,
    attributes: impl FnOnce() -> Vec<KeyValue>,
) {
    let parent = tracing::Span::current().context();
    if !parent.span().span_context().is_sampled() {
        return;
    }
    let tracer = global::tracer(SCOPE);
    let work = tracer
        .span_builder(operation)
        .with_start_time(ran.started)
        .with_attributes(attributes())
        .start_with_context(&tracer, &parent);
    let work = parent.with_span(work);
    let mut at = ran.core_started;
    for (stage, ms) in timings.iter() {
        let end = (at + Duration::from_secs_f64(ms.max(0.0) / 1e3)).min(ran.finished);
        tracer
            .span_builder(stage)
            .with_start_time(at)
            .start_with_context(&tracer, &work)
            .end_with_timestamp(end);
        at = end;
    }
    work.span().end_with_timestamp(ran.finished);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(vars: Vec<(&'static str, &'static str)>) -> impl Fn(&str) -> Option<String> {
        move |name| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| (*v).to_owned())
        }
    }

    fn target(endpoint: &str, source: &'static str) -> Option<ExportTarget> {
        Some(ExportTarget {
            endpoint: endpoint.into(),
            source,
        })
    }

    #[test]
    fn export_is_off_unless_an_endpoint_is_named_and_the_flag_wins() {
        assert_eq!(export_target(None, env(vec![])), None);
        let general = ("OTEL_EXPORTER_OTLP_ENDPOINT", "http://general:4317");
        let traces = ("OTEL_EXPORTER_OTLP_TRACES_ENDPOINT", "http://traces:4317");
        assert_eq!(
            export_target(None, env(vec![("OTEL_EXPORTER_OTLP_ENDPOINT", " ")])),
            None
        );
        assert_eq!(
            export_target(None, env(vec![("OTEL_SERVICE_NAME", "cell-3")])),
            None,
            "naming the service alone exports nothing"
        );
        assert_eq!(
            export_target(None, env(vec![general])),
            target("http://general:4317", general.0)
        );
        assert_eq!(
            export_target(None, env(vec![general, traces])),
            target("http://traces:4317", traces.0)
        );
        assert_eq!(
            export_target(Some("http://flag:4317"), env(vec![general, traces])),
            target("http://flag:4317", "--otlp-endpoint")
        );
        for off in [
            ("OTEL_SDK_DISABLED", "TRUE"),
            ("OTEL_TRACES_EXPORTER", "none"),
        ] {
            assert_eq!(
                export_target(Some("http://flag:4317"), env(vec![off, general])),
                None,
                "{off:?}"
            );
        }
    }

    #[test]
    fn a_traceparent_header_is_the_remote_parent() {
        let mut headers = HeaderMap::new();
        headers.insert(
            "traceparent",
            "00-0af7651916cd43dd8448eb211c80319c-b7ad6b7169203331-01"
                .parse()
                .unwrap(),
        );
        headers.insert("tracestate", "cell=3".parse().unwrap());
        let cx = remote_context(&headers);
        let span = cx.span();
        let remote = span.span_context();
        assert!(remote.is_valid() && remote.is_remote() && remote.is_sampled());
        assert_eq!(
            remote.trace_id().to_string(),
            "0af7651916cd43dd8448eb211c80319c"
        );
        assert_eq!(remote.span_id().to_string(), "b7ad6b7169203331");
        assert_eq!(remote.trace_state().get("cell"), Some("3"));
        let mut bad = HeaderMap::new();
        bad.insert("traceparent", "00-zz-b7ad6b7169203331-01".parse().unwrap());
        assert!(!remote_context(&bad).span().span_context().is_valid());
        assert!(
            !remote_context(&HeaderMap::new())
                .span()
                .span_context()
                .is_valid()
        );
    }
}
