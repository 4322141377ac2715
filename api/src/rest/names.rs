//! The OpenAPI `enum`s of REST's closed sets of names: the same sets as the `grasp.v1` enums,
//! listed from the core's enums, so that the contract names exactly what the server accepts and
//! returns. Request fields also list the aliases the core accepts (`door` for `door_handle`).

use grasp_core::eval::VerdictReason;
use grasp_core::pipeline::{PlannerKind, RejectReason};
use grasp_core::robot::SegmentKind;
use grasp_core::task::{ForceAxis, FrameSource, TaskKind};
use utoipa::openapi::schema::{Object, ObjectBuilder, Type};

/// The kinds of shape `/evaluate` reports (the core's shape names).
pub const SHAPE_KINDS: [&str; 5] = ["box", "cylinder", "sphere", "capsule", "mesh"];

/// A string field's schema. A field whose schema is made here has its description here too:
/// utoipa takes a `schema_with` field's schema as given, doc comment included.
fn names(values: impl IntoIterator<Item = &'static str>, description: &str) -> Object {
    ObjectBuilder::new()
        .schema_type(Type::String)
        .enum_values(Some(values))
        .description(Some(description))
        .build()
}

pub fn task_kind() -> Object {
    names(
        TaskKind::ALL
            .map(TaskKind::as_str)
            .into_iter()
            .chain(TaskKind::ALIASES.map(|(alias, _)| alias)),
        "What the grasps are for; `door`, `kettle` and `drawer` name the functional kinds too.",
    )
}

pub fn force_axis() -> Object {
    names(
        ForceAxis::ALL.map(ForceAxis::as_str),
        "The gripper axis carrying the force; default the kind's (door_handle closing, \
         kettle_handle pads, drawer_pull retract); custom needs one.",
    )
}

pub fn planner() -> Object {
    names(
        PlannerKind::ALL.map(PlannerKind::as_str),
        "How candidates are made; default `auto`: the network for `pick`, the geometric \
         planner for a functional task.",
    )
}

pub fn reject_reason() -> Object {
    names(
        RejectReason::ALL.map(RejectReason::as_str),
        "Why the candidate was dropped (one of the keys of `rejected`).",
    )
}

pub fn verdict_reason() -> Object {
    names(
        VerdictReason::ALL.map(VerdictReason::as_str),
        "Why the grasp failed, or `ok`.",
    )
}

pub fn segment_kind() -> Object {
    names(
        SegmentKind::ALL.map(SegmentKind::as_str),
        "The part of the trajectory.",
    )
}

pub fn frame_source() -> Object {
    names(
        FrameSource::ALL.map(FrameSource::as_str),
        "`registration` (the registered model's frame) or `request` (the request's `frame`).",
    )
}

pub fn shape_kind() -> Object {
    names(SHAPE_KINDS, "The object's shape.")
}

/// `/plan`'s `rejected`: every reason, zeros included, so each is a required count.
pub fn rejection_counts() -> Object {
    RejectReason::ALL
        .iter()
        .fold(ObjectBuilder::new(), |schema, reason| {
            schema
                .property(
                    reason.as_str(),
                    ObjectBuilder::new()
                        .schema_type(Type::Integer)
                        .format(Some(utoipa::openapi::SchemaFormat::KnownFormat(
                            utoipa::openapi::KnownFormat::Int64,
                        )))
                        .minimum(Some(0)),
                )
                .required(reason.as_str())
        })
        .description(Some(
            "Rejected candidates by reason: every reason, zeros included.",
        ))
        .build()
}
