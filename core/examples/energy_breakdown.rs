//! Where the energy of eq. 3.2 goes, for the grasps `/plan` returns on the shipped example
//! scene (the measurement behind docs/BENCHMARKS.md "Energy per grasp"): per segment, per joint,
//! without gravity, without the gripper payload, as net (regenerative) work instead of |τ·ω|,
//! and with the motion slowed down. Nothing here changes the model; it only re-runs it.
//!
//! `cargo run -p grasp-core --release --example energy_breakdown -- examples/scene.ply`

use grasp_core::cloud::io::CloudInput;
use grasp_core::math::{Real, Vector};
use grasp_core::pipeline::{Limits, Pipeline, PlanRequest, PlannerKind};
use grasp_core::robot::{
    InverseDynamics, JointTrajectory, Joints, LinkInertia, PickTrajectoryConfig, RobotModel,
    plan_pick,
};

/// (|τ·ω| energy, net work Σ τ·ω Δt) per joint over samples `range` of `traj`.
fn energies(
    model: &RobotModel,
    traj: &JointTrajectory,
    range: std::ops::Range<usize>,
) -> ([Real; 6], Real) {
    let dynamics = InverseDynamics::new(model);
    let mut abs = [0.0; 6];
    let mut net = 0.0;
    for k in range {
        let tau: Joints = dynamics.torques(
            &traj.positions[k],
            &traj.velocities[k],
            &traj.accelerations[k],
        );
        for i in 0..6 {
            let p = tau[i] * traj.velocities[k][i];
            abs[i] += p.abs() * traj.dt;
            net += p * traj.dt;
        }
    }
    (abs, net)
}

fn total(model: &RobotModel, traj: &JointTrajectory) -> Real {
    energies(model, traj, 0..traj.len()).0.iter().sum()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: energy_breakdown FILE.ply")?;
    let mut request = PlanRequest::new(CloudInput::Ply(std::fs::read(&path)?));
    request.planner = PlannerKind::Geometric;
    request.seed = 7;
    let response = Pipeline::new(Limits::default()).plan(&request)?;
    let model = request.robot.model();
    let config = PickTrajectoryConfig::default();
    println!(
        "grasp | E (J) | T (s) | to_pre_grasp / approach (J) | per joint 1..6 (J) | g = 0 (J) | \
         no payload (J) | net work (J) | limits / 2: E (J), T (s) | from the standby facing -x: E (J), T (s)"
    );
    for (i, g) in response.grasps.iter().enumerate() {
        let in_base = request.robot.camera_to_base * g.grasp.pose;
        let plan = plan_pick(&model, &in_base, &request.robot.joint_state, &config)?
            .ok_or("a returned grasp is reachable")?;
        let traj = &plan.trajectory;
        let seg = &traj.segments;
        let (move_j, _) = energies(&model, traj, seg[0].start..seg[0].start + seg[0].len);
        let (approach_j, approach_net) =
            energies(&model, traj, seg[1].start..seg[1].start + seg[1].len);
        let (per_joint, net) = energies(&model, traj, 0..traj.len());
        let e: Real = per_joint.iter().sum();

        let mut no_gravity = model.clone();
        no_gravity.gravity = Vector::zeros();
        let mut no_payload = model.clone();
        no_payload.payload = LinkInertia::point(0.0, Vector::zeros());
        let mut slow = model.clone();
        slow.max_joint_speed /= 2.0;
        slow.max_joint_acceleration /= 2.0;
        let slow_plan =
            plan_pick(&slow, &in_base, &request.robot.joint_state, &config)?.ok_or("reachable")?;
        // UR's customary standby: the default start turned by π about joint 1, facing base −x,
        // away from the table the default camera looks at.
        let mut away = request.robot.joint_state;
        away[0] -= std::f64::consts::PI;
        let from_away = plan_pick(&model, &in_base, &away, &config)?.ok_or("reachable")?;
        println!(
            "{i} | {e:.1} | {:.2} | {:.1} / {:.1} | {} | {:.1} | {:.1} | {net:.1} | {:.1}, {:.2} | {:.1}, {:.2}",
            traj.duration_s(),
            move_j.iter().sum::<Real>(),
            approach_j.iter().sum::<Real>(),
            per_joint
                .iter()
                .map(|v| format!("{v:.1}"))
                .collect::<Vec<_>>()
                .join(" "),
            total(&no_gravity, traj),
            total(&no_payload, traj),
            total(&slow, &slow_plan.trajectory),
            slow_plan.trajectory.duration_s(),
            total(&model, &from_away.trajectory),
            from_away.trajectory.duration_s(),
        );
        let d: Joints = std::array::from_fn(|j| plan.pre_grasp.joints[j] - model.standby[j]);
        let a: Joints = std::array::from_fn(|j| plan.grasp.joints[j] - plan.pre_grasp.joints[j]);
        println!(
            "    start -> pre-grasp joint motion (rad): {:?}; pre-grasp -> grasp: {:?}, {:.2} s, \
             net work {approach_net:.1} J",
            d.map(|v| (v * 100.0).round() / 100.0),
            a.map(|v| (v * 100.0).round() / 100.0),
            seg[1].duration_s,
        );
    }
    Ok(())
}
