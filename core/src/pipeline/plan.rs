//! [`Pipeline::plan`]: the stage sequence of `/plan`.

use crate::cloud::index::PointIndex;
use crate::cloud::plane::{RansacConfig, fit_table_plane, split_by_plane};
use crate::cloud::{PointCloud, crop, fps, normals, voxel};
use crate::constraints::scene::{self, SceneConfig};
use crate::constraints::visibility::{self, VisibilityMap};
use crate::error::{Error, Result};
use crate::math::Real;
use crate::pipeline::{
    CloudStats, Limits, ModelInfo, PlanRequest, PlanResponse, PlannedGrasp, PlannerKind,
    RejectReason, Rejections, TaskKind, Timings, plan_grasp,
};
use crate::planner::{GeometricConfig, SceneView, generate_candidates};
use crate::ranking::{ENERGY_TIE_TOLERANCE, RankingConfig, prefer_low_energy, rank_with};
use crate::rng::SplitMix64;

/// Preprocessing parameters (SPEC pipeline step 2). Not per request: they are properties of the
/// sensor and of the deployment, set once at startup.
#[derive(Debug, Clone, PartialEq)]
pub struct PreprocessConfig {
    /// Points nearer to / farther from the viewpoint than this are dropped (m): a depth camera's
    /// working range (the SPEC sensor sees 0.5–0.9 m scenes; 0.1–3 m leaves room).
    pub min_range: Real,
    pub max_range: Real,
    /// Voxel edge (m): 3 mm keeps the 10 mm fingers' clearance checks dense (≥ 3 points across a
    /// finger) while cutting a 640×480 view to tens of thousands of points.
    pub voxel_size: Real,
    pub ransac: RansacConfig,
    /// Points closer than this to the table plane are the table (m); equal to RANSAC's inlier
    /// threshold so that what RANSAC called table is removed.
    pub table_margin: Real,
    /// Neighbors of the kNN-PCA normals: 16 points span ~1 cm at 3 mm voxels.
    pub normal_neighbors: usize,
}

impl Default for PreprocessConfig {
    fn default() -> Self {
        let ransac = RansacConfig::default();
        Self {
            min_range: 0.1,
            max_range: 3.0,
            voxel_size: 0.003,
            table_margin: ransac.distance_threshold,
            ransac,
            normal_neighbors: 16,
        }
    }
}

/// The planning pipeline with its configuration (and, later, its loaded network).
#[derive(Debug, Clone, Default)]
pub struct Pipeline {
    limits: Limits,
    preprocess: PreprocessConfig,
    geometric: GeometricConfig,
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

    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Whether a learned network is loaded; without one, `planner: network` falls back to the
    /// geometric planner (reported in `ModelInfo::fallback`).
    pub fn has_network(&self) -> bool {
        false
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
        let fallback = request.planner == PlannerKind::Network && !self.has_network();
        let mut timings = Timings::default();
        let mut stats = CloudStats::default();
        let mut rng = SplitMix64::new(request.seed);
        let config = &self.preprocess;
        let viewpoint = request.viewpoint;

        let raw = timings.measure("decode", || request.cloud.decode(&self.limits.decode))?;
        let sanitized = timings.measure("sanitize", || PointCloud::sanitize(raw))?;
        stats.input_points = sanitized.input_points;
        stats.dropped_non_finite = sanitized.dropped_non_finite;

        let cropped = timings.measure("crop", || -> Result<PointCloud> {
            let before = sanitized.cloud.len();
            let in_range = crop::crop_range(
                &sanitized.cloud,
                config.min_range,
                config.max_range,
                &viewpoint,
            )?
            .ok_or(Error::NothingLeft {
                stage: "the camera range crop (0.1 m to 3 m from the viewpoint)",
                before,
            })?;
            match &request.workspace {
                Some(workspace) => crop::crop(&in_range, workspace).ok_or(Error::NothingLeft {
                    stage: "the workspace crop",
                    before: in_range.len(),
                }),
                None => Ok(in_range),
            }
        })?;
        stats.after_crop = cropped.len();

        // Voxelizing before RANSAC (the SPEC lists the table first) gives the same plane on a
        // tenth of the points: the table is what dominates a raw view.
        let dense = timings.measure("voxel", || {
            voxel::voxel_downsample(&cropped, config.voxel_size)
        })?;
        drop(cropped);

        let (table, objects) = timings.measure("table", || -> Result<_> {
            let table = match request.table {
                Some(plane) => Some(plane.facing(&viewpoint)),
                None => {
                    fit_table_plane(dense.points(), &config.ransac, &viewpoint, &mut rng.fork())?
                        .map(|fit| fit.plane)
                }
            };
            let objects = match &table {
                Some(plane) => {
                    let split = split_by_plane(&dense, plane, config.table_margin)?;
                    stats.table_inliers = split.on_plane;
                    split.above
                }
                None => Some(dense.clone()),
            };
            Ok((table, objects))
        })?;
        stats.after_voxel = dense.len();

        let model = self.model_info(fallback);
        let Some(objects) = objects else {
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

        let (objects, index) = timings.measure("normals", || -> Result<_> {
            let index = PointIndex::new(objects.points()).ok_or_else(|| {
                Error::Internal("empty object cloud after the table split".into())
            })?;
            let normals = normals::estimate_normals_with_index(
                &index,
                objects.points(),
                objects.points(),
                config.normal_neighbors,
                &viewpoint,
            )?;
            Ok((objects.with_normals(normals)?, index))
        })?;

        let samples = timings.measure("sample", || {
            let first = rng.below(objects.len());
            fps::farthest_point_sampling(objects.points(), request.num_points, first)
        })?;
        stats.points_used = samples.len();

        let visibility = timings.measure("visibility", || {
            VisibilityMap::new(objects.points(), &viewpoint, visibility::DEFAULT_CELL)
        });
        let view = SceneView::new(&objects, &index, &samples, viewpoint)?
            .with_table(table)
            .with_obstacles(&request.obstacles)
            .with_visibility(visibility.as_ref());
        let mut rejected = Rejections::default();
        let geometric = GeometricConfig {
            clearance: request.clearance,
            ..self.geometric.clone()
        };
        let candidates = timings.measure("candidates", || {
            generate_candidates(&view, &request.gripper, &geometric, &mut rng, &mut rejected)
        });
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

    fn model_info(&self, fallback: bool) -> ModelInfo {
        let (name, version) = GEOMETRIC_MODEL;
        ModelInfo {
            name: name.into(),
            version: version.into(),
            params: 0,
            fallback,
        }
    }
}
