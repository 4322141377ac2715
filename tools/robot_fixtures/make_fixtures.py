#!/usr/bin/env python3
"""Regenerates core/tests/fixtures/ur5_golden.json, the independent reference for the UR5
kinematics and dynamics of core::robot (checked by core/tests/robot_golden.rs).

Reference: Peter Corke's Robotics Toolbox for Python (PyPI `roboticstoolbox-python`, pinned in
requirements.txt beside this file): `DHRobot.fkine` for forward kinematics and `DHRobot.rne`
(recursive Newton-Euler) for joint torques. The energy of the trajectory is eq. 3.2 of the
paper evaluated here with numpy.

The DHRobot is built explicitly from graspd's table (docs/DESIGN.md §3; UR's published DH, masses
and centers of mass; ur_description cylinder inertias; the gripper as a 0.925 kg point mass at the
TCP lumped into link 6), because the toolbox's own `rtb.models.DH.UR5()` differs from UR's published
table in d1, in the sign of link 5's center of mass and in m6, and carries no inertias. The
differences are printed and recorded in the fixture.

Usage (CI has no Python; the fixture is committed):
    python3 -m venv /work/venv-rtb
    /work/venv-rtb/bin/pip install -r tools/robot_fixtures/requirements.txt
    /work/venv-rtb/bin/python tools/robot_fixtures/make_fixtures.py
"""

import json
import math
import pathlib

import numpy as np
import roboticstoolbox as rtb
from roboticstoolbox import DHRobot, RevoluteDH

OUT = pathlib.Path(__file__).resolve().parents[2] / "core" / "tests" / "fixtures" / "ur5_golden.json"
SEED = 20240607
DT = 1e-3

# (a, alpha, d) per joint: UR5 CB3 standard DH.
DH = [
    (0.0, math.pi / 2, 0.089159),
    (-0.425, 0.0, 0.0),
    (-0.39225, 0.0, 0.0),
    (0.0, math.pi / 2, 0.10915),
    (0.0, -math.pi / 2, 0.09465),
    (0.0, 0.0, 0.0823),
]
MASS = [3.7, 8.393, 2.33, 1.219, 1.219, 0.1879]
COM = [
    [0.0, -0.02561, 0.00193],
    [0.2125, 0.0, 0.11336],
    [0.15, 0.0, 0.0265],
    [0.0, -0.0018, 0.01634],
    [0.0, 0.0018, 0.01634],
    [0.0, 0.0, -0.001159],
]
# Solid cylinders (radius, length, axis index in the DH frame) from ur_description.
CYLINDER = [(0.075, 0.178, 1), (0.06, 0.425, 0), (0.06, 0.39225, 0), (0.06, 0.095, 1), (0.06, 0.085, 1), (0.0375, 0.0305, 2)]
PAYLOAD_MASS = 0.925
PAYLOAD_COM = [0.0, 0.0, 0.145]
GRAVITY = [0.0, 0.0, -9.81]


def cylinder_inertia(m, r, length, axis):
    diag = np.full(3, m * (3 * r * r + length * length) / 12.0)
    diag[axis] = 0.5 * m * r * r
    return np.diag(diag)


def lump(m1, c1, i1, m2, c2, i2):
    """One rigid body from two, in a common frame (parallel-axis theorem)."""
    m = m1 + m2
    c = (m1 * np.asarray(c1) + m2 * np.asarray(c2)) / m
    out = np.zeros((3, 3))
    for mk, ck, ik in ((m1, c1, i1), (m2, c2, i2)):
        r = np.asarray(ck) - c
        out += ik + mk * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    return m, c, out


def build_robot():
    links = []
    for j, (a, alpha, d) in enumerate(DH):
        m, c, inertia = MASS[j], np.array(COM[j]), cylinder_inertia(MASS[j], *CYLINDER[j])
        if j == 5:
            m, c, inertia = lump(m, c, inertia, PAYLOAD_MASS, PAYLOAD_COM, np.zeros((3, 3)))
        links.append(RevoluteDH(d=d, a=a, alpha=alpha, m=m, r=c, I=inertia, Jm=0.0, B=0.0, Tc=[0.0, 0.0], G=1.0))
    return DHRobot(links, name="UR5-graspd", gravity=GRAVITY)


def toolbox_model_differences():
    ref = rtb.models.DH.UR5()
    diffs = []
    for j, link in enumerate(ref.links):
        a, alpha, d = DH[j]
        for name, ours, theirs in (("a", a, link.a), ("alpha", alpha, link.alpha), ("d", d, link.d), ("m", MASS[j], link.m)):
            if abs(ours - theirs) > 1e-12:
                diffs.append(f"link {j + 1} {name}: graspd {ours}, rtb.models.DH.UR5 {theirs}")
        if np.max(np.abs(np.array(COM[j]) - np.asarray(link.r).ravel())) > 1e-12:
            diffs.append(f"link {j + 1} com: graspd {COM[j]}, rtb.models.DH.UR5 {[float(v) for v in np.asarray(link.r).ravel()]}")
        if np.max(np.abs(np.asarray(link.I))) == 0.0:
            diffs.append(f"link {j + 1} inertia: rtb.models.DH.UR5 has none")
    return diffs


def quintic(q0, q1, duration):
    n = int(round(duration / DT))
    t = np.arange(n + 1) * DT
    tau = t / duration
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / duration
    dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / duration**2
    delta = q1 - q0
    return q0 + np.outer(s, delta), np.outer(ds, delta), np.outer(dds, delta)


def main():
    robot = build_robot()
    diffs = toolbox_model_differences()
    for line in diffs:
        print("differs:", line)
    rng = np.random.default_rng(SEED)

    fk = []
    for _ in range(50):
        q = rng.uniform(-math.pi, math.pi, 6)
        pose = robot.fkine(q).A
        fk.append({"q": q.tolist(), "flange_row_major": pose.reshape(-1).tolist()})

    # A fast 0.3 s quintic between two random configurations: large velocities and
    # accelerations exercise the Coriolis, centripetal and inertial terms, not only gravity.
    q0 = rng.uniform(-2.0, 2.0, 6)
    q1 = q0 + rng.uniform(-0.6, 0.6, 6)
    qs, qds, qdds = quintic(q0, q1, 0.3)
    tau = np.array([robot.rne(q, qd, qdd) for q, qd, qdd in zip(qs, qds, qdds)])
    energy = float(np.sum(np.abs(tau * qds)) * DT)  # eq. 3.2
    # UR's customary standby; graspd's is this pose turned by pi about the base joint, which
    # changes no static torque (gravity is along that axis).
    standby = np.array([0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0])
    static = robot.rne(standby, np.zeros(6), np.zeros(6))

    fixture = {
        "generator": "tools/robot_fixtures/make_fixtures.py",
        "reference": f"roboticstoolbox-python {rtb.__version__} DHRobot.fkine / DHRobot.rne",
        "seed": SEED,
        "model": {
            "dh_a_alpha_d": [list(x) for x in DH],
            "mass": MASS,
            "com": COM,
            "cylinder_radius_length_axis": [list(x) for x in CYLINDER],
            "payload_mass": PAYLOAD_MASS,
            "payload_com": PAYLOAD_COM,
            "gravity": GRAVITY,
        },
        "toolbox_ur5_differences": diffs,
        "fk": fk,
        "static_standby": {"q": standby.tolist(), "tau": np.asarray(static).tolist()},
        "trajectory": {
            "dt": DT,
            "q": qs.tolist(),
            "qd": qds.tolist(),
            "qdd": qdds.tolist(),
            "tau": tau.tolist(),
            "energy_j": energy,
        },
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(fixture, indent=1) + "\n")
    print(f"wrote {OUT} ({len(fk)} poses, {len(qs)} samples, energy {energy:.6f} J)")


if __name__ == "__main__":
    main()
