//! Graceful shutdown of an in-process server: one signal stops both transports and the metrics
//! address, promptly.

use std::time::{Duration, Instant};

use tokio::net::TcpListener;

#[tokio::test]
async fn one_signal_stops_every_server_within_the_grace_period() {
    let http = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let grpc = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let metrics = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let (http_addr, grpc_addr) = (http.local_addr().unwrap(), grpc.local_addr().unwrap());
    let metrics_url = format!("http://{}/metrics", metrics.local_addr().unwrap());
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let mut config = grasp_server::Config::local();
    config.shutdown_grace = Duration::from_secs(5);
    let listeners = grasp_server::Listeners {
        http,
        grpc,
        metrics: Some(metrics),
    };
    let server = tokio::spawn(grasp_server::serve(config, listeners, async {
        let _ = rx.await;
    }));
    let ready = format!("http://{http_addr}/readyz");
    let mut up = false;
    for _ in 0..100 {
        if reqwest::get(&ready).await.is_ok_and(|r| r.status() == 200) {
            up = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert!(up, "server never became ready");
    let scraped = reqwest::get(&metrics_url)
        .await
        .expect("the metrics address");
    assert_eq!(scraped.status(), 200);
    let start = Instant::now();
    tx.send(()).unwrap();
    tokio::time::timeout(Duration::from_secs(10), server)
        .await
        .expect("serve returned")
        .expect("task")
        .expect("clean shutdown");
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    assert!(reqwest::get(&ready).await.is_err(), "HTTP still accepting");
    assert!(
        reqwest::get(&metrics_url).await.is_err(),
        "the metrics address still accepting"
    );
    assert!(
        tokio::net::TcpStream::connect(grpc_addr).await.is_err(),
        "gRPC still accepting"
    );
}
