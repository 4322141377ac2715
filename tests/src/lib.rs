//! Harness of the black-box tests: a server over real sockets, either the one named by
//! `GRASPD_HTTP_URL` and `GRASPD_GRPC_URL` (and `GRASPD_METRICS_URL` when it serves `/metrics` on
//! an address of its own; how `.ci/run` tests the real `graspd` process) or the
//! whole server started in-process on `127.0.0.1:0`, shared by the tests of one binary.

pub mod pki;
pub mod scene;
pub mod task;

use std::sync::OnceLock;
use std::time::Duration;

use grasp_api::pb;
use grasp_api::pb::grasp_planner_client::GraspPlannerClient;
use serde_json::Value;
use tonic::transport::Channel;

#[derive(Debug, Clone)]
pub struct Server {
    /// `http://host:port`, no trailing slash.
    pub http: String,
    pub grpc: String,
    /// `http://host:port` of the metrics address, when `/metrics` has one of its own.
    pub metrics: Option<String>,
}

impl Server {
    /// Where `/metrics` is served: the metrics address, else the REST port.
    pub fn metrics_url(&self) -> String {
        format!("{}/metrics", self.metrics.as_deref().unwrap_or(&self.http))
    }
}

static SERVER: OnceLock<Server> = OnceLock::new();

/// The server under test.
pub fn server() -> Server {
    SERVER
        .get_or_init(|| {
            match (
                std::env::var("GRASPD_HTTP_URL"),
                std::env::var("GRASPD_GRPC_URL"),
            ) {
                (Ok(http), Ok(grpc)) => Server {
                    http: http.trim_end_matches('/').to_owned(),
                    grpc: grpc.trim_end_matches('/').to_owned(),
                    metrics: std::env::var("GRASPD_METRICS_URL")
                        .ok()
                        .map(|m| m.trim_end_matches('/').to_owned()),
                },
                (Err(_), Err(_)) => start_in_process(grasp_server::Config::local()),
                _ => panic!("set both GRASPD_HTTP_URL and GRASPD_GRPC_URL, or neither"),
            }
        })
        .clone()
}

/// Whether the tests run against a server of their own (some tests need to stop it).
pub fn external() -> bool {
    std::env::var_os("GRASPD_HTTP_URL").is_some()
}

/// Starts the whole server on its own runtime thread (tests have one runtime each, so a server
/// spawned on one would die with that test), on OS-chosen loopback ports.
pub fn start_in_process(config: grasp_server::Config) -> Server {
    start_in_process_with(config, "http", reqwest::Client::new())
}

/// [`start_in_process`] for a server whose URLs have `scheme` (`https` when the config serves
/// TLS), its readiness polled with `client` (one that trusts the server's CA).
pub fn start_in_process_with(
    config: grasp_server::Config,
    scheme: &'static str,
    client: reqwest::Client,
) -> Server {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .expect("test runtime");
        rt.block_on(async move {
            let http = tokio::net::TcpListener::bind("127.0.0.1:0")
                .await
                .expect("bind http");
            let grpc = tokio::net::TcpListener::bind("127.0.0.1:0")
                .await
                .expect("bind grpc");
            let metrics = match config.separate_metrics_addr() {
                Some(addr) => Some(
                    tokio::net::TcpListener::bind(addr)
                        .await
                        .expect("bind metrics"),
                ),
                None => None,
            };
            let urls = Server {
                http: format!("{scheme}://{}", http.local_addr().expect("addr")),
                grpc: format!("{scheme}://{}", grpc.local_addr().expect("addr")),
                // Plain HTTP whatever the other ports serve.
                metrics: metrics
                    .as_ref()
                    .map(|m| format!("http://{}", m.local_addr().expect("addr"))),
            };
            let ready = format!("{}/readyz", urls.http);
            let listeners = grasp_server::Listeners {
                http,
                grpc,
                metrics,
            };
            let serving = tokio::spawn(grasp_server::serve(
                config,
                listeners,
                std::future::pending(),
            ));
            // The addresses are handed out only once the server says it is ready (it loads the
            // object library and the model first): a test must never race its startup.
            loop {
                if serving.is_finished() {
                    panic!("in-process graspd exited: {:?}", serving.await);
                }
                if client
                    .get(&ready)
                    .send()
                    .await
                    .is_ok_and(|r| r.status().is_success())
                {
                    break;
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            tx.send(urls).expect("report the addresses");
            serving
                .await
                .expect("in-process graspd task")
                .expect("in-process graspd");
        });
    });
    rx.recv_timeout(Duration::from_secs(30))
        .expect("in-process graspd started")
}

/// The `grasp-cli` binary of this build: integration tests of another package cannot name it
/// with `CARGO_BIN_EXE_*`, so it is found beside the test binary (`target/<profile>/deps/..`).
pub fn grasp_cli() -> std::path::PathBuf {
    workspace_binary("grasp-cli")
}

/// The `graspd` binary of this build, found as [`grasp_cli`] is.
pub fn graspd() -> std::path::PathBuf {
    workspace_binary("graspd")
}

fn workspace_binary(name: &str) -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>/deps");
    let binary = dir.join(name);
    assert!(
        binary.exists(),
        "{} is missing: build the workspace's binaries first (scripts/test.sh does)",
        binary.display()
    );
    binary
}

pub async fn channel(s: &Server) -> Channel {
    Channel::from_shared(s.grpc.clone())
        .expect("gRPC URL")
        .connect()
        .await
        .expect("connect to gRPC")
}

pub async fn grpc_client(s: &Server) -> GraspPlannerClient<Channel> {
    GraspPlannerClient::connect(s.grpc.clone())
        .await
        .expect("connect to gRPC")
        .max_decoding_message_size(usize::MAX)
}

/// POSTs a JSON body (as raw bytes) to `/plan`: status and parsed body.
pub async fn rest_plan(s: &Server, body: impl Into<reqwest::Body>) -> (u16, Value) {
    rest_post(s, "/plan", body).await
}

/// POSTs a JSON body (as raw bytes) to `path`: status and parsed body.
pub async fn rest_post(s: &Server, path: &str, body: impl Into<reqwest::Body>) -> (u16, Value) {
    let response = reqwest::Client::new()
        .post(format!("{}{path}", s.http))
        .header("content-type", "application/json")
        .body(body)
        .send()
        .await
        .unwrap_or_else(|e| panic!("POST {path}: {e}"));
    let status = response.status().as_u16();
    let bytes = response
        .bytes()
        .await
        .unwrap_or_else(|e| panic!("read the {path} body: {e}"));
    let value = serde_json::from_slice(&bytes).unwrap_or_else(|e| {
        panic!(
            "{path} answered {status} with non-JSON ({e}): {}",
            String::from_utf8_lossy(&bytes)
        )
    });
    (status, value)
}

/// Asserts the uniform REST error body; returns (code, message).
pub fn rest_error(status: u16, body: &Value, want_status: u16) -> (String, String) {
    assert_eq!(status, want_status, "{body}");
    let code = body["error"]["code"]
        .as_str()
        .unwrap_or_else(|| panic!("no error.code: {body}"));
    let message = body["error"]["message"]
        .as_str()
        .unwrap_or_else(|| panic!("no error.message: {body}"));
    (code.to_owned(), message.to_owned())
}

pub async fn grpc_plan(
    s: &Server,
    request: pb::PlanRequest,
) -> Result<pb::PlanResponse, tonic::Status> {
    grpc_client(s)
        .await
        .plan(request)
        .await
        .map(|r| r.into_inner())
}

/// A valid request still works after whatever the test did (over both transports).
pub async fn assert_valid_plan_works(s: &Server) {
    let (status, body) = rest_plan(
        s,
        scene::rest_request(&scene::box_on_table(), 7).to_string(),
    )
    .await;
    let grpc = grpc_plan(s, scene::grpc_request(&scene::box_on_table(), 7)).await;
    assert_eq!(status, 200, "{body}");
    assert!(
        !body["grasps"].as_array().expect("grasps").is_empty(),
        "{body}"
    );
    assert!(!grpc.expect("gRPC plan").grasps.is_empty());
}

/// A gRPC response's pose as REST's 16 row-major numbers, to compare the two transports.
pub fn row_major(pose: &Option<pb::Pose>) -> [f64; 16] {
    let pose = grasp_api::proto::geometry::pose_in("pose", *pose).expect("a response pose");
    grasp_core::math::pose_to_row_major(&pose)
}

/// A point (m) for a gRPC request.
pub fn pb_point([x, y, z]: [f64; 3]) -> pb::Point {
    pb::Point { x, y, z }
}

/// A vector for a gRPC request.
pub fn pb_vector([x, y, z]: [f64; 3]) -> pb::Vector3 {
    pb::Vector3 { x, y, z }
}

/// Panics unless `a` and `b` have the same shape and strings and their numbers agree to `tol`
/// (relative to their size above 1): what both transports return for one request when a pose
/// travels as a matrix over REST and as a quaternion over gRPC, which round differently.
pub fn assert_json_close(a: &Value, b: &Value, tol: f64, path: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let scale = x.abs().max(y.abs()).max(1.0);
            assert!((x - y).abs() <= tol * scale, "{path}: {x} vs {y}");
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: lengths");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                assert_json_close(x, y, tol, &format!("{path}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            let keys = |m: &serde_json::Map<String, Value>| m.keys().cloned().collect::<Vec<_>>();
            assert_eq!(keys(x), keys(y), "{path}: keys");
            for (k, v) in x {
                assert_json_close(v, &y[k], tol, &format!("{path}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

/// GETs `url`: status, content type, body.
pub async fn http_get(url: &str) -> (u16, String, String) {
    let r = reqwest::get(url)
        .await
        .unwrap_or_else(|e| panic!("GET {url}: {e}"));
    let status = r.status().as_u16();
    let ctype = r
        .headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or_default()
        .to_owned();
    (status, ctype, r.text().await.expect("body"))
}
