//! graspd's gRPC contract: the `grasp.v1` messages and the `GraspPlanner` service generated from
//! `grasp/v1/grasp.proto`, the encoded descriptor set for server reflection, and (behind the
//! `convert` feature) the conversions to and from the core's domain types.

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

#[cfg(feature = "convert")]
pub mod convert;
#[cfg(feature = "convert")]
pub mod convert_eval;
#[cfg(feature = "convert")]
pub mod convert_plan_request;
#[cfg(feature = "convert")]
pub mod convert_register;
#[cfg(feature = "convert")]
pub mod convert_task;
