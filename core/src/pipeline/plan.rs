//! [`Pipeline::plan`]: the stage sequence of `/plan`.

use std::sync::Arc;

use crate::constraints::scene::{self, Accepted, Contact, SceneConfig};
use crate::constraints::visibility::{self, VisibilityMap};
use crate::error::Result;
use crate::network::decode::{APPROACH_SPINS, DecodeConfig};
use crate::network::{self, IndexingConfig, NetworkInput, NetworkModel};
use crate::pipeline::preprocess::{PreprocessConfig, PreprocessInput, Preprocessed, preprocess};
use crate::pipeline::{
    Limits, ModelInfo, PlanRequest, PlanResponse, PlannedGrasp, PlannerKind, focus_samples,
    locate_task, plan_grasp, resolve_task, task_axes, task_filter,
};
use crate::planner::{
    ContactNeighborhood, GeometricConfig, generate_candidates, generate_with_axes, place_hand,
};
use crate::ranking::{ENERGY_TIE_TOLERANCE, RankingConfig, prefer_low_energy, rank_with};
use crate::registration::ModelLibrary;
use crate::report::{RejectReason, RejectedLog, Rejections, Timings};
use crate::rng::SplitMix64;
use crate::view::{ObjectCloud, SceneView};

/// The planning pipeline with its configuration and, when loaded, its network.
#[derive(Debug, Clone)]
pub struct Pipeline {
    limits: Limits,
    preprocess: PreprocessConfig,
    geometric: GeometricConfig,
    network: Option<Arc<NetworkModel>>,
    indexing: IndexingConfig,
    decode: DecodeConfig,
    /// The object models functional tasks register (shared with `/register`).
    models: Arc<ModelLibrary>,
}

impl Default for Pipeline {
    fn default() -> Self {
        Self {
            limits: Limits::default(),
            preprocess: PreprocessConfig::default(),
            geometric: GeometricConfig::default(),
            network: None,
            indexing: IndexingConfig::default(),
            decode: DecodeConfig::default(),
            models: Arc::new(ModelLibrary::functional()),
        }
    }
}

/// Which filters of the dual-constraint selection run (the three arms of the paper's Fig. 9:
/// candidates alone, + scene constraints, + task constraints), and whether the robot check does.
/// `/plan` runs everything ([`PlanSwitches::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanSwitches {
    /// Eq. 2.12. Off: every candidate goes on, with its own score, and the task filter's part
    /// test uses the TCP origin for both contacts.
    pub scene_constraints: bool,
    /// Eq. 2.13 and the task term of the score. Off: functional grasps are still assessed (each
    /// returned grasp carries its [`crate::constraints::task::TaskAssessment`]) but not
    /// filtered or rescored, and an untrusted registration does not stop the plan.
    pub task_constraints: bool,
    /// UR5 reachability, joints and energy of each returned grasp.
    pub robot: bool,
    /// For a functional task with a registered part, the planner samples around the functional
    /// part ([`crate::pipeline::focus_samples`]): the geometric planner's contacts, and the
    /// network's N input points (an FPS over a door leaf leaves a few points on the lever); only
    /// with the task constraints on (the other arms see the whole scene, as the paper's network
    /// does).
    pub focus_sampling: bool,
}

impl Default for PlanSwitches {
    fn default() -> Self {
        Self {
            scene_constraints: true,
            task_constraints: true,
            robot: true,
            focus_sampling: true,
        }
    }
}

/// The contacts of a candidate the scene filter did not check: none computed (`points: 0`),
/// placed at the TCP origin.
fn unchecked(grasp: &crate::grasp::Grasp) -> Accepted {
    let contact = Contact {
        point: grasp.position(),
        normal: crate::math::UnitVector::new_normalize(grasp.closing()),
        cone_angle: 0.0,
        points: 0,
        observed: false,
    };
    Accepted {
        grasp: *grasp,
        quality: 1.0,
        score: grasp.score.clamp(0.0, 1.0),
        contacts: [contact; 2],
    }
}

/// The geometric planner's identity in responses.
const GEOMETRIC_MODEL: (&str, &str) = ("geometric-gpd", "1");

impl Pipeline {
    pub fn new(limits: Limits) -> Self {
        Self {
            limits,
            ..Self::default()
        }
    }

    pub fn with_preprocess(self, preprocess: PreprocessConfig) -> Self {
        Self { preprocess, ..self }
    }

    /// Serves `planner: network` with `model` (built once at startup; shared by every call).
    pub fn with_network(self, model: Arc<NetworkModel>) -> Self {
        Self {
            network: Some(model),
            ..self
        }
    }

    /// Registers functional tasks' models from `models` (a server shares one library between
    /// `/plan` and `/register`).
    pub fn with_models(self, models: Arc<ModelLibrary>) -> Self {
        Self { models, ..self }
    }

    pub fn models(&self) -> &Arc<ModelLibrary> {
        &self.models
    }

    pub fn network(&self) -> Option<&Arc<NetworkModel>> {
        self.network.as_ref()
    }

    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Whether a learned network is loaded; without one, `planner: network` falls back to the
    /// geometric planner (reported in `ModelInfo::fallback`).
    pub fn has_network(&self) -> bool {
        self.network.is_some()
    }

    /// `/plan`: every filter and the robot check on.
    pub fn plan(&self, request: &PlanRequest) -> Result<PlanResponse> {
        self.plan_with(request, &PlanSwitches::default())
    }

    /// The pipeline with the filters chosen by `switches` (the Fig. 9 benchmark's arms).
    pub fn plan_with(
        &self,
        request: &PlanRequest,
        switches: &PlanSwitches,
    ) -> Result<PlanResponse> {
        request.validate(&self.limits)?;
        let task = resolve_task(request.task, &request.task_params)?;
        let network = match request.planner {
            PlannerKind::Network => self.network.as_deref(),
            PlannerKind::Geometric => None,
        };
        let fallback = request.planner == PlannerKind::Network && network.is_none();
        let mut timings = Timings::default();
        let mut rng = SplitMix64::new(request.seed);
        let viewpoint = request.viewpoint;

        let raw = timings.measure("decode", || request.cloud.decode(&self.limits.decode))?;
        let input = PreprocessInput {
            viewpoint,
            workspace: request.workspace.as_ref(),
            table: request.table,
            num_points: request.num_points,
        };
        let Preprocessed {
            table,
            objects,
            stats,
        } = preprocess(raw, &self.preprocess, &input, &mut rng, &mut timings)?;

        let model = self.model_info(network, fallback);
        let mut response = PlanResponse {
            grasps: Vec::new(),
            rejected: Rejections::default(),
            candidates: 0,
            cloud: stats,
            table,
            timings: Timings::default(),
            model,
            task: None,
            rejected_grasps: Vec::new(),
        };
        let Some(view_objects) = objects else {
            // Nothing stands on the table: a valid scene with no grasp, not an error.
            response.task = task.map(|t| crate::pipeline::TaskReport {
                kind: t.kind,
                frame: t.frame,
                source: t.frame.map(|_| crate::pipeline::FrameSource::Request),
                registration: None,
                unresolved: t
                    .frame
                    .is_none()
                    .then(|| "nothing stands on the table to register the model in".into()),
            });
            response.timings = timings;
            return Ok(response);
        };

        let ObjectCloud {
            cloud: objects,
            index,
            samples,
        } = &view_objects;
        let geometry = match &task {
            None => None,
            Some(task) => {
                let (report, geometry) = locate_task(
                    task,
                    &self.models,
                    objects,
                    table,
                    viewpoint,
                    &mut rng,
                    &mut timings,
                )?;
                let unresolved = geometry.is_none();
                response.task = Some(report);
                if unresolved && switches.task_constraints {
                    // No trusted task frame: no grasp can be shown to serve the task.
                    response.timings = timings;
                    return Ok(response);
                }
                geometry
            }
        };
        let focused = match &geometry {
            Some(g) if switches.task_constraints && switches.focus_sampling => timings
                .measure("task_focus", || {
                    focus_samples(g, objects.points(), request.num_points, &mut rng)
                })?,
            _ => None,
        };
        let visibility = timings.measure("visibility", || {
            VisibilityMap::new(objects.points(), &viewpoint, visibility::DEFAULT_CELL)
        });
        let samples = focused.as_deref().unwrap_or(samples);
        let view = SceneView::new(objects, index, samples, viewpoint)?
            .with_table(table)
            .with_obstacles(&request.obstacles)
            .with_visibility(visibility.as_ref());
        let mut rejected = Rejections::default();
        let mut log = RejectedLog::new(request.return_rejected);
        let geometric = GeometricConfig {
            clearance: request.clearance,
            ..self.geometric.clone()
        };
        let candidates = match network {
            Some(net) => {
                let input = timings.measure("network_indexing", || {
                    NetworkInput::from_samples(
                        &view_objects,
                        focused.as_deref().unwrap_or(&view_objects.samples),
                        request.num_points,
                        &self.indexing,
                    )
                })?;
                let output = timings.measure("inference", || net.run(&input))?;
                timings.measure("candidates", || {
                    let decoded =
                        network::decode::decode(&input, &output, &request.gripper, &self.decode);
                    // The network picks the contact and the hand's orientation; GPD's finger
                    // placement seats the hand on the cloud (`place_hand`: why).
                    let mut out = Vec::with_capacity(decoded.len() * APPROACH_SPINS.len());
                    for c in &decoded {
                        let around = ContactNeighborhood::gather(
                            &view,
                            &request.gripper,
                            &geometric,
                            c.contact,
                        );
                        for spin in APPROACH_SPINS {
                            match place_hand(&around, &request.gripper, &geometric, &c.spun(spin)) {
                                Ok(g) => out.push(g),
                                Err(reason) => rejected.add(reason),
                            }
                        }
                    }
                    out
                })
            }
            None => timings.measure("candidates", || {
                let mut out = generate_candidates(
                    &view,
                    &request.gripper,
                    &geometric,
                    &mut rng,
                    &mut rejected,
                );
                // A functional plan adds the hands whose closing axis the task needs, on the
                // focused contacts (or on the scene's when the frame came without parts).
                if let (Some(g), true) = (&geometry, switches.task_constraints) {
                    let contacts = focused.as_deref().unwrap_or(view.samples());
                    let axes = task_axes(g, contacts, view.normals());
                    out.extend(generate_with_axes(
                        &view,
                        &request.gripper,
                        &geometric,
                        &axes,
                        &mut rng,
                        &mut rejected,
                    ));
                }
                out
            }),
        };
        let generated = candidates.len() + rejected.total();

        let scene_config = SceneConfig {
            clearance: request.clearance,
            ..SceneConfig::default()
        };
        let accepted = if switches.scene_constraints {
            timings.measure("scene_filter", || {
                let verdicts = scene::verdicts(&view, &request.gripper, &scene_config, &candidates);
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
        } else {
            candidates.iter().map(unchecked).collect()
        };
        let accepted = match (&geometry, switches.task_constraints) {
            (Some(g), true) => timings.measure("task_filter", || {
                task_filter(
                    g,
                    accepted,
                    switches.scene_constraints,
                    &mut rejected,
                    &mut log,
                )
            }),
            _ => accepted,
        };
        // The robot check runs inside the ranking, lazily in rank order (see `rank_with`): its
        // time is reported under its own stage and taken out of the ranking's.
        let arm = request.robot.model();
        let mut robot_ms = 0.0;
        let mut robot_error = None;
        let ranking_start = std::time::Instant::now();
        let mut ranked = {
            let config = RankingConfig {
                max_grasps: request.max_grasps,
                ..RankingConfig::default()
            };
            rank_with(
                accepted,
                &config,
                &mut rejected,
                RejectReason::Unreachable,
                |a| {
                    if !switches.robot {
                        return Some(None);
                    }
                    let start = std::time::Instant::now();
                    let plan = plan_grasp(&request.robot, &arm, &a.grasp.pose);
                    robot_ms += start.elapsed().as_secs_f64() * 1e3;
                    match plan {
                        Ok(plan) => plan.map(Some),
                        Err(e) => {
                            robot_error.get_or_insert(e);
                            None
                        }
                    }
                },
            )
        };
        let total_ms = ranking_start.elapsed().as_secs_f64() * 1e3;
        timings.record("ranking", (total_ms - robot_ms).max(0.0));
        timings.record("robot", robot_ms);
        if let Some(e) = robot_error {
            return Err(e);
        }
        if request.prefer_low_energy {
            prefer_low_energy(
                &mut ranked,
                ENERGY_TIE_TOLERANCE,
                |(a, _)| a.score,
                |(_, robot)| robot.as_ref().map_or(0.0, |r| r.energy_j),
            );
        }

        response.grasps = ranked
            .into_iter()
            .map(|(a, robot)| {
                let contacts = switches
                    .scene_constraints
                    .then(|| a.contacts.map(|c| c.point));
                let grasp = crate::grasp::Grasp {
                    score: a.score,
                    ..a.grasp
                };
                PlannedGrasp {
                    base_point: grasp.base_point(&request.gripper),
                    task: geometry.as_ref().map(|g| g.assess(&a.grasp, contacts)),
                    grasp,
                    robot,
                }
            })
            .collect();
        response.rejected = rejected;
        response.candidates = generated;
        response.timings = timings;
        response.rejected_grasps = log.into_grasps();
        Ok(response)
    }

    fn model_info(&self, network: Option<&NetworkModel>, fallback: bool) -> ModelInfo {
        if let Some(net) = network {
            let meta = net.meta();
            return ModelInfo {
                name: meta.name.clone(),
                version: meta.version.clone(),
                params: meta.params,
                fallback: false,
            };
        }
        let (name, version) = GEOMETRIC_MODEL;
        ModelInfo {
            name: name.into(),
            version: version.into(),
            params: 0,
            fallback,
        }
    }
}
