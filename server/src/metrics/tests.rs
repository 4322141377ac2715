use std::time::Duration;

use super::*;

/// The value of the sample `series` (name and labels exactly as rendered).
fn sample(text: &str, series: &str) -> Option<f64> {
    text.lines()
        .find_map(|l| l.strip_prefix(series)?.strip_prefix(' '))
        .map(|v| v.parse().expect("a number"))
}

/// Checks the OpenMetrics text format line by line: `# HELP`, `# TYPE` and `# UNIT` of the
/// family that follows, each sample `name{label="value",...} number` inside the family last
/// declared (its name, or the name with a suffix its type allows), one `# EOF` at the end.
fn assert_well_formed(text: &str) {
    let (body, eof) = text.rsplit_once("# EOF\n").expect("ends with # EOF");
    assert!(eof.is_empty() && !body.contains("# EOF"), "{text}");
    let mut family: Option<(String, String)> = None;
    let name_ok = |n: &str| {
        !n.is_empty()
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':')
            && !n.starts_with(|c: char| c.is_ascii_digit())
    };
    for line in body.lines() {
        if let Some(meta) = line.strip_prefix("# ") {
            let mut words = meta.splitn(3, ' ');
            let (kind, name) = (words.next().unwrap(), words.next().expect("a name"));
            assert!(name_ok(name), "{line}");
            match kind {
                "TYPE" => {
                    let ty = words.next().expect("a type");
                    let types = ["counter", "gauge", "histogram", "info", "unknown"];
                    assert!(types.contains(&ty), "{line}");
                    family = Some((name.to_owned(), ty.to_owned()));
                }
                "HELP" | "UNIT" => assert!(words.next().is_some(), "{line}"),
                _ => panic!("unknown descriptor: {line}"),
            }
            continue;
        }
        let (series, value) = line.rsplit_once(' ').expect("series and value");
        value
            .parse::<f64>()
            .unwrap_or_else(|_| panic!("not a number: {line}"));
        let (name, labels) = match series.split_once('{') {
            Some((name, labels)) => (name, labels.strip_suffix('}').expect("closed labels")),
            None => (series, ""),
        };
        for label in labels.split(',').filter(|l| !l.is_empty()) {
            let (key, value) = label.split_once('=').expect("key=value");
            assert!(name_ok(key), "{line}");
            assert!(
                value.len() >= 2 && value.starts_with('"') && value.ends_with('"'),
                "{line}"
            );
        }
        let (family, ty) = family.as_ref().expect("a sample after its # TYPE");
        let suffixes: &[&str] = match ty.as_str() {
            "counter" => &["_total", "_created"],
            "histogram" => &["_bucket", "_sum", "_count", "_created"],
            "info" => &["_info"],
            _ => &[""],
        };
        let suffix = name.strip_prefix(family.as_str()).unwrap_or("?");
        assert!(
            suffixes.contains(&suffix),
            "{line} in family {family} ({ty})"
        );
    }
}

#[test]
fn histogram_buckets_are_cumulative_and_counts_add_up() {
    let m = Metrics::default();
    m.observe("http", "/plan", "200", None, 0.003);
    m.observe("http", "/plan", "200", None, 0.2);
    m.observe("http", "/plan", "400", Some("malformed_json"), 100.0);
    let text = m.render();
    let requests = r#"graspd_requests_total{transport="http",route="/plan",status="200"}"#;
    assert_eq!(sample(&text, requests), Some(2.0), "{text}");
    let bucket = |le: &str| {
        sample(
            &text,
            &format!(
                r#"graspd_request_duration_seconds_bucket{{le="{le}",transport="http",route="/plan"}}"#
            ),
        )
    };
    assert_eq!(bucket("0.005"), Some(1.0), "{text}");
    assert_eq!(bucket("0.25"), Some(2.0));
    assert_eq!(bucket("30.0"), Some(2.0));
    assert_eq!(bucket("+Inf"), Some(3.0));
    let count = r#"graspd_request_duration_seconds_count{transport="http",route="/plan"}"#;
    assert_eq!(sample(&text, count), Some(3.0));
    assert_well_formed(&text);
}

#[test]
fn each_stage_is_observed_once_per_call_with_its_total() {
    let m = Metrics::default();
    let mut timings = Timings::default();
    timings.record("decode", 0.7);
    timings.record("normals", 30.0);
    // A stage that runs twice in one call (per object, say) counts once with its sum.
    timings.record("normals", 40.0);
    m.observe_stages(Operation::Plan, &timings);
    let text = m.render();
    let series = |stage: &str, suffix: &str| {
        format!(r#"graspd_stage_duration_seconds_{suffix}{{route="plan",stage="{stage}"}}"#)
    };
    let bucket = |stage: &str, le: &str| {
        let name = format!(
            r#"graspd_stage_duration_seconds_bucket{{le="{le}",route="plan",stage="{stage}"}}"#
        );
        sample(&text, &name)
    };
    assert_eq!(bucket("decode", "0.0005"), Some(0.0), "{text}");
    assert_eq!(bucket("decode", "0.001"), Some(1.0));
    assert_eq!(bucket("normals", "0.05"), Some(0.0));
    assert_eq!(bucket("normals", "0.1"), Some(1.0));
    assert_eq!(sample(&text, &series("normals", "count")), Some(1.0));
    let sum = sample(&text, &series("normals", "sum")).unwrap();
    assert!((sum - 0.07).abs() < 1e-12, "{sum}");
    let buckets = text
        .lines()
        .filter(|l| {
            l.starts_with("graspd_stage_duration_seconds_bucket{")
                && l.contains(r#"route="plan",stage="decode"}"#)
        })
        .count();
    assert_eq!(buckets, STAGE_BUCKETS_S.len() + 1, "{text}");
    assert_well_formed(&text);
}

#[test]
fn rejections_are_counted_by_error_code() {
    let m = Metrics::default();
    m.observe("http", "/plan", "503", Some("overloaded"), 0.001);
    m.observe(
        "grpc",
        "/grasp.v1.GraspPlanner/Plan",
        "Unavailable",
        Some("overloaded"),
        0.001,
    );
    m.observe("http", "/plan", "504", Some("timeout"), 30.0);
    m.observe("http", "/plan", "200", None, 0.1);
    let text = m.render();
    assert_eq!(
        sample(&text, r#"graspd_rejections_total{reason="overloaded"}"#),
        Some(2.0)
    );
    assert_eq!(
        sample(&text, r#"graspd_rejections_total{reason="timeout"}"#),
        Some(1.0)
    );
    assert_eq!(
        text.matches("graspd_rejections_total{").count(),
        2,
        "{text}"
    );
}

#[test]
fn build_and_model_are_reported_as_info_series() {
    let m = Metrics::default();
    let text = m.render();
    let rustc = env!("GRASPD_RUSTC_VERSION");
    let build = format!(
        r#"graspd_build_info{{version="{}",rustc="{rustc}"}}"#,
        env!("CARGO_PKG_VERSION")
    );
    assert_eq!(sample(&text, &build), Some(1.0), "{text}");
    assert!(
        rustc.starts_with("1.") && rustc.split('.').count() == 3,
        "{rustc}"
    );
    assert!(
        !text.contains("graspd_model_info{"),
        "no model until one is set"
    );
    let network = ModelInfo {
        name: "graspd-contact-graspnet".into(),
        version: "3".into(),
        params: 1,
        fallback: false,
    };
    m.set_model(&network);
    let geometric = ModelInfo {
        name: "geometric-gpd".into(),
        version: "1".into(),
        params: 0,
        fallback: true,
    };
    m.set_model(&geometric);
    let text = m.render();
    let model = r#"graspd_model_info{name="geometric-gpd",version="1",fallback="true"}"#;
    assert_eq!(sample(&text, model), Some(1.0), "{text}");
    assert_eq!(
        text.matches("graspd_model_info{").count(),
        1,
        "the last model only"
    );
    assert_well_formed(&text);
}

#[test]
fn process_metrics_are_sampled_at_render_on_linux() {
    let text = Metrics::default().render();
    if cfg!(target_os = "linux") {
        let rss = sample(&text, "process_resident_memory_bytes").expect("RSS");
        assert!(rss > 1e6, "{rss}");
        assert!(
            sample(&text, "process_cpu_seconds_total").is_some(),
            "{text}"
        );
        assert!(sample(&text, "process_open_fds").unwrap() >= 3.0);
        assert!(sample(&text, "process_start_time_seconds").unwrap() > 1.5e9);
    }
    assert_well_formed(&text);
}

#[tokio::test]
async fn open_connections_are_reported_per_port() {
    let m = Metrics::default();
    let limit = ConnectionLimit::new(8, Duration::from_secs(5));
    m.watch_connections("http", limit.clone());
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let _client = tokio::net::TcpStream::connect(listener.local_addr().unwrap())
        .await
        .unwrap();
    let accepted = limit.accept(&listener).await;
    let open = r#"graspd_open_connections{port="http"}"#;
    assert_eq!(sample(&m.render(), open), Some(1.0));
    drop(accepted);
    assert_eq!(sample(&m.render(), open), Some(0.0));
}

#[test]
fn in_flight_and_queued_gauges_follow_their_holders() {
    let m = Metrics::default();
    let a = m.plan_started();
    let b = m.plan_started();
    assert_eq!(m.plans_in_flight(), 2);
    drop(a);
    assert_eq!(m.plans_in_flight(), 1);
    drop(b);
    m.plans_queued().inc();
    let text = m.render();
    assert_eq!(sample(&text, "graspd_plans_in_flight"), Some(0.0));
    assert_eq!(sample(&text, "graspd_plans_queued"), Some(1.0));
}
