//! The `grasp.v1` enums and the core's named enums they stand for. Each proto value is the core's
//! wire name upper-cased behind the enum's prefix (`TASK_KIND_DOOR_HANDLE` is `door_handle`),
//! so one rule maps every pair and REST and gRPC accept and return the same names; the tests walk
//! every core variant both ways. `*_UNSPECIFIED` (0) is "the default" in a request and is never
//! sent.

use grasp_core::eval::VerdictReason;
use grasp_core::pipeline::{PlannerKind, RejectReason};
use grasp_core::robot::SegmentKind;
use grasp_core::task::{ForceAxis, FrameSource, TaskKind};
use grasp_core::{Error, Result};

use crate::pb;

/// A core enum that travels as a `grasp.v1` enum.
pub trait WireEnum: Sized + Copy {
    /// The proto enum's value prefix, `TASK_KIND_` for `TaskKind`.
    const PREFIX: &'static str;

    /// The proto value (as prost carries it).
    fn to_wire(self) -> i32;

    /// The wire name REST carries (`door_handle`).
    fn name(self) -> &'static str;

    /// The core value of a request's field: `None` for `*_UNSPECIFIED`, an InvalidArgument
    /// naming `field` for a number this build does not know.
    fn from_wire(field: &str, raw: i32) -> Result<Option<Self>>;

    /// The core value of a response's field, where `*_UNSPECIFIED` is the sender's error.
    fn from_response(field: &str, raw: i32) -> Result<Self> {
        Self::from_wire(field, raw)?.ok_or_else(|| {
            Error::invalid(
                format!("response {field}"),
                format!("is {}UNSPECIFIED", Self::PREFIX),
            )
        })
    }

    /// A response's value as its REST name.
    fn response_name(field: &str, raw: i32) -> Result<String> {
        Self::from_response(field, raw).map(|v| v.name().to_owned())
    }
}

macro_rules! wire_enums {
    ($($core:ty => $pb:ident, $prefix:literal;)+) => {$(
        impl WireEnum for $core {
            const PREFIX: &'static str = $prefix;

            fn to_wire(self) -> i32 {
                let name = format!("{}{}", $prefix, self.as_str().to_ascii_uppercase());
                // Every core name has its proto value (the tests check each one).
                pb::$pb::from_str_name(&name).map_or(0, |v| v as i32)
            }

            fn name(self) -> &'static str {
                self.as_str()
            }

            fn from_wire(field: &str, raw: i32) -> Result<Option<Self>> {
                let value = pb::$pb::try_from(raw).map_err(|_| {
                    Error::invalid(field, format!("{raw} is not a {} value", stringify!($pb)))
                })?;
                match value.as_str_name().strip_prefix($prefix) {
                    Some("UNSPECIFIED") => Ok(None),
                    Some(name) => name.to_ascii_lowercase().parse().map(Some),
                    None => Err(Error::invalid(field, format!("{raw} has no {} name", $prefix))),
                }
            }
        }
    )+};
}

wire_enums! {
    TaskKind => TaskKind, "TASK_KIND_";
    ForceAxis => ForceAxis, "FORCE_AXIS_";
    PlannerKind => Planner, "PLANNER_";
    RejectReason => RejectReason, "REJECT_REASON_";
    SegmentKind => TrajectorySegmentKind, "TRAJECTORY_SEGMENT_KIND_";
    FrameSource => TaskFrameSource, "TASK_FRAME_SOURCE_";
    VerdictReason => VerdictReason, "VERDICT_REASON_";
}

/// The proto value of an evaluated object's shape kind (the core names it as a string).
pub fn shape_kind(kind: &str) -> i32 {
    let name = format!("SHAPE_KIND_{}", kind.to_ascii_uppercase());
    pb::ShapeKind::from_str_name(&name).map_or(0, |v| v as i32)
}

/// The REST name of a response's shape kind.
pub fn shape_kind_name(raw: i32) -> Result<String> {
    pb::ShapeKind::try_from(raw)
        .ok()
        .and_then(|k| k.as_str_name().strip_prefix("SHAPE_KIND_"))
        .filter(|name| *name != "UNSPECIFIED")
        .map(str::to_ascii_lowercase)
        .ok_or_else(|| Error::invalid("response objects.kind", format!("{raw} is not a shape")))
}

#[cfg(test)]
mod tests {
    use grasp_core::ErrorKind;

    use super::*;

    fn round_trips<E: WireEnum + PartialEq + std::fmt::Debug>(all: &[E]) {
        let mut seen = std::collections::BTreeSet::new();
        for &v in all {
            let raw = v.to_wire();
            assert_ne!(raw, 0, "{v:?} has no {} value", E::PREFIX);
            assert!(seen.insert(raw), "{v:?} shares {raw}");
            assert_eq!(E::from_wire("f", raw).unwrap(), Some(v));
        }
        assert_eq!(E::from_wire("f", 0).unwrap(), None);
        let e = E::from_wire("task.kind", 999).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert_eq!(e.field(), Some("task.kind"));
        assert!(E::from_response("f", 0).is_err());
    }

    #[test]
    fn every_core_variant_has_its_proto_value() {
        round_trips(&TaskKind::ALL);
        round_trips(&ForceAxis::ALL);
        round_trips(&PlannerKind::ALL);
        round_trips(&RejectReason::ALL);
        round_trips(&SegmentKind::ALL);
        round_trips(&FrameSource::ALL);
        round_trips(&VerdictReason::ALL);
    }

    #[test]
    fn every_proto_value_has_its_core_variant() {
        // The other direction: a value added to the proto without a core twin fails here.
        let counts = [
            (pb::TaskKind::Custom as usize, TaskKind::ALL.len()),
            (pb::ForceAxis::Retract as usize, ForceAxis::ALL.len()),
            (pb::Planner::Geometric as usize, PlannerKind::ALL.len()),
            (
                pb::RejectReason::BelowTopK as usize,
                RejectReason::ALL.len(),
            ),
            (
                pb::TrajectorySegmentKind::Close as usize,
                SegmentKind::ALL.len(),
            ),
            (
                pb::TaskFrameSource::Registration as usize,
                FrameSource::ALL.len(),
            ),
            (
                pb::VerdictReason::NoForceClosure as usize,
                VerdictReason::ALL.len(),
            ),
        ];
        for (last_value, variants) in counts {
            assert_eq!(last_value, variants);
        }
    }

    #[test]
    fn shape_kinds_map_both_ways() {
        for kind in ["box", "cylinder", "sphere", "capsule", "mesh"] {
            assert_eq!(shape_kind_name(shape_kind(kind)).unwrap(), kind);
        }
        assert!(shape_kind_name(0).is_err());
    }
}
