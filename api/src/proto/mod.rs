//! Conversions between the `grasp.v1` messages and the core's domain types: wire request →
//! domain request, domain response → wire response (and a domain evaluation request → wire, for
//! clients and the round-trip test).

pub mod cloud;
pub mod eval;
pub mod plan;
pub mod plan_request;
pub mod register;
pub mod task;

use grasp_core::pipeline::Timings;

use crate::pb;

/// Milliseconds per stage, in execution order.
fn stage_timings(timings: &Timings) -> Vec<pb::StageTiming> {
    timings
        .iter()
        .map(|(stage, ms)| pb::StageTiming {
            stage: stage.to_owned(),
            ms,
        })
        .collect()
}
