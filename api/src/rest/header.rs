//! The REST shape of a request cloud's frame and time (std_msgs/Header), echoed in `/plan`'s
//! response.

use grasp_core::Result;
use grasp_core::pipeline as core;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Where and when the cloud was taken; the grasp poses are in this frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// The cloud's frame, e.g. the camera's optical frame; at most 256 bytes.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub frame_id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stamp: Option<Stamp>,
}

/// A time as ROS 2's builtin_interfaces/Time: seconds and nanoseconds since the epoch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Stamp {
    pub sec: i64,
    /// In [0, 999999999].
    #[schema(maximum = 999_999_999)]
    pub nanosec: u32,
}

impl TryFrom<Header> for core::Header {
    type Error = grasp_core::Error;

    fn try_from(value: Header) -> Result<Self> {
        let Header { frame_id, stamp } = value;
        Ok(core::Header {
            frame_id,
            stamp: stamp
                .map(|Stamp { sec, nanosec }| core::Stamp::new("header.stamp", sec, nanosec))
                .transpose()?,
        })
    }
}
