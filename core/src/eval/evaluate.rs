//! [`evaluate`]: one `/evaluate` call. It builds the scene (inline shapes, library objects, the
//! table slab) or prepares the cloud (decode, sanitize, normals, table labels), runs the one
//! closing simulation of [`Evaluator`] or [`CloudEvaluator`] on every grasp, and computes the
//! metrics of [`metrics::compute`]. Both transports call this and nothing else.

use crate::cloud::PointCloud;
use crate::cloud::plane::RansacConfig;
use crate::cloud::prepare::with_normals;
use crate::error::{Error, Result};
use crate::eval::closing::Evaluator;
use crate::eval::closing_cloud::CloudEvaluator;
use crate::eval::ground_truth::GroundTruthGrasp;
use crate::eval::metrics::{self, Metrics, MetricsConfig};
use crate::eval::request::{
    EvalLimits, EvalScene, EvalTarget, EvaluateRequest, GroundTruthInput, ObjectSource,
};
use crate::eval::verdict::Verdict;
use crate::geometry::Plane;
use crate::math::{Point, Pose, Real, Rotation, Vector};
use crate::pipeline::PreprocessConfig;
use crate::report::Timings;
use crate::scene::{Label, ObjectLibrary, SceneObject, TABLE_LABEL, Table};

/// Half size (m) of the slab that stands for an infinite table plane, around the objects'
/// centroid: farther than any gripper near the objects reaches.
const TABLE_HALF_SIZE: Real = 5.0;
/// Half thickness (m) of that slab: a gripper must be wholly 1 m below the top to miss it.
const TABLE_HALF_THICKNESS: Real = 0.5;

/// An object as the evaluator saw it: `verdicts[i].object` and contact labels refer to these.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluatedObject {
    pub label: Label,
    pub name: String,
    /// [`crate::scene::ObjectShape::kind`].
    pub kind: &'static str,
}

/// What happened to the cloud of a cloud evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CloudSummary {
    pub input_points: usize,
    pub dropped_non_finite: usize,
    /// Points labeled as the table (within the RANSAC inlier distance of the given plane).
    pub table_points: usize,
    /// False when the cloud carried its own normals (PLY/PCD `nx ny nz`).
    pub normals_estimated: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateResponse {
    /// One per request grasp, in request order.
    pub verdicts: Vec<Verdict>,
    pub metrics: Metrics,
    /// The scene's objects with their labels (empty for a cloud).
    pub objects: Vec<EvaluatedObject>,
    /// The table plane used, if any.
    pub table: Option<Plane>,
    /// Present for a cloud evaluation.
    pub cloud: Option<CloudSummary>,
    pub timings: Timings,
}

/// Evaluates `request` (taken by value: inline meshes move into the built shapes) within
/// `limits`, resolving `object_id`s in `library`.
pub fn evaluate(
    request: EvaluateRequest,
    limits: &EvalLimits,
    library: &ObjectLibrary,
) -> Result<EvaluateResponse> {
    request.validate(limits)?;
    let EvaluateRequest {
        grasps,
        target,
        ground_truth,
        gripper,
        config,
    } = request;
    let mut timings = Timings::default();
    let metrics_config = MetricsConfig::default();
    match target {
        EvalTarget::Scene(scene) => {
            let table_plane = scene.table;
            let (objects, table) = timings.measure("build", || build_scene(scene, library))?;
            let truth = ground_truth_grasps(&ground_truth, &objects, config.friction_threshold)?;
            let evaluator = Evaluator::from_parts(table, &objects, gripper, config)?;
            let verdicts = timings.measure("closing", || evaluator.evaluate_all(&grasps))?;
            let metrics = timings.measure("metrics", || {
                metrics::compute(&grasps, &verdicts, &truth, &metrics_config)
            })?;
            Ok(EvaluateResponse {
                verdicts,
                metrics,
                objects: objects
                    .iter()
                    .map(|o| EvaluatedObject {
                        label: o.label,
                        name: o.name.clone(),
                        kind: o.shape.kind(),
                    })
                    .collect(),
                table: table_plane,
                cloud: None,
                timings,
            })
        }
        EvalTarget::Cloud { cloud, table } => {
            let raw = timings.measure("decode", || cloud.decode(&limits.decode))?;
            drop(cloud);
            let sanitized = timings.measure("sanitize", || PointCloud::sanitize(raw))?;
            let mut points = sanitized.cloud;
            let normals_estimated = points.normals().is_none();
            if normals_estimated {
                points = timings.measure("normals", || -> Result<PointCloud> {
                    // The camera is at the origin of the cloud's frame (DESIGN.md §1).
                    let k = PreprocessConfig::default().normal_neighbors;
                    Ok(with_normals(points, k, &Point::origin())?.cloud)
                })?;
            }
            // The same table margin as /plan's split (the RANSAC inlier distance).
            let margin = RansacConfig::default().distance_threshold;
            let labels: Option<Vec<Option<Label>>> = table.map(|plane| {
                points
                    .points()
                    .iter()
                    .map(|p| (plane.signed_distance(p) <= margin).then_some(TABLE_LABEL))
                    .collect()
            });
            let table_points = labels
                .as_ref()
                .map_or(0, |l| l.iter().filter(|l| l.is_some()).count());
            // Labels of an observed cloud are unknown, so the ground truth's objects cannot be
            // matched: any label stands for "the object between the pads".
            let truth: Vec<GroundTruthGrasp> = ground_truth
                .iter()
                .map(|g| GroundTruthGrasp {
                    grasp: g.grasp,
                    object_label: g.object.unwrap_or(1),
                    quality_mu: config.friction_threshold,
                })
                .collect();
            let evaluator =
                CloudEvaluator::new(&points, labels.as_deref(), table, gripper, config)?;
            let verdicts = timings.measure("closing", || evaluator.evaluate_all(&grasps))?;
            let mut metrics = timings.measure("metrics", || {
                metrics::compute(&grasps, &verdicts, &truth, &metrics_config)
            })?;
            unlabeled_metrics(&mut metrics);
            Ok(EvaluateResponse {
                verdicts,
                metrics,
                objects: Vec::new(),
                table,
                cloud: Some(CloudSummary {
                    input_points: sanitized.input_points,
                    dropped_non_finite: sanitized.dropped_non_finite,
                    table_points,
                    normals_estimated,
                }),
                timings,
            })
        }
    }
}

/// Recall and the effective grasp count count successes per object, which an unlabeled cloud
/// cannot attribute: they are not reported rather than reported as 0.
fn unlabeled_metrics(metrics: &mut Metrics) {
    metrics.recall = None;
    metrics.f1 = None;
    metrics.effective_grasps_mean = None;
    metrics.effective_grasps.clear();
}

/// The scene's objects (labels defaulting to their 1-based position) and the table slab.
fn build_scene(
    scene: EvalScene,
    library: &ObjectLibrary,
) -> Result<(Vec<SceneObject>, Option<Table>)> {
    let EvalScene { objects, table } = scene;
    let mut built = Vec::with_capacity(objects.len());
    for (i, object) in objects.into_iter().enumerate() {
        let field = format!("scene.objects[{i}]");
        let label = object.label.unwrap_or(i as Label + 1);
        let (shape, default_name) = match object.source {
            ObjectSource::Shape(spec) => {
                let shape = spec.build().map_err(|e| match e {
                    Error::InvalidArgument {
                        field: what,
                        reason,
                    } => Error::invalid(format!("{field} ({what})"), reason),
                    other => other,
                })?;
                let name = format!("{}_{label}", shape.kind());
                (shape, name)
            }
            ObjectSource::Library(id) => {
                let known = library.get(&id)?;
                (known.shape.clone(), id)
            }
        };
        built.push(SceneObject {
            label,
            name: object.name.unwrap_or(default_name),
            shape,
            pose: object.pose,
        });
    }
    let table = table.map(|plane| table_slab(&plane, &built));
    Ok((built, table))
}

/// A slab whose top face is `plane`, centered under the objects' mean position.
fn table_slab(plane: &Plane, objects: &[SceneObject]) -> Table {
    let n = plane.normal.into_inner();
    let center = if objects.is_empty() {
        Point::origin()
    } else {
        let sum = objects
            .iter()
            .fold(Vector::zeros(), |s, o| s + o.pose.translation.vector);
        Point::from(sum / objects.len() as Real)
    };
    let on_plane = center - n * plane.signed_distance(&center);
    // The slab's +z is the plane normal; rotation_between fails only for n = −z.
    let rotation = Rotation::rotation_between(&Vector::z(), &n)
        .unwrap_or_else(|| Rotation::from_axis_angle(&Vector::x_axis(), std::f64::consts::PI));
    Table {
        pose: Pose::from_parts(on_plane.coords.into(), rotation),
        half_extents: Vector::new(TABLE_HALF_SIZE, TABLE_HALF_SIZE, TABLE_HALF_THICKNESS),
    }
}

/// The request's ground truth against the scene's labels.
fn ground_truth_grasps(
    inputs: &[GroundTruthInput],
    objects: &[SceneObject],
    threshold: Real,
) -> Result<Vec<GroundTruthGrasp>> {
    inputs
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let label = match (g.object, objects) {
                (Some(l), _) if objects.iter().any(|o| o.label == l) => l,
                (Some(l), _) => {
                    return Err(Error::invalid(
                        format!("ground_truth[{i}].object"),
                        format!(
                            "label {l} is not a scene object; the labels are {:?}",
                            objects.iter().map(|o| o.label).collect::<Vec<_>>()
                        ),
                    ));
                }
                (None, [only]) => only.label,
                (None, _) => {
                    return Err(Error::invalid(
                        format!("ground_truth[{i}].object"),
                        format!("is required when the scene has {} objects", objects.len()),
                    ));
                }
            };
            Ok(GroundTruthGrasp {
                grasp: g.grasp,
                object_label: label,
                // Unknown for a given grasp; the metrics do not read it.
                quality_mu: threshold,
            })
        })
        .collect()
}

#[cfg(test)]
#[path = "evaluate_tests.rs"]
mod tests;
