//! The `/evaluate` response in its REST shape, from the gRPC message. The REST handler converts
//! the domain response to the gRPC message and then to this, so the two transports share one
//! conversion from the domain and cannot disagree; clients (grasp-cli, the e2e tests) use the
//! same function to print or compare a gRPC answer in the REST shape.

use grasp_core::{Error, Result};
use grasp_proto::pb;

use super::dto::Plane;
use super::dto_eval::{
    AngleError, Contact, EvalCloudStats, EvalMetrics, EvaluateResponse, EvaluatedObject, Verdict,
};
use super::ordered::OrderedMap;

fn array<const N: usize>(what: &str, v: Vec<f64>) -> Result<[f64; N]> {
    let n = v.len();
    v.try_into().map_err(|_| {
        Error::invalid(
            format!("response {what}"),
            format!("{n} numbers, expected {N}"),
        )
    })
}

/// Map entries ordered by their numeric key (k, μ, label), as the domain lists them.
fn by_number<V>(map: std::collections::HashMap<String, V>) -> OrderedMap<V> {
    let mut entries: Vec<(String, V)> = map.into_iter().collect();
    entries.sort_by(|a, b| {
        let key = |s: &str| s.parse::<f64>().unwrap_or(f64::INFINITY);
        key(&a.0).total_cmp(&key(&b.0)).then_with(|| a.0.cmp(&b.0))
    });
    OrderedMap(entries)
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
                precision_at: by_number(precision_at),
                ap,
                ap_per_mu: by_number(ap_per_mu),
                graspable_objects,
                recall,
                f1,
                coverage,
                pose_angle_error: pose_angle_error.map(
                    |pb::AngleError {
                         mean_deg,
                         median_deg,
                         count,
                     }| AngleError {
                        mean_deg,
                        median_deg,
                        count,
                    },
                ),
                effective_grasps: by_number(effective_grasps),
                effective_grasps_mean,
            },
            objects: objects
                .into_iter()
                .map(
                    |pb::EvaluatedObject { label, name, kind }| EvaluatedObject {
                        label,
                        name,
                        kind,
                    },
                )
                .collect(),
            table: table
                .map(|pb::Plane { normal, d }| {
                    Ok::<_, Error>(Plane {
                        normal: array("table.normal", normal)?,
                        d,
                    })
                })
                .transpose()?,
            cloud: cloud.map(
                |pb::EvalCloudStats {
                     input_points,
                     dropped_non_finite,
                     table_points,
                     normals_estimated,
                 }| EvalCloudStats {
                    input_points,
                    dropped_non_finite,
                    table_points,
                    normals_estimated,
                },
            ),
            timings_ms: OrderedMap(
                timings_ms
                    .into_iter()
                    .map(|pb::StageTiming { stage, ms }| (stage, ms))
                    .collect(),
            ),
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
