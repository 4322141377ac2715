//! graspd's wire formats and their one set of conversions:
//!
//! - [`pb`]: the `grasp.v1` messages and the `GraspPlanner` service generated from
//!   `grasp/v1/grasp.proto`, and the encoded descriptor set for server reflection;
//! - [`rest`]: the REST (JSON) shapes, which the OpenAPI contract is generated from;
//! - [`proto`] (core ⇄ gRPC), the conversions in [`rest`] (core ⇄ REST) and [`transcode`]
//!   (gRPC ⇄ REST, for clients that print either transport's answer in the REST shape);
//! - [`fields`]: the field parsers both transports share (poses, planes, the robot, ...).
//!
//! Validation happens at this edge: wrong array lengths, non-rigid poses and unknown names become
//! the core's [`grasp_core::Error`] (InvalidArgument) before anything reaches the pipeline. Every
//! conversion destructures its source exhaustively, so a field added to a wire type or to a core
//! type cannot be dropped silently.

/// Generated `grasp.v1` types, client and server.
pub mod pb {
    #![allow(missing_debug_implementations, clippy::all)]
    tonic::include_proto!("grasp.v1");
}

/// The encoded `FileDescriptorSet` of `grasp.v1`, for tonic-reflection.
pub const FILE_DESCRIPTOR_SET: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/grasp_v1_descriptor.bin"));

/// Fully qualified service name, as reflection and health report it.
pub const SERVICE_NAME: &str = "grasp.v1.GraspPlanner";

/// `From` impls between structs that carry the same fields with the same types, from one field
/// list: each source is destructured exhaustively and each target built in full, so a field
/// added on either side stops the build until it is listed here.
macro_rules! same_fields {
    ($fields:tt $($from:path => $to:path),+ $(,)?) => {
        $(same_fields!(@one $fields $from => $to);)+
    };
    (@one { $($field:ident),+ $(,)? } $from:path => $to:path) => {
        impl From<$from> for $to {
            fn from(value: $from) -> Self {
                let $from { $($field),+ } = value;
                Self { $($field),+ }
            }
        }
    };
}

pub mod fields;
pub mod proto;
pub mod rest;
pub mod transcode;
