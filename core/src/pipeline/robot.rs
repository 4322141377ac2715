//! The robot part of `/plan` (DESIGN.md §3, §4 stage 13): the request's robot (where the camera
//! sits relative to the UR5 base, the arm's current joints, the tool offset) and the reachability
//! check that attaches a joint solution, energy (eq. 3.2) and duration to each returned grasp.

use crate::error::{Error, Result};
use crate::math::{Pose, Real, Rotation, na};
use crate::robot::{
    Joints, MAX_RETURNED_RATE_HZ, MIN_RETURNED_RATE_HZ, PickTrajectoryConfig, RobotModel,
    SampledTrajectory, pick_energy, plan_pick,
};

/// Largest accepted tool offset (m): a gripper longer than half a metre is not a parallel-jaw
/// gripper on a UR5 (the arm's last link is 0.08 m, its reach 0.85 m).
pub const MAX_TCP_OFFSET: Real = 0.5;

/// Bound on `trajectory_rate_hz × max_grasps` (Hz·grasps) when trajectories are returned. With
/// the UR5's limits a pick lasts at most ~15.5 s (two quintics over at most 4π rad each at
/// π rad/s and 1.4 rad/s², 7.5 s apiece, plus the 0.5 s close), so a response carries at most
/// ~15.5 × 5000 ≈ 78 000 samples (13 numbers each: ≈ 8 MB of protobuf doubles); a typical 4–5 s
/// pick at the default 100 Hz × 10 grasps is ~4 500 samples (≈ 0.5 MB).
pub const MAX_TRAJECTORY_RATE_BUDGET: Real = 5000.0;

/// The base frame of a UR arm in `ur_description` and the ROS 2 driver.
pub const DEFAULT_BASE_FRAME_ID: &str = "base_link";

/// The robot a `/plan` request plans for.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotRequest {
    /// Whether `/plan` checks the robot at all: off, grasps are returned without reachability
    /// filter, joints, energy or trajectory (a cell with another arm plans its own motion).
    pub enabled: bool,
    /// The name of the robot base frame `camera_to_base` maps into (ROS's `base_link` for a UR
    /// arm).
    pub base_frame_id: String,
    /// Maps camera-frame points into the robot base frame.
    pub camera_to_base: Pose,
    /// The arm's current joints: the trajectory starts here and the nearest IK solution to it
    /// is chosen.
    pub joint_state: Joints,
    /// Flange-to-TCP distance along the flange z axis (m); `None` keeps the default 0.145.
    pub tcp_offset: Option<Real>,
    /// Return each grasp's trajectory sampled at this rate (Hz, in [1, 1000]); `None` returns
    /// none.
    pub trajectory_rate_hz: Option<Real>,
}

/// The default camera (DESIGN.md §1): 0.75 m above the base plane at (0.45, 0, 0.75), looking
/// straight down; rows (0, −1, 0 | 0.45), (−1, 0, 0 | 0), (0, 0, −1 | 0.75).
pub fn default_camera_to_base() -> Pose {
    let r = na::Matrix3::new(0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    Pose::from_parts(
        na::Translation3::new(0.45, 0.0, 0.75),
        Rotation::from_matrix(&r),
    )
}

impl Default for RobotRequest {
    fn default() -> Self {
        Self {
            enabled: true,
            base_frame_id: DEFAULT_BASE_FRAME_ID.to_owned(),
            camera_to_base: default_camera_to_base(),
            joint_state: RobotModel::ur5().standby,
            tcp_offset: None,
            trajectory_rate_hz: None,
        }
    }
}

impl RobotRequest {
    pub fn validate(&self) -> Result<()> {
        let model = RobotModel::ur5();
        for (i, &q) in self.joint_state.iter().enumerate() {
            let (lo, hi) = (model.joint_min[i], model.joint_max[i]);
            if !(q.is_finite() && q >= lo && q <= hi) {
                return Err(Error::invalid(
                    format!("robot.joint_state[{i}]"),
                    format!("{q} rad is outside the joint limits [{lo}, {hi}]"),
                ));
            }
        }
        if self.base_frame_id.len() > crate::pipeline::MAX_FRAME_ID_BYTES {
            return Err(Error::invalid(
                "robot.base_frame_id",
                format!(
                    "at most {} bytes, got {}",
                    crate::pipeline::MAX_FRAME_ID_BYTES,
                    self.base_frame_id.len()
                ),
            ));
        }
        if let Some(offset) = self.tcp_offset
            && !(offset.is_finite() && offset > 0.0 && offset <= MAX_TCP_OFFSET)
        {
            return Err(Error::invalid(
                "robot.tcp_offset",
                format!("must be in (0, {MAX_TCP_OFFSET}] m, got {offset}"),
            ));
        }
        if let Some(rate) = self.trajectory_rate_hz
            && !(rate.is_finite() && (MIN_RETURNED_RATE_HZ..=MAX_RETURNED_RATE_HZ).contains(&rate))
        {
            return Err(Error::invalid(
                "robot.trajectory_rate_hz",
                format!(
                    "must be in [{MIN_RETURNED_RATE_HZ}, {MAX_RETURNED_RATE_HZ}] Hz, got {rate}"
                ),
            ));
        }
        let pose = &self.camera_to_base;
        let finite = pose.translation.vector.iter().all(|v| v.is_finite())
            && pose.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(Error::invalid("robot.camera_to_base", "must be finite"));
        }
        Ok(())
    }

    /// The UR5 with this request's tool offset.
    pub fn model(&self) -> RobotModel {
        let model = RobotModel::ur5();
        match self.tcp_offset {
            Some(offset) => model.with_tcp_offset(offset),
            None => model,
        }
    }
}

/// What the robot check attaches to a returned grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotPlan {
    /// The grasp's TCP pose in the robot base frame (`camera_to_base` × the cloud-frame pose).
    pub tcp_in_base: Pose,
    /// The IK solution that puts the TCP on the grasp (nearest to the pre-grasp solution).
    pub joints: Joints,
    /// E of eq. 3.2 over start → pre-grasp → grasp → close (J).
    pub energy_j: Real,
    pub duration_s: Real,
    /// max_k |τ_i(k)| per joint (N·m).
    pub peak_torque_nm: [Real; 6],
    /// The trajectory at the request's `trajectory_rate_hz`, when one was asked for.
    pub trajectory: Option<SampledTrajectory>,
}

/// Plans the pick of a camera-frame grasp pose; `Ok(None)` when the UR5 cannot reach it.
pub fn plan_grasp(
    robot: &RobotRequest,
    model: &RobotModel,
    grasp_in_camera: &Pose,
) -> Result<Option<RobotPlan>> {
    let in_base = robot.camera_to_base * grasp_in_camera;
    let Some(plan) = plan_pick(
        model,
        &in_base,
        &robot.joint_state,
        &PickTrajectoryConfig::default(),
    )?
    else {
        return Ok(None);
    };
    let energy = pick_energy(model, &plan.trajectory);
    let trajectory = robot
        .trajectory_rate_hz
        .map(|rate| plan.trajectory.resample(rate))
        .transpose()?;
    Ok(Some(RobotPlan {
        tcp_in_base: in_base,
        joints: plan.grasp.joints,
        energy_j: energy.energy_j,
        duration_s: energy.duration_s,
        peak_torque_nm: energy.peak_torque_nm,
        trajectory,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Point, pose_from_row_major};
    use crate::robot::tcp_pose;

    #[test]
    fn default_camera_matches_the_spec_rows() {
        let rows = [
            0.0, -1.0, 0.0, 0.45, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.75, 0.0, 0.0, 0.0, 1.0,
        ];
        let spec = pose_from_row_major(&rows).unwrap();
        let p = Point::new(0.1, 0.2, 0.7);
        let d = (spec * p - default_camera_to_base() * p).norm();
        assert!(d < 1e-12, "{d}");
        // A point 0.7 m in front of the camera is 0.05 m above the base plane.
        assert!(((default_camera_to_base() * p).z - 0.05).abs() < 1e-12);
    }

    #[test]
    fn validate_names_the_bad_field() {
        let ok = RobotRequest::default();
        assert!(ok.validate().is_ok());
        let mut r = ok.clone();
        r.joint_state[3] = Real::NAN;
        assert!(
            r.validate()
                .unwrap_err()
                .to_string()
                .contains("joint_state[3]")
        );
        let mut r = ok.clone();
        r.joint_state[0] = 7.0;
        assert!(
            r.validate()
                .unwrap_err()
                .to_string()
                .contains("joint_state[0]")
        );
        for bad in [0.0, -0.1, 0.6, Real::INFINITY] {
            let r = RobotRequest {
                tcp_offset: Some(bad),
                ..ok.clone()
            };
            let msg = r.validate().unwrap_err().to_string();
            assert!(msg.contains("tcp_offset"), "{msg}");
        }
        let r = RobotRequest {
            tcp_offset: Some(0.2),
            ..ok.clone()
        };
        assert!(r.validate().is_ok());
        let r = RobotRequest {
            base_frame_id: "b".repeat(300),
            ..ok.clone()
        };
        assert_eq!(
            r.validate().unwrap_err().field(),
            Some("robot.base_frame_id")
        );
        for bad in [0.0, 0.99, 1000.1, Real::NAN] {
            let r = RobotRequest {
                trajectory_rate_hz: Some(bad),
                ..ok.clone()
            };
            let msg = r.validate().unwrap_err().to_string();
            assert!(msg.contains("trajectory_rate_hz"), "{msg}");
        }
    }

    #[test]
    fn a_grasp_below_the_camera_is_reached_and_far_ones_are_not() {
        let robot = RobotRequest::default();
        let model = robot.model();
        // Camera frame: 0.65 m ahead of the camera, approach along the camera's +z (downwards).
        let grasp = Pose::translation(0.0, 0.0, 0.65);
        let plan = plan_grasp(&robot, &model, &grasp).unwrap().unwrap();
        let reached = tcp_pose(&model, &plan.joints);
        let want = robot.camera_to_base * grasp;
        assert!((reached.translation.vector - want.translation.vector).norm() < 1e-6);
        assert!(reached.rotation.angle_to(&want.rotation) < 1e-6);
        assert!(plan.energy_j > 0.0 && plan.duration_s > 0.5);
        assert!(plan.trajectory.is_none());
        let sampled = RobotRequest {
            trajectory_rate_hz: Some(50.0),
            ..robot.clone()
        };
        let with = plan_grasp(&sampled, &model, &grasp).unwrap().unwrap();
        let traj = with.trajectory.as_ref().unwrap();
        assert_eq!(traj.positions[0], robot.joint_state);
        assert_eq!(traj.positions.last(), Some(&with.joints));
        assert_eq!(traj.times_s.last().copied(), Some(with.duration_s));
        assert_eq!(with.energy_j, plan.energy_j);
        let far = Pose::translation(3.0, 0.0, 0.65);
        assert!(plan_grasp(&robot, &model, &far).unwrap().is_none());
    }
}
