//! The pre-stop delay: after the signal, readiness and gRPC health report NOT_SERVING at once
//! while both transports keep answering, and only after the delay do the listeners close.

use std::time::{Duration, Instant};

use grasp_e2e::scene;
use tokio::net::TcpListener;
use tonic_health::pb::HealthCheckRequest;
use tonic_health::pb::health_check_response::ServingStatus;
use tonic_health::pb::health_client::HealthClient;

const DELAY: Duration = Duration::from_secs(4);

#[tokio::test]
async fn during_the_delay_readiness_is_down_and_requests_are_still_served() {
    let http = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let grpc = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let (http_addr, grpc_addr) = (http.local_addr().unwrap(), grpc.local_addr().unwrap());
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let mut config = grasp_server::Config::local();
    config.shutdown_delay = DELAY;
    config.shutdown_grace = Duration::from_secs(5);
    let listeners = grasp_server::Listeners {
        http,
        grpc,
        metrics: None,
    };
    let server = tokio::spawn(grasp_server::serve(config, listeners, async {
        let _ = rx.await;
    }));
    let client = reqwest::Client::new();
    let ready = format!("http://{http_addr}/readyz");
    let mut up = false;
    for _ in 0..250 {
        if client
            .get(&ready)
            .send()
            .await
            .is_ok_and(|r| r.status() == 200)
        {
            up = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert!(up, "server never became ready");

    let signalled = Instant::now();
    tx.send(()).unwrap();
    let mut not_ready = false;
    for _ in 0..50 {
        if client
            .get(&ready)
            .send()
            .await
            .is_ok_and(|r| r.status() == 503)
        {
            not_ready = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    assert!(not_ready, "readiness still up after the signal");
    // New connections, both transports, while the delay lasts.
    let channel = tonic::transport::Channel::from_shared(format!("http://{grpc_addr}"))
        .unwrap()
        .connect()
        .await
        .expect("gRPC still accepts during the delay");
    let mut health = HealthClient::new(channel);
    let status = health
        .check(HealthCheckRequest {
            service: String::new(),
        })
        .await
        .expect("health answers")
        .into_inner()
        .status();
    assert_eq!(status, ServingStatus::NotServing);
    let mut body = scene::rest_request(&scene::box_on_table(), 1);
    body["planner"] = "geometric".into();
    let planned = client
        .post(format!("http://{http_addr}/plan"))
        .json(&body)
        .send()
        .await
        .expect("REST still accepts during the delay");
    assert_eq!(planned.status(), 200);
    assert!(
        signalled.elapsed() < DELAY,
        "the checks must run inside the delay"
    );

    tokio::time::timeout(Duration::from_secs(15), server)
        .await
        .expect("serve returned")
        .expect("task")
        .expect("clean shutdown");
    assert!(signalled.elapsed() >= DELAY, "{:?}", signalled.elapsed());
    assert!(
        tokio::net::TcpStream::connect(http_addr).await.is_err(),
        "HTTP still accepting after the delay"
    );
    assert!(
        tokio::net::TcpStream::connect(grpc_addr).await.is_err(),
        "gRPC still accepting after the delay"
    );
}
