//! The quality report: averages of the server's per-run metrics, shaped like the paper's
//! Table 1 (precision, recall, F1, AP, time per plan), Fig. 8 (effective grasps vs points),
//! Fig. 10 (latency vs occlusion) and Table 2 (noise levels).
//!
//! Aggregation: precision@10, recall, AP, coverage, angle error, effective grasps and times are
//! means over the runs of a cell (a metric the server left null, e.g. recall on a scene
//! without ground truth, is left out of its mean); F1 is the harmonic mean of the cell's mean
//! precision@10 and mean recall, as the paper's Table 1 derives F1 from P and R.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use super::Run;
use grasp_sim::plot::{LineChart, Series};

pub struct Report<'a> {
    name: &'a str,
    runs: &'a [Run],
    points: &'a [u32],
    full_points: u32,
    planners: Vec<&'a str>,
}

/// Means of one cell of a table.
struct Cell {
    runs: usize,
    precision: f64,
    recall: Option<f64>,
    ap: f64,
    coverage: Option<f64>,
    angle_deg: Option<f64>,
    effective: Option<f64>,
    energy_j: Option<f64>,
    server_ms: f64,
    server_ms_without_robot: f64,
    round_trip_p50_ms: f64,
    grasps: f64,
    occlusion_achieved: Option<f64>,
}

impl Cell {
    fn of(runs: &[&Run]) -> Option<Cell> {
        if runs.is_empty() {
            return None;
        }
        let mean =
            |f: &dyn Fn(&Run) -> f64| runs.iter().map(|r| f(r)).sum::<f64>() / runs.len() as f64;
        let mean_opt = |f: &dyn Fn(&Run) -> Option<f64>| {
            let v: Vec<f64> = runs.iter().filter_map(|r| f(r)).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        let mut trips: Vec<f64> = runs.iter().map(|r| r.round_trip_ms).collect();
        trips.sort_by(f64::total_cmp);
        Some(Cell {
            runs: runs.len(),
            precision: mean(&|r| r.precision_at_10),
            recall: mean_opt(&|r| r.recall),
            ap: mean(&|r| r.ap),
            coverage: mean_opt(&|r| r.coverage),
            angle_deg: mean_opt(&|r| r.angle_error_mean_deg),
            effective: mean_opt(&|r| r.effective_grasps_mean),
            energy_j: mean_opt(&|r| r.mean_energy_j),
            server_ms: mean(&|r| r.server_ms),
            server_ms_without_robot: mean(&|r| r.server_ms_without_robot),
            round_trip_p50_ms: trips[(trips.len() - 1) / 2],
            grasps: mean(&|r| r.grasps as f64),
            occlusion_achieved: mean_opt(&|r| r.occlusion_achieved),
        })
    }

    fn f1(&self) -> Option<f64> {
        self.recall.map(|r| {
            if self.precision + r > 0.0 {
                2.0 * self.precision * r / (self.precision + r)
            } else {
                0.0
            }
        })
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".to_owned(), |v| format!("{v:.digits$}"))
}

fn pct(v: f64) -> String {
    format!("{:.1}", 100.0 * v)
}

fn pct_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "–".to_owned(), pct)
}

/// The renders of Table 1 and Fig. 8: normal light, no occluder.
fn unoccluded_normal(r: &Run) -> bool {
    r.noise == "normal" && r.group != "occlusion"
}

/// The asked occlusion level of a render in percent (`None` outside the occlusion series).
fn occlusion_percent(r: &Run) -> Option<u32> {
    r.occlusion.map(|l| (l * 100.0).round() as u32)
}

const NOISE_LEVELS: [&str; 3] = ["normal", "low_light", "high_light"];
const FIG8_FILE: &str = "fig8_effective_grasps.svg";
const FIG10_FILE: &str = "fig10_latency_occlusion.svg";

impl<'a> Report<'a> {
    pub fn new(name: &'a str, runs: &'a [Run], points: &'a [u32], full_points: u32) -> Self {
        let mut planners: Vec<&str> = Vec::new();
        for r in runs {
            if !planners.contains(&r.planner.as_str()) {
                planners.push(&r.planner);
            }
        }
        Self {
            name,
            runs,
            points,
            full_points,
            planners,
        }
    }

    fn select(&self, keep: impl Fn(&Run) -> bool) -> Vec<&'a Run> {
        self.runs.iter().filter(|r| keep(r)).collect()
    }

    fn table1_run(&self, r: &Run) -> bool {
        unoccluded_normal(r) && r.num_points == self.full_points
    }

    /// Fig. 8's cell: planner `p` at `n` points on the Table 1 renders.
    fn points_cell(&self, p: &str, n: u32) -> Option<Cell> {
        Cell::of(&self.select(|r| r.planner == p && unoccluded_normal(r) && r.num_points == n))
    }

    /// Fig. 10's cell: planner `p` at occlusion `level` (%).
    fn occlusion_cell(&self, p: &str, level: u32) -> Option<Cell> {
        Cell::of(&self.select(|r| r.planner == p && occlusion_percent(r) == Some(level)))
    }

    /// Occlusion levels present, ascending, in percent.
    fn occlusion_levels(&self) -> Vec<u32> {
        let levels: BTreeSet<u32> = self.runs.iter().filter_map(occlusion_percent).collect();
        levels.into_iter().collect()
    }

    /// The scenes rendered at more than one noise level (Table 2 compares like with like).
    fn noise_scenes(&self) -> BTreeSet<&'a str> {
        self.runs
            .iter()
            .filter(|r| r.noise != "normal")
            .map(|r| r.scene_id.as_str())
            .collect()
    }

    pub fn figures(&self) -> Vec<(String, String)> {
        let mut figures = Vec::new();
        let fig8: Vec<Series> = self
            .planners
            .iter()
            .map(|&p| Series {
                name: p.to_owned(),
                points: self
                    .points
                    .iter()
                    .filter_map(|&n| {
                        let e = self.points_cell(p, n)?.effective?;
                        Some((f64::from(n), e))
                    })
                    .collect(),
            })
            .collect();
        figures.push((
            FIG8_FILE.to_owned(),
            LineChart {
                title: "Fig. 8: effective grasps per graspable object vs sampled points",
                x_label: "points (FPS)",
                y_label: "distinct successful grasps per object",
                series: fig8,
                x_range: None,
                y_range: None,
            }
            .to_svg(),
        ));
        let fig10: Vec<Series> = self
            .planners
            .iter()
            .map(|&p| Series {
                name: p.to_owned(),
                points: self
                    .occlusion_levels()
                    .into_iter()
                    .filter_map(|level| {
                        let c = self.occlusion_cell(p, level)?;
                        Some((f64::from(level), c.server_ms_without_robot))
                    })
                    .collect(),
            })
            .collect();
        figures.push((
            FIG10_FILE.to_owned(),
            LineChart {
                title: "Fig. 10: plan latency vs occlusion of the target",
                x_label: "occlusion (% of the target's visible surface)",
                y_label: "server time without the robot stage (ms)",
                series: fig10,
                x_range: None,
                y_range: None,
            }
            .to_svg(),
        ));
        figures
    }

    pub fn markdown(&self) -> String {
        let mut out = String::new();
        // Writing to a String cannot fail.
        let _ = self.write_markdown(&mut out);
        out
    }

    fn write_markdown(&self, out: &mut String) -> std::fmt::Result {
        writeln!(out, "## Quality benchmark `{}`\n", self.name)?;
        let served: BTreeSet<String> = self
            .runs
            .iter()
            .map(|r| {
                format!(
                    "`{}` → served by `{}`{}",
                    r.planner,
                    r.served_by,
                    if r.fallback { " (fallback)" } else { "" }
                )
            })
            .collect();
        writeln!(
            out,
            "{} runs; planners: {}. Success: collision-free closing and force closure at μ ≤ 0.8; \
             P@10 divides by 10 even when fewer grasps come back (GraspNet). Times are the \
             server's stage sums without the robot stage (UR5 IK, trajectory and energy for every \
             returned grasp), the robot stage separately, and the client's round-trip median.\n",
            self.runs.len(),
            served.into_iter().collect::<Vec<_>>().join(", ")
        )?;

        writeln!(
            out,
            "### Table 1: precision, recall, F1, AP, time ({} points)\n",
            self.full_points
        )?;
        writeln!(
            out,
            "| planner | scenes | P@10 % | recall % | F1 % | AP % | coverage % | grasps | plan ms | robot ms | round trip p50 ms |"
        )?;
        writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|")?;
        for &p in &self.planners {
            for group in ["ycb", "procedural", "all"] {
                let runs = self.select(|r| {
                    r.planner == p && self.table1_run(r) && (group == "all" || r.group == group)
                });
                if let Some(c) = Cell::of(&runs) {
                    writeln!(
                        out,
                        "| {p} ({group}) | {} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} |",
                        c.runs,
                        pct(c.precision),
                        pct_opt(c.recall),
                        pct_opt(c.f1()),
                        pct(c.ap),
                        pct_opt(c.coverage),
                        c.grasps,
                        c.server_ms_without_robot,
                        c.server_ms - c.server_ms_without_robot,
                        c.round_trip_p50_ms
                    )?;
                }
            }
        }

        writeln!(out, "\n### Fig. 8: effective grasps vs sampled points\n")?;
        writeln!(out, "![Fig. 8]({FIG8_FILE})\n")?;
        writeln!(
            out,
            "| planner | points | effective grasps / object | P@10 % | recall % | plan ms |"
        )?;
        writeln!(out, "|---|---|---|---|---|---|")?;
        for &p in &self.planners {
            for &n in self.points {
                if let Some(c) = self.points_cell(p, n) {
                    writeln!(
                        out,
                        "| {p} | {n} | {} | {} | {} | {:.1} |",
                        opt(c.effective, 2),
                        pct(c.precision),
                        pct_opt(c.recall),
                        c.server_ms_without_robot
                    )?;
                }
            }
        }

        writeln!(out, "\n### Fig. 10: latency and quality vs occlusion\n")?;
        writeln!(out, "![Fig. 10]({FIG10_FILE})\n")?;
        writeln!(
            out,
            "| planner | occlusion % (achieved) | renders | plan ms | round trip p50 ms | P@10 % | recall % |"
        )?;
        writeln!(out, "|---|---|---|---|---|---|---|")?;
        for &p in &self.planners {
            for level in self.occlusion_levels() {
                if let Some(c) = self.occlusion_cell(p, level) {
                    writeln!(
                        out,
                        "| {p} | {level} ({}) | {} | {:.1} | {:.1} | {} | {} |",
                        pct_opt(c.occlusion_achieved),
                        c.runs,
                        c.server_ms_without_robot,
                        c.round_trip_p50_ms,
                        pct(c.precision),
                        pct_opt(c.recall)
                    )?;
                }
            }
        }

        let noise_scenes = self.noise_scenes();
        writeln!(
            out,
            "\n### Table 2: noise levels ({} scenes, each rendered at the three levels)\n",
            noise_scenes.len()
        )?;
        writeln!(
            out,
            "| planner | noise | P@10 % | recall % | F1 % | AP % | pose angle error ° | energy per successful grasp J | plan ms |"
        )?;
        writeln!(out, "|---|---|---|---|---|---|---|---|---|")?;
        for &p in &self.planners {
            for noise in NOISE_LEVELS {
                let runs = self.select(|r| {
                    r.planner == p
                        && r.noise == noise
                        && r.num_points == self.full_points
                        && noise_scenes.contains(r.scene_id.as_str())
                });
                if let Some(c) = Cell::of(&runs) {
                    writeln!(
                        out,
                        "| {p} | {noise} | {} | {} | {} | {} | {} | {} | {:.1} |",
                        pct(c.precision),
                        pct_opt(c.recall),
                        pct_opt(c.f1()),
                        pct(c.ap),
                        opt(c.angle_deg, 2),
                        opt(c.energy_j, 2),
                        c.server_ms_without_robot
                    )?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(planner: &str, group: &str, noise: &str, points: u32, p10: f64, recall: f64) -> Run {
        Run {
            entry: format!("{group}_{noise}"),
            scene_id: group.to_owned(),
            group: group.to_owned(),
            noise: noise.to_owned(),
            occlusion: None,
            occlusion_achieved: None,
            objects: 3,
            planner: planner.to_owned(),
            served_by: planner.to_owned(),
            fallback: false,
            num_points: points,
            grasps: 10,
            precision_at_10: p10,
            ap: p10 / 2.0,
            recall: Some(recall),
            coverage: None,
            angle_error_mean_deg: None,
            effective_grasps_mean: Some(points as f64 / 100.0),
            mean_energy_j: Some(8.0),
            server_ms: 60.0,
            server_ms_without_robot: 50.0,
            round_trip_ms: 70.0,
            outcomes: Vec::new(),
            widths: Vec::new(),
        }
    }

    #[test]
    fn f1_comes_from_the_mean_precision_and_recall() {
        let runs = [
            run("geometric", "ycb", "normal", 1024, 1.0, 0.5),
            run("geometric", "ycb", "normal", 1024, 0.5, 1.0),
        ];
        let c = Cell::of(&runs.iter().collect::<Vec<_>>()).unwrap();
        assert!((c.precision - 0.75).abs() < 1e-12);
        assert!((c.f1().unwrap() - 0.75).abs() < 1e-12);
        assert!(Cell::of(&[]).is_none());
    }

    #[test]
    fn the_report_has_every_section_and_only_measured_cells() {
        let runs = vec![
            run("geometric", "ycb", "normal", 1024, 0.8, 0.9),
            run("geometric", "ycb", "normal", 512, 0.6, 0.7),
            run("geometric", "ycb", "low_light", 1024, 0.5, 0.6),
        ];
        let report = Report::new("t", &runs, &[512, 1024], 1024);
        let md = report.markdown();
        for section in ["Table 1", "Fig. 8", "Fig. 10", "Table 2"] {
            assert!(md.contains(section), "{section} missing:\n{md}");
        }
        assert!(md.contains("| geometric (ycb) | 1 | 80.0 | 90.0 |"), "{md}");
        assert!(
            !md.contains("(procedural)"),
            "no procedural run, no row:\n{md}"
        );
        assert!(md.contains("| geometric | low_light | 50.0 |"), "{md}");
        let figures = report.figures();
        assert_eq!(figures.len(), 2);
        assert!(figures[0].1.contains("<svg"));
    }
}
