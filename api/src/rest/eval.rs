//! `/evaluate`'s REST shapes and the request's conversion to the domain (the response is made
//! from its gRPC message, [`crate::transcode::eval`]). Object shapes take the scene file's form
//! (`graspd-scene/1`), so the objects of a scene file can be sent as they are.

use grasp_core::eval::{
    self as core, EvalObject as CoreObject, EvalScene as CoreScene, EvalTarget, GroundTruthInput,
    ObjectSource,
};
use grasp_core::math::{Point, Vector};
use grasp_core::scene::ShapeSpec;
use grasp_core::{Error, Result};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::cloud::Cloud;
use super::ordered::OrderedMap;
use super::plan::{Gripper, Plane};
use crate::fields;

/// `/evaluate` request: grasps and exactly one of `scene` (known shapes) or `cloud`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvaluateRequest {
    /// Ranked by `score` for the metrics; verdicts come back in this order. May be empty.
    pub grasps: Vec<GraspInput>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<EvalScene>,
    /// An observed cloud, when the shapes are unknown (every encoding of `/plan`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cloud: Option<Cloud>,
    /// With `cloud` only: its table plane (points within 8 mm of it are the table). With a
    /// scene, the table is `scene.table`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Plane>,
    /// Ground-truth grasps: enable recall, F1, coverage and the pose angle error.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ground_truth: Vec<GroundTruthGrasp>,
    /// Overrides of the default gripper, as in `/plan`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<Gripper>,
    /// Success needs force closure at this friction coefficient; default 0.8 (DESIGN.md §7).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_threshold: Option<f64>,
}

/// A grasp to score: TCP pose (16 row-major numbers, +z approach, +x closing), width, score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct GraspInput {
    #[schema(min_items = 16, max_items = 16)]
    pub pose: Vec<f64>,
    pub width: f64,
    pub score: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct GroundTruthGrasp {
    #[schema(min_items = 16, max_items = 16)]
    pub pose: Vec<f64>,
    pub width: f64,
    pub score: f64,
    /// Label of the object it holds; may be omitted when the scene has one object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object: Option<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvalScene {
    pub objects: Vec<EvalObject>,
    /// The table top n·p + d = 0, n towards the objects (normalized if not unit); omitted: no
    /// table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Plane>,
}

/// One object: exactly one of `mesh`, `object_id`, `shape`; and its pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvalObject {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<Mesh>,
    /// An object of the server's library (`models/objects/<id>.json`); unknown ids are a 404.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object_id: Option<String>,
    /// A shape as scene files write it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<Shape>,
    /// Maps the object's coordinates into the request's frame, 16 row-major numbers.
    #[schema(min_items = 16, max_items = 16)]
    pub pose: Vec<f64>,
    /// Unique, ≥ 1; default the object's 1-based position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<u32>,
    /// Default the object id, or the shape kind and label (`box_2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

/// A closed triangle mesh with outward (counter-clockwise from outside) faces, meters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    pub faces: Vec<[u32; 3]>,
}

/// Dimensions in meters; cylinder and capsule axes run along the object's local y axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    Box {
        half_extents: [f64; 3],
    },
    Cylinder {
        radius: f64,
        half_height: f64,
    },
    Sphere {
        radius: f64,
    },
    Capsule {
        radius: f64,
        half_height: f64,
    },
    Mesh {
        vertices: Vec<[f64; 3]>,
        faces: Vec<[u32; 3]>,
    },
}

/// `/evaluate` response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvaluateResponse {
    /// One per request grasp, in request order.
    pub verdicts: Vec<Verdict>,
    pub metrics: EvalMetrics,
    /// The scene's objects and their labels (empty for a cloud).
    pub objects: Vec<EvaluatedObject>,
    /// The table plane used, if any.
    pub table: Option<Plane>,
    /// For a cloud evaluation.
    pub cloud: Option<EvalCloudStats>,
    /// Milliseconds per stage, in execution order.
    #[schema(value_type = std::collections::HashMap<String, f64>)]
    pub timings_ms: OrderedMap<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Verdict {
    pub success: bool,
    /// `ok`, `collision`, `no_contact`, `different_objects` or `no_force_closure`.
    #[schema(schema_with = super::names::verdict_reason)]
    pub reason: String,
    /// Smallest μ of {0.2, 0.4, …, 1.2} at which force closure holds.
    pub quality_mu: Option<f64>,
    /// The exact friction coefficient force closure needs.
    pub min_mu: Option<f64>,
    /// Left pad (x = −w/2 side), right pad; empty when the pads touched nothing.
    pub contacts: Vec<Contact>,
    /// Label of the object held.
    pub object: Option<u32>,
    /// Pad separation when both pads stopped (m).
    pub closed_width: Option<f64>,
    /// What a collision hit: 0 the table, k ≥ 1 object k.
    pub collided_with: Option<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    pub point: [f64; 3],
    /// Outward unit surface normal at the point (it faces the pad).
    pub normal: [f64; 3],
    pub object: Option<u32>,
    /// A planned grasp's contact on a surface facing away from the camera: only the object's
    /// silhouette was seen there, and the normal is the pad's axis, not a measured one.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub normal_assumed: bool,
}

/// The metrics of DESIGN.md §7 over the grasps ranked by score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvalMetrics {
    pub grasps: u64,
    pub successes: u64,
    pub success_rate: f64,
    /// precision@k for k = 1, 5, 10, 25, 50 (a missing grasp counts as a failure).
    #[schema(value_type = std::collections::HashMap<String, f64>)]
    pub precision_at: OrderedMap<f64>,
    /// GraspNet AP: mean over μ and k = 1..50 of precision@k.
    pub ap: f64,
    /// AP at each μ.
    #[schema(value_type = std::collections::HashMap<String, f64>)]
    pub ap_per_mu: OrderedMap<f64>,
    /// Objects with at least one ground-truth grasp.
    pub graspable_objects: u64,
    /// With ground truth on a scene: fraction of graspable objects with a success.
    pub recall: Option<f64>,
    /// Harmonic mean of precision@10 and recall.
    pub f1: Option<f64>,
    /// With ground truth: fraction of ground-truth grasps with a success within 2 cm and 30°.
    pub coverage: Option<f64>,
    /// With ground truth: rotation to the nearest ground-truth grasp of each success.
    pub pose_angle_error: Option<AngleError>,
    /// Object label → mutually distinct successful grasps on it (scenes only).
    #[schema(value_type = std::collections::HashMap<String, u64>)]
    pub effective_grasps: OrderedMap<u64>,
    /// Distinct successes per graspable object (with ground truth on a scene).
    pub effective_grasps_mean: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AngleError {
    pub mean_deg: f64,
    pub median_deg: f64,
    pub count: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvaluatedObject {
    pub label: u32,
    pub name: String,
    /// `box`, `cylinder`, `sphere`, `capsule` or `mesh`.
    #[schema(schema_with = super::names::shape_kind)]
    pub kind: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvalCloudStats {
    pub input_points: u64,
    pub dropped_non_finite: u64,
    /// Points within 8 mm of the table plane (or below it).
    pub table_points: u64,
    /// False when the cloud carried its own normals.
    pub normals_estimated: bool,
}

impl TryFrom<EvaluateRequest> for core::EvaluateRequest {
    type Error = Error;

    fn try_from(value: EvaluateRequest) -> Result<Self> {
        let EvaluateRequest {
            grasps,
            scene,
            cloud,
            table,
            ground_truth,
            gripper,
            friction_threshold,
        } = value;
        let grasps = grasps
            .into_iter()
            .enumerate()
            .map(|(i, GraspInput { pose, width, score })| {
                fields::grasp(&format!("grasps[{i}]"), &pose, width, score)
            })
            .collect::<Result<_>>()?;
        let table = table
            .map(|Plane { normal, d }| fields::plane("table", &normal, d))
            .transpose()?;
        let target = match (scene, cloud) {
            (Some(scene), None) => {
                if table.is_some() {
                    return Err(Error::invalid(
                        "table",
                        "goes with `cloud`; a scene's table is `scene.table`",
                    ));
                }
                EvalTarget::Scene(eval_scene(scene)?)
            }
            (None, Some(cloud)) => EvalTarget::Cloud {
                cloud: cloud.try_into()?,
                table,
            },
            (scene, _) => {
                return Err(Error::invalid(
                    "request",
                    format!(
                        "needs exactly one of scene, cloud; got {}",
                        if scene.is_some() { "both" } else { "neither" }
                    ),
                ));
            }
        };
        let mut request = core::EvaluateRequest::new(grasps, target);
        request.ground_truth = ground_truth
            .into_iter()
            .enumerate()
            .map(|(i, g)| {
                let GroundTruthGrasp {
                    pose,
                    width,
                    score,
                    object,
                } = g;
                Ok(GroundTruthInput {
                    grasp: fields::grasp(&format!("ground_truth[{i}]"), &pose, width, score)?,
                    object,
                })
            })
            .collect::<Result<_>>()?;
        fields::override_gripper(&mut request.gripper, gripper.map(Into::into));
        if let Some(mu) = friction_threshold {
            request.config.friction_threshold = mu;
        }
        Ok(request)
    }
}

fn eval_scene(scene: EvalScene) -> Result<CoreScene> {
    let EvalScene { objects, table } = scene;
    Ok(CoreScene {
        objects: objects
            .into_iter()
            .enumerate()
            .map(|(i, o)| eval_object(i, o))
            .collect::<Result<_>>()?,
        table: table
            .map(|Plane { normal, d }| fields::plane("scene.table", &normal, d))
            .transpose()?,
    })
}

fn points(vertices: Vec<[f64; 3]>) -> Vec<Point> {
    vertices.into_iter().map(Point::from).collect()
}

fn eval_object(index: usize, value: EvalObject) -> Result<CoreObject> {
    let EvalObject {
        mesh,
        object_id,
        shape,
        pose,
        label,
        name,
    } = value;
    let field = format!("scene.objects[{index}]");
    let source = match (mesh, object_id, shape) {
        (Some(Mesh { vertices, faces }), None, None) => ObjectSource::Shape(ShapeSpec::Mesh {
            vertices: points(vertices),
            faces,
        }),
        (None, Some(id), None) => ObjectSource::Library(id),
        (None, None, Some(shape)) => ObjectSource::Shape(match shape {
            Shape::Box { half_extents } => ShapeSpec::Box {
                half_extents: Vector::from(half_extents),
            },
            Shape::Cylinder {
                radius,
                half_height,
            } => ShapeSpec::Cylinder {
                radius,
                half_height,
            },
            Shape::Sphere { radius } => ShapeSpec::Sphere { radius },
            Shape::Capsule {
                radius,
                half_height,
            } => ShapeSpec::Capsule {
                radius,
                half_height,
            },
            Shape::Mesh { vertices, faces } => ShapeSpec::Mesh {
                vertices: points(vertices),
                faces,
            },
        }),
        (mesh, id, shape) => {
            let given = [
                ("mesh", mesh.is_some()),
                ("object_id", id.is_some()),
                ("shape", shape.is_some()),
            ]
            .into_iter()
            .filter_map(|(n, set)| set.then_some(n))
            .collect::<Vec<_>>();
            return Err(Error::invalid(
                field,
                format!(
                    "needs exactly one of mesh, object_id, shape; got {}",
                    if given.is_empty() {
                        "none".to_owned()
                    } else {
                        given.join(" and ")
                    }
                ),
            ));
        }
    };
    Ok(CoreObject {
        source,
        pose: fields::pose(&format!("{field}.pose"), &pose)?,
        label,
        name,
    })
}

#[cfg(test)]
#[path = "eval_tests.rs"]
mod tests;
