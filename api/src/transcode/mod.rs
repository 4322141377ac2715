//! Between the two wire shapes: gRPC responses in the REST shape, and `/evaluate`'s REST request
//! as its gRPC message (number for number, so both transports hand the core the same values).
//!
//! Every REST response is made here: the server converts the core's answer to its gRPC message
//! once ([`crate::proto`]) and serves REST from that, so both transports carry the same numbers by
//! construction, and grasp-cli prints either transport's answer in the REST shape with the same
//! code.
//!
//! proto3 has no null: an empty repeated field or string is "absent" here. Poses become REST's
//! 16 row-major numbers and quaternions its w, x, y, z; enums their snake_case names.

pub mod eval;
pub mod plan;
pub mod register;

use grasp_core::math::{Pose, pose_to_row_major};
use grasp_core::{Error, Result};

use crate::pb;
use crate::proto::geometry::pose_in;
use crate::rest::{OrderedMap, Plane};

/// A fixed-size array of a response; a wrong length is the server's error, named by `what`.
fn array<const N: usize>(what: &str, v: Vec<f64>) -> Result<[f64; N]> {
    let n = v.len();
    v.try_into().map_err(|_| {
        Error::invalid(
            format!("response {what}"),
            format!("{n} numbers, expected {N}"),
        )
    })
}

fn missing(what: &str) -> Error {
    Error::invalid(format!("response {what}"), "is missing")
}

/// A response's point as REST's x, y, z.
fn point(what: &str, p: Option<pb::Point>) -> Result<[f64; 3]> {
    let pb::Point { x, y, z } = p.ok_or_else(|| missing(what))?;
    Ok([x, y, z])
}

/// A response's vector as REST's x, y, z.
fn vector(what: &str, v: Option<pb::Vector3>) -> Result<[f64; 3]> {
    let pb::Vector3 { x, y, z } = v.ok_or_else(|| missing(what))?;
    Ok([x, y, z])
}

/// A response's pose (checked as a request's would be: the sender's error otherwise).
fn pose(what: &str, p: Option<pb::Pose>) -> Result<Pose> {
    pose_in(&format!("response {what}"), p)
}

/// A response's pose as REST's 16 row-major numbers.
fn pose_matrix(what: &str, p: Option<pb::Pose>) -> Result<[f64; 16]> {
    pose(what, p).map(|p| pose_to_row_major(&p))
}

/// Milliseconds per stage, in execution order.
fn stage_timings(timings: Vec<pb::StageTiming>) -> OrderedMap<f64> {
    OrderedMap(
        timings
            .into_iter()
            .map(|pb::StageTiming { stage, duration_ms }| (stage, duration_ms))
            .collect(),
    )
}

impl TryFrom<pb::Plane> for Plane {
    type Error = Error;

    fn try_from(value: pb::Plane) -> Result<Self> {
        let pb::Plane { normal, offset_m } = value;
        Ok(Plane {
            normal: vector("table.normal", normal)?,
            d: offset_m,
        })
    }
}
