//! Who may call, over TLS on both ports: with a bearer token configured, a call without it is
//! refused before any work (401 / UNAUTHENTICATED) while health stays open; with a client CA,
//! gRPC callers need a certificate it signed.

use grasp_api::pb::grasp_planner_client::GraspPlannerClient;
use grasp_e2e::pki::TestPki;
use grasp_e2e::{Server, scene, start_in_process_with};
use tonic::transport::Channel;

const TOKEN: &str = "robot-cell-token-0123456789";

fn tls_config(pki: &TestPki) -> grasp_server::Config {
    let mut config = grasp_server::Config::local();
    config.tls_cert = Some(pki.server_cert.clone());
    config.tls_key = Some(pki.server_key.clone());
    config
}

async fn grpc_over_tls(s: &Server, pki: &TestPki, identify: bool) -> Result<Channel, String> {
    Channel::from_shared(s.grpc.clone())
        .expect("gRPC URL")
        .tls_config(pki.grpc_tls(identify))
        .expect("client TLS")
        .connect()
        .await
        .map_err(|e| format!("{e:?}"))
}

fn authorized<T>(message: T, token: &str) -> tonic::Request<T> {
    let mut request = tonic::Request::new(message);
    request.metadata_mut().insert(
        "authorization",
        format!("Bearer {token}").parse().expect("metadata value"),
    );
    request
}

#[tokio::test]
async fn with_a_token_over_tls_only_callers_presenting_it_get_work_done_on_both_transports() {
    let pki = TestPki::new("token");
    let mut config = tls_config(&pki);
    config.auth_token = Some(grasp_server::transport::auth::BearerToken::new(TOKEN).unwrap());
    let rest = pki.rest_client();
    let s = start_in_process_with(config, "https", rest.clone());
    let body = scene::rest_request(&scene::box_on_table(), 7).to_string();
    let post = |token: Option<&str>, body: String| {
        let mut request = rest
            .post(format!("{}/plan", s.http))
            .header("content-type", "application/json")
            .body(body);
        if let Some(token) = token {
            request = request.bearer_auth(token);
        }
        request.send()
    };

    // REST: none, another, then the token.
    for token in [None, Some("not-the-token-0123456789")] {
        let response = post(token, body.clone()).await.expect("https POST");
        assert_eq!(response.status(), 401, "{token:?}");
        assert_eq!(
            response.headers()["www-authenticate"],
            r#"Bearer realm="graspd""#
        );
        let error: serde_json::Value = response.json().await.unwrap();
        assert_eq!(error["error"]["code"], "unauthenticated", "{error}");
    }
    // Refused before the body is read: malformed JSON gets the 401, not a 400.
    let response = post(None, "{".into()).await.unwrap();
    assert_eq!(response.status(), 401);
    let response = post(Some(TOKEN), body.clone()).await.unwrap();
    assert_eq!(response.status(), 200);
    let planned: serde_json::Value = response.json().await.unwrap();
    let rest_grasps = planned["grasps"].as_array().expect("grasps").len();
    assert!(rest_grasps > 0, "{planned}");
    for open in ["/healthz", "/readyz"] {
        let response = rest.get(format!("{}{open}", s.http)).send().await.unwrap();
        assert_eq!(response.status(), 200, "{open}");
    }
    // The REST port speaks TLS only.
    let plain = s.http.replacen("https://", "http://", 1);
    let answer = reqwest::get(format!("{plain}/healthz")).await;
    assert!(
        answer.map_or(true, |r| !r.status().is_success()),
        "plain HTTP was served on the TLS port"
    );

    // gRPC: the same three calls.
    let mut client = GraspPlannerClient::new(grpc_over_tls(&s, &pki, false).await.unwrap());
    let request = || scene::grpc_request(&scene::box_on_table(), 7);
    let refused = client.plan(request()).await.unwrap_err();
    assert_eq!(refused.code(), tonic::Code::Unauthenticated, "{refused:?}");
    let refused = client
        .plan(authorized(request(), "not-the-token-0123456789"))
        .await
        .unwrap_err();
    assert_eq!(refused.code(), tonic::Code::Unauthenticated, "{refused:?}");
    let planned = client.plan(authorized(request(), TOKEN)).await.unwrap();
    assert_eq!(planned.get_ref().grasps.len(), rest_grasps);
    // Health stays open over gRPC too.
    let mut health = tonic_health::pb::health_client::HealthClient::new(
        grpc_over_tls(&s, &pki, false).await.unwrap(),
    );
    let status = health
        .check(tonic_health::pb::HealthCheckRequest {
            service: String::new(),
        })
        .await
        .unwrap();
    assert_eq!(
        status.get_ref().status,
        tonic_health::pb::health_check_response::ServingStatus::Serving as i32
    );
}

#[tokio::test]
async fn with_a_client_ca_grpc_callers_need_a_certificate_it_signed() {
    let pki = TestPki::new("client-ca");
    let mut config = tls_config(&pki);
    config.tls_client_ca = Some(pki.ca_file.clone());
    let rest = pki.rest_client();
    let s = start_in_process_with(config, "https", rest.clone());

    let request = || scene::grpc_request(&scene::box_on_table(), 7);
    // Without a certificate the handshake (or the first call on it) fails.
    let anonymous = match grpc_over_tls(&s, &pki, false).await {
        Err(_) => true,
        Ok(channel) => GraspPlannerClient::new(channel)
            .plan(request())
            .await
            .is_err(),
    };
    assert!(
        anonymous,
        "a gRPC caller without a client certificate was served"
    );
    let channel = grpc_over_tls(&s, &pki, true).await.expect("mutual TLS");
    let planned = GraspPlannerClient::new(channel)
        .plan(request())
        .await
        .expect("a caller with the CA's certificate is served");
    assert!(!planned.get_ref().grasps.is_empty());
    // REST keeps server-only TLS: the web tool needs no client certificate.
    let response = rest
        .get(format!("{}/healthz", s.http))
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
}

#[tokio::test]
async fn grasp_cli_plans_over_tls_with_the_token_on_both_transports() {
    let pki = TestPki::new("cli");
    let mut config = tls_config(&pki);
    config.auth_token = Some(grasp_server::transport::auth::BearerToken::new(TOKEN).unwrap());
    let s = start_in_process_with(config, "https", pki.rest_client());
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/scene.ply");
    let ca = pki.ca_file.display().to_string();
    let run = move |url: String, grpc: bool, token: Option<&'static str>| {
        let ca = ca.clone();
        tokio::task::spawn_blocking(move || {
            let mut command = std::process::Command::new(grasp_e2e::grasp_cli());
            command.args(["plan", "--cloud", scene, "--planner", "geometric", "--json"]);
            command.args(["--server", &url, "--ca-cert", &ca]);
            if grpc {
                command.arg("--grpc");
            }
            command.env_remove("GRASPD_TOKEN");
            if let Some(token) = token {
                command.env("GRASPD_TOKEN", token);
            }
            command.output().expect("grasp-cli runs")
        })
    };
    for (url, grpc) in [(s.http.clone(), false), (s.grpc.clone(), true)] {
        let refused = run(url.clone(), grpc, None).await.unwrap();
        assert!(!refused.status.success(), "served without the token");
        let stderr = String::from_utf8_lossy(&refused.stderr);
        assert!(
            stderr.contains("unauthenticated") || stderr.contains("Unauthenticated"),
            "{stderr}"
        );
        let planned = run(url, grpc, Some(TOKEN)).await.unwrap();
        assert!(
            planned.status.success(),
            "{}",
            String::from_utf8_lossy(&planned.stderr)
        );
        let response: serde_json::Value = serde_json::from_slice(&planned.stdout).unwrap();
        assert!(
            !response["grasps"].as_array().unwrap().is_empty(),
            "{response}"
        );
    }
}
