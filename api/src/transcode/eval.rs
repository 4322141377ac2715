//! `/evaluate` between its REST and gRPC shapes, for clients (grasp-cli, the e2e tests): a gRPC
//! answer in the REST shape, and a REST request as its gRPC message.

use grasp_core::cloud::io::CloudInput;
use grasp_core::{Error, Result};

use super::{array, stage_timings};
use crate::pb;
use crate::proto::cloud::pb_cloud;
use crate::rest::{
    AngleError, Contact, EvalCloudStats, EvalMetrics, EvalObject, EvalScene, EvaluateRequest,
    EvaluateResponse, EvaluatedObject, GraspInput, GroundTruthGrasp, Mesh, OrderedMap, Plane,
    Shape, Verdict,
};

same_fields! {
    { mean_deg, median_deg, count }
    pb::AngleError => AngleError,
}

same_fields! {
    { input_points, dropped_non_finite, table_points, normals_estimated }
    pb::EvalCloudStats => EvalCloudStats,
}

same_fields! {
    { label, name, kind }
    pb::EvaluatedObject => EvaluatedObject,
}

impl TryFrom<pb::EvaluateResponse> for EvaluateResponse {
    type Error = Error;

    fn try_from(value: pb::EvaluateResponse) -> Result<Self> {
        let pb::EvaluateResponse {
            verdicts,
            metrics,
            objects,
            table,
            cloud,
            timings_ms,
        } = value;
        let pb::EvalMetrics {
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
            pose_angle_error,
            effective_grasps,
            effective_grasps_mean,
        } = metrics.unwrap_or_default();
        Ok(EvaluateResponse {
            verdicts: verdicts.into_iter().map(verdict).collect::<Result<_>>()?,
            metrics: EvalMetrics {
                grasps,
                successes,
                success_rate,
                precision_at: OrderedMap::by_number(precision_at),
                ap,
                ap_per_mu: OrderedMap::by_number(ap_per_mu),
                graspable_objects,
                recall,
                f1,
                coverage,
                pose_angle_error: pose_angle_error.map(AngleError::from),
                effective_grasps: OrderedMap::by_number(effective_grasps),
                effective_grasps_mean,
            },
            objects: objects.into_iter().map(EvaluatedObject::from).collect(),
            table: table.map(Plane::try_from).transpose()?,
            cloud: cloud.map(EvalCloudStats::from),
            timings_ms: stage_timings(timings_ms),
        })
    }
}

fn verdict(v: pb::Verdict) -> Result<Verdict> {
    let pb::Verdict {
        success,
        reason,
        quality_mu,
        min_mu,
        contacts,
        object,
        closed_width,
        collided_with,
    } = v;
    Ok(Verdict {
        success,
        reason,
        quality_mu,
        min_mu,
        contacts: contacts
            .into_iter()
            .map(
                |pb::Contact {
                     point,
                     normal,
                     object,
                 }| {
                    Ok(Contact {
                        point: array("contact point", point)?,
                        normal: array("contact normal", normal)?,
                        object,
                    })
                },
            )
            .collect::<Result<_>>()?,
        object,
        closed_width,
        collided_with,
    })
}

/// The gRPC message of a REST request, for clients that speak gRPC (grasp-cli, the e2e tests).
/// Poses, meshes and planes are copied number for number, so both transports hand the core the
/// same values; explicit cloud points become f32, the gRPC contract's precision.
impl TryFrom<EvaluateRequest> for pb::EvaluateRequest {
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
        use pb::evaluate_request::Target;
        let target = match (scene, cloud) {
            (Some(EvalScene { objects, table }), None) => Some(Target::Scene(pb::EvalScene {
                objects: objects.into_iter().map(pb_object).collect(),
                table: table.map(pb::Plane::from),
            })),
            (None, Some(cloud)) => Some(Target::Cloud(pb::EvalCloud {
                cloud: Some(pb_cloud(&CloudInput::try_from(cloud)?)),
                table: table.map(pb::Plane::from),
            })),
            // Left for the server to refuse, with its own message.
            _ => None,
        };
        Ok(pb::EvaluateRequest {
            grasps: grasps
                .into_iter()
                .map(|GraspInput { pose, width, score }| pb::GraspInput { pose, width, score })
                .collect(),
            target,
            ground_truth: ground_truth
                .into_iter()
                .map(
                    |GroundTruthGrasp {
                         pose,
                         width,
                         score,
                         object,
                     }| pb::GroundTruthGrasp {
                        pose,
                        width,
                        score,
                        object,
                    },
                )
                .collect(),
            gripper: gripper.map(pb::GripperOverrides::from),
            friction_threshold,
        })
    }
}

fn pb_object(o: EvalObject) -> pb::EvalObject {
    let EvalObject {
        mesh,
        object_id,
        shape,
        pose,
        label,
        name,
    } = o;
    use pb::eval_object::Shape as S;
    let packed = |vertices: Vec<[f64; 3]>, faces: Vec<[u32; 3]>| pb::Mesh {
        vertices: vertices.into_iter().flatten().collect(),
        faces: faces.into_iter().flatten().collect(),
    };
    // A request with several forms keeps the first here; the REST side refuses it.
    let shape = match (mesh, object_id, shape) {
        (Some(Mesh { vertices, faces }), _, _) => Some(S::Mesh(packed(vertices, faces))),
        (None, Some(id), _) => Some(S::ObjectId(id)),
        (None, None, Some(shape)) => Some(match shape {
            Shape::Box { half_extents } => S::Box(pb::BoxShape {
                half_extents: half_extents.to_vec(),
            }),
            Shape::Cylinder {
                radius,
                half_height,
            } => S::Cylinder(pb::CylinderShape {
                radius,
                half_height,
            }),
            Shape::Sphere { radius } => S::Sphere(pb::SphereShape { radius }),
            Shape::Capsule {
                radius,
                half_height,
            } => S::Capsule(pb::CapsuleShape {
                radius,
                half_height,
            }),
            Shape::Mesh { vertices, faces } => S::Mesh(packed(vertices, faces)),
        }),
        (None, None, None) => None,
    };
    pb::EvalObject {
        shape,
        pose,
        label,
        name: name.unwrap_or_default(),
    }
}
