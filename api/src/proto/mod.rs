//! Conversions between the `grasp.v1` messages and the core's domain types: wire request →
//! domain request, domain response → wire response (and a domain evaluation request → wire, for
//! clients and the round-trip test).

pub mod cloud;
pub mod enums;
pub mod eval;
pub mod geometry;
pub mod plan;
pub mod plan_request;
pub mod register;
pub mod task;

use grasp_core::geometry::Plane;
use grasp_core::gripper::{GripperGeometry, GripperOverrides};
use grasp_core::pipeline::{Header, Stamp, Timings};
use grasp_core::{Error, Result};

use self::geometry::vector_in;
use crate::pb;

/// Milliseconds per stage, in execution order.
fn stage_timings(timings: &Timings) -> Vec<pb::StageTiming> {
    timings
        .iter()
        .map(|(stage, ms)| pb::StageTiming {
            stage: stage.to_owned(),
            duration_ms: ms,
        })
        .collect()
}

/// A request's header: its stamp's nanoseconds in [0, 10⁹).
pub fn header_in(value: pb::Header) -> Result<Header> {
    let pb::Header { frame_id, stamp } = value;
    let stamp = stamp
        .map(|prost_types::Timestamp { seconds, nanos }| {
            let nanos = u32::try_from(nanos).map_err(|_| {
                Error::invalid(
                    "header.stamp",
                    format!("nanos must be in [0, 999999999], got {nanos}"),
                )
            })?;
            Stamp::new("header.stamp", seconds, nanos)
        })
        .transpose()?;
    Ok(Header { frame_id, stamp })
}

/// The echoed header; unset when the request had none.
pub fn header_out(header: &Header) -> Option<pb::Header> {
    let Header { frame_id, stamp } = header;
    (*header != Header::default()).then(|| pb::Header {
        frame_id: frame_id.clone(),
        stamp: stamp.map(|Stamp { sec, nanosec }| prost_types::Timestamp {
            seconds: sec,
            // Below 10⁹ by construction, so it fits.
            nanos: i32::try_from(nanosec).unwrap_or(i32::MAX),
        }),
    })
}

/// A request's plane n·p + offset_m = 0 (`field` names it); range checks are [`Plane::new`]'s.
pub fn plane_in(field: &str, value: pb::Plane) -> Result<Plane> {
    let pb::Plane { normal, offset_m } = value;
    let normal = vector_in(&format!("{field}.normal"), normal)?;
    Plane::new(normal, offset_m).map_err(|e| match e {
        Error::InvalidArgument { reason, .. } => Error::invalid(field, reason),
        other => other,
    })
}

pub fn plane_out(p: &Plane) -> pb::Plane {
    pb::Plane {
        normal: Some(geometry::vector_out(&p.normal)),
        offset_m: p.d,
    }
}

impl From<pb::GripperOverrides> for GripperOverrides {
    fn from(value: pb::GripperOverrides) -> Self {
        let pb::GripperOverrides {
            max_width_m,
            finger_thickness_m,
            finger_depth_m,
            finger_length_m,
            finger_tip_z_m,
            palm_thickness_m,
            mass_kg,
        } = value;
        GripperOverrides {
            max_width: max_width_m,
            finger_thickness: finger_thickness_m,
            finger_depth: finger_depth_m,
            finger_length: finger_length_m,
            finger_tip_z: finger_tip_z_m,
            palm_thickness: palm_thickness_m,
            mass: mass_kg,
        }
    }
}

/// Every field of a gripper, so that a client's gripper is the server's exactly.
pub fn gripper_out(gripper: &GripperGeometry) -> pb::GripperOverrides {
    let GripperGeometry {
        max_width,
        finger_thickness,
        finger_depth,
        finger_length,
        finger_tip_z,
        palm_thickness,
        mass,
    } = *gripper;
    pb::GripperOverrides {
        max_width_m: Some(max_width),
        finger_thickness_m: Some(finger_thickness),
        finger_depth_m: Some(finger_depth),
        finger_length_m: Some(finger_length),
        finger_tip_z_m: Some(finger_tip_z),
        palm_thickness_m: Some(palm_thickness),
        mass_kg: Some(mass),
    }
}

/// The REST names of the fields `grasp.v1` spells with their unit, and the proto names. Two
/// depend on where they are: a plane's `d` is `offset_m` (CameraInfo's `d` is ROS's distortion)
/// and a grasp's `width` is `width_m` (an image's is in pixels).
const UNIT_NAMES: [(&str, &str); 15] = [
    ("max_width", "max_width_m"),
    ("finger_thickness", "finger_thickness_m"),
    ("finger_depth", "finger_depth_m"),
    ("finger_length", "finger_length_m"),
    ("finger_tip_z", "finger_tip_z_m"),
    ("palm_thickness", "palm_thickness_m"),
    ("mass", "mass_kg"),
    ("clearance", "clearance_m"),
    ("joint_state", "joint_state_rad"),
    ("tcp_offset", "tcp_offset_m"),
    ("size", "size_m"),
    ("half_extents", "half_extents_m"),
    ("radius", "radius_m"),
    ("half_height", "half_height_m"),
    ("icp_convergence", "icp_convergence_m2"),
];

/// A field path as the core names it (REST's names, `robot.joint_state[4]`) in `grasp.v1`'s
/// names (`robot.joint_state_rad[4]`), for the gRPC status of an invalid argument.
pub fn proto_field_path(path: &str) -> String {
    let mut parent = "";
    let mut out = Vec::new();
    for segment in path.split('.') {
        let (name, index) = segment.split_at(segment.find('[').unwrap_or(segment.len()));
        let renamed = match name {
            "d" if parent == "table" => "offset_m",
            "width" if ["grasps", "ground_truth"].contains(&parent) => "width_m",
            _ => UNIT_NAMES
                .iter()
                .find_map(|(rest, proto)| (*rest == name).then_some(*proto))
                .unwrap_or(name),
        };
        out.push(format!("{renamed}{index}"));
        parent = name;
    }
    out.join(".")
}

#[cfg(test)]
mod field_path_tests {
    use prost::Message;

    use super::*;

    #[test]
    fn unit_names_are_renamed_segment_by_segment() {
        assert_eq!(
            proto_field_path("robot.joint_state[4]"),
            "robot.joint_state_rad[4]"
        );
        assert_eq!(proto_field_path("gripper.max_width"), "gripper.max_width_m");
        assert_eq!(proto_field_path("grasps[3].width"), "grasps[3].width_m");
        assert_eq!(proto_field_path("cloud.depth.width"), "cloud.depth.width");
        assert_eq!(proto_field_path("scene.table.d"), "scene.table.offset_m");
        assert_eq!(
            proto_field_path("cloud.depth.camera_info.d"),
            "cloud.depth.camera_info.d"
        );
        assert_eq!(
            proto_field_path("scene.objects[1].box.half_extents"),
            "scene.objects[1].box.half_extents_m"
        );
        assert_eq!(proto_field_path("cloud.depth.fx"), "cloud.depth.fx");
    }

    #[test]
    fn every_renamed_field_is_a_proto_field_and_no_rest_name_is() {
        let set = prost_types::FileDescriptorSet::decode(crate::FILE_DESCRIPTOR_SET).unwrap();
        let names: std::collections::BTreeSet<&str> = set
            .file
            .iter()
            .flat_map(|f| &f.message_type)
            .flat_map(|m| &m.field)
            .map(|f| f.name())
            .collect();
        for (rest, proto) in UNIT_NAMES {
            assert!(names.contains(proto), "{proto} is not a grasp.v1 field");
            assert!(!names.contains(rest), "{rest} is still a grasp.v1 field");
        }
        assert!(names.contains("offset_m") && names.contains("width_m"));
    }
}
