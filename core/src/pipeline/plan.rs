//! [`Pipeline::plan`]: the stage sequence of `/plan`.

use std::sync::Arc;

use crate::error::Result;
use crate::network::decode::DecodeConfig;
use crate::network::{IndexingConfig, NetworkModel};
use crate::pipeline::preprocess::{PreprocessConfig, Preprocessed};
use crate::pipeline::{Limits, ModelInfo, PlanRequest, PlanResponse, PlannerKind};
use crate::planner::GeometricConfig;
use crate::registration::ModelLibrary;
use crate::task::resolve_task;
use crate::view::SceneView;

mod stages;

use stages::PlanContext;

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
    /// returned grasp carries its [`crate::task::TaskAssessment`]) but not
    /// filtered or rescored, and an untrusted registration does not stop the plan.
    pub task_constraints: bool,
    /// UR5 reachability, joints and energy of each returned grasp.
    pub robot: bool,
    /// For a functional task with a registered part, the planner samples around the functional
    /// part ([`crate::task::focus_samples`]): the geometric planner's contacts, and the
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

    /// The model that answers `planner: network`, as its responses report it: the loaded network,
    /// or the geometric planner with `fallback` set when none is loaded.
    pub fn network_planner_model(&self) -> ModelInfo {
        self.model_info(self.network.as_deref(), self.network.is_none())
    }

    /// `/plan`: every filter and the robot check on.
    pub fn plan(&self, request: &PlanRequest) -> Result<PlanResponse> {
        self.plan_with(request, &PlanSwitches::default())
    }

    /// The pipeline with the filters chosen by `switches` (the Fig. 9 benchmark's arms): the
    /// stages of [`stages`] in order, each drawing from one seeded random stream.
    pub fn plan_with(
        &self,
        request: &PlanRequest,
        switches: &PlanSwitches,
    ) -> Result<PlanResponse> {
        request.validate(&self.limits)?;
        let task = resolve_task(request.task, &request.task_params)?;
        let planner = request.planner.resolve(task.is_some());
        let network = match planner {
            PlannerKind::Network => self.network.as_deref(),
            PlannerKind::Geometric | PlannerKind::Auto => None,
        };
        let fallback = planner == PlannerKind::Network && network.is_none();
        let mut ctx = PlanContext::new(request, switches);

        let Preprocessed {
            table,
            objects,
            stats,
        } = self.preprocess_stage(&mut ctx)?;
        ctx.check_deadline("preprocessing")?;
        let model = self.model_info(network, fallback);
        let mut response = stages::empty_response(stats, table, model);
        let Some(objects) = objects else {
            // Nothing stands on the table: a valid scene with no grasp, not an error.
            response.task = task.as_ref().map(stages::nothing_to_register);
            return Ok(ctx.respond(response, Vec::new(), None, 0));
        };
        let geometry = match &task {
            None => None,
            Some(task) => {
                let (report, geometry) = self.locate_stage(&mut ctx, task, &objects, table)?;
                ctx.check_deadline("task location")?;
                response.task = Some(report);
                if geometry.is_none() && switches.task_constraints {
                    // No trusted task frame: no grasp can be shown to serve the task.
                    return Ok(ctx.respond(response, Vec::new(), None, 0));
                }
                geometry
            }
        };
        let geometry = geometry.as_ref();

        let focused = stages::focus(&mut ctx, geometry, &objects)?;
        let visibility = stages::visibility(&mut ctx, &objects);
        let view = SceneView::new(
            &objects.cloud,
            &objects.index,
            focused.as_deref().unwrap_or(&objects.samples),
            request.viewpoint,
        )?
        .with_table(table)
        .with_obstacles(&request.obstacles)
        .with_visibility(visibility.as_ref())
        .with_known(
            geometry
                .filter(|_| switches.task_constraints)
                .and_then(|g| g.known.as_ref()),
        );
        let candidates = match network {
            Some(net) => {
                let mut proposals =
                    self.network_candidates(&mut ctx, net, &view, &objects, &focused)?;
                proposals.extend(stages::weighted(
                    self.geometric_candidates(
                        &mut ctx,
                        "geometric_proposals",
                        stages::GEOMETRIC_PROPOSAL_CONTACTS,
                        &view,
                        geometry,
                        &focused,
                    ),
                    stages::GEOMETRIC_PROPOSAL_WEIGHT,
                ));
                proposals
            }
            None => self.geometric_candidates(
                &mut ctx,
                "candidates",
                self.geometric.max_contacts,
                &view,
                geometry,
                &focused,
            ),
        };
        ctx.check_deadline("candidates")?;
        let generated = candidates.len() + ctx.rejected.total();
        let accepted = stages::scene_filter(&mut ctx, &view, &candidates);
        ctx.check_deadline("scene filter")?;
        let accepted = stages::task_filter(&mut ctx, geometry, accepted);
        let ranked = stages::rank(&mut ctx, &view, geometry, accepted)?;
        ctx.check_deadline("ranking")?;
        Ok(ctx.respond(response, ranked, geometry, generated))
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
