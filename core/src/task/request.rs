//! The task part of a `/plan` request: the kind, the optional overrides of its eq. 2.13
//! parameters and an optional explicit task frame, resolved into a [`PlanTask`] once per call.
//!
//! Built-in kinds (`door_handle`, `drawer_pull`, `kettle_handle`) start from
//! [`TaskDescriptor::builtin`] and take their frame from registering their object model, unless
//! the request gives a frame. `custom` has no built-in values: it needs a `force_axis` and a frame
//! (explicit, or from a `model_id`); θ_max defaults to 30°, τ_min to 0 and F to
//! [`OPERATING_FORCE_N`]. `pick` takes none of these fields.

use crate::error::{Error, Result};
use crate::math::Real;
use crate::task::{
    DEFAULT_THETA_MAX_DEG, ForceAxis, OPERATING_FORCE_N, TaskDescriptor, TaskFrame, TaskKind,
};

/// The request's task fields beyond `kind`; `None` keeps the kind's value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TaskParams {
    /// The object model registered for the task frame and the part labels (a
    /// [`crate::registration::ModelLibrary`] id).
    pub model_id: Option<String>,
    /// θ_max (degrees, as the wire field `theta_max_deg`), in (0, 90].
    pub theta_max_deg: Option<Real>,
    /// τ_min (N·m), ≥ 0.
    pub tau_min_nm: Option<Real>,
    /// F of τ = F·R (N), > 0.
    pub applied_force_n: Option<Real>,
    pub force_axis: Option<ForceAxis>,
    /// The task frame in the cloud's frame; registration is skipped when given.
    pub frame: Option<TaskFrame>,
}

impl TaskParams {
    fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// A functional task ready to plan: what it asks of a grasp and where its frame comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanTask {
    pub kind: TaskKind,
    pub descriptor: TaskDescriptor,
    /// The request's explicit frame (cloud frame); `None`: register `descriptor.model_id`.
    pub frame: Option<TaskFrame>,
}

/// The largest θ_max a request may set (degrees): a force at a right angle to the task's does
/// nothing for it.
pub const MAX_THETA_MAX_DEG: Real = 90.0;

/// Resolves `kind` with `params`: `None` for `pick`, an error naming the field for anything out
/// of range or missing.
pub fn resolve_task(kind: TaskKind, params: &TaskParams) -> Result<Option<PlanTask>> {
    let mut descriptor = match (kind, kind.functional()) {
        (TaskKind::Pick, _) => {
            if !params.is_empty() {
                return Err(Error::invalid(
                    "task",
                    "`pick` takes no task parameters (model_id, theta_max_deg, tau_min_nm, \
                     applied_force_n, force_axis, frame); use a functional kind or `custom`",
                ));
            }
            return Ok(None);
        }
        (_, Some(functional)) => TaskDescriptor::builtin(functional),
        (_, None) => {
            let force_axis = params.force_axis.ok_or_else(|| {
                Error::invalid(
                    "task.force_axis",
                    format!(
                        "a custom task needs one of {}",
                        ForceAxis::ALL.map(ForceAxis::as_str).join(", ")
                    ),
                )
            })?;
            if params.frame.is_none() && params.model_id.is_none() {
                return Err(Error::invalid(
                    "task",
                    "a custom task needs a `frame` or a `model_id` to register",
                ));
            }
            TaskDescriptor {
                model_id: None,
                theta_max: DEFAULT_THETA_MAX_DEG.to_radians(),
                tau_min: 0.0,
                applied_force: OPERATING_FORCE_N,
                force_axis,
            }
        }
    };
    let TaskParams {
        model_id,
        theta_max_deg,
        tau_min_nm,
        applied_force_n,
        force_axis,
        frame,
    } = params.clone();
    if let Some(id) = model_id {
        descriptor.model_id = Some(id);
    }
    if let Some(deg) = theta_max_deg {
        // Checked here in degrees so that the message quotes the number the caller sent.
        if !(deg.is_finite() && deg > 0.0 && deg <= MAX_THETA_MAX_DEG) {
            return Err(Error::invalid(
                "task.theta_max_deg",
                format!("must be in (0, {MAX_THETA_MAX_DEG}], got {deg}"),
            ));
        }
        descriptor.theta_max = deg.to_radians();
    }
    if let Some(tau) = tau_min_nm {
        descriptor.tau_min = tau;
    }
    if let Some(f) = applied_force_n {
        descriptor.applied_force = f;
    }
    if let Some(axis) = force_axis {
        descriptor.force_axis = axis;
    }
    descriptor.validate()?;
    Ok(Some(PlanTask {
        kind,
        descriptor,
        frame,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::FunctionalKind;

    #[test]
    fn builtin_kinds_resolve_with_overrides_and_pick_takes_none() {
        assert_eq!(
            resolve_task(TaskKind::Pick, &TaskParams::default()).unwrap(),
            None
        );
        let with_theta = TaskParams {
            theta_max_deg: Some(20.0),
            ..TaskParams::default()
        };
        assert!(resolve_task(TaskKind::Pick, &with_theta).is_err());
        let door = resolve_task(
            TaskKind::Functional(FunctionalKind::DoorHandle),
            &with_theta,
        )
        .unwrap()
        .unwrap();
        assert!((door.descriptor.theta_max.to_degrees() - 20.0).abs() < 1e-12);
        assert_eq!(door.descriptor.model_id.as_deref(), Some("door_lever"));
        assert_eq!(door.descriptor.force_axis, ForceAxis::Closing);
        assert!(door.frame.is_none());
    }

    #[test]
    fn out_of_range_and_missing_fields_name_themselves() {
        for deg in [0.0, -5.0, 90.5, Real::NAN] {
            let p = TaskParams {
                theta_max_deg: Some(deg),
                ..TaskParams::default()
            };
            let msg = resolve_task(TaskKind::Functional(FunctionalKind::KettleHandle), &p)
                .unwrap_err()
                .to_string();
            assert!(
                msg.contains("theta_max_deg") && msg.contains("(0, 90]"),
                "{msg}"
            );
        }
        let p = TaskParams {
            theta_max_deg: Some(90.0),
            ..TaskParams::default()
        };
        assert!(resolve_task(TaskKind::Functional(FunctionalKind::KettleHandle), &p).is_ok());
        let msg = resolve_task(TaskKind::Custom, &TaskParams::default())
            .unwrap_err()
            .to_string();
        assert!(msg.contains("force_axis"), "{msg}");
        let no_frame = TaskParams {
            force_axis: Some(ForceAxis::Retract),
            ..TaskParams::default()
        };
        let msg = resolve_task(TaskKind::Custom, &no_frame)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("frame") && msg.contains("model_id"), "{msg}");
        let negative = TaskParams {
            tau_min_nm: Some(-1.0),
            ..TaskParams::default()
        };
        assert!(resolve_task(TaskKind::Functional(FunctionalKind::DoorHandle), &negative).is_err());
        let msg = "sideways".parse::<ForceAxis>().unwrap_err().to_string();
        assert!(msg.contains("sideways") && msg.contains("retract"), "{msg}");
    }
}
