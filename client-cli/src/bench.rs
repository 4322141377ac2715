//! `grasp-cli bench latency`: sequential `/plan` latency against a running server.

use std::fmt::Write as _;
use std::time::Instant;

use anyhow::{Result, bail};

use crate::BenchArgs;
use crate::{progress, transport};

/// Runs the warm-up and the measured requests, and formats the report.
pub async fn run(args: &BenchArgs) -> Result<String> {
    if args.requests == 0 {
        bail!("--requests must be at least 1");
    }
    let bar = progress::counter((args.warmup + args.requests) as u64, "requests", false);
    bar.set_message("warm-up");
    for _ in 0..args.warmup {
        transport::plan(&args.plan).await?;
        bar.inc(1);
    }
    bar.set_message("measured");
    let mut round_trip_ms = Vec::with_capacity(args.requests);
    let mut server_ms = Vec::with_capacity(args.requests);
    let mut grasps = 0;
    for _ in 0..args.requests {
        let start = Instant::now();
        let response = transport::plan(&args.plan).await?;
        round_trip_ms.push(start.elapsed().as_secs_f64() * 1e3);
        server_ms.push(response.timings_ms.sum());
        grasps = response.grasps.len();
        bar.inc(1);
    }
    bar.finish_and_clear();
    let transport = if args.plan.server.grpc {
        "gRPC Plan"
    } else {
        "REST /plan"
    };
    let mut out = String::new();
    writeln!(
        out,
        "{transport} on {}: {} requests after {} warm-up, {grasps} grasps per response",
        [&args.plan.request, &args.plan.cloud]
            .into_iter()
            .flatten()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" with cloud "),
        args.requests,
        args.warmup
    )?;
    writeln!(
        out,
        "{}",
        summary("round trip (client)", &mut round_trip_ms)
    )?;
    writeln!(
        out,
        "{}",
        summary("pipeline (server stages)", &mut server_ms)
    )?;
    Ok(out)
}

/// `name: p50 … p90 … p99 … max … mean … ms` (nearest-rank percentiles).
fn summary(name: &str, ms: &mut [f64]) -> String {
    ms.sort_by(f64::total_cmp);
    let rank = |p: f64| ms[((p * ms.len() as f64).ceil() as usize).clamp(1, ms.len()) - 1];
    let mean = ms.iter().sum::<f64>() / ms.len() as f64;
    format!(
        "{name:<26} p50 {:7.1}  p90 {:7.1}  p99 {:7.1}  max {:7.1}  mean {:7.1} ms",
        rank(0.50),
        rank(0.90),
        rank(0.99),
        ms[ms.len() - 1],
        mean
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let mut ms: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let line = summary("x", &mut ms);
        assert!(line.contains("p50    50.0"), "{line}");
        assert!(line.contains("p99    99.0"), "{line}");
        assert!(line.contains("max   100.0"), "{line}");
        let mut one = vec![7.0];
        assert!(summary("x", &mut one).contains("p50     7.0"));
    }
}
