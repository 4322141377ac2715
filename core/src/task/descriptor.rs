//! Task constraints (eq. 2.13, the paper's Fig. 4 motion filtering): a grasp serves a task when
//! the force it can apply points within θ_max of the task's required direction, when the torque
//! it produces about the task's rotation axis, τ = F·R, reaches τ_min, and when it holds the
//! functional part of the object (the lever, not the door leaf).
//!
//! Tasks are data ([`TaskDescriptor`]); the built-in ones are documented constants below, and a
//! custom one carries the same fields.

use crate::error::{Error, Result};
use crate::grasp::Grasp;
use crate::math::{Real, UnitVector, Vector};
use crate::task::{FunctionalKind, TaskFrame};

/// Default permitted deviation θ_max between f_j and f_req (the paper's; DESIGN.md §4 stage 11).
pub const DEFAULT_THETA_MAX_DEG: Real = 30.0;

/// Force a person may need to operate a control: 5 lbf = 22.2 N, the ADA Standards for
/// Accessible Design (2010) §309.4 limit for operable parts; used as the applied force F of the
/// door lever and the drawer pull (a UR5 with a 2F-85 applies it easily: 20–235 N grip force).
pub const OPERATING_FORCE_N: Real = 22.2;

/// Torque that turns a residential door lever's latch: ~1 N·m (EN 1906 grade 2–3 lever
/// return springs are rated below 1 N·m). With F = 22.2 N the lever arm must be ≥ 45 mm.
pub const DOOR_LEVER_TORQUE_NM: Real = 1.0;

/// Weight of a full 1.5 l kettle, ≈ 1.5 kg × 9.81 m/s², the force the lift must carry.
pub const KETTLE_LIFT_FORCE_N: Real = 15.0;

crate::named_enum! {
    /// Which axis of the grasp frame carries the task's force (grasp frame of DESIGN.md §2: x
    /// closing, y along the pads, z approach).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum ForceAxis: "task force_axis" {
        /// ±x: the pads push along the closing direction (pressing a lever down between them).
        /// Sign-free, since a parallel gripper pushes either way and T ≡ T·Rz(π).
        Closing = "closing",
        /// ±y: friction along the pads carries the load (lifting a handle bar held across).
        Pads = "pads",
        /// −z: the gripper pulls back along its approach (pulling a drawer out).
        Retract = "retract",
    }
}

impl ForceAxis {
    fn direction(self, grasp: &Grasp) -> (Vector, bool) {
        let r = grasp.pose.rotation;
        match self {
            ForceAxis::Closing => (r * Vector::x(), true),
            ForceAxis::Pads => (r * Vector::y(), true),
            ForceAxis::Retract => (-(r * Vector::z()), false),
        }
    }
}

/// What a task asks of a grasp (eq. 2.13's parameters), independent of where the object is.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskDescriptor {
    /// The object model whose registration gives the task frame and part labels, if any.
    pub model_id: Option<String>,
    /// θ_max (rad), in (0, π/2].
    pub theta_max: Real,
    /// τ_min (N·m), ≥ 0; 0 turns the torque test off.
    pub tau_min: Real,
    /// F (N) of τ = F·R.
    pub applied_force: Real,
    pub force_axis: ForceAxis,
}

impl TaskDescriptor {
    /// The built-in descriptor of a functional task, for the matching object model.
    pub fn builtin(kind: FunctionalKind) -> Self {
        let theta_max = DEFAULT_THETA_MAX_DEG.to_radians();
        match kind {
            FunctionalKind::DoorHandle => Self {
                model_id: Some("door_lever".into()),
                theta_max,
                tau_min: DOOR_LEVER_TORQUE_NM,
                applied_force: OPERATING_FORCE_N,
                force_axis: ForceAxis::Closing,
            },
            // Pulling and lifting are translations: no rotation axis, no lever arm, so τ_min = 0;
            // what they need is the direction (and the functional part).
            FunctionalKind::DrawerPull => Self {
                model_id: Some("drawer_pull".into()),
                theta_max,
                tau_min: 0.0,
                applied_force: OPERATING_FORCE_N,
                force_axis: ForceAxis::Retract,
            },
            FunctionalKind::KettleHandle => Self {
                model_id: Some("kettle".into()),
                theta_max,
                tau_min: 0.0,
                applied_force: KETTLE_LIFT_FORCE_N,
                force_axis: ForceAxis::Pads,
            },
        }
    }

    pub fn validate(&self) -> Result<()> {
        if !(self.theta_max.is_finite()
            && self.theta_max > 0.0
            && self.theta_max <= std::f64::consts::FRAC_PI_2)
        {
            return Err(Error::invalid(
                "task theta_max_deg",
                format!("must be in (0, 90], got {}", self.theta_max.to_degrees()),
            ));
        }
        if !(self.tau_min.is_finite() && self.tau_min >= 0.0) {
            return Err(Error::invalid(
                "task tau_min",
                format!("must be ≥ 0 N·m, got {}", self.tau_min),
            ));
        }
        if !(self.applied_force.is_finite() && self.applied_force > 0.0) {
            return Err(Error::invalid(
                "task applied_force",
                format!("must be > 0 N, got {}", self.applied_force),
            ));
        }
        Ok(())
    }
}

/// Why a grasp fails the task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskFailure {
    /// ∠(f_j, f_req) ≥ θ_max.
    Direction,
    /// τ_j = F·R < τ_min.
    Torque,
    /// The grasp does not hold the functional part.
    Part,
}

/// How one grasp relates to the task: the numbers the response explains itself with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskAssessment {
    /// ∠(f_j, f_req) (rad).
    pub force_angle: Real,
    /// Lever arm R (m) from the grasp to the rotation axis; 0 without an axis.
    pub lever_arm: Real,
    /// τ_j = F·R (N·m).
    pub torque: Real,
    /// Task feasibility in [0, 1]: 1 at f_j = f_req, falling linearly to 0 at θ_max.
    pub feasibility: Real,
    pub failure: Option<TaskFailure>,
}

/// Checks eq. 2.13 for `grasp` against `frame` (both in the same frame). `on_functional_part`
/// says whether the grasp holds the functional part (from the registered model's part labels);
/// it is checked last, after the direction and the torque, so each grasp counts under the first
/// reason it fails.
pub fn assess(
    grasp: &Grasp,
    descriptor: &TaskDescriptor,
    frame: &TaskFrame,
    on_functional_part: bool,
) -> TaskAssessment {
    let (f, sign_free) = descriptor.force_axis.direction(grasp);
    let cos = f.dot(&frame.force_direction);
    let cos = if sign_free { cos.abs() } else { cos };
    let force_angle = cos.clamp(-1.0, 1.0).acos();
    let lever_arm = frame.rotation_axis.map_or(0.0, |axis| {
        lever_arm(&grasp.pose.translation.vector, frame, &axis)
    });
    let torque = descriptor.applied_force * lever_arm;
    let failure = if force_angle >= descriptor.theta_max {
        Some(TaskFailure::Direction)
    } else if torque < descriptor.tau_min {
        Some(TaskFailure::Torque)
    } else if !on_functional_part {
        Some(TaskFailure::Part)
    } else {
        None
    };
    TaskAssessment {
        force_angle,
        lever_arm,
        torque,
        feasibility: (1.0 - force_angle / descriptor.theta_max).max(0.0),
        failure,
    }
}

/// Distance from `p` to the axis through `frame.origin` along `axis`.
fn lever_arm(p: &Vector, frame: &TaskFrame, axis: &UnitVector) -> Real {
    let r = p - frame.origin.coords;
    (r - axis.into_inner() * r.dot(axis)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Point, Pose, Rotation};

    /// The door frame of the tests: spindle along −y through the origin, press down.
    fn door() -> TaskFrame {
        TaskFrame {
            origin: Point::origin(),
            rotation_axis: Some(-Vector::y_axis()),
            force_direction: -Vector::z_axis(),
        }
    }

    /// A grasp at `(x, 0, 0)` approaching along +y (towards the door), closing axis turned
    /// `tilt_deg` away from vertical about the approach.
    fn lever_grasp(x: Real, tilt_deg: Real) -> Grasp {
        let tilt = tilt_deg.to_radians();
        let closing = Vector::new(tilt.sin(), 0.0, tilt.cos());
        let approach = Vector::y();
        let y = approach.cross(&closing);
        let rotation = Rotation::from_matrix(&crate::math::na::Matrix3::from_columns(&[
            closing, y, approach,
        ]));
        Grasp {
            pose: Pose::from_parts(Vector::new(x, 0.0, 0.0).into(), rotation),
            width: 0.03,
            score: 0.9,
        }
    }

    #[test]
    fn direction_within_theta_max_passes_and_beyond_fails() {
        let d = TaskDescriptor::builtin(FunctionalKind::DoorHandle);
        let ok = assess(&lever_grasp(-0.10, 10.0), &d, &door(), true);
        assert_eq!(ok.failure, None, "{ok:?}");
        assert!((ok.force_angle.to_degrees() - 10.0).abs() < 1e-9);
        assert!((ok.torque - 0.10 * OPERATING_FORCE_N).abs() < 1e-9);
        assert!((ok.feasibility - (1.0 - 10.0 / 30.0)).abs() < 1e-9);
        let bad = assess(&lever_grasp(-0.10, 45.0), &d, &door(), true);
        assert_eq!(bad.failure, Some(TaskFailure::Direction), "{bad:?}");
        // The closing axis is sign-free: the grasp turned by π about its approach is the same.
        let flipped = lever_grasp(-0.10, 190.0);
        assert_eq!(assess(&flipped, &d, &door(), true).failure, None);
    }

    #[test]
    fn a_grasp_near_the_rotation_axis_fails_on_torque() {
        let d = TaskDescriptor::builtin(FunctionalKind::DoorHandle);
        // 3 cm from the spindle: τ = 22.2 N × 0.03 m = 0.67 N·m < 1 N·m.
        let near = assess(&lever_grasp(-0.03, 0.0), &d, &door(), true);
        assert_eq!(near.failure, Some(TaskFailure::Torque), "{near:?}");
        assert!((near.lever_arm - 0.03).abs() < 1e-12);
        // Moving along the axis does not change the lever arm.
        let mut along = lever_grasp(-0.10, 0.0);
        along.pose.translation.vector.y = -0.2;
        assert!((assess(&along, &d, &door(), true).lever_arm - 0.10).abs() < 1e-12);
    }

    #[test]
    fn a_grasp_off_the_functional_part_fails_on_part() {
        let d = TaskDescriptor::builtin(FunctionalKind::DoorHandle);
        let leaf = assess(&lever_grasp(-0.10, 0.0), &d, &door(), false);
        assert_eq!(leaf.failure, Some(TaskFailure::Part));
    }

    #[test]
    fn retract_is_signed_and_pads_are_not() {
        let drawer = TaskFrame {
            origin: Point::origin(),
            rotation_axis: None,
            force_direction: -Vector::y_axis(),
        };
        let d = TaskDescriptor::builtin(FunctionalKind::DrawerPull);
        // Approaching the front along +y, pulling back along −y: aligned.
        let pull = lever_grasp(0.0, 0.0);
        let a = assess(&pull, &d, &drawer, true);
        assert_eq!(a.failure, None);
        assert_eq!(a.torque, 0.0);
        // Approaching from behind (along −y) would push the drawer in.
        let mut push = pull;
        push.pose.rotation =
            Rotation::from_axis_angle(&Vector::z_axis(), std::f64::consts::PI) * push.pose.rotation;
        assert_eq!(
            assess(&push, &d, &drawer, true).failure,
            Some(TaskFailure::Direction)
        );

        let kettle = TaskFrame {
            origin: Point::origin(),
            rotation_axis: None,
            force_direction: Vector::z_axis(),
        };
        let k = TaskDescriptor::builtin(FunctionalKind::KettleHandle);
        // Closing horizontally across a vertical bar, pads' y axis vertical either way up.
        let rotation = Rotation::from_matrix(&crate::math::na::Matrix3::from_columns(&[
            Vector::x(),
            -Vector::z(),
            Vector::y(),
        ]));
        let g = Grasp {
            pose: Pose::from_parts(Vector::zeros().into(), rotation),
            width: 0.03,
            score: 1.0,
        };
        assert_eq!(assess(&g, &k, &kettle, true).failure, None);
    }

    #[test]
    fn descriptors_validate_their_ranges() {
        let mut d = TaskDescriptor::builtin(FunctionalKind::DoorHandle);
        d.validate().unwrap();
        d.theta_max = 100.0_f64.to_radians();
        assert!(d.validate().is_err());
        d.theta_max = 0.0;
        assert!(d.validate().is_err());
        d.theta_max = 0.5;
        d.tau_min = -1.0;
        assert!(d.validate().is_err());
        d.tau_min = 1.0;
        d.applied_force = Real::NAN;
        assert!(d.validate().is_err());
    }
}
