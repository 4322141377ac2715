//! Slow and idle clients cannot hold the REST port: headers must arrive within the client
//! timeout, a body must keep a minimum rate, and a thousand such connections at once leave
//! `/healthz` and `/plan` answering on both transports.

use std::time::Duration;

use grasp_e2e::{Server, assert_valid_plan_works, start_in_process};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// Upper bound for a test to see what it waits for; the server's own deadlines are far shorter.
const PATIENCE: Duration = Duration::from_secs(15);

fn with_client_timeout(seconds: u64) -> Server {
    let mut config = grasp_server::Config::local();
    config.client_timeout = Duration::from_secs(seconds);
    start_in_process(config)
}

fn address(url: &str) -> String {
    url.trim_start_matches("http://").to_owned()
}

/// Everything the server sends until it closes the connection.
async fn read_to_close(stream: &mut TcpStream) -> Vec<u8> {
    let mut answer = Vec::new();
    tokio::time::timeout(PATIENCE, async {
        let mut buf = [0u8; 4096];
        loop {
            match stream.read(&mut buf).await {
                Ok(0) | Err(_) => break,
                Ok(n) => answer.extend_from_slice(&buf[..n]),
            }
        }
    })
    .await
    .expect("the server closed the connection");
    answer
}

#[tokio::test]
async fn a_client_that_sends_no_or_half_its_headers_is_disconnected() {
    let s = with_client_timeout(1);
    let mut idle = TcpStream::connect(address(&s.http)).await.unwrap();
    let mut slow = TcpStream::connect(address(&s.http)).await.unwrap();
    slow.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
        .await
        .unwrap();
    // One more header byte every 300 ms: never the blank line that ends them.
    let trickle = tokio::spawn(async move {
        for _ in 0..20 {
            if slow.write_all(b"X").await.is_err() {
                break;
            }
            tokio::time::sleep(Duration::from_millis(300)).await;
        }
        slow
    });
    read_to_close(&mut idle).await;
    let mut slow = trickle.await.unwrap();
    let answer = read_to_close(&mut slow).await;
    assert!(
        !answer.starts_with(b"HTTP/1.1 200"),
        "half a request was served: {}",
        String::from_utf8_lossy(&answer)
    );
    assert_valid_plan_works(&s).await;
}

#[tokio::test]
async fn a_trickled_body_gets_408() {
    let s = with_client_timeout(1);
    let mut stream = TcpStream::connect(address(&s.http)).await.unwrap();
    stream
        .write_all(
            b"POST /plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 100000\r\n\r\n{",
        )
        .await
        .unwrap();
    let (mut read, mut write) = stream.into_split();
    let trickle = tokio::spawn(async move {
        for _ in 0..40 {
            if write.write_all(b" ").await.is_err() {
                break;
            }
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    });
    let mut answer = Vec::new();
    tokio::time::timeout(PATIENCE, read.read_to_end(&mut answer))
        .await
        .expect("answered and closed")
        .ok();
    trickle.abort();
    let text = String::from_utf8_lossy(&answer);
    assert!(text.starts_with("HTTP/1.1 408"), "{text}");
    assert!(text.contains("body_too_slow"), "{text}");
}

/// File descriptors this process may open (its soft limit), from `/proc/self/limits`.
fn open_file_limit() -> Option<usize> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max open files"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

#[tokio::test]
async fn a_thousand_slow_and_idle_connections_leave_health_and_plan_answering() {
    // Both ends of every connection live in this process: two descriptors each.
    let wanted = 1000;
    let connections =
        open_file_limit().map_or(wanted, |limit| wanted.min(limit.saturating_sub(256) / 2));
    assert!(
        connections >= 200,
        "the descriptor limit ({:?}) leaves too few connections for this test",
        open_file_limit()
    );
    if connections < wanted {
        eprintln!("descriptor limit: {connections} connections instead of {wanted}");
    }
    let s = with_client_timeout(20);
    let mut held = Vec::with_capacity(connections);
    for i in 0..connections {
        let url = if i % 4 == 3 { &s.grpc } else { &s.http };
        let mut stream = TcpStream::connect(address(url)).await.unwrap();
        // Half send the start of a request and stop; the rest send nothing.
        if i % 2 == 0 {
            stream
                .write_all(b"POST /plan HTTP/1.1\r\nHost: x\r\nContent-Le")
                .await
                .unwrap();
        }
        held.push(stream);
    }
    let health = reqwest::Client::new()
        .get(format!("{}/healthz", s.http))
        .timeout(PATIENCE)
        .send()
        .await
        .expect("/healthz answers");
    assert_eq!(health.status(), 200);
    assert_valid_plan_works(&s).await;
    drop(held);
}
