//! The task benchmark of the paper's Fig. 9, in process: per task (door handle, drawer pull, kettle
//! handle) `--scenes` functional scenes (random dimensions and pose, 0–3 primitive distractors, the
//! three noise levels of DESIGN.md §8 in turn; seeds 800 000 + 10 000·task + scene), each planned
//! by the three arms (planner alone, + scene constraints, full dual-constraint pipeline) with each
//! `--planner`, every returned grasp judged by the evaluator against the TRUE scene and task frame
//! (`grasp_sim::eval::task_benchmark`). Writes `report.md` and one precision–recall SVG per task to
//! `--out`, and prints the report.
//!
//! `cargo run -p grasp-sim --release --example task_benchmark -- --scenes 10 --planner
//! geometric,network --model models/grasp_net.onnx --out docs/bench/task`

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use grasp_core::eval::VerdictReason;
use grasp_core::math::Real;
use grasp_core::network::NetworkModel;
use grasp_core::pipeline::{Pipeline, PlannerKind, RejectReason};
use grasp_core::task::FunctionalKind;
use grasp_sim::eval::TaskOutcome;
use grasp_sim::eval::task_benchmark::{
    Arm, ArmRun, ArmSummary, BenchConfig, BenchScene, MAX_DISTRACTORS, TARGET_PRECISION,
    TARGET_RECALL, build_scene, run_arm,
};
use grasp_sim::plot::{LineChart, Series};

struct Args {
    scenes: usize,
    planners: Vec<PlannerKind>,
    model: PathBuf,
    out: PathBuf,
    only: Option<FunctionalKind>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        scenes: 10,
        planners: vec![PlannerKind::Geometric],
        model: PathBuf::from("models/grasp_net.onnx"),
        out: PathBuf::from("docs/bench/task"),
        only: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--scenes" => args.scenes = value()?.parse().map_err(|e| format!("--scenes: {e}"))?,
            "--planner" => {
                args.planners = value()?
                    .split(',')
                    .map(|p| p.parse().map_err(|e| format!("--planner: {e}")))
                    .collect::<Result<_, String>>()?
            }
            "--model" => args.model = PathBuf::from(value()?),
            "--out" => args.out = PathBuf::from(value()?),
            "--only" => {
                let name = value()?;
                args.only = Some(
                    FunctionalKind::ALL
                        .into_iter()
                        .find(|k| k.as_str() == name)
                        .ok_or_else(|| format!("--only: unknown task `{name}`"))?,
                );
            }
            other => return Err(format!("unknown argument `{other}`; see the file's doc")),
        }
    }
    Ok(args)
}

/// The outcome columns of the judgement table, in order.
const OUTCOMES: [TaskOutcome; 8] = [
    TaskOutcome::Ok,
    TaskOutcome::Grasp(VerdictReason::Collision),
    TaskOutcome::Grasp(VerdictReason::NoContact),
    TaskOutcome::Grasp(VerdictReason::DifferentObjects),
    TaskOutcome::Grasp(VerdictReason::NoForceClosure),
    TaskOutcome::OffPart,
    TaskOutcome::Direction,
    TaskOutcome::Torque,
];

struct TaskRuns {
    kind: FunctionalKind,
    scenes: Vec<BenchScene>,
    build_ms: Real,
    /// (planner, runs of every scene and arm).
    runs: Vec<(PlannerKind, Vec<ArmRun>)>,
}

impl TaskRuns {
    fn summary(&self, planner: PlannerKind, arm: Arm) -> Option<ArmSummary> {
        let (_, runs) = self.runs.iter().find(|(p, _)| *p == planner)?;
        let of_arm: Vec<&ArmRun> = runs.iter().filter(|r| r.arm == arm).collect();
        Some(ArmSummary::new(self.kind, arm, &of_arm))
    }
}

fn pipeline_for(planner: PlannerKind, model: &std::path::Path) -> Result<Pipeline, String> {
    match planner {
        PlannerKind::Geometric => Ok(Pipeline::default()),
        // `auto` resolves per request; it needs the network for the requests it sends there.
        PlannerKind::Network | PlannerKind::Auto => {
            let net = NetworkModel::from_path(model)
                .map_err(|e| format!("--model {}: {e}", model.display()))?;
            Ok(Pipeline::default().with_network(Arc::new(net)))
        }
    }
}

fn run(args: &Args) -> Result<Vec<TaskRuns>, String> {
    let pipelines: Vec<(PlannerKind, Pipeline)> = args
        .planners
        .iter()
        .map(|&p| pipeline_for(p, &args.model).map(|pipe| (p, pipe)))
        .collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    for kind in FunctionalKind::ALL {
        if args.only.is_some_and(|o| o != kind) {
            continue;
        }
        let start = Instant::now();
        let config = BenchConfig::default();
        let scenes: Vec<BenchScene> = (0..args.scenes)
            .map(|i| build_scene(kind, i, &config))
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{}: {e}", kind.as_str()))?;
        let build_ms = start.elapsed().as_secs_f64() * 1e3 / args.scenes.max(1) as Real;
        eprintln!(
            "{}: {} scenes built ({build_ms:.0} ms each with the ground truth)",
            kind.as_str(),
            scenes.len()
        );
        let mut runs = Vec::new();
        for (planner, pipeline) in &pipelines {
            let config = BenchConfig {
                planner: *planner,
                ..BenchConfig::default()
            };
            let mut of_planner = Vec::new();
            for scene in &scenes {
                for arm in Arm::ALL {
                    let r = run_arm(pipeline, scene, arm, &config)
                        .map_err(|e| format!("{} seed {}: {e}", kind.as_str(), scene.seed))?;
                    eprintln!(
                        "  {} seed {} {:?} {:?}: {} grasps, {} task-successful, {:.0} ms",
                        planner.as_str(),
                        scene.seed,
                        scene.level,
                        arm,
                        r.grasps.len(),
                        r.verdicts.iter().filter(|v| v.success()).count(),
                        r.plan_ms
                    );
                    of_planner.push(r);
                }
            }
            runs.push((*planner, of_planner));
        }
        out.push(TaskRuns {
            kind,
            scenes,
            build_ms,
            runs,
        });
    }
    Ok(out)
}

fn pr_svg(task: &TaskRuns, planners: &[PlannerKind]) -> String {
    let mut series = Vec::new();
    for &planner in planners {
        for arm in Arm::ALL {
            if let Some(s) = task.summary(planner, arm) {
                series.push(Series {
                    name: format!("{} {}", planner.as_str(), short(arm)),
                    points: s.curve.vertices(),
                });
            }
        }
    }
    let title = format!("Fig. 9: {} precision vs recall", task.kind.as_str());
    LineChart {
        title: &title,
        x_label: "recall (task ground truth covered within 2 cm, 30°)",
        y_label: "precision (task-successful / returned)",
        series,
        x_range: Some((0.0, 1.0)),
        y_range: Some((0.0, 1.0)),
    }
    .to_svg()
}

fn short(arm: Arm) -> &'static str {
    match arm {
        Arm::Planner => "alone",
        Arm::Scene => "+scene",
        Arm::Full => "full",
    }
}

fn report(args: &Args, tasks: &[TaskRuns]) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = write_report(&mut out, args, tasks);
    out
}

fn write_report(out: &mut String, args: &Args, tasks: &[TaskRuns]) -> std::fmt::Result {
    let planners: Vec<&str> = args.planners.iter().map(|p| p.as_str()).collect();
    writeln!(
        out,
        "Command: `cargo run -p grasp-sim --release --example task_benchmark -- --scenes {} \
         --planner {}{} --out {}`.\n",
        args.scenes,
        planners.join(","),
        if args.planners.contains(&PlannerKind::Network) {
            format!(" --model {}", args.model.display())
        } else {
            String::new()
        },
        args.out.display()
    )?;
    writeln!(
        out,
        "| task | scenes | distractors (mean, 0–{MAX_DISTRACTORS}) | task ground truth / scene | \
         scenes without | scene + ground truth ms |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|")?;
    for t in tasks {
        let n = t.scenes.len().max(1) as Real;
        writeln!(
            out,
            "| {} | {} | {:.1} | {:.1} | {} | {:.0} |",
            t.kind.as_str(),
            t.scenes.len(),
            t.scenes.iter().map(|s| s.distractors as Real).sum::<Real>() / n,
            t.scenes
                .iter()
                .map(|s| s.ground_truth.len() as Real)
                .sum::<Real>()
                / n,
            t.scenes
                .iter()
                .filter(|s| s.ground_truth.is_empty())
                .count(),
            t.build_ms
        )?;
    }
    writeln!(
        out,
        "\n#### Precision–recall per task (target for the full pipeline: precision ≥ \
         {TARGET_PRECISION:.2} at recall {TARGET_RECALL})\n"
    )?;
    writeln!(
        out,
        "| task | planner | arm | AP | precision @ recall {TARGET_RECALL} | max recall | P@10 | \
         grasps / plan | ms / plan |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|")?;
    for t in tasks {
        for &planner in &args.planners {
            for arm in Arm::ALL {
                let Some(s) = t.summary(planner, arm) else {
                    continue;
                };
                let at = match s.curve.precision_at_recall(TARGET_RECALL) {
                    Some(p) => format!("{p:.3}"),
                    None => "not reached".into(),
                };
                writeln!(
                    out,
                    "| {} | {} | {} | {:.3} | {at} | {:.3} | {:.3} | {:.1} | {:.0} |",
                    t.kind.as_str(),
                    planner.as_str(),
                    arm.as_str(),
                    s.curve.ap(),
                    s.curve.max_recall(),
                    s.precision_at_10,
                    s.grasps,
                    s.plan_ms
                )?;
            }
        }
    }
    writeln!(
        out,
        "\n#### Task filter of the full arm (candidates rejected, summed over the scenes)\n"
    )?;
    writeln!(
        out,
        "| task | planner | task_direction | task_torque | task_part | registration not trusted \
         (scenes) |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|")?;
    for t in tasks {
        for &planner in &args.planners {
            let Some(s) = t.summary(planner, Arm::Full) else {
                continue;
            };
            let r = |reason| s.rejected.get(reason);
            writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} of {} |",
                t.kind.as_str(),
                planner.as_str(),
                r(RejectReason::TaskDirection),
                r(RejectReason::TaskTorque),
                r(RejectReason::TaskPart),
                s.untrusted,
                s.scenes
            )?;
        }
    }
    writeln!(
        out,
        "\n#### Judgement of the returned grasps (first failure, against the true scene and \
         frame)\n"
    )?;
    let names: Vec<&str> = OUTCOMES.iter().map(|o| o.as_str()).collect();
    writeln!(out, "| task | planner | arm | {} |", names.join(" | "))?;
    writeln!(out, "|---|---|---|{}", "---|".repeat(OUTCOMES.len()))?;
    for t in tasks {
        for &planner in &args.planners {
            for arm in Arm::ALL {
                let Some(s) = t.summary(planner, arm) else {
                    continue;
                };
                let counts: Vec<String> = OUTCOMES
                    .iter()
                    .map(|o| s.outcomes.get(o).copied().unwrap_or(0).to_string())
                    .collect();
                writeln!(
                    out,
                    "| {} | {} | {} | {} |",
                    t.kind.as_str(),
                    planner.as_str(),
                    short(arm),
                    counts.join(" | ")
                )?;
            }
        }
    }
    writeln!(out)?;
    for t in tasks {
        writeln!(
            out,
            "![Fig. 9 {}]({}.svg)",
            t.kind.as_str(),
            t.kind.as_str()
        )?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let result = parse_args().and_then(|args| {
        let tasks = run(&args)?;
        let text = report(&args, &tasks);
        let write = |name: String, body: &str| {
            let path = args.out.join(name);
            std::fs::create_dir_all(&args.out)
                .and_then(|()| std::fs::write(&path, body))
                .map_err(|e| format!("cannot write {}: {e}", path.display()))
        };
        write("report.md".into(), &text)?;
        for t in &tasks {
            write(
                format!("{}.svg", t.kind.as_str()),
                &pr_svg(t, &args.planners),
            )?;
        }
        print!("{text}");
        Ok(())
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("task_benchmark: {e}");
            ExitCode::FAILURE
        }
    }
}
