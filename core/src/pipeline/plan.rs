//! [`Pipeline::plan`]: the stage sequence of `/plan`.

use std::sync::Arc;

use crate::constraints::scene::{self, SceneConfig};
use crate::constraints::visibility::{self, VisibilityMap};
use crate::error::{Error, Result};
use crate::network::{self, IndexingConfig, NetworkInput, NetworkModel, decode::DecodeConfig};
use crate::pipeline::preprocess::{
    ObjectCloud, PreprocessConfig, PreprocessInput, Preprocessed, preprocess,
};
use crate::pipeline::{
    Limits, ModelInfo, PlanRequest, PlanResponse, PlannedGrasp, PlannerKind, RejectReason,
    Rejections, TaskKind, Timings, plan_grasp,
};
use crate::planner::{GeometricConfig, SceneView, generate_candidates};
use crate::ranking::{ENERGY_TIE_TOLERANCE, RankingConfig, prefer_low_energy, rank_with};
use crate::rng::SplitMix64;

/// The planning pipeline with its configuration and, when loaded, its network.
#[derive(Debug, Clone, Default)]
pub struct Pipeline {
    limits: Limits,
    preprocess: PreprocessConfig,
    geometric: GeometricConfig,
    network: Option<Arc<NetworkModel>>,
    indexing: IndexingConfig,
    decode: DecodeConfig,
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

    pub fn plan(&self, request: &PlanRequest) -> Result<PlanResponse> {
        request.validate(&self.limits)?;
        if request.task != TaskKind::Pick {
            return Err(Error::Unsupported {
                what: format!("task `{}`", request.task),
                reason: "functional tasks need the task constraints of eq. 2.13, which this \
                         server version does not have yet; use `pick`"
                    .into(),
            });
        }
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
        let Some(view_objects) = objects else {
            // Nothing stands on the table: a valid scene with no grasp, not an error.
            return Ok(PlanResponse {
                grasps: Vec::new(),
                rejected: Rejections::default(),
                candidates: 0,
                cloud: stats,
                table,
                timings,
                model,
            });
        };

        let ObjectCloud {
            cloud: objects,
            index,
            samples,
        } = &view_objects;
        let visibility = timings.measure("visibility", || {
            VisibilityMap::new(objects.points(), &viewpoint, visibility::DEFAULT_CELL)
        });
        let view = SceneView::new(objects, index, samples, viewpoint)?
            .with_table(table)
            .with_obstacles(&request.obstacles)
            .with_visibility(visibility.as_ref());
        let mut rejected = Rejections::default();
        let geometric = GeometricConfig {
            clearance: request.clearance,
            ..self.geometric.clone()
        };
        let candidates = match network {
            Some(net) => {
                let input = timings.measure("network_indexing", || {
                    NetworkInput::new(&view_objects, request.num_points, &self.indexing)
                })?;
                let output = timings.measure("inference", || net.run(&input))?;
                timings.measure("candidates", || {
                    network::decode::decode(&input, &output, &request.gripper, &self.decode)
                })
            }
            None => timings.measure("candidates", || {
                generate_candidates(&view, &request.gripper, &geometric, &mut rng, &mut rejected)
            }),
        };
        let generated = candidates.len() + rejected.total();

        let scene_config = SceneConfig {
            clearance: request.clearance,
            ..SceneConfig::default()
        };
        let accepted = timings.measure("scene_filter", || {
            scene::filter(
                &view,
                &request.gripper,
                &scene_config,
                &candidates,
                &mut rejected,
            )
        });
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
                    let start = std::time::Instant::now();
                    let plan = plan_grasp(&request.robot, &arm, &a.grasp.pose);
                    robot_ms += start.elapsed().as_secs_f64() * 1e3;
                    match plan {
                        Ok(plan) => plan,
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
                |(_, robot)| robot.energy_j,
            );
        }

        let grasps = ranked
            .into_iter()
            .map(|(a, robot)| {
                let grasp = crate::grasp::Grasp {
                    score: a.score,
                    ..a.grasp
                };
                PlannedGrasp {
                    base_point: grasp.base_point(&request.gripper),
                    grasp,
                    robot: Some(robot),
                }
            })
            .collect();
        Ok(PlanResponse {
            grasps,
            rejected,
            candidates: generated,
            cloud: stats,
            table,
            timings,
            model,
        })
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
