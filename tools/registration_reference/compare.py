"""Side-by-side registration benchmark: graspd's PPF + ICP against OpenCV's ppf_match_3d
(PPF3DDetector + its ICP) and OpenCV PPF + Open3D registration_icp, on the cases exported by

    cargo run -p grasp-sim --release --example registration_benchmark -- --trials N --export DIR

Each case is `<case>_scene.txt` (prepared scene rows "x y z nx ny nz"), `<kind>_model.txt` (the
model cloud, same rows), `<case>_truth.txt` (row-major 4x4 model -> scene), `<case>_ours.txt`
(our row-major pose; our PPF and ICP ms; the table normal our upright prior used).

    python compare.py DIR [--trial T]

appends one JSON line per finished case to DIR/compare_results.jsonl (a rerun skips the cases
already there, so a long run can be stopped and resumed; `--trial T` keeps only the cases of
trial T), then prints one Markdown table: success within 2 deg / 5 mm, median rotation and translation errors,
mean time per stage, for every method, per object and overall.

Settings, matched to ours where the libraries allow (see docs/BENCHMARKS.md):
- OpenCV PPF: relativeSamplingStep = relativeDistanceStep = 0.05 (Drost's tau_d, ours too),
  match with relativeSceneSampleStep = 1/5 (every fifth scene point a reference, as ours) and
  relativeSceneDistance = 0.05. Its results are filtered by the same upright prior ours uses
  (model +z within 10 deg of the table normal): without it OpenCV returns the flipped twins.
- OpenCV ICP: ppf_match_3d_ICP(iterations=100, tolerence=0.005, rejectionScale=2.5,
  numLevels=4) on the 3 best upright PPF poses, the lowest residual kept.
- Open3D: registration_icp point-to-point from the best upright OpenCV PPF pose, two passes
  as ours (max correspondence distance 2 model sampling steps, then 8 mm), 50 iterations each,
  relative_rmse 1e-6.
"""

import argparse
import glob
import json
import os
import sys
import time

import cv2
import numpy as np
import open3d as o3d

ROT_OK_DEG = 2.0
TRANS_OK_M = 0.005
UPRIGHT_TILT_DEG = 10.0


def load_rows(path):
    return np.loadtxt(path, dtype=np.float64).reshape(-1, 6)


def pose_error(estimate, truth):
    r = estimate[:3, :3].T @ truth[:3, :3]
    angle = np.degrees(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)))
    return angle, np.linalg.norm(estimate[:3, 3] - truth[:3, 3])


def diameter(points):
    return np.linalg.norm(points.max(axis=0) - points.min(axis=0))


def o3d_cloud(rows):
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(rows[:, :3]))
    pc.normals = o3d.utility.Vector3dVector(rows[:, 3:])
    return pc


def upright(pose, up):
    return pose[:3, :3] @ np.array([0.0, 0.0, 1.0]) @ up >= np.cos(np.radians(UPRIGHT_TILT_DEG))


def case_kind(case):
    return "_".join(case.split("_")[:2])


def run_case(directory, case, models):
    """Our exported pose and the two reference pipelines on one case: a list of result rows."""
    kind = case_kind(case)
    if kind not in models:
        rows = load_rows(os.path.join(directory, f"{kind}_model.txt"))
        detector = cv2.ppf_match_3d_PPF3DDetector(0.05, 0.05)
        t = time.perf_counter()
        detector.trainModel(rows.astype(np.float32))
        train_ms = (time.perf_counter() - t) * 1e3
        print(f"{kind}: OpenCV trainModel {train_ms:.0f} ms ({len(rows)} points)", file=sys.stderr)
        models[kind] = (rows, detector, o3d_cloud(rows), diameter(rows[:, :3]), train_ms)
    model_rows, detector, model_o3d, diam, train_ms = models[kind]
    truth = np.loadtxt(os.path.join(directory, f"{case}_truth.txt")).reshape(4, 4)
    scene_rows = load_rows(os.path.join(directory, f"{case}_scene.txt"))
    with open(os.path.join(directory, f"{case}_ours.txt")) as f:
        lines = f.read().split("\n")
    ours_pose = np.array(lines[0].split(), dtype=float).reshape(4, 4)
    ours_ppf, ours_icp = (float(v) for v in lines[1].split())
    up = np.array(lines[2].split(), dtype=float)

    scene32 = scene_rows.astype(np.float32)
    t = time.perf_counter()
    results = detector.match(scene32, 1.0 / 5.0, 0.05)
    ppf_ms = (time.perf_counter() - t) * 1e3
    kept = [r for r in results if upright(np.asarray(r.pose), up)][:3]
    best_ppf = np.asarray(kept[0].pose) if kept else np.eye(4)

    t = time.perf_counter()
    cv_pose = best_ppf
    if kept:
        icp = cv2.ppf_match_3d_ICP(100, 0.005, 2.5, 4)
        _, refined = icp.registerModelToScene(model_rows.astype(np.float32), scene32, kept)
        cv_pose = np.asarray(min(refined, key=lambda r: r.residual).pose)
    cv_icp_ms = (time.perf_counter() - t) * 1e3

    t = time.perf_counter()
    scene_o3d = o3d_cloud(scene_rows)
    p2p = o3d.pipelines.registration.TransformationEstimationPointToPoint()
    criteria = o3d.pipelines.registration.ICPConvergenceCriteria(
        relative_fitness=1e-6, relative_rmse=1e-6, max_iteration=50
    )
    o3d_pose = best_ppf
    for gate in (2.0 * 0.05 * diam, 0.008):
        o3d_pose = o3d.pipelines.registration.registration_icp(
            model_o3d, scene_o3d, gate, o3d_pose, p2p, criteria
        ).transformation
    o3d_icp_ms = (time.perf_counter() - t) * 1e3

    rows = []
    for method, pose, ppf, icp_ms in (
        ("graspd PPF + ICP", ours_pose, ours_ppf, ours_icp),
        ("OpenCV PPF + OpenCV ICP", cv_pose, ppf_ms, cv_icp_ms),
        ("OpenCV PPF + Open3D ICP", np.asarray(o3d_pose), ppf_ms, o3d_icp_ms),
    ):
        rot, trans = pose_error(pose, truth)
        rows.append({"case": case, "kind": kind, "method": method, "rot_deg": float(rot),
                     "trans_mm": float(trans * 1e3), "ppf_ms": float(ppf),
                     "icp_ms": float(icp_ms), "opencv_train_ms": float(train_ms)})
    return rows


def print_table(results):
    stats = {}
    train = {}
    for r in results:
        train[r["kind"]] = r["opencv_train_ms"]
        for key in (r["kind"], "all"):
            s = stats.setdefault((r["method"], key), {"n": 0, "ok": 0, "rot": [], "trans": [],
                                                      "ppf": 0.0, "icp": 0.0})
            s["n"] += 1
            s["ok"] += int(r["rot_deg"] <= ROT_OK_DEG and r["trans_mm"] <= TRANS_OK_M * 1e3)
            s["rot"].append(r["rot_deg"])
            s["trans"].append(r["trans_mm"])
            s["ppf"] += r["ppf_ms"]
            s["icp"] += r["icp_ms"]
    print("| method | object | success (≤2°, ≤5 mm) | median rot (°) | median trans (mm) "
          "| PPF (ms) | ICP (ms) | total (ms) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for (method, key), s in sorted(stats.items(), key=lambda kv: (kv[0][1] == "all", kv[0])):
        n = s["n"]
        ppf, icp = s["ppf"] / n, s["icp"] / n
        print(f"| {method} | {key} | {s['ok']}/{n} ({100.0 * s['ok'] / n:.0f}%) "
              f"| {np.median(s['rot']):.2f} | {np.median(s['trans']):.2f} "
              f"| {ppf:.0f} | {icp:.0f} | {ppf + icp:.0f} |")
    for kind, train_ms in sorted(train.items()):
        print(f"\nOpenCV model training (once per model, not in the table), {kind}: "
              f"{train_ms:.0f} ms", end="")
    print()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("directory", nargs="?", default="registration_cases")
    parser.add_argument("--trial", type=int, help="only the cases of this trial index")
    args = parser.parse_args()
    directory = args.directory
    cases = sorted(os.path.basename(p)[: -len("_truth.txt")]
                   for p in glob.glob(os.path.join(directory, "*_truth.txt")))
    if args.trial is not None:
        cases = [c for c in cases if c.rsplit("_", 1)[1] == str(args.trial)]
    if not cases:
        sys.exit(f"no matching *_truth.txt in {directory}")
    log_path = os.path.join(directory, "compare_results.jsonl")
    results = []
    if os.path.exists(log_path):
        with open(log_path) as f:
            results = [json.loads(line) for line in f if line.strip()]
    done = {r["case"] for r in results}
    models = {}
    with open(log_path, "a") as log:
        for case in cases:
            if case in done:
                continue
            rows = run_case(directory, case, models)
            for row in rows:
                log.write(json.dumps(row) + "\n")
            log.flush()
            results.extend(rows)
            print(f"{case}: done", file=sys.stderr)
    wanted = set(cases)
    print_table([r for r in results if r["case"] in wanted])


if __name__ == "__main__":
    main()
