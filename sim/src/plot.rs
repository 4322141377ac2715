//! A small line chart written as SVG text (axes, "nice" ticks, one polyline with markers per
//! series, a legend). Plotting crates need a font backend to lay out text; an SVG viewer lays
//! out `<text>` itself, so plain markup is enough for the reports' figures (`grasp-cli`'s quality
//! report, the task benchmark's precision–recall curves).

use std::fmt::Write as _;

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    /// (x, y), drawn in order.
    pub points: Vec<(f64, f64)>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LineChart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: Vec<Series>,
    /// Fixed axis ranges (a precision–recall plot spans [0, 1] × [0, 1] whatever its data);
    /// `None`: x spans the data, y spans 0 to the data's maximum plus 5%.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

const WIDTH: f64 = 640.0;
const HEIGHT: f64 = 400.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 160.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 55.0;
/// Colour-blind-safe palette (Okabe & Ito, 2008).
const COLOURS: [&str; 6] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9",
];

/// Ticks at 1, 2 or 5 × 10^k covering [lo, hi], about `count` of them.
fn ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / count.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).floor() as i64;
    let last = (hi / step).ceil() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

fn label(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        format!("{v:.2}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_owned()
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl LineChart<'_> {
    pub fn to_svg(&self) -> String {
        let all: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        let (x_lo, x_hi, y_hi) = if all.is_empty() {
            (0.0, 1.0, 1.0)
        } else {
            let x_lo = all.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
            let x_hi = all.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
            let y_hi = all.iter().map(|p| p.1).fold(0.0, f64::max);
            (x_lo, x_hi.max(x_lo + 1e-9), y_hi.max(1e-9))
        };
        let (x_lo, x_hi) = self.x_range.unwrap_or((x_lo, x_hi));
        let (y_lo, y_hi) = self.y_range.unwrap_or((0.0, y_hi * 1.05));
        let x_ticks = ticks(x_lo, x_hi, 6);
        let y_ticks = ticks(y_lo, y_hi, 5);
        let (x0, x1) = (x_ticks[0], *x_ticks.last().unwrap_or(&x_hi));
        let (y0, y1) = (y_ticks[0], *y_ticks.last().unwrap_or(&y_hi));
        let plot_w = WIDTH - LEFT - RIGHT;
        let plot_h = HEIGHT - TOP - BOTTOM;
        let px = |x: f64| LEFT + (x - x0) / (x1 - x0).max(1e-12) * plot_w;
        let py = |y: f64| TOP + plot_h - (y - y0) / (y1 - y0).max(1e-12) * plot_h;

        let mut svg = String::new();
        // Writing to a String cannot fail.
        let _ = (|| -> std::fmt::Result {
            writeln!(
                svg,
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="12">"#
            )?;
            writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#)?;
            writeln!(
                svg,
                r#"<text x="{}" y="22" text-anchor="middle" font-size="14">{}</text>"#,
                LEFT + plot_w / 2.0,
                escape(self.title)
            )?;
            for &t in &y_ticks {
                let y = py(t);
                writeln!(
                    svg,
                    r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
                    LEFT + plot_w,
                    LEFT - 6.0,
                    y + 4.0,
                    label(t)
                )?;
            }
            for &t in &x_ticks {
                let x = px(t);
                writeln!(
                    svg,
                    r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#999"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
                    TOP + plot_h,
                    TOP + plot_h + 5.0,
                    TOP + plot_h + 19.0,
                    label(t)
                )?;
            }
            writeln!(
                svg,
                r##"<rect x="{LEFT}" y="{TOP}" width="{plot_w}" height="{plot_h}" fill="none" stroke="#333"/>"##
            )?;
            writeln!(
                svg,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                LEFT + plot_w / 2.0,
                HEIGHT - 12.0,
                escape(self.x_label)
            )?;
            writeln!(
                svg,
                r#"<text x="16" y="{:.1}" text-anchor="middle" transform="rotate(-90 16 {:.1})">{}</text>"#,
                TOP + plot_h / 2.0,
                TOP + plot_h / 2.0,
                escape(self.y_label)
            )?;
            for (i, s) in self.series.iter().enumerate() {
                let colour = COLOURS[i % COLOURS.len()];
                let path: Vec<String> = s
                    .points
                    .iter()
                    .map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
                    .collect();
                writeln!(
                    svg,
                    r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"#,
                    path.join(" ")
                )?;
                for &(x, y) in &s.points {
                    writeln!(
                        svg,
                        r#"<circle cx="{:.1}" cy="{:.1}" r="3.5" fill="{colour}"><title>{}: ({}, {:.3})</title></circle>"#,
                        px(x),
                        py(y),
                        escape(&s.name),
                        label(x),
                        y
                    )?;
                }
                let ly = TOP + 14.0 + 20.0 * i as f64;
                let lx = LEFT + plot_w + 14.0;
                writeln!(
                    svg,
                    r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{colour}" stroke-width="2"/><text x="{}" y="{}">{}</text>"#,
                    lx + 22.0,
                    lx + 28.0,
                    ly + 4.0,
                    escape(&s.name)
                )?;
            }
            writeln!(svg, "</svg>")
        })();
        svg
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            ticks(512.0, 1024.0, 6),
            vec![500.0, 600.0, 700.0, 800.0, 900.0, 1000.0, 1100.0]
        );
        let t = ticks(0.0, 0.93, 5);
        assert_eq!(t.first(), Some(&0.0));
        assert!(*t.last().unwrap() >= 0.93);
        assert_eq!(label(0.2), "0.2");
        assert_eq!(label(75.0), "75");
    }

    #[test]
    fn every_point_is_drawn_inside_the_plot() {
        let chart = LineChart {
            title: "a <b>",
            x_label: "x",
            y_label: "y",
            series: vec![Series {
                name: "s".into(),
                points: vec![(0.0, 1.0), (25.0, 3.0), (50.0, 2.0)],
            }],
            x_range: None,
            y_range: None,
        };
        let svg = chart.to_svg();
        assert_eq!(svg.matches("<circle").count(), 3);
        assert!(svg.contains("a &lt;b&gt;"));
        for c in svg.split("<circle cx=\"").skip(1) {
            let x: f64 = c.split('"').next().unwrap().parse().unwrap();
            assert!((LEFT..=WIDTH - RIGHT).contains(&x), "{x}");
        }
        // A fixed [0, 1] range: (0.5, 0.5) is drawn in the middle of the plot.
        let unit = LineChart {
            series: vec![Series {
                name: "pr".into(),
                points: vec![(0.5, 0.5)],
            }],
            x_range: Some((0.0, 1.0)),
            y_range: Some((0.0, 1.0)),
            ..chart
        };
        let svg = unit.to_svg();
        let middle_x = LEFT + 0.5 * (WIDTH - LEFT - RIGHT);
        assert!(svg.contains(&format!("cx=\"{middle_x:.1}\"")), "{svg}");
    }
}
