//! Times the closed-form IK and the energy of a 1 kHz trajectory (RNEA at every sample + eq. 3.2)
//! on inputs written by `tools/robot_fixtures/bench_reference.py`, which runs this binary and
//! compares with roboticstoolbox-python's `ikine_LM` and `rne` on the same inputs. Prints one
//! JSON object to stdout.
//!
//! `cargo run -p grasp-core --release --example robot_timing -- INPUT.json`

use std::hint::black_box;
use std::time::Instant;

use grasp_core::math::{Real, pose_from_row_major};
use grasp_core::robot::energy::energy_report;
use grasp_core::robot::ik::inverse_flange;
use grasp_core::robot::{InverseDynamics, Joints, RobotModel, flange_pose};
use serde_json::{Value, json};

fn rows<const N: usize>(v: &Value, what: &str) -> Vec<[Real; N]> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: not an array"))
        .iter()
        .map(|r| {
            let r: Vec<Real> = r
                .as_array()
                .unwrap_or_else(|| panic!("{what}: row not an array"))
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect();
            r.try_into()
                .unwrap_or_else(|_| panic!("{what}: rows need {N} numbers"))
        })
        .collect()
}

fn median(mut v: Vec<Real>) -> Real {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: robot_timing INPUT.json");
    let text = std::fs::read_to_string(&path).expect("read the input file");
    let input: Value = serde_json::from_str(&text).expect("input is JSON");
    let model = RobotModel::ur5();
    let poses: Vec<_> = rows::<16>(&input["poses_flange_row_major"], "poses")
        .iter()
        .map(|m| pose_from_row_major(m).expect("rigid pose"))
        .collect();
    let q_start: Joints = rows::<6>(&json!([input["q_start"].clone()]), "q_start")[0];
    let rounds = input["rounds"].as_u64().unwrap_or(7) as usize;

    // IK: all solutions per pose, nearest 2π-equivalents to q_start.
    let mut solved = 0;
    let mut solution_counts = Vec::with_capacity(poses.len());
    let mut worst_residual: Real = 0.0;
    for pose in &poses {
        let sols = inverse_flange(&model, pose, &q_start).expect("valid inputs");
        if !sols.is_empty() {
            solved += 1;
        }
        for s in &sols {
            let got = flange_pose(&model, &s.joints);
            let err = (got.to_homogeneous() - pose.to_homogeneous()).abs().max();
            worst_residual = worst_residual.max(err);
        }
        solution_counts.push(sols.len());
    }
    let ik_passes = 200;
    let ik_us: Vec<Real> = (0..rounds)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..ik_passes {
                for pose in &poses {
                    black_box(inverse_flange(&model, black_box(pose), &q_start).unwrap());
                }
            }
            start.elapsed().as_secs_f64() * 1e6 / (ik_passes * poses.len()) as Real
        })
        .collect();

    // Energy of the trajectory: RNEA at every sample, then eq. 3.2.
    let t = &input["trajectory"];
    let dt = t["dt"].as_f64().expect("dt");
    let (q, qd, qdd) = (
        rows::<6>(&t["q"], "q"),
        rows::<6>(&t["qd"], "qd"),
        rows::<6>(&t["qdd"], "qdd"),
    );
    let energy_of = || {
        let dynamics = InverseDynamics::new(&model);
        let torques: Vec<Joints> = (0..q.len())
            .map(|k| dynamics.torques(&q[k], &qd[k], &qdd[k]))
            .collect();
        energy_report(&torques, &qd, dt)
    };
    let report = energy_of();
    let energy_passes = 20;
    let energy_ms: Vec<Real> = (0..rounds)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..energy_passes {
                black_box(energy_of());
            }
            start.elapsed().as_secs_f64() * 1e3 / energy_passes as Real
        })
        .collect();

    let out = json!({
        "ik_us_per_pose_median": median(ik_us.clone()),
        "ik_us_per_pose_rounds": ik_us,
        "ik_poses": poses.len(),
        "ik_solved": solved,
        "ik_solution_counts": solution_counts,
        "ik_worst_fk_residual": worst_residual,
        "energy_ms_median": median(energy_ms.clone()),
        "energy_ms_rounds": energy_ms,
        "energy_samples": q.len(),
        "energy_j": report.energy_j,
        "peak_torque_nm": report.peak_torque_nm,
    });
    println!("{out}");
}
