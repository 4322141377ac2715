//! The task benchmark of the paper's Fig. 9: per task, functional scenes of
//! random dimensions, pose, clutter and sensor noise, each planned by three arms of
//! [`Pipeline::plan_with`] (the planner alone, + the scene constraints of eq. 2.12, + the task
//! constraints of eq. 2.13 with registration: the full dual-constraint pipeline), every returned
//! grasp judged by [`TaskJudge`] against the TRUE scene and task frame, and pooled into
//! precision–recall curves ([`PrCurve`]) against the task ground truth.
//!
//! `sim/examples/task_benchmark.rs` runs it and writes the report; the tests below run one
//! small scene per task.
//!
//! What every arm gets: the whole rendered cloud (camera frame, camera at the origin), the
//! table plane (a robot knows its table; RANSAC finds it too, `task::tests`), the same seed, up to
//! `max_grasps` grasps. The robot check is off in every arm: the scenes' cameras are drawn around
//! the object, and no UR5 placement belongs to them.

use std::collections::HashMap;
use std::time::Instant;

use grasp_core::cloud::io::CloudInput;
use grasp_core::error::{Error, Result};
use grasp_core::eval::ground_truth::{GroundTruthConfig, GroundTruthGrasp};
use grasp_core::eval::metrics::{self, MetricsConfig};
use grasp_core::eval::verdict::{EvalConfig, Verdict};
use grasp_core::grasp::Grasp;
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::{Point, Real};
use grasp_core::pipeline::{Pipeline, PlanRequest, PlanSwitches, PlannerKind, Rejections};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::Scene;
use grasp_core::task::FunctionalKind;
use grasp_core::task::FunctionalTruth;
use grasp_core::task::TaskDescriptor;
use grasp_core::task::TaskKind;

use crate::eval::pr_curve::{PrCurve, ScoredScene};
use crate::eval::task_judge::{TaskJudge, TaskOutcome, TaskVerdict};
use crate::scene::{
    GeneratorConfig, NoiseLevel, example_config, generate_functional_varied, render,
};

/// Scene seeds are `SEED_BASE + 10 000 · task + index`: 800 000–829 999, never a training scene
/// (≥ 1 000 000) nor one of the quality set (500 000–700 004).
pub const SEED_BASE: u64 = 800_000;
/// Scenes per task the seed layout leaves room for.
pub const MAX_SCENES: usize = 10_000;

/// The three lighting levels of DESIGN.md §8; scene `i` is rendered at `NOISE_LEVELS[i % 3]`.
pub const NOISE_LEVELS: [NoiseLevel; 3] = [
    NoiseLevel::Normal,
    NoiseLevel::LowLight,
    NoiseLevel::HighLight,
];

/// Clutter objects beside the functional object: 0 to this many, uniformly per scene.
pub const MAX_DISTRACTORS: usize = 3;

/// The target for the full pipeline: precision ≥ 0.90 at recall 0.6, above the paper's
/// functional precision of > 0.88 at that recall (Fig. 9).
pub const TARGET_RECALL: Real = 0.6;
pub const TARGET_PRECISION: Real = 0.9;

grasp_core::named_enum! {
    /// One arm of Fig. 9.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
    pub enum Arm: "task benchmark arm" {
        /// The planner's candidates, ranked, nothing filtered.
        Planner = "planner alone",
        /// + the scene constraints (eq. 2.12).
        Scene = "+ scene constraints (eq. 2.12)",
        /// + registration and the task constraints (eq. 2.13): `/plan` as served.
        Full = "full (eqs. 2.12 + 2.13, registration)",
    }
}

impl Arm {
    pub fn switches(self) -> PlanSwitches {
        PlanSwitches {
            scene_constraints: self != Arm::Planner,
            task_constraints: self == Arm::Full,
            robot: false,
            focus_sampling: true,
        }
    }
}

/// What a run of the benchmark plans with.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchConfig {
    pub planner: PlannerKind,
    /// Grasps asked per plan: enough that each curve has points.
    pub max_grasps: usize,
    pub num_points: usize,
    /// The task ground truth's sampler (on the functional part only).
    pub ground_truth: GroundTruthConfig,
    pub metrics: MetricsConfig,
}

impl Default for BenchConfig {
    fn default() -> Self {
        Self {
            planner: PlannerKind::Geometric,
            max_grasps: 100,
            num_points: 1024,
            // One small part per scene: twice the sampler's default density on it.
            ground_truth: GroundTruthConfig {
                samples_per_object: 128,
                ..GroundTruthConfig::default()
            },
            metrics: MetricsConfig::default(),
        }
    }
}

/// One benchmark scene: the truth in the camera frame, the rendered cloud, the task ground truth.
#[derive(Debug, Clone)]
pub struct BenchScene {
    pub kind: FunctionalKind,
    pub seed: u64,
    pub level: NoiseLevel,
    /// Clutter objects placed (those overlapping the object are left out by the generator).
    pub distractors: usize,
    /// Camera frame.
    pub scene: Scene,
    pub truth: FunctionalTruth,
    pub cloud: Vec<Point>,
    pub ground_truth: Vec<GroundTruthGrasp>,
}

pub fn scene_seed(kind: FunctionalKind, index: usize) -> u64 {
    let task = FunctionalKind::ALL
        .iter()
        .position(|k| *k == kind)
        .unwrap_or(0) as u64;
    SEED_BASE + 10_000 * task + index as u64
}

fn judge<'a>(scene: &'a Scene, truth: &FunctionalTruth) -> Result<TaskJudge<'a>> {
    TaskJudge::new(
        scene,
        TaskDescriptor::builtin(truth.kind),
        truth.task_frame,
        (
            truth.parts.iter().map(|(_, label, _)| *label).collect(),
            truth.functional_labels(),
        ),
        GripperGeometry::default(),
        EvalConfig::default(),
    )
}

/// Scene `index` of `kind`, deterministic: [`generate_functional_varied`] (part profiles drawn
/// too) with the example scenes'
/// camera ranges ([`example_config`]: low cameras for the lever and the bar, 35–50° for the
/// kettle), 0–[`MAX_DISTRACTORS`] primitives beside it, rendered at its noise level.
pub fn build_scene(kind: FunctionalKind, index: usize, config: &BenchConfig) -> Result<BenchScene> {
    if index >= MAX_SCENES {
        return Err(Error::invalid(
            "scene index",
            format!("must be below {MAX_SCENES}, got {index}"),
        ));
    }
    let seed = scene_seed(kind, index);
    let level = NOISE_LEVELS[index % NOISE_LEVELS.len()];
    let mut rng = SplitMix64::new(seed ^ 0x7a5c_be4c_0000_0009);
    let wanted = rng.below(MAX_DISTRACTORS + 1);
    // The generator draws at least one clutter object; none wanted: it is removed again.
    let generator = GeneratorConfig {
        objects: (wanted.max(1), wanted.max(1)),
        ..example_config(kind)
    };
    let mut fs = generate_functional_varied(seed, kind, &generator)?;
    let parts = fs.part_labels.len();
    if wanted == 0 {
        fs.scene.objects.truncate(parts);
    }
    let frame = render(&fs.scene, level, rng.next_u64())?;
    let cloud = frame.back_project().points;
    let truth = fs.truth();
    let scene = fs.scene.in_camera_frame();
    let ground_truth = judge(&scene, &truth)?.ground_truth(&config.ground_truth, seed)?;
    Ok(BenchScene {
        kind,
        seed,
        level,
        distractors: scene.objects.len() - parts,
        scene,
        truth,
        cloud,
        ground_truth,
    })
}

/// One arm on one scene.
#[derive(Debug, Clone)]
pub struct ArmRun {
    pub arm: Arm,
    /// Returned grasps with their final scores, rank order.
    pub grasps: Vec<Grasp>,
    pub verdicts: Vec<TaskVerdict>,
    /// Wall time of the plan (ms).
    pub plan_ms: Real,
    pub rejected: Rejections,
    /// Whether a task frame was placed (registration trusted).
    pub frame_trusted: bool,
    pub scored: ScoredScene,
    /// Task successes among the top 10, divided by 10 ([`metrics::compute`]).
    pub precision_at_10: Real,
}

/// Plans `scene` with `arm` and judges every returned grasp.
pub fn run_arm(
    pipeline: &Pipeline,
    scene: &BenchScene,
    arm: Arm,
    config: &BenchConfig,
) -> Result<ArmRun> {
    let mut request = PlanRequest::new(CloudInput::points(scene.cloud.clone()));
    request.task = TaskKind::from(scene.kind);
    request.planner = config.planner;
    request.max_grasps = config.max_grasps;
    request.num_points = config.num_points;
    request.seed = scene.seed;
    request.table = Some(scene.scene.table.plane());
    let start = Instant::now();
    let response = pipeline.plan_with(&request, &arm.switches())?;
    let plan_ms = start.elapsed().as_secs_f64() * 1e3;
    let grasps: Vec<Grasp> = response.grasps.iter().map(|g| g.grasp).collect();
    let verdicts = judge(&scene.scene, &scene.truth)?.judge_all(&grasps)?;
    let success: Vec<bool> = verdicts.iter().map(TaskVerdict::success).collect();
    let object: Vec<_> = verdicts.iter().map(|v| v.verdict.object).collect();
    let scored = ScoredScene::new(
        &grasps,
        &success,
        &object,
        &scene.ground_truth,
        &config.metrics,
    );
    let task_verdicts: Vec<Verdict> = verdicts.iter().map(TaskVerdict::as_task_verdict).collect();
    let m = metrics::compute(&grasps, &task_verdicts, &[], &config.metrics)?;
    let precision_at_10 = m
        .precision_at
        .iter()
        .find(|(k, _)| *k == 10)
        .map_or(0.0, |p| p.1);
    Ok(ArmRun {
        arm,
        grasps,
        verdicts,
        plan_ms,
        rejected: response.rejected,
        frame_trusted: response.task.is_some_and(|t| t.frame.is_some()),
        scored,
        precision_at_10,
    })
}

/// One (task, arm) cell of the report.
#[derive(Debug, Clone)]
pub struct ArmSummary {
    pub kind: FunctionalKind,
    pub arm: Arm,
    pub scenes: usize,
    pub curve: PrCurve,
    /// Means per scene.
    pub precision_at_10: Real,
    pub grasps: Real,
    pub plan_ms: Real,
    /// Every returned grasp's judgement, counted.
    pub outcomes: HashMap<TaskOutcome, usize>,
    /// The pipeline's rejection counts summed over the scenes.
    pub rejected: Rejections,
    /// Scenes whose registration was not trusted (no task frame placed).
    pub untrusted: usize,
}

impl ArmSummary {
    pub fn new(kind: FunctionalKind, arm: Arm, runs: &[&ArmRun]) -> Self {
        let n = runs.len().max(1) as Real;
        let scored: Vec<ScoredScene> = runs.iter().map(|r| r.scored.clone()).collect();
        let mut outcomes = HashMap::new();
        let mut rejected = Rejections::default();
        for r in runs {
            for v in &r.verdicts {
                *outcomes.entry(v.outcome).or_insert(0) += 1;
            }
            rejected.merge(&r.rejected);
        }
        Self {
            kind,
            arm,
            scenes: runs.len(),
            curve: PrCurve::new(&scored),
            precision_at_10: runs.iter().map(|r| r.precision_at_10).sum::<Real>() / n,
            grasps: runs.iter().map(|r| r.grasps.len() as Real).sum::<Real>() / n,
            plan_ms: runs.iter().map(|r| r.plan_ms).sum::<Real>() / n,
            outcomes,
            rejected,
            untrusted: runs.iter().filter(|r| !r.frame_trusted).count(),
        }
    }

    /// Whether the target holds: precision ≥ 0.90 at recall 0.6.
    pub fn meets_target(&self) -> bool {
        self.curve
            .precision_at_recall(TARGET_RECALL)
            .is_some_and(|p| p >= TARGET_PRECISION)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::pipeline::RejectReason;

    #[test]
    fn one_small_scene_per_task_runs_every_arm_and_judges_against_the_truth() {
        let pipeline = Pipeline::default();
        let config = BenchConfig {
            max_grasps: 30,
            ground_truth: GroundTruthConfig {
                samples_per_object: 32,
                ..GroundTruthConfig::default()
            },
            ..BenchConfig::default()
        };
        for kind in FunctionalKind::ALL {
            // The first scene with task ground truth (a distractor standing in front of the
            // handle can leave none: drawer scene 0).
            let scene = (0..4)
                .map(|i| build_scene(kind, i, &config).unwrap())
                .find(|s| !s.ground_truth.is_empty())
                .unwrap_or_else(|| panic!("{kind:?}: no task ground truth in 4 scenes"));
            let index = (scene.seed - scene_seed(kind, 0)) as usize;
            let again = build_scene(kind, index, &config).unwrap();
            assert_eq!(scene.cloud, again.cloud, "{kind:?}: deterministic");
            assert_eq!(scene.ground_truth, again.ground_truth);
            assert!(scene.distractors <= MAX_DISTRACTORS);
            let runs: Vec<ArmRun> = Arm::ALL
                .iter()
                .map(|&arm| run_arm(&pipeline, &scene, arm, &config).unwrap())
                .collect();
            for r in &runs {
                assert_eq!(r.grasps.len(), r.verdicts.len());
                assert!(r.grasps.len() <= config.max_grasps);
                let s = ArmSummary::new(kind, r.arm, &[r]);
                let recall = s.curve.max_recall();
                assert!((0.0..=1.0).contains(&recall), "{recall}");
                let successes = r.verdicts.iter().filter(|v| v.success()).count();
                assert_eq!(
                    s.outcomes.get(&TaskOutcome::Ok).copied().unwrap_or(0),
                    successes
                );
                // A grasp covering ground truth is a success: no success, no recall.
                assert!(successes > 0 || recall == 0.0);
                eprintln!(
                    "{kind:?} seed {} {:?}: {} grasps, {successes} task successes, recall \
                     {recall:.2}, {:.0} ms, frame {}, outcomes {:?}, rejected {:?}",
                    scene.seed,
                    r.arm,
                    r.grasps.len(),
                    r.plan_ms,
                    r.frame_trusted,
                    s.outcomes,
                    r.rejected
                );
            }
            // Only the full arm filters by the task; every arm registers the same way.
            let task_rejections = |r: &ArmRun| {
                [
                    RejectReason::TaskDirection,
                    RejectReason::TaskTorque,
                    RejectReason::TaskPart,
                ]
                .map(|reason| r.rejected.get(reason))
                .iter()
                .sum::<usize>()
            };
            assert_eq!(task_rejections(&runs[0]) + task_rejections(&runs[1]), 0);
            assert_eq!(runs[0].frame_trusted, runs[2].frame_trusted);
        }
    }
}
