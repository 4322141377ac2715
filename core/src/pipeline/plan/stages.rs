//! The stages of [`Pipeline::plan_with`], one function each, in the order they run: preprocess,
//! locate the task, focus the samples, candidates (network or geometric), scene filter
//! (eq. 2.12), task filter (eq. 2.13), rank with the robot check, respond. Each takes the
//! [`PlanContext`] the plan carries from stage to stage.

use super::{Pipeline, PlanSwitches};
use crate::constraints::scene::{self, Accepted, Contact, SceneConfig};
use crate::constraints::visibility::{self, VisibilityMap};
use crate::error::Result;
use crate::geometry::Plane;
use crate::grasp::Grasp;
use crate::math::{Real, UnitVector, Vector};
use crate::network::decode::APPROACH_SPINS;
use crate::network::{self, NetworkInput, NetworkModel};
use crate::pipeline::motion;
use crate::pipeline::preprocess::{PreprocessInput, Preprocessed, preprocess};
use crate::pipeline::{
    CloudStats, ModelInfo, PlanRequest, PlanResponse, PlannedGrasp, RobotPlan, plan_grasp,
};
use crate::planner::{
    AxisNeighborhood, GeometricConfig, generate_candidates, generate_with_approaches,
    generate_with_axes, place_hand,
};
use crate::ranking::{ENERGY_TIE_TOLERANCE, RankingConfig, prefer_low_energy, suppress};
use crate::report::{RejectReason, RejectedLog, Rejections, Timings};
use crate::rng::SplitMix64;
use crate::task::{
    FrameSource, PlanTask, TASK_APPROACH_TURNS, TaskGeometry, TaskReport, focus_samples,
    locate_task, task_approaches, task_axes,
};
use crate::view::{ObjectCloud, SceneView};
use rayon::prelude::*;

/// What a plan carries from stage to stage: its inputs, the one random stream seeded by the
/// request (each stage draws from it in the order the stages run, so a seed gives one answer),
/// the stage timings, the rejection counts and the log of rejected candidates.
pub(super) struct PlanContext<'a> {
    pub request: &'a PlanRequest,
    pub switches: &'a PlanSwitches,
    pub rng: SplitMix64,
    pub timings: Timings,
    pub rejected: Rejections,
    pub log: RejectedLog,
    /// When the plan started, for the deadline's message.
    started: std::time::Instant,
}

/// A ranked grasp with its robot plan (`None` where the robot check is off).
type Ranked = (Accepted, Option<RobotPlan>);

impl<'a> PlanContext<'a> {
    /// Whether the robot check runs: on in the pipeline and in the request.
    pub fn robot_on(&self) -> bool {
        self.switches.robot && self.request.robot.enabled
    }

    /// `Err` once the request's deadline has passed: the stage just finished was `stage`.
    pub fn check_deadline(&self, stage: &'static str) -> Result<()> {
        match self.request.deadline {
            Some(deadline) if std::time::Instant::now() >= deadline => {
                Err(crate::Error::DeadlineExceeded {
                    what: "planning",
                    stage,
                    budget_ms: deadline
                        .saturating_duration_since(self.started)
                        .as_secs_f64()
                        * 1e3,
                })
            }
            _ => Ok(()),
        }
    }

    pub fn new(request: &'a PlanRequest, switches: &'a PlanSwitches) -> Self {
        Self {
            request,
            switches,
            rng: SplitMix64::new(request.seed),
            timings: Timings::default(),
            rejected: Rejections::default(),
            log: RejectedLog::new(request.return_rejected),
            started: std::time::Instant::now(),
        }
    }

    /// The last stage: the ranked grasps with their derived quantities, and what the context
    /// gathered. `geometry` is the task's, when one was placed; `generated` counts the candidates
    /// before filtering.
    pub fn respond(
        self,
        mut response: PlanResponse,
        ranked: Vec<Ranked>,
        geometry: Option<&TaskGeometry>,
        generated: usize,
    ) -> PlanResponse {
        let request = self.request;
        let contacts_known = self.switches.scene_constraints;
        let task_frame = response.task.as_ref().and_then(|t| t.frame.as_ref());
        let retreat_direction = motion::retreat_direction(
            task_frame,
            response.table.as_ref(),
            &request.robot.camera_to_base,
        );
        response.grasps = ranked
            .into_iter()
            .map(|(a, robot)| {
                let contacts = contacts_known.then_some(a.contacts);
                let grasp = Grasp {
                    score: a.score,
                    ..a.grasp
                };
                PlannedGrasp {
                    base_point: grasp.base_point(&request.gripper),
                    task: geometry
                        .map(|g| g.assess(&a.grasp, contacts.map(|c| c.map(|c| c.point)))),
                    approach: motion::approach(&grasp, &request.gripper),
                    retreat: motion::retreat(retreat_direction, &request.gripper),
                    contacts,
                    grasp,
                    robot,
                }
            })
            .collect();
        response.header = request.header.clone();
        response.base_frame_id = self.robot_on().then(|| request.robot.base_frame_id.clone());
        response.rejected = self.rejected;
        response.candidates = generated;
        response.timings = self.timings;
        response.rejected_grasps = self.log.into_grasps();
        response
    }
}

/// A response without grasps yet: what preprocessing found and which planner answers.
pub(super) fn empty_response(
    cloud: CloudStats,
    table: Option<Plane>,
    model: ModelInfo,
) -> PlanResponse {
    PlanResponse {
        grasps: Vec::new(),
        rejected: Rejections::default(),
        candidates: 0,
        cloud,
        table,
        timings: Timings::default(),
        model,
        task: None,
        rejected_grasps: Vec::new(),
        header: Default::default(),
        base_frame_id: None,
    }
}

/// The task report of a scene with nothing on the table: the request's frame if it gave one,
/// otherwise no frame (there is nothing to register the model in).
pub(super) fn nothing_to_register(task: &PlanTask) -> TaskReport {
    TaskReport {
        kind: task.kind,
        frame: task.frame,
        source: task.frame.map(|_| FrameSource::Request),
        registration: None,
        unresolved: task
            .frame
            .is_none()
            .then(|| "nothing stands on the table to register the model in".into()),
    }
}

impl Pipeline {
    /// Decode, then [`preprocess`]: sanitize, crop, voxel, table, normals, FPS sample.
    pub(super) fn preprocess_stage(&self, ctx: &mut PlanContext<'_>) -> Result<Preprocessed> {
        let request = ctx.request;
        let raw = ctx
            .timings
            .measure("decode", || request.cloud.decode(&self.limits.decode))?;
        let input = PreprocessInput {
            viewpoint: request.viewpoint,
            workspace: request.workspace.as_ref(),
            table: request.table,
            num_points: request.num_points,
        };
        preprocess(
            raw,
            &self.preprocess,
            &input,
            &mut ctx.rng,
            &mut ctx.timings,
        )
    }

    /// Places the task frame: the request's, or the registered model's ([`locate_task`]).
    pub(super) fn locate_stage(
        &self,
        ctx: &mut PlanContext<'_>,
        task: &PlanTask,
        objects: &ObjectCloud,
        table: Option<Plane>,
    ) -> Result<(TaskReport, Option<TaskGeometry>)> {
        locate_task(
            task,
            &self.models,
            &objects.cloud,
            table,
            ctx.request.viewpoint,
            &mut ctx.rng,
            &mut ctx.timings,
        )
    }

    /// The network's candidates: inference on the indexed samples, decoded contacts and hand
    /// orientations, each seated on the cloud by GPD's finger placement ([`place_hand`]: why).
    pub(super) fn network_candidates(
        &self,
        ctx: &mut PlanContext<'_>,
        net: &NetworkModel,
        view: &SceneView<'_>,
        objects: &ObjectCloud,
        focused: &Option<Vec<usize>>,
    ) -> Result<Vec<Grasp>> {
        let request = ctx.request;
        let input = ctx.timings.measure("network_indexing", || {
            NetworkInput::from_samples(
                objects,
                focused.as_deref().unwrap_or(&objects.samples),
                request.num_points,
                &self.indexing,
            )
        })?;
        let output = ctx.timings.measure("inference", || net.run(&input))?;
        let geometric = self.geometric_config(request);
        let rejected = &mut ctx.rejected;
        Ok(ctx.timings.measure("candidates", || {
            let decoded = network::decode::decode(&input, &output, &request.gripper, &self.decode);
            // Contacts in parallel, results in contact order: the same candidates and counts
            // at any thread count.
            let placed: Vec<[Result<Grasp, RejectReason>; APPROACH_SPINS.len()]> = decoded
                .par_iter()
                .map(|c| {
                    // Every spin turns the hand about its closing axis: one sorted neighborhood
                    // serves them all.
                    let closing = UnitVector::new_normalize(c.grasp.pose.rotation * Vector::x());
                    let around = AxisNeighborhood::gather(
                        view,
                        &request.gripper,
                        &geometric,
                        c.contact,
                        closing,
                    );
                    APPROACH_SPINS.map(|spin| {
                        place_hand(&around, &request.gripper, &geometric, &c.spun(spin))
                    })
                })
                .collect();
            let mut out = Vec::with_capacity(decoded.len() * APPROACH_SPINS.len());
            for result in placed.into_iter().flatten() {
                match result {
                    Ok(g) => out.push(g),
                    Err(reason) => rejected.add(reason),
                }
            }
            out
        }))
    }

    /// The geometric planner's candidates on at most `max_contacts` of the samples, timed as
    /// `stage`; a functional plan adds the hands whose closing axis the task needs, on the
    /// focused contacts (or on the scene's when the frame came without parts).
    pub(super) fn geometric_candidates(
        &self,
        ctx: &mut PlanContext<'_>,
        stage: &'static str,
        max_contacts: usize,
        view: &SceneView<'_>,
        geometry: Option<&TaskGeometry>,
        focused: &Option<Vec<usize>>,
    ) -> Vec<Grasp> {
        let request = ctx.request;
        let task_constraints = ctx.switches.task_constraints;
        let geometric = GeometricConfig {
            max_contacts,
            ..self.geometric_config(request)
        };
        let (rng, rejected) = (&mut ctx.rng, &mut ctx.rejected);
        ctx.timings.measure(stage, || {
            let mut out = generate_candidates(view, &request.gripper, &geometric, rng, rejected);
            if let (Some(g), true) = (geometry, task_constraints) {
                let contacts = focused.as_deref().unwrap_or(view.samples());
                let axes = task_axes(g, contacts, view.normals());
                out.extend(generate_with_approaches(
                    view,
                    &request.gripper,
                    &geometric,
                    &task_approaches(g, &axes),
                    &TASK_APPROACH_TURNS,
                    rejected,
                ));
                out.extend(generate_with_axes(
                    view,
                    &request.gripper,
                    &geometric,
                    &axes,
                    rng,
                    rejected,
                ));
            }
            out
        })
    }

    fn geometric_config(&self, request: &PlanRequest) -> GeometricConfig {
        GeometricConfig {
            clearance: request.clearance,
            ..self.geometric.clone()
        }
    }
}

/// The score factor of the geometric sampler's hands among the network planner's proposals.
/// The network proposes where it has learned to; on objects unlike its training data it misses
/// graspable parts, and the sampler's hands (scored by the view prior, 0.5 to 1) fill them in,
/// ranked below the network's confident ones. On the validation set (YCB TRAIN objects, the
/// proposals then from all 1024 samples) the union returned 22 grasps per scene instead of 14
/// and raised precision@10 from 55.5 % to 58.9 %; factors 0.3 to 0.8 gave 56.5 to 59.3 %
/// (docs/BENCHMARKS.md).
pub(super) const GEOMETRIC_PROPOSAL_WEIGHT: Real = 0.5;

/// How many of the samples the network planner's geometric proposals start from: half the
/// default 1024. On the validation set 1024 gave precision@10 61.5 % against 59.5 %, at a REST
/// p50 of 184 ms against 152 ms on the shipped example (docs/BENCHMARKS.md).
pub(super) const GEOMETRIC_PROPOSAL_CONTACTS: usize = 512;

/// `grasps` with their scores scaled by `weight`.
pub(super) fn weighted(mut grasps: Vec<Grasp>, weight: Real) -> Vec<Grasp> {
    for g in &mut grasps {
        g.score *= weight;
    }
    grasps
}

/// For a functional task with a registered part (and the task constraints and focus sampling
/// on), the samples around the functional part ([`focus_samples`]); `None`: the scene's FPS.
pub(super) fn focus(
    ctx: &mut PlanContext<'_>,
    geometry: Option<&TaskGeometry>,
    objects: &ObjectCloud,
) -> Result<Option<Vec<usize>>> {
    let switches = ctx.switches;
    match geometry {
        Some(g) if switches.task_constraints && switches.focus_sampling => {
            let n = ctx.request.num_points;
            let rng = &mut ctx.rng;
            ctx.timings.measure("task_focus", || {
                focus_samples(g, objects.cloud.points(), n, rng)
            })
        }
        _ => Ok(None),
    }
}

/// The free space seen from the viewpoint (the hidden-space check of the scene filter).
pub(super) fn visibility(
    ctx: &mut PlanContext<'_>,
    objects: &ObjectCloud,
) -> Option<VisibilityMap> {
    let viewpoint = ctx.request.viewpoint;
    ctx.timings.measure("visibility", || {
        VisibilityMap::new(objects.cloud.points(), &viewpoint, visibility::DEFAULT_CELL)
    })
}

/// Eq. 2.12 on every candidate; with the scene constraints off every candidate goes on
/// unchecked, with its own score.
pub(super) fn scene_filter(
    ctx: &mut PlanContext<'_>,
    view: &SceneView<'_>,
    candidates: &[Grasp],
) -> Vec<Accepted> {
    if !ctx.switches.scene_constraints {
        return candidates.iter().map(unchecked).collect();
    }
    let request = ctx.request;
    let config = scene_config(request);
    let (rejected, log) = (&mut ctx.rejected, &mut ctx.log);
    ctx.timings.measure("scene_filter", || {
        let verdicts = scene::verdicts(view, &request.gripper, &config, candidates);
        let mut accepted = Vec::new();
        for (grasp, verdict) in candidates.iter().zip(verdicts) {
            match verdict {
                Ok(a) => accepted.push(a),
                Err(reason) => {
                    rejected.add(reason);
                    log.push(grasp, reason);
                }
            }
        }
        accepted
    })
}

/// The scene constraints' configuration for a request: its clearance, defaults otherwise.
fn scene_config(request: &PlanRequest) -> SceneConfig {
    SceneConfig {
        clearance: request.clearance,
        ..SceneConfig::default()
    }
}

/// The contacts of a candidate the scene filter did not check: none computed (`points: 0`),
/// placed at the TCP origin.
fn unchecked(grasp: &Grasp) -> Accepted {
    let contact = Contact {
        point: grasp.position(),
        normal: UnitVector::new_normalize(grasp.closing()),
        cone_angle: 0.0,
        points: 0,
        observed: false,
    };
    Accepted {
        grasp: *grasp,
        // Not measured: no contacts were computed.
        friction: 0.0,
        quality: 1.0,
        score: grasp.score.clamp(0.0, 1.0),
        contacts: [contact; 2],
        span: (0.0, 0.0),
    }
}

/// Eq. 2.13 on the scene filter's survivors, when a task frame was placed and the task
/// constraints are on.
pub(super) fn task_filter(
    ctx: &mut PlanContext<'_>,
    geometry: Option<&TaskGeometry>,
    accepted: Vec<Accepted>,
) -> Vec<Accepted> {
    match (geometry, ctx.switches.task_constraints) {
        (Some(g), true) => {
            let contacts_known = ctx.switches.scene_constraints;
            let (rejected, log) = (&mut ctx.rejected, &mut ctx.log);
            ctx.timings.measure("task_filter", || {
                crate::task::task_filter(g, accepted, contacts_known, rejected, log)
            })
        }
        _ => accepted,
    }
}

/// Ranking and non-maximum suppression, then the top k, each refined on the observed points
/// ([`scene::refine`]; onto the registered part's faces for a functional task) and checked by
/// the robot lazily in rank order
/// ([`crate::ranking::Suppressed::select`]; the stage `robot` times both). Energy breaks
/// near-ties when the request prefers low energy.
pub(super) fn rank(
    ctx: &mut PlanContext<'_>,
    view: &SceneView<'_>,
    geometry: Option<&TaskGeometry>,
    accepted: Vec<Accepted>,
) -> Result<Vec<Ranked>> {
    let request = ctx.request;
    let robot_on = ctx.robot_on();
    let refine_on = ctx.switches.scene_constraints;
    // With the task constraints on, a refinement must still serve the task (it turns the
    // closing axis) and the pads turn onto the registered part's faces.
    let task = geometry.filter(|_| ctx.switches.task_constraints);
    let scene_config = scene_config(request);
    let arm = request.robot.model();
    let config = RankingConfig {
        max_grasps: request.max_grasps,
        ..RankingConfig::default()
    };
    let rejected = &mut ctx.rejected;
    let suppressed = ctx
        .timings
        .measure("ranking", || suppress(accepted, &config, rejected));
    // A robot error (not an unreachable grasp: a fault of the request's robot) keeps its
    // grasp's place so that the first one in rank order is the one reported.
    let selected = ctx.timings.measure("robot", || {
        suppressed.select(
            config.max_grasps,
            rejected,
            RejectReason::Unreachable,
            |a| {
                let refined = if refine_on {
                    let known_axis = task
                        .and_then(|g| g.parts.as_ref())
                        .and_then(|p| p.face_axis(&a.grasp.closing()));
                    let r = scene::refine(view, &request.gripper, &scene_config, *a, known_axis);
                    let serves = task.is_none_or(|g| {
                        g.assess(&r.grasp, Some(r.contacts.map(|c| c.point)))
                            .failure
                            .is_none()
                    });
                    // The score the ranking used: refinement runs after the order is fixed, and
                    // the task term of the score is not the scene filter's to recompute.
                    if serves {
                        Accepted {
                            score: a.score,
                            ..r
                        }
                    } else {
                        *a
                    }
                } else {
                    *a
                };
                if !robot_on {
                    return Some(Ok((refined, None)));
                }
                match plan_grasp(&request.robot, &arm, &refined.grasp.pose) {
                    Ok(plan) => plan.map(|p| Ok((refined, Some(p)))),
                    Err(e) => Some(Err(e)),
                }
            },
        )
    });
    let mut ranked = selected
        .into_iter()
        .map(|(_, refined)| refined)
        .collect::<Result<Vec<Ranked>>>()?;
    if request.prefer_low_energy {
        prefer_low_energy(
            &mut ranked,
            ENERGY_TIE_TOLERANCE,
            |(a, _)| a.score,
            |(_, robot)| robot.as_ref().map_or(0.0, |r| r.energy_j),
        );
    }
    Ok(ranked)
}
