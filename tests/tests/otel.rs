//! Trace export over OTLP/gRPC from a real `graspd` process: a fake collector on loopback
//! receives the spans of one plan over REST and one over gRPC, each continuing the trace its
//! caller named in `traceparent`, with the pipeline's stages as children, flushed at SIGTERM.

use std::collections::HashMap;
use std::io::BufRead;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use grasp_e2e::scene;
use opentelemetry_proto::tonic::collector::trace::v1::trace_service_server::{
    TraceService, TraceServiceServer,
};
use opentelemetry_proto::tonic::collector::trace::v1::{
    ExportTraceServiceRequest, ExportTraceServiceResponse,
};
use opentelemetry_proto::tonic::common::v1::KeyValue;
use opentelemetry_proto::tonic::common::v1::any_value::Value as AnyValue;
use opentelemetry_proto::tonic::trace::v1::span::SpanKind;
use tokio_stream::wrappers::TcpListenerStream;

/// What the collector received: each span with its resource's `service.name`.
#[derive(Debug, Default, Clone)]
struct Received(Arc<Mutex<Vec<(String, Span)>>>);

type Span = opentelemetry_proto::tonic::trace::v1::Span;

#[tonic::async_trait]
impl TraceService for Received {
    async fn export(
        &self,
        request: tonic::Request<ExportTraceServiceRequest>,
    ) -> Result<tonic::Response<ExportTraceServiceResponse>, tonic::Status> {
        let mut received = self.0.lock().expect("collector lock");
        for resource_spans in request.into_inner().resource_spans {
            let service = resource_spans
                .resource
                .as_ref()
                .and_then(|r| string(&r.attributes, "service.name"))
                .unwrap_or_default();
            for scope in resource_spans.scope_spans {
                for span in scope.spans {
                    received.push((service.clone(), span));
                }
            }
        }
        Ok(tonic::Response::new(ExportTraceServiceResponse {
            partial_success: None,
        }))
    }
}

fn attribute<'a>(attributes: &'a [KeyValue], key: &str) -> Option<&'a AnyValue> {
    attributes
        .iter()
        .find(|kv| kv.key == key)
        .and_then(|kv| kv.value.as_ref()?.value.as_ref())
}

fn string(attributes: &[KeyValue], key: &str) -> Option<String> {
    match attribute(attributes, key)? {
        AnyValue::StringValue(s) => Some(s.clone()),
        _ => None,
    }
}

fn int(attributes: &[KeyValue], key: &str) -> Option<i64> {
    match attribute(attributes, key)? {
        AnyValue::IntValue(i) => Some(*i),
        _ => None,
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A `graspd` process, killed if the test ends without stopping it.
struct Graspd(Option<Child>);

impl Drop for Graspd {
    fn drop(&mut self) {
        if let Some(mut child) = self.0.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Starts `graspd` on loopback ports of the OS's choosing, exporting to `collector`; returns
/// the process and its REST and gRPC addresses, read from its "graspd ready" log line.
fn start_graspd(collector: &str) -> (Graspd, String, String) {
    let mut command = Command::new(grasp_e2e::graspd());
    command
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .args(["--http-addr", "127.0.0.1:0", "--grpc-addr", "127.0.0.1:0"])
        .args(["--log-format", "json", "--warm-models", "false"])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    // Only what the test sets: a developer's own graspd or OpenTelemetry settings stay out.
    for (name, _) in std::env::vars_os() {
        let name_str = name.to_string_lossy();
        if name_str.starts_with("OTEL_") || name_str.starts_with("GRASPD_") {
            command.env_remove(name);
        }
    }
    // The standard variable (not --otlp-endpoint), as a deployment's environment names it.
    command.env("OTEL_EXPORTER_OTLP_ENDPOINT", collector);
    // No export before shutdown: every span the collector gets, the shutdown flush sent.
    command.env("OTEL_BSP_SCHEDULE_DELAY", "600000");
    command.env("RUST_LOG", "info");
    let mut child = command.spawn().expect("graspd starts");
    let stdout = child.stdout.take().expect("graspd's stdout");
    let child = Graspd(Some(child));
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut tx = Some(tx);
        // Read to the end, so graspd never blocks on a full pipe.
        for line in std::io::BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            let Ok(log) = serde_json::from_str::<serde_json::Value>(&line) else {
                continue;
            };
            let fields = &log["fields"];
            if fields["message"] == "graspd ready"
                && let Some(tx) = tx.take()
            {
                let addr = |key: &str| fields[key].as_str().unwrap_or_default().to_owned();
                let _ = tx.send((addr("http_addr"), addr("grpc_addr")));
            }
        }
    });
    let (http, grpc) = rx
        .recv_timeout(Duration::from_secs(60))
        .expect("graspd logged that it is ready");
    (child, format!("http://{http}"), format!("http://{grpc}"))
}

/// Sends SIGTERM (through the shell's `kill`, present wherever a shell is) and waits, bounded,
/// for a clean exit.
fn stop(mut graspd: Graspd) {
    let child = graspd.0.as_mut().expect("a running graspd");
    let status = Command::new("sh")
        .args(["-c", &format!("kill -TERM {}", child.id())])
        .status()
        .expect("sh runs");
    assert!(status.success());
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if let Some(status) = child.try_wait().expect("graspd's status") {
            assert!(status.success(), "graspd exited with {status}");
            return;
        }
        assert!(
            Instant::now() < deadline,
            "graspd did not exit within 30 s of SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

const REST_TRACE: &str = "0af7651916cd43dd8448eb211c80319c";
const REST_PARENT: &str = "b7ad6b7169203331";
const GRPC_TRACE: &str = "4bf92f3577b34da6a3ce929d0e0e4736";
const GRPC_PARENT: &str = "00f067aa0ba902b7";

/// Stages every plan of the test scene runs, whichever planner answers.
const STAGES: [&str; 4] = ["decode", "normals", "candidates", "scene_filter"];

/// The spans of one trace, checked: a server span named `name` whose parent is the caller's
/// span, carrying the caller's `trace_state`, a `plan` span under it with the grasp count and
/// points, and each of [`STAGES`] under that, within its time.
fn check_trace(
    spans: &[(String, Span)],
    (trace, parent, trace_state): (&str, &str, &str),
    name: &str,
) {
    let in_trace: Vec<&(String, Span)> = spans
        .iter()
        .filter(|(_, s)| hex(&s.trace_id) == trace)
        .collect();
    let names: Vec<&str> = in_trace.iter().map(|(_, s)| s.name.as_str()).collect();
    let server = in_trace
        .iter()
        .map(|(_, s)| s)
        .find(|s| hex(&s.parent_span_id) == parent)
        .unwrap_or_else(|| panic!("no span of trace {trace:?} under {parent}: {names:?}"));
    assert_eq!(server.name, name);
    assert_eq!(server.trace_state, trace_state, "{server:?}");
    assert_eq!(server.kind, SpanKind::Server as i32, "{server:?}");
    assert!(
        string(&server.attributes, "request_id").is_some_and(|id| !id.is_empty()),
        "{server:?}"
    );
    let children = |of: &Span| -> HashMap<String, Span> {
        in_trace
            .iter()
            .filter(|(_, s)| s.parent_span_id == of.span_id)
            .map(|(_, s)| (s.name.clone(), s.clone()))
            .collect()
    };
    let under_server = children(server);
    let plan = under_server
        .get("plan")
        .unwrap_or_else(|| panic!("no plan span under {name}: {names:?}"));
    assert!(
        int(&plan.attributes, "graspd.grasps").unwrap_or(0) > 0,
        "{plan:?}"
    );
    assert!(
        int(&plan.attributes, "graspd.points.used").unwrap_or(0) > 0,
        "{plan:?}"
    );
    assert!(
        int(&plan.attributes, "graspd.points.input").unwrap_or(0) > 0,
        "{plan:?}"
    );
    let stages = children(plan);
    for stage in STAGES {
        let span = stages
            .get(stage)
            .unwrap_or_else(|| panic!("no {stage} span under plan: {names:?}"));
        assert!(
            plan.start_time_unix_nano <= span.start_time_unix_nano
                && span.start_time_unix_nano <= span.end_time_unix_nano
                && span.end_time_unix_nano <= plan.end_time_unix_nano,
            "{stage} {span:?} outside plan {plan:?}"
        );
    }
    for (service, span) in &in_trace {
        assert_eq!(service, "graspd", "{span:?}");
    }
}

#[tokio::test]
async fn spans_of_plans_over_both_transports_reach_the_collector_under_the_callers_trace() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("bind the collector");
    let collector = format!("http://{}", listener.local_addr().expect("addr"));
    let received = Received::default();
    tokio::spawn(
        tonic::transport::Server::builder()
            .add_service(TraceServiceServer::new(received.clone()))
            .serve_with_incoming(TcpListenerStream::new(listener)),
    );
    let (graspd, http, grpc) = tokio::task::spawn_blocking(move || start_graspd(&collector))
        .await
        .expect("start graspd");

    let response = reqwest::Client::new()
        .post(format!("{http}/plan"))
        .header("content-type", "application/json")
        .header("traceparent", format!("00-{REST_TRACE}-{REST_PARENT}-01"))
        .header("tracestate", "cell=3")
        .body(scene::rest_request(&scene::box_on_table(), 7).to_string())
        .send()
        .await
        .expect("POST /plan");
    assert_eq!(response.status(), 200);

    // A probe is logged, not traced.
    let (status, _, _) = grasp_e2e::http_get(&format!("{http}/readyz")).await;
    assert_eq!(status, 200);

    let mut client = grasp_api::pb::grasp_planner_client::GraspPlannerClient::connect(grpc)
        .await
        .expect("connect to gRPC")
        .max_decoding_message_size(usize::MAX);
    let mut request = tonic::Request::new(scene::grpc_request(&scene::box_on_table(), 7));
    request.metadata_mut().insert(
        "traceparent",
        format!("00-{GRPC_TRACE}-{GRPC_PARENT}-01")
            .parse()
            .expect("metadata"),
    );
    let planned = client.plan(request).await.expect("gRPC plan").into_inner();
    assert!(!planned.grasps.is_empty());

    tokio::task::spawn_blocking(move || stop(graspd))
        .await
        .expect("stop graspd");

    // graspd exits only once the collector has answered its last export, and the collector
    // stores spans before it answers: whatever reached it is here now.
    let spans = received.0.lock().expect("collector lock").clone();
    let names: Vec<&str> = spans.iter().map(|(_, s)| s.name.as_str()).collect();
    assert!(!names.contains(&"GET /readyz"), "{names:?}");
    check_trace(&spans, (REST_TRACE, REST_PARENT, "cell=3"), "POST /plan");
    check_trace(
        &spans,
        (GRPC_TRACE, GRPC_PARENT, ""),
        "grasp.v1.GraspPlanner/Plan",
    );
}
