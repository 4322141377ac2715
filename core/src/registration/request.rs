//! `/register` in the core: a scene cloud and a model (by id from the cached library, or inline)
//! in, the registered pose, its fitness and the PPF hypotheses out. The transports only convert.

use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};

use super::icp::IcpConfig;
use super::matching::{PoseHypothesis, Upright};
use super::ppf::{PpfConfig, PpfModel};
use super::register::{Registration, RegistrationConfig, register};
use super::scene::{ScenePrepConfig, TableSource, prepare_scene};
use crate::cloud::io::{CloudInput, DecodeLimits};
use crate::cloud::{PointCloud, normals};
use crate::error::{Error, Result};
use crate::geometry::Plane;
use crate::math::{Point, Pose, Real, UnitVector, Vector};
use crate::report::Timings;
use crate::rng::SplitMix64;
use crate::scene::surface::{sample_surface, thin};
use crate::task::{FunctionalKind, FunctionalObject, TaskFrame};

/// The most ICP steps per pass a request may ask for.
pub const MAX_ICP_ITERATIONS: usize = 1000;
/// Inline model clouds larger than this are refused (413): a model is an object, not a scene;
/// the built-in models have 21 000–70 000 points at 3 mm.
pub const MAX_INLINE_MODEL_POINTS: usize = 100_000;
/// Surface spacing of the built-in model clouds (m): the 3 mm voxel of the scene side.
pub const MODEL_SPACING: Real = 0.003;
/// Largest tilt of the upright prior (rad): a RANSAC table normal is good to a degree or two.
pub const UPRIGHT_TILT: Real = 10.0 * std::f64::consts::PI / 180.0;

/// A model ready to register: its cloud (with outward normals), its PPF table, and what the
/// library knows about it.
#[derive(Debug)]
pub struct RegistrationModel {
    pub id: String,
    pub cloud: PointCloud,
    pub ppf: PpfModel,
    /// The model axis that points up when the object stands on its support plane.
    pub up: Option<UnitVector>,
    pub task: Option<TaskFrame>,
    /// The functional object the model was sampled from, in the model frame: its parts and
    /// which of them are functional (the task filter's part labels).
    pub object: Option<FunctionalObject>,
    /// For each point of `cloud`, the index of the `object` part it lies on (empty without an
    /// object).
    pub part_of: Vec<usize>,
}

impl RegistrationModel {
    /// Builds the PPF table of `cloud` (which needs normals).
    pub fn new(id: impl Into<String>, cloud: PointCloud) -> Result<Self> {
        let ppf = PpfModel::build(&cloud, &PpfConfig::default())?;
        Ok(Self {
            id: id.into(),
            cloud,
            ppf,
            up: None,
            task: None,
            object: None,
            part_of: Vec::new(),
        })
    }

    /// The nominal functional object's outer surface, sampled every [`MODEL_SPACING`] (the
    /// registration benchmark's model), standing upright (+z) with its task frame.
    pub fn functional(kind: FunctionalKind) -> Result<Self> {
        let object = FunctionalObject::nominal(kind)?;
        let parts = object.place(&Pose::identity(), 1);
        let samples = sample_surface(&parts, 400_000, &mut SplitMix64::new(11))?;
        let samples = thin(&samples, MODEL_SPACING)?;
        let (points, normals): (Vec<Point>, Vec<Vector>) =
            samples.iter().map(|s| (s.point, s.normal)).unzip();
        let cloud = PointCloud::new(points)?.with_normals(normals)?;
        let mut model = Self::new(kind.as_str(), cloud)?;
        model.up = Some(Vector::z_axis());
        model.task = Some(object.task);
        model.object = Some(object);
        model.part_of = samples.iter().map(|s| s.object).collect();
        Ok(model)
    }

    /// An inline model: points with normals, or points alone (normals then estimated by kNN
    /// PCA and turned away from the centroid, right for the convex-ish outer surface of an
    /// object model, not for its concave pockets).
    pub fn inline(points: Vec<Point>, normals: Option<Vec<Vector>>) -> Result<Self> {
        if points.len() > MAX_INLINE_MODEL_POINTS {
            return Err(Error::TooManyPoints {
                what: "the inline model cloud",
                count: points.len(),
                limit: MAX_INLINE_MODEL_POINTS,
            });
        }
        let cloud = PointCloud::new(points)?;
        let cloud = match normals {
            Some(n) => cloud.with_normals(n)?,
            None => {
                let centroid = Point::from(
                    cloud.points().iter().map(|p| p.coords).sum::<Vector>() / cloud.len() as Real,
                );
                let towards = normals::estimate_normals(cloud.points(), 16, &centroid)?;
                cloud.with_normals(towards.into_iter().map(|n| -n).collect::<Vec<_>>())?
            }
        };
        Self::new("inline", cloud)
    }
}

/// The models a server knows by id, each built on first use (or by [`Self::warm`] at startup)
/// and then shared.
#[derive(Debug, Default)]
pub struct ModelLibrary {
    /// A build failure is kept as its message (the core `Error` is not `Clone`); it cannot happen
    /// for the built-in objects short of a bug, which the tests would show.
    models: BTreeMap<String, OnceLock<std::result::Result<Arc<RegistrationModel>, String>>>,
}

impl ModelLibrary {
    /// The three functional objects: `door_handle`, `drawer_pull`, `kettle_handle` (the task
    /// names), also under the short ids `door_lever`, `drawer_pull`, `kettle`.
    pub fn functional() -> Self {
        let mut models = BTreeMap::new();
        for id in [
            "door_handle",
            "door_lever",
            "drawer_pull",
            "kettle_handle",
            "kettle",
        ] {
            models.insert(id.to_owned(), OnceLock::new());
        }
        Self { models }
    }

    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.models.keys().map(String::as_str)
    }

    fn kind_of(id: &str) -> Option<FunctionalKind> {
        match id {
            "door_handle" | "door_lever" => Some(FunctionalKind::DoorHandle),
            "drawer_pull" => Some(FunctionalKind::DrawerPull),
            "kettle_handle" | "kettle" => Some(FunctionalKind::KettleHandle),
            _ => None,
        }
    }

    /// The model of `id`, built once.
    pub fn get(&self, id: &str) -> Result<Arc<RegistrationModel>> {
        let (Some(slot), Some(kind)) = (self.models.get(id), Self::kind_of(id)) else {
            return Err(Error::NotFound {
                what: "registration model",
                id: id.to_owned(),
            });
        };
        slot.get_or_init(|| {
            let mut model = RegistrationModel::functional(kind).map_err(|e| e.to_string())?;
            model.id = id.to_owned();
            Ok(Arc::new(model))
        })
        .clone()
        .map_err(|e| Error::Internal(format!("building registration model `{id}`: {e}")))
    }

    /// Builds every model now (a server calls this at startup, off the request path).
    pub fn warm(&self) -> Result<()> {
        for id in self.models.keys() {
            self.get(id)?;
        }
        Ok(())
    }
}

/// Which model to register.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelSource {
    Id(String),
    /// A model in its own frame, in any cloud encoding (normals used when it carries them).
    Cloud(CloudInput),
}

/// Where the support plane comes from (table removal and the upright prior).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TableChoice {
    Estimate,
    Given(Plane),
    /// The scene is the object alone; no upright prior.
    None,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RegisterRequest {
    pub cloud: CloudInput,
    pub model: ModelSource,
    pub init_pose: Option<Pose>,
    /// ε of eq. 2.9 (default 0.6, paper Fig. 7b).
    pub matching_epsilon: Real,
    pub icp_max_iterations: usize,
    pub icp_convergence: Real,
    pub table: TableChoice,
    /// Use the model's `up` against the table normal (library models that stand on it).
    pub upright: bool,
    pub seed: u64,
}

impl RegisterRequest {
    pub fn new(cloud: CloudInput, model: ModelSource) -> Self {
        let icp = IcpConfig::default();
        Self {
            cloud,
            model,
            init_pose: None,
            matching_epsilon: 0.6,
            icp_max_iterations: 50,
            icp_convergence: icp.convergence,
            table: TableChoice::Estimate,
            upright: true,
            seed: 0,
        }
    }
}

#[derive(Debug, Clone)]
pub struct RegisterResponse {
    pub model_id: String,
    /// Model → scene (camera frame).
    pub pose: Pose,
    pub fitness: Real,
    pub rmse: Real,
    pub iterations: usize,
    pub converged: bool,
    pub hypotheses: Vec<PoseHypothesis>,
    /// The model's task frame in the scene frame, for library models that have one.
    pub task_frame: Option<TaskFrame>,
    pub scene_points: usize,
    pub timings: Timings,
}

/// Runs the request against `library` (for `ModelSource::Id`).
pub fn run_register(
    library: &ModelLibrary,
    request: &RegisterRequest,
    limits: &DecodeLimits,
) -> Result<RegisterResponse> {
    let mut timings = Timings::default();
    if request.icp_max_iterations == 0 || request.icp_max_iterations > MAX_ICP_ITERATIONS {
        return Err(Error::invalid(
            "icp_max_iterations",
            format!(
                "must be in 1..={MAX_ICP_ITERATIONS}, got {}",
                request.icp_max_iterations
            ),
        ));
    }
    let raw = timings.measure("decode", || request.cloud.decode(limits))?;
    let scene = timings
        .measure("sanitize", || PointCloud::sanitize(raw))?
        .cloud;
    // The scene is checked first: a bad request should not wait for a model build.
    let model = match &request.model {
        ModelSource::Id(id) => library.get(id)?,
        ModelSource::Cloud(input) => {
            let raw = timings.measure("model_decode", || input.decode(limits))?;
            // The scene's errors name "the cloud"; these name the model.
            let model = PointCloud::sanitize(raw).map_err(|e| match e {
                Error::EmptyCloud => Error::invalid("model_cloud", "has no points"),
                Error::NoFinitePoints { dropped } => Error::invalid(
                    "model_cloud",
                    format!("has no finite points ({dropped} NaN/Inf points)"),
                ),
                other => other,
            })?;
            let (points, normals) = model.cloud.into_parts();
            timings.measure("model_build", || {
                RegistrationModel::inline(points, normals).map(Arc::new)
            })?
        }
    };
    let mut rng = SplitMix64::new(request.seed);
    let prep = ScenePrepConfig {
        table: match request.table {
            TableChoice::Estimate => TableSource::Estimate,
            TableChoice::Given(p) => TableSource::Given(p),
            TableChoice::None => TableSource::None,
        },
        ..ScenePrepConfig::default()
    };
    let prepared = prepare_scene(&scene, &prep, &mut rng)?;
    for (stage, ms) in prepared.timings.iter() {
        timings.record(stage, ms);
    }
    let mut config = RegistrationConfig {
        init_pose: request.init_pose,
        icp_max_iterations: request.icp_max_iterations,
        icp_convergence: request.icp_convergence,
        ..RegistrationConfig::default()
    };
    config.ppf.epsilon = request.matching_epsilon;
    if let (true, Some(up), Some(table)) = (request.upright, model.up, prepared.table) {
        config.ppf.upright = Some(Upright {
            model_up: up,
            scene_up: table.normal,
            max_tilt: UPRIGHT_TILT,
        });
    }
    let Some(cloud) = prepared.cloud else {
        // Nothing but the table: no instance of the model, reported as fitness 0.
        return Ok(RegisterResponse {
            model_id: model.id.clone(),
            pose: request.init_pose.unwrap_or_else(Pose::identity),
            fitness: 0.0,
            rmse: 0.0,
            iterations: 0,
            converged: false,
            hypotheses: Vec::new(),
            task_frame: None,
            scene_points: 0,
            timings,
        });
    };
    let Registration {
        pose,
        fitness,
        rmse,
        iterations,
        converged,
        hypotheses,
        timings: stages,
    } = register(&model.ppf, &model.cloud, &cloud, &config, &mut rng)?;
    for (stage, ms) in stages.iter() {
        timings.record(stage, ms);
    }
    Ok(RegisterResponse {
        model_id: model.id.clone(),
        pose,
        fitness,
        rmse,
        iterations,
        converged,
        hypotheses,
        task_frame: model.task.map(|t| t.transformed(&pose)),
        scene_points: cloud.len(),
        timings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing;

    fn lever_request(scene: &PointCloud) -> RegisterRequest {
        let model = testing::lever_cloud(2000, 1);
        let (points, normals) = model.into_parts();
        let mut r = RegisterRequest::new(
            CloudInput::points(scene.points().to_vec()),
            ModelSource::Cloud(CloudInput::Points { points, normals }),
        );
        r.table = TableChoice::None;
        r
    }

    #[test]
    fn a_model_in_any_encoding_registers_alike_and_its_holes_are_dropped() {
        let mut rng = SplitMix64::new(4);
        let truth = testing::random_pose(&mut rng);
        let scene = testing::view(&testing::lever_cloud(6000, 9), &truth, 0.001, &mut rng);
        let library = ModelLibrary::functional();
        let limits = DecodeLimits::default();
        let by_points = lever_request(&scene);
        let ModelSource::Cloud(CloudInput::Points { points, .. }) = &by_points.model else {
            unreachable!("lever_request sends points");
        };
        let mut with_holes = points.clone();
        with_holes.push(Point::new(Real::NAN, 0.0, 0.0));
        let f32_points: Vec<Point> = points.iter().map(|p| p.map(|v| v as f32 as Real)).collect();
        let mut by_blob = by_points.clone();
        by_blob.model = ModelSource::Cloud(CloudInput::F32Blob(
            crate::cloud::io::f32_blob::encode(&with_holes),
        ));
        let mut by_rounded = by_points.clone();
        by_rounded.model = ModelSource::Cloud(CloudInput::points(f32_points));
        let blob = run_register(&library, &by_blob, &limits).unwrap();
        let rounded = run_register(&library, &by_rounded, &limits).unwrap();
        assert_eq!(blob.pose, rounded.pose);
        let (rot, trans) = testing::pose_error(&blob.pose, &truth);
        assert!(rot.to_degrees() < 2.0 && trans < 0.005, "{rot} {trans}");

        let mut only_holes = by_points;
        only_holes.model =
            ModelSource::Cloud(CloudInput::points(vec![Point::new(Real::NAN, 0.0, 0.0)]));
        let e = run_register(&library, &only_holes, &limits).unwrap_err();
        assert!(e.to_string().contains("model_cloud"), "{e}");
    }

    #[test]
    fn an_inline_model_is_found_and_bad_requests_say_why() {
        let mut rng = SplitMix64::new(3);
        let truth = testing::random_pose(&mut rng);
        let scene = testing::view(&testing::lever_cloud(6000, 9), &truth, 0.001, &mut rng);
        let library = ModelLibrary::functional();
        let limits = DecodeLimits::default();
        let r = run_register(&library, &lever_request(&scene), &limits).unwrap();
        let (rot, trans) = testing::pose_error(&r.pose, &truth);
        assert!(rot.to_degrees() < 2.0 && trans < 0.005, "{rot} {trans}");
        assert!(r.fitness > 0.5 && !r.hypotheses.is_empty(), "{}", r.fitness);
        assert!(r.timings.get("registration_icp").is_some());

        let e = library.get("teapot").unwrap_err();
        assert!(matches!(e, Error::NotFound { .. }) && e.to_string().contains("teapot"));
        let big = vec![Point::origin(); MAX_INLINE_MODEL_POINTS + 1];
        let e = RegistrationModel::inline(big, None).unwrap_err();
        assert!(matches!(e, Error::TooManyPoints { .. }), "{e}");
        let mut zero = lever_request(&scene);
        zero.icp_max_iterations = 0;
        assert!(run_register(&library, &zero, &limits).is_err());
    }

    #[test]
    fn inline_normals_are_estimated_pointing_outwards() {
        let ball: Vec<Point> = (0..2000)
            .map(|i| {
                let (a, b) = (i as Real * 2.4, (i as Real / 2000.0) * 2.0 - 1.0);
                let r = (1.0 - b * b).sqrt();
                Point::new(0.05 * r * a.cos(), 0.05 * r * a.sin(), 0.05 * b)
            })
            .collect();
        let m = RegistrationModel::inline(ball, None).unwrap();
        let outward = m
            .cloud
            .points()
            .iter()
            .zip(m.cloud.normals().unwrap())
            .filter(|(p, n)| p.coords.dot(n) > 0.0)
            .count();
        assert!(outward * 100 >= 99 * m.cloud.len(), "{outward}");
    }
}
