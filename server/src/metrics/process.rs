//! The standard `process_*` metrics of the Prometheus client libraries, read from `/proc` at each
//! scrape. `prometheus-client` has no process collector (unlike the Go and Java clients), so this
//! is a small Linux reader of its own; on other systems nothing is reported.

use prometheus_client::registry::Registry;

#[cfg(target_os = "linux")]
pub fn register(registry: &mut Registry) {
    registry.register_collector(Box::new(linux::ProcessCollector));
}

#[cfg(not(target_os = "linux"))]
pub fn register(_registry: &mut Registry) {}

#[cfg(target_os = "linux")]
mod linux {
    use std::fmt;

    use prometheus_client::collector::Collector;
    use prometheus_client::encoding::{DescriptorEncoder, EncodeGaugeValue, EncodeMetric};
    use prometheus_client::metrics::counter::ConstCounter;
    use prometheus_client::metrics::gauge::ConstGauge;
    use prometheus_client::registry::Unit;

    /// The unit of the times in `/proc/<pid>/stat` (USER_HZ): 100 on every architecture graspd
    /// is built for. `sysconf(_SC_CLK_TCK)` would say so too, but needs `unsafe` (forbidden in
    /// this workspace); the Go client's procfs library assumes the same.
    const TICKS_PER_SECOND: f64 = 100.0;

    /// What one scrape reads; a file that cannot be read or parsed leaves its fields out.
    #[derive(Debug, Default, PartialEq)]
    pub struct Sample {
        pub cpu_seconds: Option<f64>,
        pub resident_bytes: Option<i64>,
        pub virtual_bytes: Option<i64>,
        pub start_time_seconds: Option<f64>,
        pub open_fds: Option<i64>,
        pub max_fds: Option<i64>,
    }

    impl Sample {
        pub fn read() -> Self {
            let read = |path: &str| std::fs::read_to_string(path).ok();
            let stat = read("/proc/self/stat").and_then(|s| Stat::parse(&s));
            let boot_time = read("/proc/stat").and_then(|s| boot_time(&s));
            Self {
                cpu_seconds: stat.as_ref().map(|s| s.cpu_ticks as f64 / TICKS_PER_SECOND),
                resident_bytes: read("/proc/self/status").and_then(|s| resident_bytes(&s)),
                virtual_bytes: stat.as_ref().map(|s| s.virtual_bytes),
                start_time_seconds: stat
                    .as_ref()
                    .zip(boot_time)
                    .map(|(s, boot)| boot as f64 + s.start_ticks as f64 / TICKS_PER_SECOND),
                open_fds: std::fs::read_dir("/proc/self/fd")
                    .ok()
                    .map(|dir| i64::try_from(dir.count()).unwrap_or(i64::MAX)),
                max_fds: read("/proc/self/limits").and_then(|s| max_open_files(&s)),
            }
        }
    }

    /// The fields of `/proc/self/stat` used here (proc(5)).
    #[derive(Debug, PartialEq)]
    pub struct Stat {
        /// utime + stime.
        pub cpu_ticks: u64,
        /// Since boot.
        pub start_ticks: u64,
        pub virtual_bytes: i64,
    }

    impl Stat {
        pub fn parse(text: &str) -> Option<Self> {
            // The command name (field 2) is in parentheses and may itself hold spaces and ')':
            // the fields that follow start after the last ')', with field 3 (state).
            let rest = &text[text.rfind(')')? + 1..];
            let fields: Vec<&str> = rest.split_ascii_whitespace().collect();
            let field = |n: usize| fields.get(n - 3)?.parse::<u64>().ok();
            Some(Self {
                cpu_ticks: field(14)? + field(15)?,
                start_ticks: field(22)?,
                virtual_bytes: i64::try_from(field(23)?).ok()?,
            })
        }
    }

    /// `VmRSS` of `/proc/self/status`, in bytes. `/proc/self/statm` and the stat file count
    /// resident memory in pages, whose size (4 to 64 KiB on aarch64) only `sysconf` tells; the
    /// status file says kilobytes.
    pub fn resident_bytes(status: &str) -> Option<i64> {
        let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
        let kib: i64 = line["VmRSS:".len()..]
            .trim()
            .strip_suffix("kB")?
            .trim()
            .parse()
            .ok()?;
        kib.checked_mul(1024)
    }

    /// `btime` of `/proc/stat`: the boot time, in seconds since the epoch.
    pub fn boot_time(stat: &str) -> Option<u64> {
        stat.lines()
            .find_map(|l| l.strip_prefix("btime "))?
            .trim()
            .parse()
            .ok()
    }

    /// The soft limit of open files in `/proc/self/limits` (`None` when unlimited).
    pub fn max_open_files(limits: &str) -> Option<i64> {
        let line = limits.lines().find(|l| l.starts_with("Max open files"))?;
        line["Max open files".len()..]
            .split_ascii_whitespace()
            .next()?
            .parse()
            .ok()
    }

    fn gauge<N: EncodeGaugeValue>(
        encoder: &mut DescriptorEncoder<'_>,
        name: &str,
        help: &str,
        unit: Option<&Unit>,
        value: Option<N>,
    ) -> Result<(), fmt::Error> {
        let Some(value) = value else { return Ok(()) };
        let gauge = ConstGauge::new(value);
        gauge.encode(encoder.encode_descriptor(name, help, unit, gauge.metric_type())?)
    }

    #[derive(Debug)]
    pub struct ProcessCollector;

    impl Collector for ProcessCollector {
        fn encode(&self, mut encoder: DescriptorEncoder<'_>) -> Result<(), fmt::Error> {
            let sample = Sample::read();
            if let Some(seconds) = sample.cpu_seconds {
                let counter = ConstCounter::new(seconds);
                counter.encode(encoder.encode_descriptor(
                    "process_cpu",
                    "User and system CPU time spent.",
                    Some(&Unit::Seconds),
                    counter.metric_type(),
                )?)?;
            }
            let bytes = Some(&Unit::Bytes);
            let seconds = Some(&Unit::Seconds);
            let memory = "Resident memory size.";
            gauge(
                &mut encoder,
                "process_resident_memory",
                memory,
                bytes,
                sample.resident_bytes,
            )?;
            let memory = "Virtual memory size.";
            gauge(
                &mut encoder,
                "process_virtual_memory",
                memory,
                bytes,
                sample.virtual_bytes,
            )?;
            let start = "Start time of the process since the Unix epoch.";
            gauge(
                &mut encoder,
                "process_start_time",
                start,
                seconds,
                sample.start_time_seconds,
            )?;
            let fds = "Open file descriptors.";
            gauge(&mut encoder, "process_open_fds", fds, None, sample.open_fds)?;
            let fds = "Limit of open file descriptors (soft).";
            gauge(&mut encoder, "process_max_fds", fds, None, sample.max_fds)?;
            Ok(())
        }
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn stat_fields_are_found_after_a_command_name_with_spaces_and_parentheses() {
            // proc(5) layout; fields 14, 15 (utime, stime), 22 (starttime), 23 (vsize).
            let mut fields: Vec<String> = (3..=52).map(|n| n.to_string()).collect();
            fields[14 - 3] = "250".into();
            fields[15 - 3] = "50".into();
            fields[22 - 3] = "12345".into();
            fields[23 - 3] = "104857600".into();
            let text = format!("4242 (tokio) (x) {}\n", fields.join(" "));
            assert_eq!(
                Stat::parse(&text),
                Some(Stat {
                    cpu_ticks: 300,
                    start_ticks: 12345,
                    virtual_bytes: 104_857_600,
                })
            );
            assert_eq!(Stat::parse("4242 (cut short) R 1 2"), None);
        }

        #[test]
        fn status_limits_and_boot_time_parse() {
            let status = "Name:\tgraspd\nVmPeak:\t  300 kB\nVmRSS:\t   10240 kB\nThreads:\t9\n";
            assert_eq!(resident_bytes(status), Some(10 * 1024 * 1024));
            assert_eq!(resident_bytes("Name:\tkthreadd\n"), None);
            assert_eq!(
                boot_time("cpu  1 2 3\nbtime 1700000000\nprocesses 9\n"),
                Some(1_700_000_000)
            );
            let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                          Max open files            1024                 1048576              files\n";
            assert_eq!(max_open_files(limits), Some(1024));
            let unlimited =
                "Max open files            unlimited            unlimited            files\n";
            assert_eq!(max_open_files(unlimited), None);
        }

        #[test]
        fn this_process_is_sampled() {
            let sample = Sample::read();
            assert!(sample.resident_bytes.unwrap() > 1024 * 1024, "{sample:?}");
            assert!(sample.cpu_seconds.unwrap() >= 0.0);
            assert!(sample.open_fds.unwrap() >= 3, "{sample:?}");
            let now = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_secs_f64();
            let start = sample.start_time_seconds.unwrap();
            // A test process started within the hour (boot time is in whole seconds).
            assert!(
                start <= now + 1.0 && start > now - 3600.0,
                "{start} vs {now}"
            );
        }
    }
}
