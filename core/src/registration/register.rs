//! The whole registration (paper §2.2, Fig. 5, pseudocode Stages 1 and 2): PPF hypotheses, each
//! of the best few refined by ICP, the best refined pose kept by fitness, then RMSE.

use super::icp::{IcpConfig, IcpMethod, IcpResult, IcpTarget, icp};
use super::matching::{PoseHypothesis, PpfMatchConfig, match_scene};
use super::ppf::PpfModel;
use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use crate::math::{Point, Pose, Real, Vector};
use crate::report::Timings;
use crate::rng::SplitMix64;

/// The fine ICP pass uses at most this many model points (every k-th beyond it): a denser
/// model does not make the pose better than the scene's own sampling allows.
pub const MAX_ICP_MODEL_POINTS: usize = 5_000;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegistrationConfig {
    pub ppf: PpfMatchConfig,
    /// How many PPF hypotheses (best score first) are refined by ICP.
    pub refine_top: usize,
    pub icp_method: IcpMethod,
    /// K of pseudocode line 17, per ICP pass.
    pub icp_max_iterations: usize,
    /// ε of pseudocode line 23 (m², on the mean squared error; see [`IcpConfig::convergence`]).
    pub icp_convergence: Real,
    /// Maximum correspondence distance of the first ICP pass (on the sampled model), relative
    /// to the sampling distance: 2 steps cover the error of a PPF pose (half an angle bin, i.e.
    /// 6°, at the model's radius is about one step).
    pub coarse_gate: Real,
    /// ... of the second pass (on the sampled model), which ranks the refined hypotheses: 0.6
    /// steps, the same tolerance as the ε of eq. 2.9.
    pub fine_gate: Real,
    /// ... of the last pass (on the dense model, m), which also defines the reported fitness
    /// and RMSE. Absolute, not relative to the model: the sampling step of a 0.57 m door
    /// leaf is 28 mm, and a gate of 0.6 steps (17 mm) lets the leaf's plane slide under an
    /// occluded view. The default is about 3σ of the sensor noise at the reference depth (low
    /// light: σ = 3 mm, DESIGN.md §8). The gate used is the smaller of this and `fine_gate` steps.
    pub dense_gate: Real,
    /// Normal compatibility of ICP pairs (see [`IcpConfig::normal_gate`]). Off by default: on
    /// the lever views it lowered the 2° / 5 mm rate of `register` from 39/40 to 37/40 (the
    /// misses were 2.2–3.6°) and did not help ICP alone on the box (5/10 either way).
    pub icp_normal_gate: Option<Real>,
    /// Optional T_init (pseudocode lines 13–14): the PPF estimate is made in T_init's frame and
    /// composed as T_coarse = T_init ∘ T_PPF; T_init itself (T_PPF = identity) is refined too, so
    /// that a good prior wins where the votes fail.
    pub init_pose: Option<Pose>,
    /// The camera position in the scene frame, for visibility-aware ICP (see
    /// [`IcpConfig::viewpoint`]); the origin for clouds in the camera frame (DESIGN.md §1), `None`
    /// to pair every model point as plain ICP does.
    pub viewpoint: Option<Point>,
}

impl Default for RegistrationConfig {
    fn default() -> Self {
        Self {
            ppf: PpfMatchConfig::default(),
            refine_top: 3,
            icp_method: IcpMethod::PointToPoint,
            icp_max_iterations: 50,
            icp_convergence: IcpConfig::default().convergence,
            coarse_gate: 2.0,
            fine_gate: 0.6,
            dense_gate: 0.008,
            icp_normal_gate: None,
            init_pose: None,
            viewpoint: Some(Point::origin()),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Registration {
    /// Maps model coordinates into the scene.
    pub pose: Pose,
    /// Fraction of model points within the fine gate of a scene point. A partial view caps it
    /// (about 0.5 for a camera seeing half the object); a scene without the object gives a low
    /// value, not an error.
    pub fitness: Real,
    pub rmse: Real,
    /// ICP steps of both passes of the kept hypothesis.
    pub iterations: usize,
    pub converged: bool,
    /// The PPF hypotheses (in the scene frame), best score first.
    pub hypotheses: Vec<PoseHypothesis>,
    pub timings: Timings,
}

/// Registers `model` (built from `model_cloud`) in `scene`; both clouds need normals.
pub fn register(
    model: &PpfModel,
    model_cloud: &PointCloud,
    scene: &PointCloud,
    config: &RegistrationConfig,
    rng: &mut SplitMix64,
) -> Result<Registration> {
    if config.refine_top == 0
        || !(config.coarse_gate.is_finite() && config.coarse_gate > 0.0)
        || !(config.fine_gate.is_finite() && config.fine_gate > 0.0)
        || !(config.dense_gate.is_finite() && config.dense_gate > 0.0)
    {
        return Err(Error::invalid(
            "registration",
            format!(
                "refine_top ({}), coarse_gate ({}), fine_gate ({}) and dense_gate ({}) must be \
                 positive",
                config.refine_top, config.coarse_gate, config.fine_gate, config.dense_gate
            ),
        ));
    }
    if model_cloud.len() < 3 {
        return Err(Error::invalid(
            "model_cloud",
            format!("the model has {} points, fewer than 3", model_cloud.len()),
        ));
    }
    let mut timings = Timings::default();
    let hypotheses = timings.measure("registration_ppf", || match config.init_pose {
        None => match_scene(model, scene, &config.ppf, rng),
        Some(init) => {
            let local = transform_cloud(scene, &init.inverse())?;
            let mut h = match_scene(model, &local, &config.ppf, rng)?;
            for hypothesis in &mut h {
                hypothesis.pose = init * hypothesis.pose;
            }
            Ok(h)
        }
    })?;
    let mut starts: Vec<Pose> = hypotheses
        .iter()
        .take(config.refine_top)
        .map(|h| h.pose)
        .collect();
    starts.extend(config.init_pose);
    let stride = model_cloud.len().div_ceil(MAX_ICP_MODEL_POINTS);
    let fine_normals: Option<Vec<Vector>> = model_cloud
        .normals()
        .map(|n| n.iter().step_by(stride).copied().collect());
    let fine_source: Vec<Point> = model_cloud
        .points()
        .iter()
        .step_by(stride)
        .copied()
        .collect();
    let best = timings.measure("registration_icp", || {
        let target = IcpTarget::new(scene);
        let pass = |distance: Real| IcpConfig {
            max_iterations: config.icp_max_iterations,
            convergence: config.icp_convergence,
            max_correspondence_distance: distance,
            method: config.icp_method,
            normal_gate: config.icp_normal_gate,
            viewpoint: config.viewpoint,
        };
        // Every start is refined on the sampled model (a few hundred points), first with the
        // wide gate that pulls it in, then with the narrow one that scores it; only the winner
        // gets the pass over the dense model, which costs ten times as much per step.
        let sampled = (model.sampled_points(), Some(model.sampled_normals()));
        let step = model.sampling_distance();
        let narrow_gate = step * config.fine_gate;
        let mut best: Option<(IcpResult, usize)> = None;
        for start in &starts {
            let coarse = icp(
                sampled.0,
                sampled.1,
                &target,
                start,
                &pass(step * config.coarse_gate),
            )?;
            let narrow = icp(
                sampled.0,
                sampled.1,
                &target,
                &coarse.pose,
                &pass(narrow_gate),
            )?;
            let steps = coarse.iterations + narrow.iterations;
            if best.as_ref().is_none_or(|(b, _)| better(&narrow, b)) {
                best = Some((narrow, steps));
            }
        }
        let Some((winner, steps)) = best else {
            return Ok::<_, Error>(None);
        };
        let fine = icp(
            &fine_source,
            fine_normals.as_deref(),
            &target,
            &winner.pose,
            &pass(narrow_gate.min(config.dense_gate)),
        )?;
        Ok(Some((fine, steps + fine.iterations)))
    })?;
    Ok(match best {
        Some((r, iterations)) => Registration {
            pose: r.pose,
            fitness: r.fitness,
            rmse: r.rmse,
            iterations,
            converged: r.converged,
            hypotheses,
            timings,
        },
        // No scene pair matched any model pair and no prior was given: nothing to refine.
        None => Registration {
            pose: Pose::identity(),
            fitness: 0.0,
            rmse: 0.0,
            iterations: 0,
            converged: false,
            hypotheses,
            timings,
        },
    })
}

/// Fitness first; within 0.01 of each other (a handful of points on a partial view), the lower
/// RMSE.
fn better(a: &IcpResult, b: &IcpResult) -> bool {
    if (a.fitness - b.fitness).abs() > 0.01 {
        a.fitness > b.fitness
    } else {
        a.rmse < b.rmse
    }
}

fn transform_cloud(cloud: &PointCloud, pose: &Pose) -> Result<PointCloud> {
    let points: Vec<Point> = cloud.points().iter().map(|p| pose * p).collect();
    let moved = PointCloud::new(points)?;
    match cloud.normals() {
        Some(n) => moved.with_normals(n.iter().map(|v| pose * v).collect::<Vec<Vector>>()),
        None => Ok(moved),
    }
}
