//! Conversions of the `Evaluate` messages: wire request → domain request (validated at the
//! edge, exhaustively destructured), domain request → wire (for clients, and the round-trip
//! test), domain response → wire.

use grasp_core::cloud::io::CloudInput;

use super::cloud::pb_cloud;
use grasp_core::eval::{
    self as core, Contact, EvalObject, EvalScene, EvalTarget, GroundTruthInput, ObjectSource,
    Verdict,
};
use grasp_core::grasp::Grasp;
use grasp_core::math::{Point, Real};
use grasp_core::scene::ShapeSpec;
use grasp_core::{Error, Result};

use super::enums::{WireEnum, shape_kind};
use super::geometry::{point_out, pose_in, pose_out, vector_in, vector_out};
use super::{gripper_out, plane_in, plane_out};
use crate::fields::{key, obstacle_label, override_gripper};
use crate::pb;

/// A grasp of the request (`field` names it); ranges are the core's checks.
fn grasp_in(field: &str, pose: Option<pb::Pose>, width: Real, score: Real) -> Result<Grasp> {
    Ok(Grasp {
        pose: pose_in(&format!("{field}.pose"), pose)?,
        width,
        score,
    })
}

impl TryFrom<pb::EvaluateRequest> for core::EvaluateRequest {
    type Error = Error;

    fn try_from(value: pb::EvaluateRequest) -> Result<Self> {
        let pb::EvaluateRequest {
            grasps,
            target,
            ground_truth,
            gripper,
            friction_threshold,
        } = value;
        let grasps = grasps
            .into_iter()
            .enumerate()
            .map(
                |(
                    i,
                    pb::GraspInput {
                        pose,
                        width_m,
                        score,
                    },
                )| grasp_in(&format!("grasps[{i}]"), pose, width_m, score),
            )
            .collect::<Result<_>>()?;
        use pb::evaluate_request::Target;
        let target = match target {
            None => {
                return Err(Error::invalid("target", "set exactly one of scene, cloud"));
            }
            Some(Target::Scene(pb::EvalScene { objects, table })) => EvalTarget::Scene(EvalScene {
                objects: objects
                    .into_iter()
                    .enumerate()
                    .map(|(i, o)| eval_object(i, o))
                    .collect::<Result<_>>()?,
                table: table.map(|t| plane_in("scene.table", t)).transpose()?,
            }),
            Some(Target::Cloud(pb::EvalCloud { cloud, table })) => EvalTarget::Cloud {
                cloud: CloudInput::try_from(
                    cloud.ok_or_else(|| Error::invalid("cloud.cloud", "is required"))?,
                )?,
                table: table.map(|t| plane_in("cloud.table", t)).transpose()?,
            },
        };
        let mut request = core::EvaluateRequest::new(grasps, target);
        request.ground_truth = ground_truth
            .into_iter()
            .enumerate()
            .map(
                |(
                    i,
                    pb::GroundTruthGrasp {
                        pose,
                        width_m,
                        score,
                        object,
                    },
                )| {
                    Ok(GroundTruthInput {
                        grasp: grasp_in(&format!("ground_truth[{i}]"), pose, width_m, score)?,
                        object,
                    })
                },
            )
            .collect::<Result<_>>()?;
        override_gripper(&mut request.gripper, gripper.map(Into::into));
        if let Some(mu) = friction_threshold {
            request.config.friction_threshold = mu;
        }
        Ok(request)
    }
}

fn eval_object(index: usize, value: pb::EvalObject) -> Result<EvalObject> {
    let pb::EvalObject {
        shape,
        pose,
        label,
        name,
    } = value;
    let field = format!("scene.objects[{index}]");
    use pb::eval_object::Shape;
    let source = match shape {
        None => {
            return Err(Error::invalid(
                field,
                "set exactly one of mesh, object_id, box, cylinder, sphere, capsule",
            ));
        }
        Some(Shape::ObjectId(id)) => ObjectSource::Library(id),
        Some(Shape::Mesh(pb::Mesh { vertices_m, faces })) => {
            ObjectSource::Shape(mesh(&format!("{field}.mesh"), &vertices_m, &faces)?)
        }
        Some(Shape::Box(pb::BoxShape { half_extents_m })) => ObjectSource::Shape(ShapeSpec::Box {
            half_extents: vector_in(&format!("{field}.box.half_extents_m"), half_extents_m)?,
        }),
        Some(Shape::Cylinder(pb::CylinderShape {
            radius_m,
            half_height_m,
        })) => ObjectSource::Shape(ShapeSpec::Cylinder {
            radius: radius_m,
            half_height: half_height_m,
        }),
        Some(Shape::Sphere(pb::SphereShape { radius_m })) => {
            ObjectSource::Shape(ShapeSpec::Sphere { radius: radius_m })
        }
        Some(Shape::Capsule(pb::CapsuleShape {
            radius_m,
            half_height_m,
        })) => ObjectSource::Shape(ShapeSpec::Capsule {
            radius: radius_m,
            half_height: half_height_m,
        }),
    };
    Ok(EvalObject {
        source,
        pose: pose_in(&format!("{field}.pose"), pose)?,
        label,
        name: (!name.is_empty()).then_some(name),
    })
}

/// A mesh from packed vertex coordinates and face indices (range checks are the core's).
pub fn mesh(field: &str, vertices: &[Real], faces: &[u32]) -> Result<ShapeSpec> {
    if !vertices.len().is_multiple_of(3) || !faces.len().is_multiple_of(3) {
        return Err(Error::invalid(
            field,
            format!(
                "needs x, y, z vertex triples and i, j, k face triples, got {} and {} numbers",
                vertices.len(),
                faces.len()
            ),
        ));
    }
    Ok(ShapeSpec::Mesh {
        vertices: vertices
            .chunks_exact(3)
            .map(|c| Point::new(c[0], c[1], c[2]))
            .collect(),
        faces: faces.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    })
}

/// The wire form of a domain request (what a client sends). Explicit points travel as f32, the
/// gRPC contract's sensor precision.
impl From<&core::EvaluateRequest> for pb::EvaluateRequest {
    fn from(value: &core::EvaluateRequest) -> Self {
        let core::EvaluateRequest {
            grasps,
            target,
            ground_truth,
            gripper,
            config,
        } = value;
        use pb::evaluate_request::Target;
        let target = match target {
            EvalTarget::Scene(EvalScene { objects, table }) => Target::Scene(pb::EvalScene {
                objects: objects.iter().map(pb_object).collect(),
                table: table.as_ref().map(plane_out),
            }),
            EvalTarget::Cloud { cloud, table } => Target::Cloud(pb::EvalCloud {
                cloud: Some(pb_cloud(cloud)),
                table: table.as_ref().map(plane_out),
            }),
        };
        pb::EvaluateRequest {
            grasps: grasps
                .iter()
                .map(|g| pb::GraspInput {
                    pose: Some(pose_out(&g.pose)),
                    width_m: g.width,
                    score: g.score,
                })
                .collect(),
            target: Some(target),
            ground_truth: ground_truth
                .iter()
                .map(|g| pb::GroundTruthGrasp {
                    pose: Some(pose_out(&g.grasp.pose)),
                    width_m: g.grasp.width,
                    score: g.grasp.score,
                    object: g.object,
                })
                .collect(),
            gripper: Some(gripper_out(gripper)),
            friction_threshold: Some(config.friction_threshold),
        }
    }
}

fn pb_object(o: &EvalObject) -> pb::EvalObject {
    let EvalObject {
        source,
        pose,
        label,
        name,
    } = o;
    use pb::eval_object::Shape;
    let shape = match source {
        ObjectSource::Library(id) => Shape::ObjectId(id.clone()),
        ObjectSource::Shape(ShapeSpec::Box { half_extents }) => Shape::Box(pb::BoxShape {
            half_extents_m: Some(vector_out(half_extents)),
        }),
        ObjectSource::Shape(ShapeSpec::Cylinder {
            radius,
            half_height,
        }) => Shape::Cylinder(pb::CylinderShape {
            radius_m: *radius,
            half_height_m: *half_height,
        }),
        ObjectSource::Shape(ShapeSpec::Sphere { radius }) => {
            Shape::Sphere(pb::SphereShape { radius_m: *radius })
        }
        ObjectSource::Shape(ShapeSpec::Capsule {
            radius,
            half_height,
        }) => Shape::Capsule(pb::CapsuleShape {
            radius_m: *radius,
            half_height_m: *half_height,
        }),
        ObjectSource::Shape(ShapeSpec::Mesh { vertices, faces }) => Shape::Mesh(pb::Mesh {
            vertices_m: vertices
                .iter()
                .flat_map(|v| v.coords.iter().copied())
                .collect(),
            faces: faces.iter().flatten().copied().collect(),
        }),
    };
    pb::EvalObject {
        shape: Some(shape),
        pose: Some(pose_out(pose)),
        label: *label,
        name: name.clone().unwrap_or_default(),
    }
}

impl From<&core::EvaluateResponse> for pb::EvaluateResponse {
    fn from(value: &core::EvaluateResponse) -> Self {
        let core::EvaluateResponse {
            verdicts,
            metrics,
            objects,
            table,
            cloud,
            timings,
        } = value;
        pb::EvaluateResponse {
            verdicts: verdicts.iter().map(pb::Verdict::from).collect(),
            metrics: Some(pb::EvalMetrics::from(metrics)),
            objects: objects.iter().map(pb::EvaluatedObject::from).collect(),
            table: table.as_ref().map(plane_out),
            cloud: cloud.as_ref().map(pb::EvalCloudStats::from),
            timings: super::stage_timings(timings),
        }
    }
}

/// Also the REST shape's source (the two carry the same values).
impl From<&core::EvaluatedObject> for pb::EvaluatedObject {
    fn from(value: &core::EvaluatedObject) -> Self {
        let core::EvaluatedObject { label, name, kind } = value;
        pb::EvaluatedObject {
            label: *label,
            name: name.clone(),
            kind: shape_kind(kind),
        }
    }
}

/// Also the REST shape's source.
impl From<&core::CloudSummary> for pb::EvalCloudStats {
    fn from(value: &core::CloudSummary) -> Self {
        let core::CloudSummary {
            input_points,
            dropped_non_finite,
            table_points,
            normals_estimated,
        } = *value;
        pb::EvalCloudStats {
            input_points: input_points as u64,
            dropped_non_finite: dropped_non_finite as u64,
            table_points: table_points as u64,
            normals_estimated,
        }
    }
}

/// Also the REST shape's source.
impl From<&core::AngleError> for pb::AngleError {
    fn from(value: &core::AngleError) -> Self {
        let core::AngleError {
            mean,
            median,
            count,
        } = *value;
        pb::AngleError {
            mean_deg: mean.to_degrees(),
            median_deg: median.to_degrees(),
            count: count as u64,
        }
    }
}

impl From<&Verdict> for pb::Verdict {
    fn from(value: &Verdict) -> Self {
        let Verdict {
            success,
            reason,
            quality_mu,
            min_mu,
            contacts,
            object,
            closed_width,
            collided_with,
        } = value;
        pb::Verdict {
            success: *success,
            reason: reason.to_wire(),
            quality_mu: *quality_mu,
            min_mu: *min_mu,
            contacts: contacts
                .iter()
                .flatten()
                .map(
                    |Contact {
                         point,
                         normal,
                         object,
                     }| pb::Contact {
                        point: Some(point_out(point)),
                        normal: Some(vector_out(normal)),
                        object: *object,
                        normal_assumed: false,
                    },
                )
                .collect(),
            object: *object,
            closed_width_m: *closed_width,
            collided_with: collided_with.as_ref().map(obstacle_label),
        }
    }
}

impl From<&core::Metrics> for pb::EvalMetrics {
    fn from(value: &core::Metrics) -> Self {
        let core::Metrics {
            grasps,
            successes,
            success_rate,
            precision_at,
            ap,
            ap_per_mu,
            graspable_objects,
            recall,
            f1,
            coverage,
            angle_error,
            effective_grasps,
            effective_grasps_mean,
        } = value;
        pb::EvalMetrics {
            grasps: *grasps as u64,
            successes: *successes as u64,
            success_rate: *success_rate,
            precision_at: precision_at.iter().map(|(k, p)| (key(k), *p)).collect(),
            ap: *ap,
            ap_per_mu: ap_per_mu.iter().map(|(mu, p)| (key(mu), *p)).collect(),
            graspable_objects: *graspable_objects as u64,
            recall: *recall,
            f1: *f1,
            coverage: *coverage,
            pose_angle_error: angle_error.as_ref().map(pb::AngleError::from),
            effective_grasps: effective_grasps
                .iter()
                .map(|(label, n)| (key(label), *n as u64))
                .collect(),
            effective_grasps_mean: *effective_grasps_mean,
        }
    }
}

#[cfg(test)]
#[path = "eval_tests.rs"]
mod tests;
