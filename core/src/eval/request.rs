//! The domain form of an `/evaluate` call (DESIGN.md §9): the grasps to score,
//! what to score them against (a point cloud, or a scene of known shapes), optional ground truth,
//! and the limits that bound one call's work.

use crate::cloud::io::{CloudInput, DecodeLimits};
use crate::error::{Error, Result};
use crate::eval::closing::pad_ray_grid;
use crate::eval::stepping::max_steps;
use crate::eval::verdict::EvalConfig;
use crate::geometry::Plane;
use crate::grasp::Grasp;
use crate::gripper::GripperGeometry;
use crate::math::Pose;
use crate::scene::{Label, ShapeSpec};

/// Where an object's geometry comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectSource {
    /// Given inline (a primitive or a mesh).
    Shape(ShapeSpec),
    /// An object of the server's [`crate::scene::ObjectLibrary`], by id.
    Library(String),
}

/// One object of an evaluation scene.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalObject {
    pub source: ObjectSource,
    /// Maps the object's own coordinates into the request's frame (the grasps' frame).
    pub pose: Pose,
    /// Instance label (≥ 1, unique); `None`: the object's 1-based position in the list.
    pub label: Option<Label>,
    /// `None`: the library object's id, or the shape kind and label (`box_2`).
    pub name: Option<String>,
}

/// Known shapes on an optional table.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalScene {
    pub objects: Vec<EvalObject>,
    /// The table top n·p + d = 0, n towards the objects; `None`: no table.
    pub table: Option<Plane>,
}

/// What the grasps are scored against.
#[derive(Debug, Clone, PartialEq)]
pub enum EvalTarget {
    /// Known shapes: the closing simulation of [`crate::eval::Evaluator`].
    Scene(EvalScene),
    /// An observed cloud (shapes unknown): [`crate::eval::CloudEvaluator`]. With a `table`, the
    /// points within the RANSAC inlier distance of it are the table (touching them is a
    /// collision) and nothing may go below it; without one every point is an obstacle or an
    /// object, which the closing cannot tell apart.
    Cloud {
        cloud: CloudInput,
        table: Option<Plane>,
    },
}

/// A ground-truth grasp and the object (label) it holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundTruthInput {
    pub grasp: Grasp,
    /// `None` is allowed only when the target has at most one object (then that one).
    pub object: Option<Label>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateRequest {
    /// Scored in rank order by `score` for the metrics; verdicts come back in this order.
    pub grasps: Vec<Grasp>,
    pub target: EvalTarget,
    /// Empty: recall, F1, coverage and pose angle error are not reported.
    pub ground_truth: Vec<GroundTruthInput>,
    pub gripper: GripperGeometry,
    /// The closing step, the success threshold μ (default 0.8), the contact patch.
    pub config: EvalConfig,
}

impl EvaluateRequest {
    /// A request with the defaults (gripper, μ ≤ 0.8, 1 mm steps).
    pub fn new(grasps: Vec<Grasp>, target: EvalTarget) -> Self {
        Self {
            grasps,
            target,
            ground_truth: Vec::new(),
            gripper: GripperGeometry::default(),
            config: EvalConfig::default(),
        }
    }

    /// Every size limit and every field's documented range, before any work.
    pub fn validate(&self, limits: &EvalLimits) -> Result<()> {
        let count = |what, count, limit| {
            if count > limit {
                Err(Error::TooMany { what, count, limit })
            } else {
                Ok(())
            }
        };
        count("grasps", self.grasps.len(), limits.max_grasps)?;
        count(
            "ground_truth grasps",
            self.ground_truth.len(),
            limits.max_ground_truth,
        )?;
        if let EvalTarget::Scene(scene) = &self.target {
            count("scene objects", scene.objects.len(), limits.max_objects)?;
            let (vertices, faces) = scene
                .objects
                .iter()
                .filter_map(|o| match &o.source {
                    ObjectSource::Shape(s) => Some(s.mesh_size()),
                    ObjectSource::Library(_) => None,
                })
                .fold((0, 0), |(v, f), (dv, df)| (v + dv, f + df));
            count(
                "mesh vertices in the request",
                vertices,
                limits.max_mesh_vertices,
            )?;
            count("mesh faces in the request", faces, limits.max_mesh_faces)?;
        }
        for (i, g) in self.grasps.iter().enumerate() {
            check_grasp(&format!("grasps[{i}]"), g)?;
        }
        for (i, g) in self.ground_truth.iter().enumerate() {
            check_grasp(&format!("ground_truth[{i}]"), &g.grasp)?;
        }
        self.gripper.validate()?;
        self.config.validate()?;
        count(
            "closing queries (finger steps and pad rays over all grasps)",
            self.closing_queries(),
            limits.max_closing_queries,
        )?;
        count(
            "ground-truth × grasp comparisons",
            self.ground_truth.len().saturating_mul(self.grasps.len()),
            limits.max_truth_comparisons,
        )
    }

    /// The most collision and ray queries the closing simulation can make for these grasps:
    /// per grasp, two fingers at each of the steps from its opening, then the ray grid of both
    /// pads. Counted from the same step and grid rules the simulation runs, so that a request
    /// is refused on what it would cost (a 1 m gripper or 0.01 mm steps), before it costs it.
    pub fn closing_queries(&self) -> usize {
        let [across, along] = pad_ray_grid(&self.gripper, &self.config);
        let rays = 2 * across * along;
        self.grasps
            .iter()
            .map(|g| {
                let opening = self.config.opening(g.width, self.gripper.max_width);
                2 * max_steps(0.5 * opening, self.config.step) + rays
            })
            .fold(0usize, usize::saturating_add)
    }
}

/// Width and score must be finite (the pose is a rigid transform by construction at the edge;
/// its finiteness is the evaluator's check).
fn check_grasp(field: &str, g: &Grasp) -> Result<()> {
    if !(g.width.is_finite() && g.width >= 0.0) {
        return Err(Error::invalid(
            format!("{field}.width"),
            format!("must be finite and non-negative, got {}", g.width),
        ));
    }
    if !g.score.is_finite() {
        return Err(Error::invalid(
            format!("{field}.score"),
            format!("must be finite, got {}", g.score),
        ));
    }
    Ok(())
}

/// Documented limits of one `/evaluate` call (README "Limits"); each excess is a 413 /
/// RESOURCE_EXHAUSTED naming the count and the limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EvalLimits {
    pub decode: DecodeLimits,
    /// 10 000 grasps is 200 × GraspNet's top-50 per scene: a whole benchmark split in one call.
    pub max_grasps: usize,
    pub max_ground_truth: usize,
    /// 64 objects: 8× the generator's 8 per scene.
    pub max_objects: usize,
    /// Summed over the inline meshes of a request; one mesh at the core's own per-mesh limits
    /// ([`crate::scene::shape::MAX_MESH_VERTICES`], [`crate::scene::shape::MAX_MESH_FACES`])
    /// fits, and so do several YCB meshes of a few tens of thousands of faces each.
    pub max_mesh_vertices: usize,
    pub max_mesh_faces: usize,
    /// [`EvaluateRequest::closing_queries`]: twice what `max_grasps` grasps cost with the
    /// default gripper and closing settings (about 2 300 queries each), so every request within
    /// the count limits at the defaults fits, while a gripper override of a metre or steps of
    /// a hundredth of a millimetre over many grasps do not.
    pub max_closing_queries: usize,
    /// Ground-truth × grasp pairs the coverage and pose-error metrics compare: 10 000 grasps
    /// against 10 000 ground-truth grasps (a pair is a few arithmetic operations, ~0.1 s per
    /// 10⁷ on one core).
    pub max_truth_comparisons: usize,
}

impl Default for EvalLimits {
    fn default() -> Self {
        Self {
            decode: DecodeLimits::default(),
            max_grasps: 10_000,
            max_ground_truth: 100_000,
            max_objects: 64,
            max_mesh_vertices: crate::scene::shape::MAX_MESH_VERTICES,
            max_mesh_faces: crate::scene::shape::MAX_MESH_FACES,
            max_closing_queries: 50_000_000,
            max_truth_comparisons: 100_000_000,
        }
    }
}
