//! What a load run measured: the latency histograms of successful and of refused requests, the
//! count of each status, and the report (JSON and text) made from them.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Duration;

use hdrhistogram::Histogram;
use serde::Serialize;

/// Latencies are recorded in microseconds from 1 µs to 10 min with 3 significant digits, so a
/// percentile is within 0.1 % of the exact nearest-rank value.
const HISTOGRAM_MAX_US: u64 = 600_000_000;
const SIGNIFICANT_DIGITS: u8 = 3;
/// Distinct failure messages kept for the report (enough to tell the causes apart).
const MAX_ERROR_SAMPLES: usize = 5;

/// The result of one request: its status (`200`, `503`, `OK`, `UNAVAILABLE`, or a transport
/// failure such as `connect error`), whether it succeeded, and why not.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outcome {
    pub status: String,
    pub ok: bool,
    pub error: Option<String>,
    /// The server turned the request away for load (REST 503, gRPC `UNAVAILABLE` or
    /// `RESOURCE_EXHAUSTED` from the server itself, not from a failed connection).
    pub refused: bool,
    /// The retry hint of a refusal: `Retry-After` (REST) or `google.rpc.RetryInfo` (gRPC).
    pub retry_after: Option<Duration>,
}

impl Outcome {
    pub fn success(status: impl Into<String>) -> Self {
        Self {
            status: status.into(),
            ok: true,
            error: None,
            refused: false,
            retry_after: None,
        }
    }

    pub fn failure(status: impl Into<String>, error: impl Into<String>) -> Self {
        Self {
            status: status.into(),
            ok: false,
            error: Some(error.into()),
            refused: false,
            retry_after: None,
        }
    }

    pub fn refusal(
        status: impl Into<String>,
        error: impl Into<String>,
        retry_after: Option<Duration>,
    ) -> Self {
        Self {
            refused: true,
            retry_after,
            ..Self::failure(status, error)
        }
    }
}

/// Accumulates the outcomes of a run.
#[derive(Debug)]
pub struct Recorder {
    /// Latency of the successful requests only: refusals (503 at the admission limit) return in
    /// microseconds and would hide the planning time.
    ok_latency_us: Histogram<u64>,
    /// How long a refusal took to come back: a server that sheds load answers at once.
    refused_latency_us: Histogram<u64>,
    refused_with_retry_after: u64,
    statuses: BTreeMap<String, u64>,
    ok: u64,
    failed: u64,
    error_samples: Vec<String>,
}

fn latency_histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, HISTOGRAM_MAX_US, SIGNIFICANT_DIGITS)
        .expect("constant histogram bounds are valid")
}

fn record_us(histogram: &mut Histogram<u64>, latency: Duration) {
    let us = u64::try_from(latency.as_micros()).unwrap_or(u64::MAX);
    histogram.saturating_record(us.max(1));
}

impl Default for Recorder {
    fn default() -> Self {
        Self {
            ok_latency_us: latency_histogram(),
            refused_latency_us: latency_histogram(),
            refused_with_retry_after: 0,
            statuses: BTreeMap::new(),
            ok: 0,
            failed: 0,
            error_samples: Vec::new(),
        }
    }
}

impl LatencyMs {
    fn of(h: &Histogram<u64>) -> Option<Self> {
        let ms = |us: u64| us as f64 / 1e3;
        (!h.is_empty()).then(|| Self {
            min: ms(h.min()),
            p50: ms(h.value_at_quantile(0.50)),
            p90: ms(h.value_at_quantile(0.90)),
            p99: ms(h.value_at_quantile(0.99)),
            p999: ms(h.value_at_quantile(0.999)),
            max: ms(h.max()),
            mean: h.mean() / 1e3,
        })
    }
}

impl Recorder {
    pub fn record(&mut self, latency: Duration, outcome: Outcome) {
        let Outcome {
            status,
            ok,
            error,
            refused,
            retry_after,
        } = outcome;
        *self.statuses.entry(status).or_default() += 1;
        if ok {
            self.ok += 1;
            record_us(&mut self.ok_latency_us, latency);
        } else {
            self.failed += 1;
            if refused {
                record_us(&mut self.refused_latency_us, latency);
                self.refused_with_retry_after += u64::from(retry_after.is_some());
            }
            if let Some(e) = error
                && self.error_samples.len() < MAX_ERROR_SAMPLES
                && !self.error_samples.contains(&e)
            {
                self.error_samples.push(e);
            }
        }
    }

    pub fn ok(&self) -> u64 {
        self.ok
    }

    pub fn failed(&self) -> u64 {
        self.failed
    }

    pub fn report(&self, run: RunInfo, elapsed: Duration) -> Report {
        let requests = self.ok + self.failed;
        let secs = elapsed.as_secs_f64();
        let per_s = |n: u64| if secs > 0.0 { n as f64 / secs } else { 0.0 };
        let refused = LatencyMs::of(&self.refused_latency_us).map(|latency_ms| Refused {
            count: self.refused_latency_us.len(),
            with_retry_after: self.refused_with_retry_after,
            latency_ms,
        });
        Report {
            run,
            elapsed_s: secs,
            requests,
            ok: self.ok,
            failed: self.failed,
            requests_per_s: per_s(requests),
            ok_per_s: per_s(self.ok),
            statuses: self.statuses.clone(),
            latency_ms: LatencyMs::of(&self.ok_latency_us),
            refused,
            error_samples: self.error_samples.clone(),
        }
    }
}

/// What was run, as the report states it.
#[derive(Debug, Clone, Serialize)]
pub struct RunInfo {
    /// `rest` or `grpc`.
    pub transport: &'static str,
    pub server: String,
    pub request: String,
    pub concurrency: usize,
    /// Requests started per second when the run is open-loop (`--rate`); absent for a closed
    /// loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_per_s: Option<f64>,
    /// The run's limit: seconds or a request count.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_requests: Option<u64>,
}

/// Client-side round trip of the successful requests, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LatencyMs {
    pub min: f64,
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub p999: f64,
    pub max: f64,
    pub mean: f64,
}

/// The requests the server turned away for load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Refused {
    pub count: u64,
    /// How many of them said when to come back.
    pub with_retry_after: u64,
    /// Client-side round trip of the refusals.
    pub latency_ms: LatencyMs,
}

/// The `--json` report of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub run: RunInfo,
    pub elapsed_s: f64,
    pub requests: u64,
    pub ok: u64,
    pub failed: u64,
    pub requests_per_s: f64,
    /// Successful plans per second: the throughput.
    pub ok_per_s: f64,
    /// Requests per status: HTTP status codes over REST, gRPC code names over gRPC, and
    /// transport failures (`connect error`, `timeout`, ...).
    pub statuses: BTreeMap<String, u64>,
    /// `null` when no request succeeded.
    pub latency_ms: Option<LatencyMs>,
    /// Absent when nothing was refused.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refused: Option<Refused>,
    pub error_samples: Vec<String>,
}

impl Report {
    /// The report as text for a terminal.
    pub fn human(&self) -> String {
        let r = &self.run;
        let mut out = String::new();
        let limit = match (r.duration_s, r.max_requests) {
            (Some(s), _) => format!("{s} s"),
            (None, Some(n)) => format!("{n} requests"),
            (None, None) => String::from("unbounded"),
        };
        let pacing = match r.rate_per_s {
            Some(rate) => format!(
                "{rate} requests/s open loop, at most {} in flight",
                r.concurrency
            ),
            None => format!("concurrency {}", r.concurrency),
        };
        let _ = writeln!(
            out,
            "{} {}: {}, {pacing}, {limit}",
            r.transport, r.server, r.request
        );
        let _ = writeln!(
            out,
            "{} requests in {:.2} s: {} ok, {} failed; {:.2} ok/s ({:.2} requests/s)",
            self.requests, self.elapsed_s, self.ok, self.failed, self.ok_per_s, self.requests_per_s
        );
        let statuses: Vec<String> = self
            .statuses
            .iter()
            .map(|(status, n)| format!("{status}: {n}"))
            .collect();
        let _ = writeln!(out, "statuses: {}", statuses.join(", "));
        match &self.latency_ms {
            Some(l) => {
                let _ = writeln!(
                    out,
                    "latency (ok) ms: p50 {:.1}  p90 {:.1}  p99 {:.1}  p99.9 {:.1}  min {:.1}  max {:.1}  mean {:.1}",
                    l.p50, l.p90, l.p99, l.p999, l.min, l.max, l.mean
                );
            }
            None => out.push_str("latency: no successful request\n"),
        }
        if let Some(Refused {
            count,
            with_retry_after,
            latency_ms: l,
        }) = &self.refused
        {
            let _ = writeln!(
                out,
                "refused {count} ({with_retry_after} with a retry hint), ms: p50 {:.1}  p99 {:.1}  max {:.1}",
                l.p50, l.p99, l.max
            );
        }
        for e in &self.error_samples {
            let _ = writeln!(out, "error: {e}");
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_info() -> RunInfo {
        RunInfo {
            transport: "rest",
            server: "http://127.0.0.1:8080".into(),
            request: "r.json".into(),
            concurrency: 2,
            rate_per_s: None,
            duration_s: None,
            max_requests: Some(103),
        }
    }

    #[test]
    fn percentiles_are_nearest_rank_over_successes_within_the_histogram_precision() {
        let mut recorder = Recorder::default();
        // 1..=100 ms in shuffled order, plus fast refusals that must not enter the latencies.
        for i in (1..=100u64).map(|i| (i * 37) % 100 + 1) {
            recorder.record(Duration::from_millis(i), Outcome::success("200"));
        }
        for _ in 0..3 {
            recorder.record(
                Duration::from_micros(50),
                Outcome::failure("503", "graspd answered 503"),
            );
        }
        let report = recorder.report(run_info(), Duration::from_secs(2));
        let l = report.latency_ms.unwrap();
        let close = |got: f64, want: f64| (got - want).abs() <= want * 1e-3;
        assert!(close(l.p50, 50.0), "{l:?}");
        assert!(close(l.p90, 90.0), "{l:?}");
        assert!(close(l.p99, 99.0), "{l:?}");
        assert!(close(l.min, 1.0) && close(l.max, 100.0), "{l:?}");
        assert!(close(l.mean, 50.5), "{l:?}");
        assert_eq!((report.requests, report.ok, report.failed), (103, 100, 3));
        assert_eq!(report.ok_per_s, 50.0);
        assert_eq!(report.requests_per_s, 51.5);
        assert_eq!(report.statuses["200"], 100);
        assert_eq!(report.statuses["503"], 3);
        // One sample per distinct message.
        assert_eq!(report.error_samples, vec!["graspd answered 503".to_owned()]);
    }

    #[test]
    fn refusals_have_their_own_latencies_and_count_their_retry_hints() {
        let mut recorder = Recorder::default();
        recorder.record(Duration::from_millis(80), Outcome::success("200"));
        for ms in [1, 2, 3, 4] {
            let hint = (ms != 4).then(|| Duration::from_secs(1));
            recorder.record(
                Duration::from_millis(ms),
                Outcome::refusal("503", "busy", hint),
            );
        }
        // A failed connection is a failure but not a refusal.
        recorder.record(
            Duration::from_millis(500),
            Outcome::failure("connect error", "refused"),
        );
        let report = recorder.report(run_info(), Duration::from_secs(1));
        let refused = report.refused.unwrap();
        assert_eq!((refused.count, refused.with_retry_after), (4, 3));
        let close = |got: f64, want: f64| (got - want).abs() <= want * 1e-3;
        assert!(close(refused.latency_ms.max, 4.0), "{refused:?}");
        assert!(close(report.latency_ms.unwrap().max, 80.0));
        assert_eq!(report.failed, 5);
        assert!(report.human().contains("refused 4 (3 with a retry hint)"));
        let json = serde_json::to_value(&report).unwrap();
        assert_eq!(json["refused"]["with_retry_after"], 3);
    }

    #[test]
    fn a_run_without_success_has_no_latency_and_keeps_a_few_distinct_errors() {
        let mut recorder = Recorder::default();
        for i in 0..20 {
            recorder.record(
                Duration::from_millis(1),
                Outcome::failure("connect error", format!("refused #{}", i % 7)),
            );
        }
        let report = recorder.report(run_info(), Duration::ZERO);
        assert!(report.latency_ms.is_none());
        assert_eq!(report.error_samples.len(), MAX_ERROR_SAMPLES);
        assert_eq!(report.requests_per_s, 0.0);
        let json = serde_json::to_value(&report).unwrap();
        assert_eq!(json["latency_ms"], serde_json::Value::Null);
        assert_eq!(json["statuses"]["connect error"], 20);
        assert_eq!(json["run"]["max_requests"], 103);
        assert!(json["run"].get("duration_s").is_none());
        assert!(json.get("refused").is_none());
        assert!(report.human().contains("no successful request"));
    }

    #[test]
    fn the_text_report_states_throughput_statuses_and_percentiles() {
        let mut recorder = Recorder::default();
        recorder.record(Duration::from_millis(20), Outcome::success("OK"));
        recorder.record(
            Duration::from_millis(1),
            Outcome::failure("UNAVAILABLE", "busy"),
        );
        let text = recorder.report(run_info(), Duration::from_secs(1)).human();
        assert!(
            text.contains("2 requests in 1.00 s: 1 ok, 1 failed"),
            "{text}"
        );
        assert!(text.contains("OK: 1, UNAVAILABLE: 1"), "{text}");
        assert!(text.contains("p50 20.0"), "{text}");
        assert!(text.contains("error: busy"), "{text}");
    }
}
