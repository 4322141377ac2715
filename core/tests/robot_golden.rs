//! Golden cross-check of core::robot against Corke's Robotics Toolbox for Python (fkine, rne) and
//! a numpy evaluation of eq. 3.2. The fixture is written by tools/robot_fixtures/make_fixtures.py
//! from the same parameter table; CI only reads the committed file.

use grasp_core::math::{Real, Vector, pose_to_row_major};
use grasp_core::robot::energy::energy_report;
use grasp_core::robot::{InverseDynamics, Joints, LinkInertia, RobotModel, flange_pose};
use serde_json::Value;

const FIXTURE: &str = include_str!("fixtures/ur5_golden.json");

fn fixture() -> Value {
    serde_json::from_str(FIXTURE).expect("fixture is valid JSON")
}

fn reals(v: &Value) -> Vec<Real> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn joints(v: &Value) -> Joints {
    reals(v).try_into().expect("6 joints")
}

fn rows(v: &Value) -> Vec<Joints> {
    v.as_array().expect("rows").iter().map(joints).collect()
}

#[test]
fn fixture_parameters_are_the_default_model() {
    let f = fixture();
    let model = RobotModel::ur5();
    let p = &f["model"];
    for (j, link) in model.dh.iter().enumerate() {
        let row = reals(&p["dh_a_alpha_d"][j]);
        assert_eq!(
            [link.a, link.alpha, link.d],
            [row[0], row[1], row[2]],
            "dh {j}"
        );
        assert_eq!(
            model.links[j].mass,
            p["mass"][j].as_f64().unwrap(),
            "mass {j}"
        );
        let com = reals(&p["com"][j]);
        assert_eq!(
            model.links[j].com,
            Vector::new(com[0], com[1], com[2]),
            "com {j}"
        );
        let cyl = reals(&p["cylinder_radius_length_axis"][j]);
        let expected = LinkInertia::cylinder(
            model.links[j].mass,
            model.links[j].com,
            cyl[0],
            cyl[1],
            cyl[2] as usize,
        );
        assert_eq!(model.links[j].inertia, expected.inertia, "inertia {j}");
    }
    assert_eq!(model.payload.mass, p["payload_mass"].as_f64().unwrap());
    let pc = reals(&p["payload_com"]);
    assert_eq!(model.payload.com, Vector::new(pc[0], pc[1], pc[2]));
    let g = reals(&p["gravity"]);
    assert_eq!(model.gravity, Vector::new(g[0], g[1], g[2]));
}

#[test]
fn forward_kinematics_matches_the_toolbox() {
    let f = fixture();
    let model = RobotModel::ur5();
    let cases = f["fk"].as_array().unwrap();
    assert_eq!(cases.len(), 50);
    for case in cases {
        let q = joints(&case["q"]);
        let want = reals(&case["flange_row_major"]);
        let got = pose_to_row_major(&flange_pose(&model, &q));
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() < 1e-9, "q {q:?}: {got:?} vs {want:?}");
        }
    }
}

fn assert_torques_close(got: &Joints, want: &Joints, what: &str) {
    for i in 0..6 {
        let tol = 1e-6 * want[i].abs() + 1e-9;
        assert!(
            (got[i] - want[i]).abs() <= tol,
            "{what} joint {i}: {} vs {}",
            got[i],
            want[i]
        );
    }
}

#[test]
fn static_torques_at_standby_match_the_toolbox() {
    let f = fixture();
    let model = RobotModel::ur5();
    // The fixture's pose is UR's customary standby, ours turned by π about the base joint.
    let q = joints(&f["static_standby"]["q"]);
    let mut turned = model.standby;
    turned[0] -= std::f64::consts::PI;
    assert_eq!(q, turned);
    let want = joints(&f["static_standby"]["tau"]);
    let dynamics = InverseDynamics::new(&model);
    let got = dynamics.torques(&q, &[0.0; 6], &[0.0; 6]);
    assert_torques_close(&got, &want, "standby facing -x");
    // Gravity is along the base joint's axis: turning about it changes no static torque.
    let at_standby = dynamics.torques(&model.standby, &[0.0; 6], &[0.0; 6]);
    assert_torques_close(&at_standby, &want, "standby");
}

#[test]
fn trajectory_torques_and_energy_match_the_toolbox() {
    let f = fixture();
    let t = &f["trajectory"];
    let (q, qd, qdd, tau) = (
        rows(&t["q"]),
        rows(&t["qd"]),
        rows(&t["qdd"]),
        rows(&t["tau"]),
    );
    assert!(q.len() > 100 && q.len() == qd.len() && q.len() == qdd.len() && q.len() == tau.len());
    let dynamics = InverseDynamics::new(&RobotModel::ur5());
    let got: Vec<Joints> = (0..q.len())
        .map(|k| dynamics.torques(&q[k], &qd[k], &qdd[k]))
        .collect();
    for k in 0..q.len() {
        assert_torques_close(&got[k], &tau[k], &format!("sample {k}"));
    }
    let dt = t["dt"].as_f64().unwrap();
    let energy = energy_report(&got, &qd, dt).energy_j;
    let want = t["energy_j"].as_f64().unwrap();
    assert!(
        (energy - want).abs() <= 1e-3 * want,
        "{energy} J vs {want} J"
    );
}
