//! The task frame of eq. 2.13: where the task's force must point and what it turns about.

use crate::error::{Error, Result};
use crate::math::{Point, Pose, Real, UnitVector, Vector};

/// Vectors whose every component is within this of zero have no direction: a zero-length axis or
/// force direction is refused rather than normalized into noise. The rule is per component, not
/// on the norm, so that the REST contract can state it exactly (as for a plane's normal).
pub const MIN_DIRECTION_COMPONENT: Real = 1e-9;

/// What the task needs from a grasp, in the object frame (eq. 2.13's f_req and rotation axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskFrame {
    /// A point on the rotation axis; for a task without one, the functional part's center.
    pub origin: Point,
    /// The axis the functional part turns about (the door lever's spindle); `None` for a pure
    /// translation (pulling a drawer, lifting a kettle), where no lever arm applies.
    pub rotation_axis: Option<UnitVector>,
    /// The direction the gripper must push or pull the functional part in.
    pub force_direction: UnitVector,
}

impl TaskFrame {
    /// The same frame seen from the parent frame of `pose`.
    pub fn transformed(&self, pose: &Pose) -> Self {
        Self {
            origin: pose * self.origin,
            rotation_axis: self.rotation_axis.map(|a| pose.rotation * a),
            force_direction: pose.rotation * self.force_direction,
        }
    }
}

/// A task frame from untrusted numbers: a finite origin, a nonzero force direction and, when
/// given, a nonzero rotation axis (both normalized).
pub fn task_frame(
    origin: Point,
    force_direction: Vector,
    rotation_axis: Option<Vector>,
) -> Result<TaskFrame> {
    if !origin.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid(
            "task.frame.origin",
            format!("must be finite, got {:?}", origin.coords.as_slice()),
        ));
    }
    let direction = |field: &str, v: Vector| -> Result<UnitVector> {
        let largest = v.amax();
        if !(v.iter().all(|c| c.is_finite()) && largest > MIN_DIRECTION_COMPONENT) {
            return Err(Error::invalid(
                field,
                format!(
                    "must be a finite vector of nonzero length, got [{}, {}, {}]",
                    v.x, v.y, v.z
                ),
            ));
        }
        // Divided by the largest component first, so that |v| stays finite for components
        // near f64::MAX.
        let scaled = v / largest;
        Ok(UnitVector::new_unchecked(scaled / scaled.norm()))
    };
    Ok(TaskFrame {
        origin,
        force_direction: direction("task.frame.force_direction", force_direction)?,
        rotation_axis: rotation_axis
            .map(|a| direction("task.frame.rotation_axis", a))
            .transpose()?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{ForceAxis, TaskKind, TaskParams, resolve_task};

    #[test]
    fn directions_are_judged_per_component_and_huge_ones_normalize() {
        let tiny = MIN_DIRECTION_COMPONENT;
        assert!(task_frame(Point::origin(), Vector::new(tiny, tiny, 0.0), None).is_err());
        let f = task_frame(Point::origin(), Vector::new(2.0 * tiny, 0.0, 0.0), None).unwrap();
        assert!((f.force_direction.x - 1.0).abs() < 1e-12);
        let huge = Vector::new(f64::MAX, f64::MAX, 0.0);
        let f = task_frame(Point::origin(), Vector::z(), Some(huge)).unwrap();
        let axis = f.rotation_axis.unwrap();
        assert!(
            (axis.x - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12,
            "{axis:?}"
        );
    }

    #[test]
    fn frames_refuse_zero_length_directions_and_normalize_the_rest() {
        let msg = task_frame(Point::origin(), Vector::zeros(), None)
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("force_direction") && msg.contains("nonzero"),
            "{msg}"
        );
        let msg = task_frame(Point::origin(), Vector::z(), Some(Vector::zeros()))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("rotation_axis"), "{msg}");
        assert!(task_frame(Point::new(Real::NAN, 0.0, 0.0), Vector::z(), None).is_err());
        let f = task_frame(Point::origin(), Vector::new(0.0, 0.0, 2.0), None).unwrap();
        assert!((f.force_direction.into_inner() - Vector::z()).norm() < 1e-15);
        let custom = TaskParams {
            force_axis: Some(ForceAxis::Pads),
            frame: Some(f),
            ..TaskParams::default()
        };
        let t = resolve_task(TaskKind::Custom, &custom).unwrap().unwrap();
        assert_eq!(t.descriptor.tau_min, 0.0);
        assert_eq!(t.frame, Some(f));
    }
}
