//! `/evaluate`'s response from the domain: verdicts in request order, the metrics with their
//! maps ordered by number (k, μ, label), the objects, the table and the cloud summary. The
//! records whose REST and gRPC shapes carry the same fields come through their gRPC form, so
//! each is mapped from the domain once.

use grasp_core::eval::{self as core, Contact as CoreContact, Verdict as CoreVerdict};

use super::eval::{
    AngleError, Contact, EvalCloudStats, EvalMetrics, EvaluateResponse, EvaluatedObject, Verdict,
};
use super::ordered::OrderedMap;
use super::plan::Plane;
use crate::fields::{key, obstacle_label};
use crate::pb;

impl From<&core::EvaluateResponse> for EvaluateResponse {
    fn from(value: &core::EvaluateResponse) -> Self {
        let core::EvaluateResponse {
            verdicts,
            metrics,
            objects,
            table,
            cloud,
            timings,
        } = value;
        EvaluateResponse {
            verdicts: verdicts.iter().map(Verdict::from).collect(),
            metrics: EvalMetrics::from(metrics),
            objects: objects
                .iter()
                .map(|o| EvaluatedObject::from(pb::EvaluatedObject::from(o)))
                .collect(),
            table: table.as_ref().map(Plane::from),
            cloud: cloud
                .as_ref()
                .map(|c| EvalCloudStats::from(pb::EvalCloudStats::from(c))),
            timings_ms: OrderedMap::from(timings),
        }
    }
}

impl From<&CoreVerdict> for Verdict {
    fn from(value: &CoreVerdict) -> Self {
        let CoreVerdict {
            success,
            reason,
            quality_mu,
            min_mu,
            contacts,
            object,
            closed_width,
            collided_with,
        } = value;
        Verdict {
            success: *success,
            reason: reason.as_str().to_owned(),
            quality_mu: *quality_mu,
            min_mu: *min_mu,
            contacts: contacts
                .iter()
                .flatten()
                .map(
                    |CoreContact {
                         point,
                         normal,
                         object,
                     }| Contact {
                        point: point.coords.into(),
                        normal: normal.into_inner().into(),
                        object: *object,
                    },
                )
                .collect(),
            object: *object,
            closed_width: *closed_width,
            collided_with: collided_with.as_ref().map(obstacle_label),
        }
    }
}

impl From<&core::Metrics> for EvalMetrics {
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
        EvalMetrics {
            grasps: *grasps as u64,
            successes: *successes as u64,
            success_rate: *success_rate,
            precision_at: OrderedMap::by_number(precision_at.iter().map(|(k, p)| (key(k), *p))),
            ap: *ap,
            ap_per_mu: OrderedMap::by_number(ap_per_mu.iter().map(|(mu, p)| (key(mu), *p))),
            graspable_objects: *graspable_objects as u64,
            recall: *recall,
            f1: *f1,
            coverage: *coverage,
            pose_angle_error: angle_error
                .as_ref()
                .map(|a| AngleError::from(pb::AngleError::from(a))),
            effective_grasps: OrderedMap::by_number(
                effective_grasps
                    .iter()
                    .map(|(label, n)| (key(label), *n as u64)),
            ),
            effective_grasps_mean: *effective_grasps_mean,
        }
    }
}
