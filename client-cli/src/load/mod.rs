//! `grasp-cli bench load`: a load generator over REST or gRPC, for `--duration` or until
//! `--requests` have been sent. Closed loop by default: `--concurrency` workers each send the next
//! request as soon as their previous one is answered. Open loop with `--rate`: requests start on
//! a fixed schedule, at most `--concurrency` in flight, and each latency counts from its
//! scheduled start, so a server that falls behind shows as latency instead of slowing the
//! generator down (the coordinated omission a closed loop has). The report gives the
//! throughput, the count of each status and the latency percentiles of the successful and of
//! the refused requests.

mod report;
pub mod target;

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use report::{Recorder, Report, RunInfo};
use target::Target;

use crate::progress;

/// Used when neither `--duration` nor `--requests` is given.
const DEFAULT_DURATION: Duration = Duration::from_secs(10);

#[derive(Debug, clap::Args)]
pub struct LoadArgs {
    /// A `/plan` request body (REST JSON; over gRPC the same request is sent as a
    /// `PlanRequest`). Default: `{}`, which needs --cloud.
    #[arg(long)]
    pub request: Option<PathBuf>,
    /// A cloud file (.ply, .pcd, .json) that becomes the request's `cloud`.
    #[arg(long)]
    pub cloud: Option<PathBuf>,
    /// Requests in flight at once (closed loop: one per worker); with --rate, the most in
    /// flight at once.
    #[arg(long, default_value_t = 1)]
    pub concurrency: usize,
    /// Start this many requests per second on a fixed schedule (open loop) instead of one as
    /// each answer arrives.
    #[arg(long)]
    pub rate: Option<f64>,
    /// Run this long, in seconds (default 10 when --requests is not given); requests in flight
    /// at the end are waited for and counted.
    #[arg(long, value_parser = grasp_api::fields::parse_seconds, conflicts_with = "requests")]
    pub duration: Option<Duration>,
    /// Send this many requests in all.
    #[arg(long)]
    pub requests: Option<u64>,
    /// Longest one request may take, in seconds; slower ones count as `timeout` (REST) or
    /// `CANCELLED`/`DEADLINE_EXCEEDED` (gRPC).
    #[arg(long, value_parser = grasp_api::fields::parse_seconds, default_value = "60")]
    pub timeout: Duration,
    /// Server URL (default http://127.0.0.1:8080, or http://127.0.0.1:50051 with --grpc).
    #[arg(long)]
    pub server: Option<String>,
    /// Use gRPC instead of REST.
    #[arg(long)]
    pub grpc: bool,
    #[command(flatten)]
    pub access: crate::access::Access,
    /// Print the report as JSON (and no progress bar).
    #[arg(long)]
    pub json: bool,
    /// Also write the JSON report to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// When a run stops.
#[derive(Debug, Clone, Copy)]
enum Limit {
    Until(Instant),
    Requests(u64),
}

/// Runs the load and returns the report (JSON with --json, else text).
pub async fn run(args: &LoadArgs) -> Result<String> {
    if args.concurrency == 0 {
        bail!("--concurrency must be at least 1");
    }
    if let Some(rate) = args.rate
        && !(rate.is_finite() && rate > 0.0)
    {
        bail!("--rate must be a positive number of requests per second");
    }
    if args.requests == Some(0) {
        bail!("--requests must be at least 1");
    }
    if args.request.is_none() && args.cloud.is_none() {
        bail!("give a --request file, a --cloud file, or both");
    }
    let body = target::plan_request(args.request.as_deref(), args.cloud.as_deref())?;
    let (transport, default_server) = if args.grpc {
        ("grpc", "http://127.0.0.1:50051")
    } else {
        ("rest", "http://127.0.0.1:8080")
    };
    let server = args.server.as_deref().unwrap_or(default_server);
    let target = if args.grpc {
        Target::grpc(server, &body, args.timeout, &args.access)?
    } else {
        Target::rest(server, &body, args.timeout, &args.access)?
    };
    let duration = match args.requests {
        Some(_) => None,
        None => Some(args.duration.unwrap_or(DEFAULT_DURATION)),
    };
    let run = RunInfo {
        transport,
        server: server.to_owned(),
        request: describe_request(args),
        concurrency: args.concurrency,
        rate_per_s: args.rate,
        duration_s: duration.map(|d| d.as_secs_f64()),
        max_requests: args.requests,
    };

    let started = Instant::now();
    // Requests done out of the count, or the clock's share of the duration; hidden with --json.
    let (limit, bar) = match (args.requests, duration) {
        (Some(n), _) => (
            Limit::Requests(n),
            progress::counter(n, "requests", args.json),
        ),
        (None, Some(d)) => (
            Limit::Until(started + d),
            progress::timer(d, "requests", args.json),
        ),
        (None, None) => unreachable!("a duration is chosen when no request count is"),
    };
    let recorder = Arc::new(Mutex::new(Recorder::default()));
    let sent = Arc::new(AtomicU64::new(0));
    let schedule = Schedule {
        limit,
        started,
        rate: args.rate,
    };
    let mut workers = tokio::task::JoinSet::new();
    for _ in 0..args.concurrency {
        let mut connection = target.connect()?;
        let recorder = Arc::clone(&recorder);
        let sent = Arc::clone(&sent);
        let bar = bar.clone();
        workers.spawn(async move {
            while let Some(start) = schedule.next_start(&sent) {
                tokio::time::sleep_until(start.into()).await;
                let outcome = connection.send().await;
                let latency = start.elapsed();
                let (ok, failed) = {
                    let mut r = recorder.lock().expect("no worker panics holding the lock");
                    r.record(latency, outcome);
                    (r.ok(), r.failed())
                };
                bar.inc(1);
                bar.set_message(format!("ok {ok}, failed {failed}"));
            }
        });
    }
    while let Some(result) = workers.join_next().await {
        result.context("a load worker")?;
    }
    let elapsed = started.elapsed();
    bar.finish_and_clear();

    let report = recorder
        .lock()
        .expect("the workers are done")
        .report(run, elapsed);
    write_report(args, &report)
}

/// When requests start.
#[derive(Debug, Clone, Copy)]
struct Schedule {
    limit: Limit,
    started: Instant,
    /// Requests per second for an open loop; `None` for a closed one.
    rate: Option<f64>,
}

impl Schedule {
    /// Claims the next request of a run and says when it is due (now, in a closed loop), or
    /// `None` when the run is over.
    fn next_start(&self, sent: &AtomicU64) -> Option<Instant> {
        let Some(rate) = self.rate else {
            let more = match self.limit {
                Limit::Until(end) => Instant::now() < end,
                Limit::Requests(n) => sent.fetch_add(1, Ordering::Relaxed) < n,
            };
            return more.then(Instant::now);
        };
        let k = sent.fetch_add(1, Ordering::Relaxed);
        let due = self.started + Duration::from_secs_f64(k as f64 / rate);
        let more = match self.limit {
            Limit::Until(end) => due < end,
            Limit::Requests(n) => k < n,
        };
        more.then_some(due)
    }
}

fn describe_request(args: &LoadArgs) -> String {
    let name = |p: &Option<PathBuf>| p.as_ref().map(|p| p.display().to_string());
    match (name(&args.request), name(&args.cloud)) {
        (Some(r), Some(c)) => format!("{r} with cloud {c}"),
        (Some(r), None) => r,
        (None, Some(c)) => format!("cloud {c}"),
        (None, None) => String::new(),
    }
}

fn write_report(args: &LoadArgs, report: &Report) -> Result<String> {
    let json = serde_json::to_string_pretty(report)? + "\n";
    if let Some(path) = &args.out {
        std::fs::write(path, &json).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(if args.json { json } else { report.human() })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed(limit: Limit) -> Schedule {
        Schedule {
            limit,
            started: Instant::now(),
            rate: None,
        }
    }

    #[test]
    fn a_request_count_is_claimed_exactly_once_per_request() {
        let sent = AtomicU64::new(0);
        let schedule = closed(Limit::Requests(4));
        let claimed = (0..10)
            .filter(|_| schedule.next_start(&sent).is_some())
            .count();
        assert_eq!(claimed, 4);
    }

    #[test]
    fn a_duration_ends_at_its_deadline() {
        let sent = AtomicU64::new(0);
        let later = closed(Limit::Until(Instant::now() + Duration::from_secs(60)));
        assert!(later.next_start(&sent).is_some());
        assert!(
            closed(Limit::Until(Instant::now()))
                .next_start(&sent)
                .is_none()
        );
    }

    #[test]
    fn an_open_loop_schedules_starts_at_the_rate_until_the_limit() {
        let started = Instant::now();
        let schedule = Schedule {
            limit: Limit::Until(started + Duration::from_millis(1000)),
            started,
            rate: Some(4.0),
        };
        let sent = AtomicU64::new(0);
        let starts: Vec<Duration> =
            std::iter::from_fn(|| schedule.next_start(&sent).map(|t| t - started)).collect();
        let ms: Vec<u128> = starts.iter().map(Duration::as_millis).collect();
        // Due times do not depend on when they are claimed: 4/s for 1 s is 0, 250, 500, 750 ms.
        assert_eq!(ms, vec![0, 250, 500, 750]);
        let counted = Schedule {
            limit: Limit::Requests(3),
            ..schedule
        };
        let sent = AtomicU64::new(0);
        assert_eq!(std::iter::from_fn(|| counted.next_start(&sent)).count(), 3);
    }

    #[test]
    fn seconds_parse_as_fractions_and_refuse_negatives() {
        assert_eq!(
            grasp_api::fields::parse_seconds("2.5"),
            Ok(Duration::from_millis(2500))
        );
        assert!(grasp_api::fields::parse_seconds("-1").is_err());
        assert!(grasp_api::fields::parse_seconds("soon").is_err());
    }
}
