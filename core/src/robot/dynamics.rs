//! Recursive Newton–Euler inverse dynamics for a standard-DH chain (Luh, Walker & Paul, "On-line
//! computational scheme for mechanical manipulators", 1980; the link-frame form of Corke,
//! "Robotics, Vision and Control", §9.1). Quantities of link i live in DH frame i; joint i
//! turns about z_{i−1}. Gravity enters as an upward acceleration of the base (−g), so the
//! torques include the static load. The payload is lumped into link 6.
//!
//! Forward (i = 1..6), with R_i = Rz(θ_i)·Rx(α_i), p*_i = (a_i, d_i sin α_i, d_i cos α_i),
//! r_i the center of mass and z = (0, 0, 1):
//!   ω_i = R_iᵀ(ω_{i−1} + z q̇_i)
//!   ω̇_i = R_iᵀ(ω̇_{i−1} + z q̈_i + ω_{i−1} × z q̇_i)
//!   v̇_i = R_iᵀ v̇_{i−1} + ω̇_i × p*_i + ω_i × (ω_i × p*_i)
//!   F_i = m_i (v̇_i + ω̇_i × r_i + ω_i × (ω_i × r_i)),   N_i = I_i ω̇_i + ω_i × I_i ω_i
//! Backward (i = 6..1), forces and moments about the joint-i axis point O_{i−1}:
//!   f_i = R_{i+1} f_{i+1} + F_i
//!   n_i = R_{i+1} n_{i+1} + p*_i × R_{i+1} f_{i+1} + (p*_i + r_i) × F_i + N_i
//!   τ_i = n_i · R_iᵀ z

use crate::math::{Real, Vector, na};
use crate::robot::ur5::{Joints, LinkInertia, RobotModel};

type Matrix3 = na::Matrix3<Real>;

/// The precomputed chain of one model: call [`InverseDynamics::torques`] per sample.
#[derive(Debug, Clone)]
pub struct InverseDynamics {
    sin_alpha: [Real; 6],
    cos_alpha: [Real; 6],
    pstar: [Vector; 6],
    links: [LinkInertia; 6],
    gravity: Vector,
}

impl InverseDynamics {
    pub fn new(model: &RobotModel) -> Self {
        let mut sin_alpha = [0.0; 6];
        let mut cos_alpha = [0.0; 6];
        let mut pstar = [Vector::zeros(); 6];
        for (i, link) in model.dh.iter().enumerate() {
            (sin_alpha[i], cos_alpha[i]) = link.alpha.sin_cos();
            pstar[i] = link.origin_in_own_frame();
        }
        Self {
            sin_alpha,
            cos_alpha,
            pstar,
            links: model.links_with_payload(),
            gravity: model.gravity,
        }
    }

    /// `R_i = Rz(θ)·Rx(α)` written out, cheaper than composing quaternions.
    fn rotation(&self, i: usize, theta: Real) -> Matrix3 {
        let (st, ct) = theta.sin_cos();
        let (sa, ca) = (self.sin_alpha[i], self.cos_alpha[i]);
        Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca)
    }

    /// Joint torques (N·m) that produce accelerations `qdd` at state (`q`, `qd`).
    pub fn torques(&self, q: &Joints, qd: &Joints, qdd: &Joints) -> Joints {
        let z = Vector::z();
        let mut rot = [Matrix3::identity(); 6];
        let mut force = [Vector::zeros(); 6];
        let mut moment = [Vector::zeros(); 6];
        let mut w = Vector::zeros();
        let mut wd = Vector::zeros();
        let mut vd = -self.gravity;
        for i in 0..6 {
            let r = self.rotation(i, q[i]);
            let rt = r.transpose();
            let w_new = rt * (w + z * qd[i]);
            wd = rt * (wd + z * qdd[i] + w.cross(&(z * qd[i])));
            w = w_new;
            let p = self.pstar[i];
            vd = rt * vd + wd.cross(&p) + w.cross(&w.cross(&p));
            let body = &self.links[i];
            let c = body.com;
            let vc = vd + wd.cross(&c) + w.cross(&w.cross(&c));
            force[i] = vc * body.mass;
            moment[i] = body.inertia * wd + w.cross(&(body.inertia * w));
            rot[i] = r;
        }
        let mut tau = [0.0; 6];
        let mut f = Vector::zeros();
        let mut n = Vector::zeros();
        for i in (0..6).rev() {
            let p = self.pstar[i];
            let c = self.links[i].com;
            let (f_child, n_child) = if i == 5 {
                (Vector::zeros(), Vector::zeros())
            } else {
                (rot[i + 1] * f, rot[i + 1] * n)
            };
            n = n_child + p.cross(&f_child) + (p + c).cross(&force[i]) + moment[i];
            f = f_child + force[i];
            // z_{i−1} in frame i is the last row of R_i.
            let axis = Vector::new(rot[i][(2, 0)], rot[i][(2, 1)], rot[i][(2, 2)]);
            tau[i] = n.dot(&axis);
        }
        tau
    }
}

/// One-shot [`InverseDynamics::torques`] for `model`.
pub fn inverse_dynamics(model: &RobotModel, q: &Joints, qd: &Joints, qdd: &Joints) -> Joints {
    InverseDynamics::new(model).torques(q, qd, qdd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::robot::fk::link_frames;

    /// Static gravity torque of joint i by brute force: the moment of every body's weight about
    /// the joint axis, τ_i = −Σ_{j ≥ i} (c_j − o_{i−1}) × (m_j g) · z_{i−1}, all in the base frame.
    fn static_torque_oracle(model: &RobotModel, q: &Joints) -> Joints {
        let frames = link_frames(model, q);
        let links = model.links_with_payload();
        let mut tau = [0.0; 6];
        for (i, t) in tau.iter_mut().enumerate() {
            let (origin, axis) = if i == 0 {
                (Vector::zeros(), Vector::z())
            } else {
                (
                    frames[i - 1].translation.vector,
                    frames[i - 1].rotation * Vector::z(),
                )
            };
            for j in i..6 {
                let c = frames[j] * crate::math::Point::from(links[j].com);
                let weight = model.gravity * links[j].mass;
                *t -= (c.coords - origin).cross(&weight).dot(&axis);
            }
        }
        tau
    }

    #[test]
    fn static_torques_at_standby_match_a_hand_computation() {
        // At (0, −π/2, π/2, −π/2, −π/2, 0), the standby turned by π about the base, the upper
        // arm is vertical and the forearm horizontal towards −x, so joint 3
        // (axis z2 = −y0 through the elbow, x = 0) holds the forearm, the wrist and the gripper.
        // A weight (0, 0, −m g) at horizontal offset c_x from the elbow has moment
        // (c × F)·z2 = −m g c_x; the joint supplies the opposite, τ3 = Σ m g c_x. Offsets from
        // the frames of the standby pose (hand-derived from the DH table):
        //   forearm: frame 3 at x = −|a3|, x3 = x0, com x = 0.15        → −0.39225 + 0.15
        //   link 4: frame 4 at x = −|a3|, z4 = −x0, com z = 0.01634     → −0.39225 − 0.01634
        //   link 5: frame 5 at x = −|a3| − d5, y5 = x0, com y = 0.0018  → −0.4869 + 0.0018
        //   link 6 and the gripper: on the flange axis                  → −0.4869
        // Gravity is along the base axis, so the torques do not depend on joint 1.
        let m = RobotModel::ur5();
        let facing_minus_x = [
            0.0,
            m.standby[1],
            m.standby[2],
            m.standby[3],
            m.standby[4],
            0.0,
        ];
        let g = 9.81;
        let x_wrist2 = -0.39225 - 0.09465;
        let terms = [
            (2.33, -0.39225 + 0.15),
            (1.219, -0.39225 - 0.01634),
            (1.219, x_wrist2 + 0.0018),
            (0.1879 + 0.925, x_wrist2),
        ];
        let tau3: Real = terms.iter().map(|(mass, x)| mass * g * x).sum();
        let zero = [0.0; 6];
        let got = inverse_dynamics(&m, &facing_minus_x, &zero, &zero);
        assert!(
            (got[2] - tau3).abs() < 1e-9,
            "rnea {} vs hand {}",
            got[2],
            tau3
        );
        // Joint 1 turns about the vertical: gravity gives it no torque.
        assert!(got[0].abs() < 1e-12);
        let at_standby = inverse_dynamics(&m, &m.standby, &zero, &zero);
        assert!((at_standby[2] - tau3).abs() < 1e-9);
    }

    #[test]
    fn static_torques_match_the_lever_arm_oracle() {
        let m = RobotModel::ur5();
        let mut rng = SplitMix64::new(11);
        let zero = [0.0; 6];
        for _ in 0..50 {
            let q: Joints = std::array::from_fn(|_| rng.range(-3.0, 3.0));
            let got = inverse_dynamics(&m, &q, &zero, &zero);
            let want = static_torque_oracle(&m, &q);
            for i in 0..6 {
                assert!(
                    (got[i] - want[i]).abs() < 1e-9,
                    "joint {i}: {} vs {}",
                    got[i],
                    want[i]
                );
            }
        }
    }

    #[test]
    fn torques_are_linear_in_acceleration_with_a_positive_definite_mass_matrix() {
        // τ(q, 0, q̈) − τ(q, 0, 0) = M(q) q̈ with M symmetric positive definite: build M
        // column by column and check both properties.
        let m = RobotModel::ur5();
        let id = InverseDynamics::new(&m);
        let q = [0.3, -1.1, 1.4, -0.8, 1.2, 0.5];
        let zero = [0.0; 6];
        let g = id.torques(&q, &zero, &zero);
        let mut mass = na::Matrix6::<Real>::zeros();
        for j in 0..6 {
            let mut e = [0.0; 6];
            e[j] = 1.0;
            let t = id.torques(&q, &zero, &e);
            for i in 0..6 {
                mass[(i, j)] = t[i] - g[i];
            }
        }
        assert!((mass - mass.transpose()).abs().max() < 1e-12);
        assert!(mass.symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn power_balance_holds_without_gravity() {
        // With g = 0, q̇ᵀτ = dK/dt where K = ½ q̇ᵀ M q̇: check by finite differences along a
        // smooth motion q(t) = q0 + v t + ½ a t².
        let mut m = RobotModel::ur5();
        m.gravity = Vector::zeros();
        let id = InverseDynamics::new(&m);
        let (q0, v, a) = (
            [0.2, -1.0, 1.0, -0.5, 0.7, 0.1],
            [0.5, -0.3, 0.8, 0.4, -0.6, 1.0],
            [0.3, 0.2, -0.4, 0.1, 0.5, -0.2],
        );
        let state = |t: Real| {
            let q: Joints = std::array::from_fn(|i| q0[i] + v[i] * t + 0.5 * a[i] * t * t);
            let qd: Joints = std::array::from_fn(|i| v[i] + a[i] * t);
            (q, qd)
        };
        let kinetic = |t: Real| {
            // K = ½ q̇ᵀ M q̇ = ½ q̇ᵀ (τ(q, 0, q̇)) with g = 0.
            let (q, qd) = state(t);
            let t = id.torques(&q, &[0.0; 6], &qd);
            0.5 * qd.iter().zip(t).map(|(x, y)| x * y).sum::<Real>()
        };
        let (t0, h) = (0.4, 1e-5);
        let (q, qd) = state(t0);
        let tau = id.torques(&q, &qd, &a);
        let power: Real = qd.iter().zip(tau).map(|(x, y)| x * y).sum();
        let dk = (kinetic(t0 + h) - kinetic(t0 - h)) / (2.0 * h);
        assert!(
            (power - dk).abs() < 1e-6 * power.abs().max(1.0),
            "{power} vs {dk}"
        );
    }
}
