//! A small Prometheus registry: request counts by transport, route and status, a latency
//! histogram by transport and route, the plans in flight and the open connections per port.
//! Rendered in the text exposition format 0.0.4.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::{Arc, Mutex};

use crate::transport::connections::ConnectionLimit;

/// Upper bounds (s) of the latency buckets: the Prometheus client libraries' default buckets
/// (5 ms .. 10 s) plus 30 s, the default request timeout.
pub const LATENCY_BUCKETS_S: [f64; 12] = [
    0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0,
];

#[derive(Debug, Default)]
struct Histogram {
    /// Non-cumulative counts per bucket; the last slot is +Inf.
    counts: [u64; LATENCY_BUCKETS_S.len() + 1],
    sum: f64,
}

type RequestKey = (&'static str, String, String);
type RouteKey = (&'static str, String);

#[derive(Debug, Default)]
pub struct Metrics {
    requests: Mutex<BTreeMap<RequestKey, u64>>,
    latency: Mutex<BTreeMap<RouteKey, Histogram>>,
    plans_in_flight: AtomicI64,
    /// Each listening port's connection limit, read when rendered.
    connections: Mutex<Vec<(&'static str, ConnectionLimit)>>,
}

/// Decrements the in-flight gauge when dropped (when the blocking plan really finishes).
#[derive(Debug)]
pub struct InFlight(Arc<Metrics>);

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.plans_in_flight.fetch_sub(1, Ordering::Relaxed);
    }
}

impl Metrics {
    /// Records one finished request. `transport` is `http` or `grpc`.
    pub fn observe(&self, transport: &'static str, route: &str, status: &str, seconds: f64) {
        // A poisoned lock only means another thread panicked mid-update of a counter.
        let mut requests = self.requests.lock().unwrap_or_else(|p| p.into_inner());
        *requests
            .entry((transport, route.to_owned(), status.to_owned()))
            .or_default() += 1;
        drop(requests);
        let mut latency = self.latency.lock().unwrap_or_else(|p| p.into_inner());
        let h = latency.entry((transport, route.to_owned())).or_default();
        let bucket = LATENCY_BUCKETS_S
            .iter()
            .position(|b| seconds <= *b)
            .unwrap_or(LATENCY_BUCKETS_S.len());
        h.counts[bucket] += 1;
        h.sum += seconds;
    }

    pub fn plan_started(self: &Arc<Self>) -> InFlight {
        self.plans_in_flight.fetch_add(1, Ordering::Relaxed);
        InFlight(Arc::clone(self))
    }

    pub fn plans_in_flight(&self) -> i64 {
        self.plans_in_flight.load(Ordering::Relaxed)
    }

    /// Reports `limit`'s open connections as `graspd_open_connections{port="<port>"}`.
    pub fn watch_connections(&self, port: &'static str, limit: ConnectionLimit) {
        self.connections
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push((port, limit));
    }

    pub fn render(&self) -> String {
        let mut out = String::new();
        // Writing to a String cannot fail.
        let _ = self.render_into(&mut out);
        out
    }

    fn render_into(&self, out: &mut String) -> std::fmt::Result {
        writeln!(
            out,
            "# HELP graspd_requests_total Requests by transport, route and status."
        )?;
        writeln!(out, "# TYPE graspd_requests_total counter")?;
        let requests = self.requests.lock().unwrap_or_else(|p| p.into_inner());
        for ((transport, route, status), n) in requests.iter() {
            writeln!(
                out,
                "graspd_requests_total{{transport=\"{transport}\",route=\"{}\",status=\"{}\"}} {n}",
                escape(route),
                escape(status)
            )?;
        }
        drop(requests);
        writeln!(
            out,
            "# HELP graspd_request_duration_seconds Request latency."
        )?;
        writeln!(out, "# TYPE graspd_request_duration_seconds histogram")?;
        let latency = self.latency.lock().unwrap_or_else(|p| p.into_inner());
        for ((transport, route), h) in latency.iter() {
            let labels = format!("transport=\"{transport}\",route=\"{}\"", escape(route));
            let mut cumulative = 0;
            for (bound, n) in LATENCY_BUCKETS_S.iter().zip(h.counts) {
                cumulative += n;
                writeln!(
                    out,
                    "graspd_request_duration_seconds_bucket{{{labels},le=\"{bound}\"}} {cumulative}"
                )?;
            }
            cumulative += h.counts[LATENCY_BUCKETS_S.len()];
            writeln!(
                out,
                "graspd_request_duration_seconds_bucket{{{labels},le=\"+Inf\"}} {cumulative}"
            )?;
            writeln!(
                out,
                "graspd_request_duration_seconds_sum{{{labels}}} {}",
                h.sum
            )?;
            writeln!(
                out,
                "graspd_request_duration_seconds_count{{{labels}}} {cumulative}"
            )?;
        }
        drop(latency);
        writeln!(
            out,
            "# HELP graspd_plans_in_flight Plans being computed now."
        )?;
        writeln!(out, "# TYPE graspd_plans_in_flight gauge")?;
        writeln!(out, "graspd_plans_in_flight {}", self.plans_in_flight())?;
        writeln!(
            out,
            "# HELP graspd_open_connections Connections open on each port (at most --max-connections)."
        )?;
        writeln!(out, "# TYPE graspd_open_connections gauge")?;
        let connections = self.connections.lock().unwrap_or_else(|p| p.into_inner());
        for (port, limit) in connections.iter() {
            writeln!(
                out,
                "graspd_open_connections{{port=\"{port}\"}} {}",
                limit.open()
            )?;
        }
        Ok(())
    }
}

/// Label values escape backslash, double quote and newline (exposition format).
fn escape(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_buckets_are_cumulative_and_counts_add_up() {
        let m = Metrics::default();
        m.observe("http", "/plan", "200", 0.003);
        m.observe("http", "/plan", "200", 0.2);
        m.observe("http", "/plan", "400", 100.0);
        let text = m.render();
        assert!(text.contains(
            "graspd_requests_total{transport=\"http\",route=\"/plan\",status=\"200\"} 2"
        ));
        assert!(text.contains(
            "graspd_request_duration_seconds_bucket{transport=\"http\",route=\"/plan\",le=\"0.005\"} 1"
        ));
        assert!(text.contains(
            "graspd_request_duration_seconds_bucket{transport=\"http\",route=\"/plan\",le=\"0.25\"} 2"
        ));
        assert!(text.contains(
            "graspd_request_duration_seconds_bucket{transport=\"http\",route=\"/plan\",le=\"+Inf\"} 3"
        ));
        assert!(text.contains(
            "graspd_request_duration_seconds_count{transport=\"http\",route=\"/plan\"} 3"
        ));
    }

    #[tokio::test]
    async fn open_connections_are_reported_per_port() {
        let m = Metrics::default();
        let limit = ConnectionLimit::new(8, std::time::Duration::from_secs(5));
        m.watch_connections("http", limit.clone());
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let _client = tokio::net::TcpStream::connect(listener.local_addr().unwrap())
            .await
            .unwrap();
        let accepted = limit.accept(&listener).await;
        assert!(
            m.render()
                .contains("graspd_open_connections{port=\"http\"} 1")
        );
        drop(accepted);
        assert!(
            m.render()
                .contains("graspd_open_connections{port=\"http\"} 0")
        );
    }

    #[test]
    fn in_flight_gauge_follows_the_guards() {
        let m = Arc::new(Metrics::default());
        let a = m.plan_started();
        let b = m.plan_started();
        assert_eq!(m.plans_in_flight(), 2);
        drop(a);
        assert_eq!(m.plans_in_flight(), 1);
        drop(b);
        assert!(m.render().contains("graspd_plans_in_flight 0"));
    }
}
