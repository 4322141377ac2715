//! Property tests of the closed-form UR5 inverse kinematics: every returned solution maps back
//! to the target pose, the generating joint vector is among the solutions, interior poses have
//! all 8, and poses beyond reach have none.

use grasp_core::math::{Pose, Real, Vector, na};
use grasp_core::robot::ik::{
    angle_difference, inverse_flange, joint_distance_sq, nearest_solution,
};
use grasp_core::robot::{IkSolution, Joints, RobotModel, flange_pose};
use proptest::prelude::*;
use std::f64::consts::PI;

fn pose_error(a: &Pose, b: &Pose) -> Real {
    (a.to_homogeneous() - b.to_homogeneous()).abs().max()
}

fn contains_mod_2pi(solutions: &[IkSolution], q: &Joints, tol: Real) -> bool {
    solutions.iter().any(|s| {
        s.joints
            .iter()
            .zip(q)
            .all(|(a, b)| angle_difference(*a, *b).abs() < tol)
    })
}

fn check_round_trip(q: Joints, current: Joints, tol: Real) -> Result<(), TestCaseError> {
    let model = RobotModel::ur5();
    let target = flange_pose(&model, &q);
    let solutions = inverse_flange(&model, &target, &current).unwrap();
    prop_assert!(!solutions.is_empty(), "no solution for q = {:?}", q);
    for s in &solutions {
        let err = pose_error(&flange_pose(&model, &s.joints), &target);
        prop_assert!(
            err < 1e-9,
            "FK(IK) off by {:e} for {:?} (from q = {:?})",
            err,
            s,
            q
        );
        for (i, (&v, &c)) in s.joints.iter().zip(&current).enumerate() {
            prop_assert!(v.abs() <= 2.0 * PI + 1e-12);
            // The 2π-equivalent nearest the current state was picked: a shifted one is either
            // outside the limits or not nearer.
            for shifted in [v - 2.0 * PI, v + 2.0 * PI] {
                prop_assert!(
                    shifted.abs() > 2.0 * PI + 1e-12 || (shifted - c).abs() >= (v - c).abs() - 1e-9,
                    "joint {} = {} with current {}",
                    i,
                    v,
                    c
                );
            }
        }
    }
    // The generating q is among them, unless it is singular (then θ6 follows `current`).
    if !solutions.iter().any(|s| s.wrist_singular) {
        prop_assert!(
            contains_mod_2pi(&solutions, &q, tol),
            "q = {:?} not in {:?}",
            q,
            solutions
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn fk_of_every_solution_is_the_target(
        q in prop::array::uniform6(-2.0 * PI..2.0 * PI),
        current in prop::array::uniform6(-2.0 * PI..2.0 * PI),
    ) {
        check_round_trip(q, current, 1e-7)?;
    }

    /// Elbow clearly bent (θ3 ∈ ±[1.4, 1.9]), wrist clearly away from its singularity, and the
    /// wrist center clearly off the shoulder singularity (its distance from the base z axis
    /// 5 cm more than d4 = 0.10915 m, where the two θ1 branches meet): all the other branches
    /// then stay reachable and distinct, so the pose has exactly 8 solutions.
    #[test]
    fn interior_poses_have_eight_solutions(
        t1 in -PI..PI, t2 in -PI..PI, t3 in 1.4..1.9f64, t4 in -PI..PI,
        t5 in 0.5..2.6f64, t6 in -PI..PI, flip3 in any::<bool>(), flip5 in any::<bool>(),
    ) {
        let q = [t1, t2, if flip3 { -t3 } else { t3 }, t4, if flip5 { -t5 } else { t5 }, t6];
        let model = RobotModel::ur5();
        let target = flange_pose(&model, &q);
        // Wrist center p05 = flange origin − d6·z6 (UR5 DH: d6 = 0.0823 m).
        let wrist = target.translation.vector - target.rotation * (Vector::z() * 0.0823);
        prop_assume!(wrist.x.hypot(wrist.y) > 0.10915 + 0.05);
        let solutions = inverse_flange(&model, &target, &q).unwrap();
        prop_assert_eq!(solutions.len(), 8, "q = {:?}", q);
        for (i, a) in solutions.iter().enumerate() {
            for b in &solutions[i + 1..] {
                prop_assert!(joint_distance_sq(&a.joints, &b.joints) > 1e-6);
            }
        }
        let best = nearest_solution(&solutions, &q).unwrap();
        prop_assert!(joint_distance_sq(&best.joints, &q) < 1e-14);
    }

    #[test]
    fn poses_beyond_reach_have_no_solution(
        dir in prop::array::uniform3(-1.0..1.0f64),
        extra in 0.0..2.0f64,
        rot in prop::array::uniform3(-PI..PI),
    ) {
        let v = Vector::new(dir[0], dir[1], dir[2]);
        prop_assume!(v.norm() > 1e-3);
        let model = RobotModel::ur5();
        // The flange can be at most |a2| + |a3| + √(d4² + ...) from the shoulder; this bound
        // over-estimates the reach by adding every length.
        let reach = 0.425 + 0.39225 + 0.10915 + 0.09465 + 0.0823;
        let shoulder = Vector::new(0.0, 0.0, 0.089159);
        let p = shoulder + v.normalize() * (reach + 1e-6 + extra);
        let pose = Pose::from_parts(
            na::Translation3::from(p),
            na::UnitQuaternion::from_euler_angles(rot[0], rot[1], rot[2]),
        );
        prop_assert!(inverse_flange(&model, &pose, &model.standby).unwrap().is_empty());
    }
}

#[test]
fn exact_singularities_round_trip() {
    // θ5 = 0 (wrist), θ3 = 0 (elbow stretched), both, and the zero pose.
    let cases = [
        [0.3, -1.0, 1.2, 0.4, 0.0, 0.5],
        [0.3, -1.0, 0.0, 0.4, 1.0, 0.5],
        [0.3, -1.0, 0.0, 0.4, 0.0, 0.5],
        [0.0; 6],
        [0.1, -0.7, PI, 0.3, 1.1, -0.4],
    ];
    // At a fold the joint angles are only determined to ~√ε (the pose still to 1e-9).
    for q in cases {
        check_round_trip(q, [0.2; 6], 1e-6).unwrap();
    }
    let model = RobotModel::ur5();
    let flags = |q: &Joints| inverse_flange(&model, &flange_pose(&model, q), &[0.2; 6]).unwrap();
    assert!(
        flags(&cases[0])
            .iter()
            .any(|s| s.wrist_singular && s.joints[5] == 0.2)
    );
    assert!(flags(&cases[1]).iter().any(|s| s.elbow_singular));
}

#[test]
fn shoulder_singularity_merges_the_branches() {
    // Wrist center at distance exactly d4 from the base axis: θ1 has one solution.
    let model = RobotModel::ur5();
    let d4 = 0.10915;
    let rot = na::UnitQuaternion::from_euler_angles(PI, 0.0, 0.0); // tool pointing down
    let wrist_center = Vector::new(0.0, -d4, 0.3);
    let flange = Pose::from_parts(
        na::Translation3::from(wrist_center + (rot * Vector::z()) * 0.0823),
        rot,
    );
    let sols = inverse_flange(&model, &flange, &model.standby).unwrap();
    assert!(!sols.is_empty());
    assert!(sols.iter().all(|s| s.shoulder_singular));
    for s in &sols {
        assert!(pose_error(&flange_pose(&model, &s.joints), &flange) < 1e-9);
    }
    let t1 = sols[0].joints[0];
    assert!(
        sols.iter()
            .all(|s| angle_difference(s.joints[0], t1).abs() < 1e-9)
    );
    // A wrist center strictly inside that cylinder is out of reach.
    let inside = Pose::from_parts(
        na::Translation3::from(Vector::new(0.0, -0.9 * d4, 0.3) + (rot * Vector::z()) * 0.0823),
        rot,
    );
    assert!(
        inverse_flange(&model, &inside, &model.standby)
            .unwrap()
            .is_empty()
    );
}
