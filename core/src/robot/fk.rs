//! Forward kinematics of a standard-DH chain: `T_0^6(q) = A_1(q1) · … · A_6(q6)` (base to
//! flange), then the fixed flange-to-TCP transform.

use crate::math::Pose;
use crate::robot::ur5::{Joints, RobotModel};

/// Pose of the flange (DH frame 6) in the base frame.
pub fn flange_pose(model: &RobotModel, q: &Joints) -> Pose {
    model
        .dh
        .iter()
        .zip(q)
        .fold(Pose::identity(), |acc, (link, &theta)| {
            acc * link.transform(theta)
        })
}

/// Pose of the tool center point in the base frame.
pub fn tcp_pose(model: &RobotModel, q: &Joints) -> Pose {
    flange_pose(model, q) * model.flange_to_tcp
}

/// Poses of DH frames 1..6 in the base frame (`frames[i]` is frame i+1).
pub fn link_frames(model: &RobotModel, q: &Joints) -> [Pose; 6] {
    let mut frames = [Pose::identity(); 6];
    let mut acc = Pose::identity();
    for (i, (link, &theta)) in model.dh.iter().zip(q).enumerate() {
        acc *= link.transform(theta);
        frames[i] = acc;
    }
    frames
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn zero_configuration_is_the_stretched_arm() {
        // At q = 0 the UR5 lies along base −x: x = a2 + a3, y = −(d4 + d6), z = d1 − d5, and
        // the flange z axis points along base −y (a hand computation from the DH table).
        let m = RobotModel::ur5();
        let t = flange_pose(&m, &[0.0; 6]);
        let p = t.translation.vector;
        let expected = Vector::new(-0.425 - 0.39225, -(0.10915 + 0.0823), 0.089159 - 0.09465);
        assert!((p - expected).norm() < 1e-12, "{p}");
        assert!((t.rotation * Vector::z() - Vector::new(0.0, -1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn standby_points_the_tool_down_over_the_workspace() {
        let m = RobotModel::ur5();
        let t = tcp_pose(&m, &m.standby);
        let z = t.rotation * Vector::z();
        assert!((z - Vector::new(0.0, 0.0, -1.0)).norm() < 1e-12, "{z}");
        let f = flange_pose(&m, &m.standby).translation.vector;
        // Hand computation: upper arm vertical (z = d1 + |a2|), forearm horizontal towards +x
        // (|a3|; joint 1 at π turns the DH chain's −x to +x), wrist 2 one d5 further along +x,
        // the flange one d6 below it; joint 4 offset d4 towards +y.
        let expected = Vector::new(0.39225 + 0.09465, 0.10915, 0.089159 + 0.425 - 0.0823);
        assert!((f - expected).norm() < 1e-12, "{f}");
        let tcp = t.translation.vector;
        assert!((tcp - (f - Vector::z() * 0.145)).norm() < 1e-12);
    }

    #[test]
    fn link_frames_end_at_the_flange() {
        let m = RobotModel::ur5();
        let q = [0.3, -1.0, 0.7, FRAC_PI_2, 0.2, -2.0];
        let frames = link_frames(&m, &q);
        let diff = frames[5].to_homogeneous() - flange_pose(&m, &q).to_homogeneous();
        assert!(diff.abs().max() < 1e-15);
    }
}
