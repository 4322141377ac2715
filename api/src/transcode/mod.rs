//! Between the two wire shapes: gRPC responses in the REST shape, and `/evaluate`'s REST request
//! as its gRPC message (number for number, so both transports hand the core the same values).
//!
//! Every REST response is made here: the server converts the core's answer to its gRPC message
//! once ([`crate::proto`]) and serves REST from that, so both transports carry the same numbers by
//! construction, and grasp-cli prints either transport's answer in the REST shape with the same
//! code.
//!
//! proto3 has no null: an empty repeated field or string is "absent" here.

pub mod eval;
pub mod plan;
pub mod register;

use grasp_core::{Error, Result};

use crate::pb;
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

/// An optional fixed-size array: empty is absent.
fn optional_array<const N: usize>(what: &str, v: Vec<f64>) -> Result<Option<[f64; N]>> {
    if v.is_empty() {
        Ok(None)
    } else {
        array(what, v).map(Some)
    }
}

/// Milliseconds per stage, in execution order.
fn stage_timings(timings: Vec<pb::StageTiming>) -> OrderedMap<f64> {
    OrderedMap(
        timings
            .into_iter()
            .map(|pb::StageTiming { stage, ms }| (stage, ms))
            .collect(),
    )
}

impl TryFrom<pb::Plane> for Plane {
    type Error = Error;

    fn try_from(value: pb::Plane) -> Result<Self> {
        let pb::Plane { normal, d } = value;
        Ok(Plane {
            normal: array("table.normal", normal)?,
            d,
        })
    }
}

impl From<Plane> for pb::Plane {
    fn from(value: Plane) -> Self {
        let Plane { normal, d } = value;
        pb::Plane {
            normal: normal.to_vec(),
            d,
        }
    }
}
