//! Mechanical energy of a joint trajectory, the paper's eq. 3.2:
//! E = Σ_{i=1..6} Σ_k |τ_i(k)·ω_i(k)|·Δt, with τ from the inverse dynamics at every sample
//! (1 kHz in the paper) and absolute values so that braking work does not cancel driving work.

use crate::math::Real;
use crate::robot::dynamics::InverseDynamics;
use crate::robot::trajectory::JointTrajectory;
use crate::robot::ur5::{Joints, RobotModel};

/// Energy, duration and peak torques of one trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyReport {
    /// E of eq. 3.2 (J).
    pub energy_j: Real,
    /// Trajectory duration, first to last sample (s).
    pub duration_s: Real,
    /// max_k |τ_i(k)| per joint (N·m).
    pub peak_torque_nm: [Real; 6],
}

/// Eq. 3.2 over given torques and joint velocities sampled every `dt` seconds.
pub fn energy_report(torques: &[Joints], velocities: &[Joints], dt: Real) -> EnergyReport {
    let mut sum = EnergySum::new(dt);
    for (tau, omega) in torques.iter().zip(velocities) {
        sum.add(tau, omega);
    }
    sum.report()
}

/// The running sums of eq. 3.2, one sample at a time.
struct EnergySum {
    dt: Real,
    energy: Real,
    peak: [Real; 6],
    samples: usize,
}

impl EnergySum {
    fn new(dt: Real) -> Self {
        Self {
            dt,
            energy: 0.0,
            peak: [0.0; 6],
            samples: 0,
        }
    }

    fn add(&mut self, tau: &Joints, omega: &Joints) {
        for i in 0..6 {
            self.energy += (tau[i] * omega[i]).abs() * self.dt;
            self.peak[i] = self.peak[i].max(tau[i].abs());
        }
        self.samples += 1;
    }

    fn report(&self) -> EnergyReport {
        EnergyReport {
            energy_j: self.energy,
            duration_s: self.samples.saturating_sub(1) as Real * self.dt,
            peak_torque_nm: self.peak,
        }
    }
}

/// Runs the inverse dynamics (with the model's payload) along `trajectory` and applies eq. 3.2,
/// at every sample. A sample whose state (q, q̇, q̈) repeats the previous one exactly (the arm
/// at rest while the gripper closes) has the same torques, so they are reused rather than
/// recomputed: the sums are the same, term for term.
pub fn pick_energy(model: &RobotModel, trajectory: &JointTrajectory) -> EnergyReport {
    let dynamics = InverseDynamics::new(model);
    let mut sum = EnergySum::new(trajectory.dt);
    let mut previous: Option<(usize, Joints)> = None;
    let state = |k: usize| {
        (
            &trajectory.positions[k],
            &trajectory.velocities[k],
            &trajectory.accelerations[k],
        )
    };
    for k in 0..trajectory.len() {
        let (q, qd, qdd) = state(k);
        let tau = match previous {
            Some((j, tau)) if state(j) == (q, qd, qdd) => tau,
            _ => dynamics.torques(q, qd, qdd),
        };
        sum.add(&tau, qd);
        previous = Some((k, tau));
    }
    sum.report()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Pose, Rotation, Vector, na};
    use crate::robot::trajectory::{PickTrajectoryConfig, plan_pick};

    #[test]
    fn zero_velocity_means_zero_energy_but_nonzero_torque() {
        let m = RobotModel::ur5();
        let n = 500;
        let traj = JointTrajectory {
            dt: 1e-3,
            positions: vec![m.standby; n],
            velocities: vec![[0.0; 6]; n],
            accelerations: vec![[0.0; 6]; n],
            segments: Vec::new(),
        };
        let report = pick_energy(&m, &traj);
        assert_eq!(report.energy_j, 0.0);
        assert!((report.duration_s - 0.499).abs() < 1e-12);
        assert!(
            report.peak_torque_nm[1] > 10.0,
            "{:?}",
            report.peak_torque_nm
        );
    }

    #[test]
    fn energy_sums_absolute_power() {
        // Two samples, opposite power on two joints: absolute values add, they do not cancel.
        let torques = [[2.0, -3.0, 0.0, 0.0, 0.0, 0.0]; 2];
        let velocities = [[1.0, 1.0, 0.0, 0.0, 0.0, 0.0]; 2];
        let r = energy_report(&torques, &velocities, 0.5);
        assert!((r.energy_j - 5.0).abs() < 1e-12);
        assert_eq!(r.peak_torque_nm[1], 3.0);
    }

    #[test]
    fn a_table_pick_costs_joules_not_kilojoules() {
        let m = RobotModel::ur5();
        let grasp = Pose::from_parts(
            na::Translation3::new(-0.45, -0.15, 0.10),
            Rotation::from_axis_angle(&Vector::x_axis(), std::f64::consts::PI),
        );
        let plan = plan_pick(&m, &grasp, &m.standby, &PickTrajectoryConfig::default())
            .unwrap()
            .unwrap();
        let report = pick_energy(&m, &plan.trajectory);
        // The paper reports 7.84–9.27 J per grasp (Table 2); the same order of magnitude is the
        // sanity bound here.
        assert!(
            report.energy_j > 1.0 && report.energy_j < 100.0,
            "{} J over {} s",
            report.energy_j,
            report.duration_s
        );
        assert!(report.duration_s > 0.5);
    }
}
