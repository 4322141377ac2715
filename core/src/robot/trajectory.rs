//! The pick motion of DESIGN.md §3: start (standby or the current joint state) → pre-grasp
//! (the grasp pose moved back along its −z approach axis) → grasp → gripper close (a dwell at
//! rest), as joint-space segments with a quintic time scaling
//! s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero velocity and acceleration at both ends), sampled at 1 kHz
//! (the rate of the paper's eq. 3.2).
//!
//! Per segment of joint displacement Δ the peaks are |q̇| = (15/8)|Δ|/T at τ = ½ and
//! |q̈| = (10/√3)|Δ|/T² at τ = (3 − √3)/6, so the shortest duration honouring the model's
//! speed and acceleration limits is T = max_i max(15/8 |Δ_i| / v_max, √(10/√3 |Δ_i| / a_max)),
//! rounded up to whole samples (a longer T only lowers the peaks).

use crate::error::{Error, Result};
use crate::math::{Pose, Real};
use crate::robot::ik::{IkSolution, inverse_tcp, nearest_solution};
use crate::robot::ur5::{Joints, RobotModel};

/// Peak of ds/dτ of the quintic.
pub const QUINTIC_PEAK_VELOCITY: Real = 15.0 / 8.0;
/// Peak of |d²s/dτ²| of the quintic, 10/√3.
pub const QUINTIC_PEAK_ACCELERATION: Real = 5.773_502_691_896_258;
/// Upper bound on the samples of one trajectory (two minutes at 1 kHz): keeps buffers bounded.
pub const MAX_TRAJECTORY_SAMPLES: usize = 120_000;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PickTrajectoryConfig {
    /// How far the pre-grasp sits behind the grasp along the grasp's −z (m); default 0.10.
    pub approach_distance: Real,
    /// Time the arm rests at the grasp while the gripper closes (s). Default 0.5 s: a
    /// Robotiq 2F-85 closes its 85 mm stroke in about 0.55 s at its top speed of 150 mm/s.
    pub close_dwell_s: Real,
    /// Sampling rate (Hz); the paper records torques and speeds at 1 kHz.
    pub sample_rate_hz: Real,
}

impl Default for PickTrajectoryConfig {
    fn default() -> Self {
        Self {
            approach_distance: 0.10,
            close_dwell_s: 0.5,
            sample_rate_hz: 1000.0,
        }
    }
}

impl PickTrajectoryConfig {
    pub fn validate(&self) -> Result<()> {
        let checks = [
            ("approach_distance", self.approach_distance, 0.0, 1.0, "m"),
            ("close_dwell_s", self.close_dwell_s, 0.0, 10.0, "s"),
            ("sample_rate_hz", self.sample_rate_hz, 10.0, 10_000.0, "Hz"),
        ];
        for (name, v, lo, hi, unit) in checks {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(Error::invalid(
                    format!("trajectory.{name}"),
                    format!("{v} {unit} is outside [{lo}, {hi}]"),
                ));
            }
        }
        Ok(())
    }
}

crate::named_enum! {
    /// The phases of a pick motion, in the order the arm runs them.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum SegmentKind: "trajectory segment" {
        ToPreGrasp = "to_pre_grasp",
        Approach = "approach",
        Close = "close",
    }
}

/// Samples `start..start + len` of a [`JointTrajectory`] belong to this segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub kind: SegmentKind,
    pub start: usize,
    pub len: usize,
    pub duration_s: Real,
}

/// Joint positions, velocities and accelerations at t_k = k·dt, k = 0..len.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointTrajectory {
    pub dt: Real,
    pub positions: Vec<Joints>,
    pub velocities: Vec<Joints>,
    pub accelerations: Vec<Joints>,
    pub segments: Vec<Segment>,
}

impl JointTrajectory {
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// t_last − t_0 (s).
    pub fn duration_s(&self) -> Real {
        self.len().saturating_sub(1) as Real * self.dt
    }

    fn push(&mut self, q: Joints, qd: Joints, qdd: Joints) {
        self.positions.push(q);
        self.velocities.push(qd);
        self.accelerations.push(qdd);
    }
}

/// Everything the pipeline reports for one grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct PickPlan {
    pub pre_grasp: IkSolution,
    pub grasp: IkSolution,
    pub trajectory: JointTrajectory,
}

/// Shortest whole number of samples for a quintic from `from` to `to` within the limits.
pub fn quintic_samples(model: &RobotModel, from: &Joints, to: &Joints, dt: Real) -> usize {
    let duration = from
        .iter()
        .zip(to)
        .map(|(a, b)| {
            let delta = (b - a).abs();
            (QUINTIC_PEAK_VELOCITY * delta / model.max_joint_speed)
                .max((QUINTIC_PEAK_ACCELERATION * delta / model.max_joint_acceleration).sqrt())
        })
        .fold(0.0, Real::max);
    // The tiny slack keeps an exact multiple of dt from rounding up a whole sample.
    (duration / dt - 1e-9).ceil().max(0.0) as usize
}

/// Samples k = 0..n−1 of the quintic from `from` to `to` over n·dt seconds (the end point is
/// the next segment's first sample).
pub fn quintic_segment(from: &Joints, to: &Joints, n: usize, dt: Real, out: &mut JointTrajectory) {
    if n == 0 {
        return;
    }
    let duration = n as Real * dt;
    let delta: Joints = std::array::from_fn(|i| to[i] - from[i]);
    for k in 0..n {
        let tau = k as Real / n as Real;
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let ds = 30.0 * t2 * (1.0 - tau) * (1.0 - tau) / duration;
        let dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (duration * duration);
        out.push(
            std::array::from_fn(|i| from[i] + delta[i] * s),
            std::array::from_fn(|i| delta[i] * ds),
            std::array::from_fn(|i| delta[i] * dds),
        );
    }
}

/// Plans the pick of a grasp whose TCP pose `grasp_tcp` is given in the robot base frame,
/// starting at joint state `start`. `Ok(None)` when the pre-grasp or the grasp has no IK
/// solution (out of reach or outside the joint limits); errors for invalid inputs.
pub fn plan_pick(
    model: &RobotModel,
    grasp_tcp: &Pose,
    start: &Joints,
    config: &PickTrajectoryConfig,
) -> Result<Option<PickPlan>> {
    config.validate()?;
    for (i, &q) in start.iter().enumerate() {
        let (lo, hi) = (model.joint_min[i], model.joint_max[i]);
        if !(q >= lo && q <= hi) {
            return Err(Error::invalid(
                format!("joint_state[{i}]"),
                format!("{q} is outside the joint limits [{lo}, {hi}]"),
            ));
        }
    }
    let pre_pose = grasp_tcp * Pose::translation(0.0, 0.0, -config.approach_distance);
    let Some(pre) = nearest_solution(&inverse_tcp(model, &pre_pose, start)?, start).copied() else {
        return Ok(None);
    };
    let Some(grasp) =
        nearest_solution(&inverse_tcp(model, grasp_tcp, &pre.joints)?, &pre.joints).copied()
    else {
        return Ok(None);
    };

    let dt = 1.0 / config.sample_rate_hz;
    let n_move = quintic_samples(model, start, &pre.joints, dt);
    let n_approach = quintic_samples(model, &pre.joints, &grasp.joints, dt);
    let n_close = (config.close_dwell_s / dt - 1e-9).ceil().max(0.0) as usize;
    let total = n_move + n_approach + n_close + 1;
    if total > MAX_TRAJECTORY_SAMPLES {
        return Err(Error::invalid(
            "trajectory",
            format!(
                "{total} samples at {} Hz exceed the limit of {MAX_TRAJECTORY_SAMPLES} \
                 (raise the speed or acceleration limits)",
                config.sample_rate_hz
            ),
        ));
    }
    let mut traj = JointTrajectory {
        dt,
        positions: Vec::with_capacity(total),
        velocities: Vec::with_capacity(total),
        accelerations: Vec::with_capacity(total),
        segments: Vec::with_capacity(3),
    };
    let zero = [0.0; 6];
    let parts = [
        (SegmentKind::ToPreGrasp, *start, pre.joints, n_move),
        (SegmentKind::Approach, pre.joints, grasp.joints, n_approach),
    ];
    for (kind, from, to, n) in parts {
        traj.segments.push(Segment {
            kind,
            start: traj.len(),
            len: n,
            duration_s: n as Real * dt,
        });
        quintic_segment(&from, &to, n, dt, &mut traj);
    }
    traj.segments.push(Segment {
        kind: SegmentKind::Close,
        start: traj.len(),
        len: n_close + 1,
        duration_s: n_close as Real * dt,
    });
    for _ in 0..=n_close {
        traj.push(grasp.joints, zero, zero);
    }
    Ok(Some(PickPlan {
        pre_grasp: pre,
        grasp,
        trajectory: traj,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Rotation, Vector};
    use crate::robot::fk::tcp_pose;

    /// A top-down grasp 0.45 m in front of the base, 0.1 m above its plane: z down, the
    /// closing axis along base y.
    pub(crate) fn table_grasp() -> Pose {
        let rot = Rotation::from_axis_angle(&Vector::x_axis(), std::f64::consts::PI);
        Pose::from_parts(crate::math::na::Translation3::new(-0.45, -0.15, 0.10), rot)
    }

    #[test]
    fn pick_respects_limits_and_reaches_every_waypoint() {
        let m = RobotModel::ur5();
        let cfg = PickTrajectoryConfig::default();
        let plan = plan_pick(&m, &table_grasp(), &m.standby, &cfg)
            .unwrap()
            .unwrap();
        let traj = &plan.trajectory;
        assert_eq!(traj.positions.first().unwrap(), &m.standby);
        assert_eq!(traj.positions.last().unwrap(), &plan.grasp.joints);
        for k in 0..traj.len() {
            for i in 0..6 {
                assert!(traj.velocities[k][i].abs() <= m.max_joint_speed + 1e-12);
                assert!(traj.accelerations[k][i].abs() <= m.max_joint_acceleration + 1e-12);
            }
        }
        // The approach segment starts at the pre-grasp: 0.10 m behind the grasp along −z.
        let approach = traj.segments[1];
        let pre = tcp_pose(&m, &traj.positions[approach.start]);
        let grasp = table_grasp();
        let back = grasp.inverse() * crate::math::Point::from(pre.translation.vector);
        assert!(
            (back.coords - Vector::new(0.0, 0.0, -0.10)).norm() < 1e-9,
            "{back}"
        );
        let end = tcp_pose(&m, traj.positions.last().unwrap());
        assert!((end.translation.vector - grasp.translation.vector).norm() < 1e-9);
        // Dwell at rest for the gripper's close.
        let close = traj.segments[2];
        assert_eq!(close.kind, SegmentKind::Close);
        assert!((close.duration_s - 0.5).abs() < 1e-12);
        let total: usize = traj.segments.iter().map(|s| s.len).sum();
        assert_eq!(total, traj.len());
    }

    #[test]
    fn samples_are_consistent_with_finite_differences() {
        let m = RobotModel::ur5();
        let (from, to) = ([0.0; 6], [1.0, -0.5, 0.3, 2.0, -1.0, 0.1]);
        let n = quintic_samples(&m, &from, &to, 1e-3);
        let mut traj = JointTrajectory {
            dt: 1e-3,
            ..Default::default()
        };
        quintic_segment(&from, &to, n, 1e-3, &mut traj);
        for k in 1..n - 1 {
            for i in 0..6 {
                let v = (traj.positions[k + 1][i] - traj.positions[k - 1][i]) / 2e-3;
                let a = (traj.velocities[k + 1][i] - traj.velocities[k - 1][i]) / 2e-3;
                assert!((v - traj.velocities[k][i]).abs() < 1e-5);
                assert!((a - traj.accelerations[k][i]).abs() < 1e-5);
            }
        }
        // The duration is the tightest one: one sample fewer would break a limit.
        let peak_v = QUINTIC_PEAK_VELOCITY * 2.0 / ((n - 1) as Real * 1e-3);
        let peak_a = QUINTIC_PEAK_ACCELERATION * 2.0 / ((n - 1) as Real * 1e-3).powi(2);
        assert!(peak_v > m.max_joint_speed || peak_a > m.max_joint_acceleration);
    }

    #[test]
    fn unreachable_grasp_gives_no_plan_and_bad_inputs_are_errors() {
        let m = RobotModel::ur5();
        let cfg = PickTrajectoryConfig::default();
        let far = Pose::translation(2.0, 0.0, 0.3);
        assert!(plan_pick(&m, &far, &m.standby, &cfg).unwrap().is_none());
        let bad = PickTrajectoryConfig {
            close_dwell_s: Real::NAN,
            ..cfg
        };
        assert!(plan_pick(&m, &table_grasp(), &m.standby, &bad).is_err());
        let mut outside = m.standby;
        outside[1] = 7.0;
        let msg = plan_pick(&m, &table_grasp(), &outside, &cfg)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("joint_state[1]") && msg.contains('7'), "{msg}");
    }
}
