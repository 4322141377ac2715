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
use crate::rest::{Contact, GripperTranslation, Header, OrderedMap, Plane, Stamp};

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

/// A verdict's or a planned grasp's contact.
fn contact(value: pb::Contact) -> Result<Contact> {
    let pb::Contact {
        point: at,
        normal,
        object,
        normal_assumed,
    } = value;
    Ok(Contact {
        point: point("contacts.point", at)?,
        normal: vector("contacts.normal", normal)?,
        object,
        normal_assumed,
    })
}

fn translation(what: &str, value: Option<pb::GripperTranslation>) -> Result<GripperTranslation> {
    let pb::GripperTranslation {
        direction,
        desired_distance_m,
        min_distance_m,
    } = value.ok_or_else(|| missing(what))?;
    Ok(GripperTranslation {
        direction: vector(&format!("{what}.direction"), direction)?,
        desired_distance_m,
        min_distance_m,
    })
}

fn header(value: pb::Header) -> Header {
    let pb::Header { frame_id, stamp } = value;
    Header {
        frame_id,
        stamp: stamp.map(|prost_types::Timestamp { seconds, nanos }| Stamp {
            sec: seconds,
            // The server sends nanoseconds in [0, 10⁹).
            nanosec: u32::try_from(nanos).unwrap_or(0),
        }),
    }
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
