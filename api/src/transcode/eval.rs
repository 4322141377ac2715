//! `/evaluate` between its REST and gRPC shapes, for clients (grasp-cli, the e2e tests): a gRPC
//! answer in the REST shape, and a REST request as its gRPC message.

use grasp_core::eval::VerdictReason;
use grasp_core::{Error, Result};

use super::{contact, stage_timings};
use crate::pb;
use crate::proto::enums::{WireEnum, shape_kind_name};
use crate::rest::{
    AngleError, EvalCloudStats, EvalMetrics, EvaluateRequest, EvaluateResponse, EvaluatedObject,
    OrderedMap, Plane, Verdict,
};

same_fields! {
    { mean_deg, median_deg, count }
    pb::AngleError => AngleError,
}

same_fields! {
    { input_points, dropped_non_finite, table_points, normals_estimated }
    pb::EvalCloudStats => EvalCloudStats,
}

impl TryFrom<pb::EvaluatedObject> for EvaluatedObject {
    type Error = Error;

    fn try_from(value: pb::EvaluatedObject) -> Result<Self> {
        let pb::EvaluatedObject { label, name, kind } = value;
        Ok(EvaluatedObject {
            label,
            name,
            kind: shape_kind_name(kind)?,
        })
    }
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
            timings,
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
            objects: objects
                .into_iter()
                .map(EvaluatedObject::try_from)
                .collect::<Result<_>>()?,
            table: table.map(Plane::try_from).transpose()?,
            cloud: cloud.map(EvalCloudStats::from),
            timings_ms: stage_timings(timings),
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
        closed_width_m,
        collided_with,
    } = v;
    Ok(Verdict {
        success,
        reason: VerdictReason::response_name("verdicts.reason", reason)?,
        quality_mu,
        min_mu,
        contacts: contacts.into_iter().map(contact).collect::<Result<_>>()?,
        object,
        closed_width: closed_width_m,
        collided_with,
    })
}

/// The gRPC message of a REST request, for clients that speak gRPC (grasp-cli, the e2e tests):
/// the request is validated into the core's form first, so a client refuses what the server
/// would, and sends every value explicitly; explicit cloud points become f32, the gRPC
/// contract's precision.
impl TryFrom<EvaluateRequest> for pb::EvaluateRequest {
    type Error = Error;

    fn try_from(value: EvaluateRequest) -> Result<Self> {
        Ok(pb::EvaluateRequest::from(
            &grasp_core::eval::EvaluateRequest::try_from(value)?,
        ))
    }
}
