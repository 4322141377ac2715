//! The progress bars of the long commands (`bench quality`, `bench load`, `bench latency`).
//!
//! They draw on stderr, and only when stderr is a terminal: in a pipe, a CI log or under `--json`
//! they are hidden, so what the commands print stays the report alone.

use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};

/// Redraws per second at most.
const REFRESH_HZ: u8 = 10;
const WIDTH: usize = 30;

fn on_stderr(length: u64, hidden: bool, bar_style: ProgressStyle) -> ProgressBar {
    if hidden {
        return ProgressBar::hidden();
    }
    // A stderr target draws nothing when stderr is not a terminal.
    let target = ProgressDrawTarget::stderr_with_hz(REFRESH_HZ);
    ProgressBar::with_draw_target(Some(length), target).with_style(bar_style)
}

/// `total` steps counted in `unit` (`runs`, `requests`), with the time left at the pace so far;
/// the message says what runs now.
pub fn counter(total: u64, unit: &str, hidden: bool) -> ProgressBar {
    on_stderr(total, hidden, counter_style(unit))
}

/// A bar over `duration` that fills with the clock, not with the work, so a slow request does
/// not freeze it; its position counts `unit`s done.
pub fn timer(duration: Duration, unit: &str, hidden: bool) -> ProgressBar {
    let bar = on_stderr(0, hidden, timer_style(duration, unit));
    bar.enable_steady_tick(Duration::from_millis(1000 / u64::from(REFRESH_HZ)));
    bar
}

fn filled(fraction: f64) -> String {
    let n = ((fraction.clamp(0.0, 1.0) * WIDTH as f64) as usize).min(WIDTH);
    format!("{}{}", "=".repeat(n), " ".repeat(WIDTH - n))
}

fn counter_template(unit: &str) -> String {
    format!("[{{bar:{WIDTH}}}] {{pos}}/{{len}} {unit}  {{elapsed}}, eta {{eta}}  {{wide_msg}}")
}

fn timer_template(total_s: f64, unit: &str) -> String {
    format!("[{{clock}}] {{elapsed}}/{total_s}s  {{pos}} {unit}  {{wide_msg}}")
}

/// The style of a template of this module (the tests parse each), or indicatif's default.
fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar())
}

fn counter_style(unit: &str) -> ProgressStyle {
    style(&counter_template(unit)).progress_chars("=> ")
}

fn timer_style(duration: Duration, unit: &str) -> ProgressStyle {
    let total = duration.as_secs_f64();
    style(&timer_template(total, unit)).with_key(
        "clock",
        move |state: &ProgressState, out: &mut dyn std::fmt::Write| {
            let _ = out.write_str(&filled(state.elapsed().as_secs_f64() / total));
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_templates_parse() {
        assert_eq!(
            timer_template(2.5, "requests"),
            "[{clock}] {elapsed}/2.5s  {pos} requests  {wide_msg}"
        );
        for template in [counter_template("runs"), timer_template(2.5, "requests")] {
            assert!(
                ProgressStyle::with_template(&template).is_ok(),
                "{template}"
            );
        }
    }

    #[test]
    fn the_clock_fills_with_the_elapsed_share() {
        assert_eq!(filled(0.0), " ".repeat(WIDTH));
        assert_eq!(filled(0.5), format!("{}{}", "=".repeat(15), " ".repeat(15)));
        assert_eq!(filled(3.0), "=".repeat(WIDTH));
    }

    #[test]
    fn hidden_bars_count_but_draw_nothing() {
        let bar = counter(3, "runs", true);
        assert!(bar.is_hidden());
        bar.inc(2);
        assert_eq!(bar.position(), 2);
        assert!(timer(Duration::from_secs(1), "requests", true).is_hidden());
    }
}
