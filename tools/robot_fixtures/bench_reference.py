#!/usr/bin/env python3
"""Speed (and agreement) of core::robot against roboticstoolbox-python on the same inputs, in one
run:

- IK per pose: graspd's closed-form `inverse_flange` (all up to 8 solutions) against the toolbox's
  numerical `ikine_LM` (one solution per call, Levenberg-Marquardt from the start state), on
  seeded random flange poses FK(q), q uniform in [-pi, pi]^6 (so every pose is reachable).
- Energy per trajectory: RNEA at every sample of one standby -> pre-grasp -> grasp -> close pick
  at 1 kHz plus the eq. 3.2 sum, against the toolbox's `rne` (its C extension, called once on the
  whole trajectory matrix, and called per sample) plus the same sum in numpy.

The robot is the toolbox DHRobot of make_fixtures.py (graspd's parameter table). The script builds
and runs the Rust example `robot_timing` (release) on the inputs it wrote, then prints a markdown
table and writes target/robot_bench/results.json.

Usage (venv as in make_fixtures.py; pinned requirements.txt beside this file):
    /work/venv-rtb/bin/python tools/robot_fixtures/bench_reference.py [--poses 200] [--seed 7]
"""

import argparse
import json
import math
import pathlib
import statistics
import subprocess
import time

import numpy as np
import roboticstoolbox as rtb
from make_fixtures import build_robot

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT_DIR = ROOT / "target" / "robot_bench"
DT = 1e-3
STANDBY = np.array([0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0])
# core::robot defaults (docs/DESIGN.md §3; ur5.rs, trajectory.rs): limits, tool, approach, dwell.
V_MAX, A_MAX = math.pi, 1.4
TCP_OFFSET, APPROACH, DWELL = 0.145, 0.10, 0.5
PEAK_V, PEAK_A = 15.0 / 8.0, 10.0 / math.sqrt(3.0)


def tz(d):
    t = np.eye(4)
    t[2, 3] = d
    return t


def quintic_samples(q0, q1):
    """Samples of core::robot::trajectory::quintic_samples: the shortest whole number within
    the speed and acceleration limits."""
    delta = np.abs(q1 - q0)
    duration = np.max(np.maximum(PEAK_V * delta / V_MAX, np.sqrt(PEAK_A * delta / A_MAX)))
    return max(0, math.ceil(duration / DT - 1e-9))


def quintic(q0, q1, n):
    """Samples k = 0..n-1 of the quintic over n*dt (the end is the next segment's first)."""
    if n == 0:
        return np.zeros((0, 6)), np.zeros((0, 6)), np.zeros((0, 6))
    duration = n * DT
    tau = np.arange(n) / n
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    ds = 30 * tau**2 * (1 - tau) ** 2 / duration
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / duration**2
    d = q1 - q0
    return q0 + np.outer(s, d), np.outer(ds, d), np.outer(dds, d)


def pick_trajectory(robot):
    """standby -> pre-grasp -> grasp -> close for the top-down table grasp of core's robot bench
    (TCP at (-0.45, -0.15, 0.10) in the base frame, tool z down), joints from ikine_LM."""
    grasp_tcp = np.diag([1.0, -1.0, -1.0, 1.0])
    grasp_tcp[:3, 3] = [-0.45, -0.15, 0.10]
    flange = lambda tcp: tcp @ tz(-TCP_OFFSET)  # noqa: E731
    pre = robot.ikine_LM(flange(grasp_tcp @ tz(-APPROACH)), q0=STANDBY)
    grasp = robot.ikine_LM(flange(grasp_tcp), q0=pre.q)
    assert pre.success and grasp.success, (pre, grasp)
    parts = [quintic(STANDBY, pre.q, quintic_samples(STANDBY, pre.q)),
             quintic(pre.q, grasp.q, quintic_samples(pre.q, grasp.q))]
    n_close = math.ceil(DWELL / DT - 1e-9) + 1
    rest = np.zeros((n_close, 6))
    parts.append((np.tile(grasp.q, (n_close, 1)), rest, rest))
    q, qd, qdd = (np.vstack([p[i] for p in parts]) for i in range(3))
    return q, qd, qdd


def timed(f, rounds):
    """Median wall time (s) of f() over rounds, and the last result."""
    times, out = [], None
    for _ in range(rounds):
        start = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--poses", type=int, default=200)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    robot = build_robot()
    rng = np.random.default_rng(args.seed)

    # Inputs, written first so that both sides read the very same numbers.
    qs = rng.uniform(-math.pi, math.pi, (args.poses, 6))
    poses = [robot.fkine(q).A for q in qs]
    q, qd, qdd = pick_trajectory(robot)
    inputs = {
        "seed": args.seed,
        "rounds": args.rounds,
        "q_start": STANDBY.tolist(),
        "poses_flange_row_major": [p.reshape(-1).tolist() for p in poses],
        "trajectory": {"dt": DT, "q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist()},
    }
    input_path = OUT_DIR / "inputs.json"
    input_path.write_text(json.dumps(inputs))

    # Build the Rust side before timing anything, so the compiler does not share the CPU.
    subprocess.run(["cargo", "build", "-q", "--release", "-p", "grasp-core", "--example", "robot_timing"],
                   cwd=ROOT, check=True)

    # Toolbox IK: one ikine_LM call per pose from the start state, with its defaults (tol 1e-6
    # on E = e'We / 2, 30 iterations per search, up to 100 searches with random restarts, joint
    # limits on) and with tol 1e-14, the tightest it reaches (|e| ~ 1e-8): graspd's closed form is
    # exact to ~1e-15.
    def ik_run(solve, **kw):
        times, success, errors = [], 0, []
        for pose in poses:
            start = time.perf_counter()
            sol = solve(pose, q0=STANDBY, **kw)
            times.append(time.perf_counter() - start)
            if sol.success:
                success += 1
                errors.append(float(np.max(np.abs(robot.fkine(sol.q).A - pose))))
        return {"us_median": statistics.median(times) * 1e6, "us_mean": statistics.mean(times) * 1e6,
                "success": success, "fk_error_median": statistics.median(errors) if errors else None,
                "fk_error_max": max(errors) if errors else None,
                "fk_within_1e-9": sum(e < 1e-9 for e in errors)}

    ik_default = ik_run(robot.ikine_LM)
    ik_tight = ik_run(robot.ikine_LM, tol=1e-14)
    ik_ets = ik_run(robot.ets().ikine_LM)

    def rtb_energy_matrix():
        tau = robot.rne(q, qd, qdd)
        return float(np.sum(np.abs(tau * qd)) * DT)

    def rtb_energy_loop():
        tau = np.array([robot.rne(a, b, c) for a, b, c in zip(q, qd, qdd)])
        return float(np.sum(np.abs(tau * qd)) * DT)

    rne_matrix_s, rtb_energy = timed(rtb_energy_matrix, args.rounds)
    rne_loop_s, rtb_energy_2 = timed(rtb_energy_loop, 3)

    rust = json.loads(subprocess.run(
        [str(ROOT / "target" / "release" / "examples" / "robot_timing"), str(input_path)],
        cwd=ROOT, check=True, capture_output=True, text=True).stdout)

    ik_us, ets_us, tight_us = ik_default["us_median"], ik_ets["us_median"], ik_tight["us_median"]
    rust_ik = rust["ik_us_per_pose_median"]
    rust_e = rust["energy_ms_median"]
    counts = rust["ik_solution_counts"]
    results = {
        "rtb_version": rtb.__version__,
        "poses": args.poses,
        "seed": args.seed,
        "trajectory_samples": len(q),
        "trajectory_duration_s": (len(q) - 1) * DT,
        "ikine_LM_default": ik_default,
        "ikine_LM_tol_1e-14": ik_tight,
        "ets_ikine_LM_default": ik_ets,
        "rne_matrix_energy_ms": rne_matrix_s * 1e3,
        "rne_loop_energy_ms": rne_loop_s * 1e3,
        "rtb_energy_j": rtb_energy,
        "rust": rust,
        "energy_rel_diff": abs(rust["energy_j"] - rtb_energy) / rtb_energy,
    }
    (OUT_DIR / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    assert abs(rtb_energy - rtb_energy_2) <= 1e-9 * rtb_energy

    print(f"roboticstoolbox-python {rtb.__version__}; {args.poses} poses (seed {args.seed}); "
          f"trajectory {len(q)} samples at 1 kHz ({(len(q) - 1) * DT:.3f} s)\n")
    print("| quantity | graspd (Rust, release) | roboticstoolbox-python | ratio (rtb / graspd) |")
    print("| --- | --- | --- | --- |")
    print(f"| IK per pose (µs, median) | {rust_ik:.2f} (closed form, all solutions) "
          f"| {ik_us:.0f} (`ikine_LM`, 1 solution) | {ik_us / rust_ik:.0f}× |")
    print(f"| IK per pose, prebuilt ETS (µs) | {rust_ik:.2f} | {ets_us:.0f} (`ets().ikine_LM`) "
          f"| {ets_us / rust_ik:.0f}× |")
    print(f"| IK per pose, `tol=1e-14` (µs) | {rust_ik:.2f} | {tight_us:.0f} (`ikine_LM`) "
          f"| {tight_us / rust_ik:.0f}× |")
    print(f"| energy per trajectory (ms) | {rust_e:.3f} | {rne_matrix_s * 1e3:.2f} (`rne` on the matrix, C) "
          f"| {rne_matrix_s * 1e3 / rust_e:.1f}× |")
    print(f"| energy per trajectory, per-sample calls (ms) | {rust_e:.3f} | {rne_loop_s * 1e3:.0f} (`rne` per sample) "
          f"| {rne_loop_s * 1e3 / rust_e:.0f}× |")
    print()
    print(f"IK success: analytic {rust['ik_solved']}/{args.poses} poses "
          f"(solutions per pose min {min(counts)}, median {statistics.median(counts):.0f}, max {max(counts)}; "
          f"worst FK residual {rust['ik_worst_fk_residual']:.1e}); "
          "ikine_LM: " + "; ".join(
              f"{name}: {r['success']}/{args.poses} success, FK error median {r['fk_error_median']:.1e} "
              f"max {r['fk_error_max']:.1e}, {r['fk_within_1e-9']} within 1e-9"
              for name, r in (("defaults", ik_default), ("tol 1e-14", ik_tight))))
    print(f"energy: graspd {rust['energy_j']:.6f} J, toolbox {rtb_energy:.6f} J "
          f"(relative difference {results['energy_rel_diff']:.1e})")


if __name__ == "__main__":
    main()
