//! The conventions `grasp/v1/grasp.proto` promises in its header, checked on the compiled
//! descriptor so that a field or enum added later cannot break them unnoticed: enums open with
//! `<ENUM>_UNSPECIFIED = 0` and prefix every value; scalar lengths, durations, masses, joint
//! values and forces name their unit; poses, points and quaternions are the geometry messages.

use prost::Message;
use prost_types::field_descriptor_proto::Type;
use prost_types::{DescriptorProto, FileDescriptorSet};

fn file() -> prost_types::FileDescriptorProto {
    let set = FileDescriptorSet::decode(grasp_api::FILE_DESCRIPTOR_SET).unwrap();
    set.file
        .into_iter()
        .find(|f| f.package() == "grasp.v1")
        .expect("the grasp.v1 file")
}

/// `TaskKind` → `TASK_KIND_`.
fn prefix(enum_name: &str) -> String {
    let mut out = String::new();
    for (i, c) in enum_name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_uppercase());
    }
    out + "_"
}

#[test]
fn enums_open_with_unspecified_and_prefix_every_value() {
    let file = file();
    assert!(file.enum_type.len() >= 8, "{:?}", file.enum_type);
    for e in &file.enum_type {
        let prefix = prefix(e.name());
        let first = &e.value[0];
        assert_eq!(first.name(), format!("{prefix}UNSPECIFIED"), "{}", e.name());
        assert_eq!(first.number(), 0, "{}", e.name());
        for v in &e.value {
            assert!(
                v.name().starts_with(&prefix),
                "{} in {}",
                v.name(),
                e.name()
            );
        }
    }
}

/// Scalar fields without a unit: ratios, scores, counts, coefficients, pixel intrinsics, and the
/// fields named after the ROS messages they copy (CameraInfo's d and k).
const UNITLESS: &[&str] = &[
    "score",
    "fitness",
    "feasibility",
    "matching_epsilon",
    "friction_threshold",
    "quality_mu",
    "min_mu",
    "success_rate",
    "ap",
    "recall",
    "f1",
    "coverage",
    "effective_grasps_mean",
    "depth_scale",
    "fx",
    "fy",
    "cx",
    "cy",
    "d",
    "k",
    "normals",
];

/// Suffixes naming a unit.
const UNITS: &[&str] = &[
    "_m",
    "_m2",
    "_s",
    "_ms",
    "_kg",
    "_rad",
    "_rad_per_s",
    "_deg",
    "_j",
    "_nm",
    "_n",
    "_hz",
];

fn floating(t: Type) -> bool {
    matches!(t, Type::Double | Type::Float)
}

#[test]
fn every_floating_point_field_names_its_unit_or_is_unitless() {
    let file = file();
    let geometry = ["Point", "Vector3", "Quaternion"];
    for m in file
        .message_type
        .iter()
        .filter(|m| !geometry.contains(&m.name()))
    {
        for f in m.field.iter().filter(|f| floating(f.r#type())) {
            let name = f.name();
            assert!(
                UNITLESS.contains(&name) || UNITS.iter().any(|u| name.ends_with(u)),
                "{}.{name} names no unit",
                m.name()
            );
        }
    }
}

fn message<'a>(file: &'a prost_types::FileDescriptorProto, name: &str) -> &'a DescriptorProto {
    file.message_type
        .iter()
        .find(|m| m.name() == name)
        .unwrap_or_else(|| panic!("message {name}"))
}

#[test]
fn quaternions_are_x_y_z_w_and_poses_position_then_orientation() {
    let file = file();
    let names = |m: &DescriptorProto| {
        m.field
            .iter()
            .map(|f| f.name().to_owned())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(message(&file, "Quaternion")), ["x", "y", "z", "w"]);
    assert_eq!(names(message(&file, "Pose")), ["position", "orientation"]);
    // No pose travels as a bare list of numbers.
    for m in &file.message_type {
        for f in &m.field {
            if f.name().ends_with("pose") || f.name() == "camera_to_base" {
                assert_eq!(f.type_name(), ".grasp.v1.Pose", "{}.{}", m.name(), f.name());
            }
        }
    }
}
