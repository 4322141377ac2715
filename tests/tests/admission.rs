//! Admission over real sockets: with one slot and a queue of one, a burst of plans is served as
//! far as slot and queue allow, and the rest are refused at once with a time to come back
//! (`Retry-After` over REST, `google.rpc.RetryInfo` over gRPC); clients that stay within slot
//! plus queue are never refused.

use std::time::Duration;

use grasp_e2e::{Server, grpc_client, scene, start_in_process};
use tonic_types::StatusExt;

const BURST: usize = 12;

fn one_slot_one_queued() -> Server {
    let mut config = grasp_server::Config::local();
    config.max_concurrent_plans = 1;
    config.max_queued_plans = Some(1);
    config.max_queue_wait = Duration::from_secs(20);
    start_in_process(config)
}

#[tokio::test]
async fn a_rest_burst_beyond_slot_and_queue_is_refused_with_retry_after() {
    let s = one_slot_one_queued();
    let body = scene::rest_request(&scene::box_on_table(), 3).to_string();
    let client = reqwest::Client::new();
    let calls = (0..BURST).map(|_| {
        let request = client
            .post(format!("{}/plan", s.http))
            .header("content-type", "application/json")
            .body(body.clone());
        tokio::spawn(async move { request.send().await.expect("response") })
    });
    let mut served = 0;
    let mut refused = 0;
    for call in calls.collect::<Vec<_>>() {
        let response = call.await.unwrap();
        match response.status().as_u16() {
            200 => served += 1,
            503 => {
                refused += 1;
                let after: u64 = response.headers()["retry-after"]
                    .to_str()
                    .unwrap()
                    .parse()
                    .expect("Retry-After in whole seconds");
                assert!(after >= 1, "{after}");
                let body: serde_json::Value = response.json().await.unwrap();
                assert_eq!(body["error"]["code"], "overloaded", "{body}");
            }
            other => panic!("unexpected status {other}"),
        }
    }
    // At least the running and the queued call are served; with one slot and one queued, not
    // all of a burst can be.
    assert!(served >= 2, "served {served}");
    assert!(refused >= 1, "refused {refused}");
    assert_eq!(served + refused, BURST);
}

#[tokio::test]
async fn a_grpc_burst_beyond_slot_and_queue_is_unavailable_with_retry_info() {
    let s = one_slot_one_queued();
    let request = scene::grpc_request(&scene::box_on_table(), 3);
    let client = grpc_client(&s).await;
    let calls: Vec<_> = (0..BURST)
        .map(|_| {
            let (mut client, request) = (client.clone(), request.clone());
            tokio::spawn(async move { client.plan(request).await })
        })
        .collect();
    let (mut served, mut refused) = (0, 0);
    for call in calls {
        match call.await.unwrap() {
            Ok(_) => served += 1,
            Err(status) => {
                assert_eq!(status.code(), tonic::Code::Unavailable, "{status:?}");
                let retry = status.get_details_retry_info().expect("RetryInfo detail");
                assert!(
                    retry
                        .retry_delay
                        .is_some_and(|d| d >= Duration::from_secs(1))
                );
                refused += 1;
            }
        }
    }
    assert!(served >= 2, "served {served}");
    assert!(refused >= 1, "refused {refused}");
}

#[tokio::test]
async fn clients_within_slot_and_queue_are_all_served() {
    let s = one_slot_one_queued();
    let body = scene::rest_request(&scene::box_on_table(), 5).to_string();
    let client = reqwest::Client::new();
    // Two closed-loop clients on one slot: one runs while the other waits in the queue.
    let loops = (0..2).map(|_| {
        let (client, url, body) = (client.clone(), format!("{}/plan", s.http), body.clone());
        tokio::spawn(async move {
            for _ in 0..3 {
                let response = client
                    .post(&url)
                    .header("content-type", "application/json")
                    .body(body.clone())
                    .send()
                    .await
                    .expect("response");
                assert_eq!(response.status().as_u16(), 200);
            }
        })
    });
    for l in loops.collect::<Vec<_>>() {
        l.await.unwrap();
    }
}
