//! `grasp-cli bench quality`: plans on every render of a benchmark set through the running
//! server (`/plan`), scores the grasps against the scene's true shapes and ground truth
//! (`/evaluate`), and writes the report: the paper's Table 1, Fig. 8, Fig. 10 and the noise
//! levels of Table 2 (`report.md`, SVG plots, and `runs.json` with every run's numbers).
//!
//! The server must know the set's YCB meshes (`graspd --ycb-dir DIR`). Every number in the
//! report is computed by the server's evaluator; the runner only averages them.

mod manifest;
mod report;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_api::rest::{EvaluateResponse, PlanResponse};
use serde::Serialize;
use serde_json::{Value, json};

use crate::evaluate::scene_from;
use crate::progress;
use crate::transport::rest_post;
use manifest::{BenchmarkSet, Entry};

#[derive(Debug, clap::Args)]
pub struct QualityArgs {
    /// The benchmark set (a directory with manifest.json, e.g. benchmarks/quality-v1).
    #[arg(long)]
    pub scenes: PathBuf,
    /// Planners to compare, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "geometric")]
    pub planners: Vec<String>,
    /// Point counts of Fig. 8 (run on the Table 1 scenes); the other figures use the last.
    #[arg(long, value_delimiter = ',', default_value = "512,720,1024")]
    pub points: Vec<u32>,
    /// Grasps asked per plan (AP averages precision@k for k = 1..50).
    #[arg(long, default_value_t = 50)]
    pub max_grasps: u32,
    /// Only these groups of the set (`ycb`, `procedural`, `occlusion`), comma-separated;
    /// default all. The procedural scenes need no YCB meshes on the server.
    #[arg(long, value_delimiter = ',')]
    pub groups: Vec<String>,
    /// Only the first N renders (after --groups): a quick look.
    #[arg(long)]
    pub limit: Option<usize>,
    /// Directory of the report (created).
    #[arg(long, default_value = "bench-quality")]
    pub out: PathBuf,
    /// REST URL of the server.
    #[arg(long, default_value = "http://127.0.0.1:8080")]
    pub server: String,
    #[command(flatten)]
    pub access: crate::access::Access,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// One plan + evaluation: the numbers the report aggregates.
#[derive(Debug, Clone, Serialize)]
pub struct Run {
    pub entry: String,
    pub scene_id: String,
    pub group: String,
    pub noise: String,
    pub occlusion: Option<f64>,
    /// The share of the target's visible pixels the render actually hid.
    pub occlusion_achieved: Option<f64>,
    pub objects: usize,
    pub planner: String,
    /// The planner the server says it ran (`model.name`), and whether it fell back.
    pub served_by: String,
    pub fallback: bool,
    pub num_points: u32,
    pub grasps: usize,
    pub precision_at_10: f64,
    pub ap: f64,
    pub recall: Option<f64>,
    pub coverage: Option<f64>,
    pub angle_error_mean_deg: Option<f64>,
    pub effective_grasps_mean: Option<f64>,
    /// Mean energy of eq. 3.2 over the grasps the evaluator judged successful.
    pub mean_energy_j: Option<f64>,
    /// Sum of the server's stages; and that sum without the robot stage.
    pub server_ms: f64,
    pub server_ms_without_robot: f64,
    pub round_trip_ms: f64,
    /// The evaluator's reason for each returned grasp, in rank order (`ok` is a success).
    pub outcomes: Vec<String>,
    /// Returned width and the pads' separation at contact (m), per grasp in rank order.
    pub widths: Vec<(f64, Option<f64>)>,
}

pub async fn run(args: &QualityArgs) -> Result<String> {
    if args.planners.is_empty() || args.points.is_empty() {
        bail!("--planners and --points need at least one value each");
    }
    let mut set = BenchmarkSet::open(&args.scenes)?;
    let mut entries = set.manifest.entries.clone();
    if !args.groups.is_empty() {
        entries.retain(|e| args.groups.contains(&e.group));
        if entries.is_empty() {
            bail!(
                "no render of {} is in the groups {:?}",
                args.scenes.display(),
                args.groups
            );
        }
    }
    if let Some(limit) = args.limit {
        entries.truncate(limit);
    }
    let full_points = *args.points.last().unwrap_or(&1024);
    let jobs: Vec<(Entry, String, u32)> = entries
        .iter()
        .flat_map(|e| {
            let points = if is_table1(e) {
                args.points.clone()
            } else {
                vec![full_points]
            };
            args.planners.iter().flat_map(move |p| {
                points
                    .clone()
                    .into_iter()
                    .map(move |n| (e.clone(), p.clone(), n))
            })
        })
        .collect();
    let started = Instant::now();
    let mut runs = Vec::with_capacity(jobs.len());
    let bar = progress::counter(jobs.len() as u64, "runs", false);
    for (entry, planner, points) in &jobs {
        bar.set_message(format!("{} {planner} {points}", entry.id));
        // On an error the bar is left where it stopped, above the error.
        let run = run_one(&mut set, args, entry, planner, *points)
            .await
            .with_context(|| format!("{} with {planner} at {points} points", entry.id))?;
        bar.inc(1);
        runs.push(run);
    }
    bar.finish_and_clear();

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let runs_path = args.out.join("runs.json");
    std::fs::write(&runs_path, serde_json::to_string_pretty(&runs)? + "\n")
        .with_context(|| format!("writing {}", runs_path.display()))?;
    let report = report::Report::new(&set.manifest.name, &runs, &args.points, full_points);
    for (name, svg) in report.figures() {
        let path = args.out.join(&name);
        std::fs::write(&path, svg).with_context(|| format!("writing {}", path.display()))?;
    }
    let markdown = report.markdown();
    let md_path = args.out.join("report.md");
    std::fs::write(&md_path, &markdown)
        .with_context(|| format!("writing {}", md_path.display()))?;
    Ok(format!(
        "{markdown}\n{} runs in {:.1} s; wrote {}, {} and the figures\n",
        runs.len(),
        started.elapsed().as_secs_f64(),
        md_path.display(),
        runs_path.display()
    ))
}

/// The renders of Table 1 and Fig. 8: the unoccluded scenes at normal light.
fn is_table1(e: &Entry) -> bool {
    e.noise == "normal" && e.group != "occlusion"
}

async fn run_one(
    set: &mut BenchmarkSet,
    args: &QualityArgs,
    entry: &Entry,
    planner: &str,
    num_points: u32,
) -> Result<Run> {
    let png = set.bytes(&entry.depth.file)?;
    let k = entry.depth.intrinsics;
    let plan_request = json!({
        "cloud": {"depth": {
            "png_b64": BASE64.encode(png),
            "width": k.width, "height": k.height,
            "fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy,
            "depth_scale": entry.depth.depth_scale,
        }},
        "planner": planner,
        "num_points": num_points,
        "max_grasps": args.max_grasps,
        "seed": args.seed,
        "robot": {"camera_to_base": entry.camera_to_base},
    });
    let start = Instant::now();
    let plan: PlanResponse = rest_post(&args.access, &args.server, "/plan", &plan_request).await?;
    let round_trip_ms = start.elapsed().as_secs_f64() * 1e3;

    let scene = scene_from(set.json(&entry.scene)?)
        .with_context(|| format!("the scene file {}", entry.scene))?;
    let ground_truth = set
        .json(&entry.ground_truth)?
        .get("grasps")
        .cloned()
        .unwrap_or(Value::Array(Vec::new()));
    let grasps: Vec<Value> = plan
        .grasps
        .iter()
        .map(|g| json!({"pose": g.pose, "width": g.width, "score": g.score}))
        .collect();
    let evaluate_request = json!({
        "grasps": grasps,
        "scene": scene,
        "ground_truth": ground_truth,
    });
    let eval: EvaluateResponse =
        rest_post(&args.access, &args.server, "/evaluate", &evaluate_request).await?;
    let m = &eval.metrics;
    let precision_at_10 = m
        .precision_at
        .0
        .iter()
        .find(|(k, _)| k == "10")
        .map(|(_, v)| *v)
        .context("the evaluation has no precision@10")?;
    // The paper reports the energy of the picks that succeed; a failed grasp is never executed
    // to the end.
    let energies: Vec<f64> = plan
        .grasps
        .iter()
        .zip(&eval.verdicts)
        .filter(|(_, v)| v.success)
        .filter_map(|(g, _)| g.energy_j)
        .collect();
    let server_ms: f64 = plan.timings_ms.sum();
    let robot_ms: f64 = plan
        .timings_ms
        .0
        .iter()
        .filter(|(stage, _)| stage == "robot")
        .map(|(_, ms)| ms)
        .sum();
    Ok(Run {
        entry: entry.id.clone(),
        scene_id: entry.scene_id.clone(),
        group: entry.group.clone(),
        noise: entry.noise.clone(),
        occlusion: entry.occlusion.map(|o| o.level),
        occlusion_achieved: entry.occlusion.map(|o| o.achieved),
        objects: entry.objects,
        planner: planner.to_owned(),
        served_by: plan.model.name.clone(),
        fallback: plan.model.fallback,
        num_points,
        grasps: plan.grasps.len(),
        precision_at_10,
        ap: m.ap,
        recall: m.recall,
        coverage: m.coverage,
        angle_error_mean_deg: m.pose_angle_error.as_ref().map(|a| a.mean_deg),
        effective_grasps_mean: m.effective_grasps_mean,
        mean_energy_j: (!energies.is_empty())
            .then(|| energies.iter().sum::<f64>() / energies.len() as f64),
        server_ms,
        server_ms_without_robot: server_ms - robot_ms,
        round_trip_ms,
        outcomes: eval.verdicts.iter().map(|v| v.reason.clone()).collect(),
        widths: plan
            .grasps
            .iter()
            .zip(&eval.verdicts)
            .map(|(g, v)| (g.width, v.closed_width))
            .collect(),
    })
}
